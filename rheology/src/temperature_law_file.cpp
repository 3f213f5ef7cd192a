// The temperature law's law file (format "vibrheo-law", version 3, form "temperature"; docs/law-file.md).
#include <utility>

#include "default_law_text.hpp"
#include "law_json.hpp"
#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/temperature_law.hpp"

namespace vibrheo::rheology {

namespace {

using detail::json;
using detail::StrictObject;
constexpr int temperature_version = 3;
constexpr const char* temperature_form = "temperature";

// The parameter a law-file key names: the one mapping of keys to members that the reader, the writer's callers
// and the fit share.
template <class Parameters>
auto& slot(Parameters& P, const std::string& key) {
  if (key == "mu_s0") return P.mu_s0;
  if (key == "mu_s0_pressure.p_tilde_c") return P.mu_s0_p_tilde_c;
  if (key == "mu_s0_pressure.exponent") return P.mu_s0_exponent;
  if (key == "rate.b") return P.rate.b;
  if (key == "rate.a") return P.rate.a;
  if (key == "rate.mu_2") return P.rate.mu_2;
  if (key == "rate.I_0") return P.rate.I_0;
  if (key == "weakening.Theta_scale") return P.Theta_scale;
  if (key == "weakening.I_c") return P.I_c;
  if (key == "weakening.exponent") return P.weakening_exponent;
  if (key == "heat.diffusion_length") return P.diffusion_length;
  if (key == "heat.shear_temperature") return P.shear_temperature;
  if (key == "wall.c0") return P.wall_c0;
  if (key == "wall.en_slope") return P.wall_en_slope;
  if (key == "wall.V2_exponent") return P.wall_V2_exponent;
  if (key == "wall.A2p_exponent") return P.wall_A2p_exponent;
  if (key == "wall.f_tilde") return P.wall_f_tilde;
  if (key == "wall.f_exponent") return P.wall_f_exponent;
  if (key == "bulk.c") return P.bulk_c;
  if (key == "bulk.f_tilde") return P.bulk_f_tilde;
  throw InputError(key, "not a parameter of the temperature law");
}

}  // namespace

void set_temperature_law_parameter(TemperatureLawParameters& P, const std::string& key, double value) {
  slot(P, key) = value;
}

double temperature_law_parameter(const TemperatureLawParameters& P, const std::string& key) { return slot(P, key); }

std::string to_temperature_law_json(const TemperatureLawParameters& P) {
  json j;
  j["format"] = detail::law_format_name;
  j["version"] = temperature_version;
  j["label"] = P.label;
  j["source"] = P.source;
  j["form"] = temperature_form;
  j["mu_s0"] = P.mu_s0;
  j["mu_s0_pressure"] = {{"p_tilde_c", P.mu_s0_p_tilde_c}, {"exponent", P.mu_s0_exponent}};
  j["weakened_below"] = P.weakened_below;
  j["rate"] = detail::rate_json(P.rate);
  j["weakening"] = {{"Theta_scale", P.Theta_scale}, {"I_c", P.I_c}, {"exponent", P.weakening_exponent}};
  j["heat"] = {{"diffusion_length", P.diffusion_length}, {"shear_temperature", P.shear_temperature}};
  j["wall"] = {{"c0", P.wall_c0},
               {"en_slope", P.wall_en_slope},
               {"V2_exponent", P.wall_V2_exponent},
               {"A2p_exponent", P.wall_A2p_exponent},
               {"f_tilde", P.wall_f_tilde},
               {"f_exponent", P.wall_f_exponent}};
  j["bulk"] = {{"c", P.bulk_c}, {"f_tilde", P.bulk_f_tilde}};
  j["envelope"] = detail::envelope_json(P.envelope);
  if (P.calibration) j["calibration"] = detail::calibration_json(*P.calibration);
  return j.dump(2) + "\n";
}

TemperatureLawParameters parse_temperature_law_json(const std::string& text, const std::string& origin) {
  const json j = detail::parse_law_text(text, origin);
  return detail::with_origin(origin, [&] {
    StrictObject root(j, "");
    if (root.string("format") != detail::law_format_name)
      throw InputError("format", "expected \"" + std::string(detail::law_format_name) + "\"");
    detail::read_version(root, {temperature_version});
    TemperatureLawParameters P;
    P.label = root.string("label");
    P.source = root.string("source");
    if (const std::string form = root.string("form"); form != temperature_form)
      throw InputError("form", "got '" + form + "'; allowed: \"temperature\" (a gated law has version 1 or 2)");
    P.mu_s0 = root.number("mu_s0");
    {
      StrictObject m = root.object("mu_s0_pressure");
      P.mu_s0_p_tilde_c = m.number("p_tilde_c");
      P.mu_s0_exponent = m.number("exponent");
      m.finish();
    }
    P.weakened_below = root.number("weakened_below");
    {
      StrictObject r = root.object("rate");
      detail::read_rate(r, P.rate);
      r.finish();
    }
    // Every number of the remaining objects is a parameter with a law-file key "object.name".
    auto read_numbers = [&](const std::string& object, std::initializer_list<const char*> names) {
      StrictObject o = root.object(object);
      for (const char* name : names) slot(P, object + "." + name) = o.number(name);
      o.finish();
    };
    read_numbers("weakening", {"Theta_scale", "I_c", "exponent"});
    read_numbers("heat", {"diffusion_length", "shear_temperature"});
    read_numbers("wall", {"c0", "en_slope", "V2_exponent", "A2p_exponent", "f_tilde", "f_exponent"});
    read_numbers("bulk", {"c", "f_tilde"});
    P.envelope = detail::read_envelope(root.object("envelope"));
    if (root.has("calibration")) P.calibration = detail::read_calibration(root.object("calibration"));
    root.finish();
    P.validate();
    return P;
  });
}

TemperatureLawParameters read_temperature_law_file(const std::string& path) {
  return parse_temperature_law_json(read_text_file("law", path, "law file (JSON)"), path);
}

namespace {
constexpr std::string_view builtin_temperature = "builtin:temperature";
}

TemperatureLawParameters load_temperature_law(const std::string& spec) {
  if (spec.empty() || spec == builtin_temperature)
    return parse_temperature_law_json(detail::default_temperature_law_text(),
                                      std::string("built-in ") + detail::default_temperature_law_path());
  if (spec.rfind("builtin:", 0) == 0)
    throw InputError("law", "no built-in temperature law '" + spec + "'; allowed: " + std::string(builtin_temperature) +
                                " (the reference calibration) or a temperature law file's path");
  return read_temperature_law_file(spec);
}

std::string temperature_law_origin(const std::string& spec) {
  if (spec.empty() || spec == builtin_temperature)
    return std::string("built-in \"temperature\" (") + detail::default_temperature_law_path() + ", the reference calibration)";
  return spec;
}

void write_temperature_law_file(const std::string& path, const TemperatureLawParameters& parameters) {
  parameters.validate();
  write_file_atomically(path, to_temperature_law_json(parameters));
}

std::string law_file_kind(const std::string& text, const std::string& origin) {
  const json j = detail::parse_law_text(text, origin);
  if (!j.is_object()) throw InputError(origin, "expected a JSON object");
  const auto form = j.find("form");
  return form != j.end() && form->is_string() && form->get<std::string>() == temperature_form ? "temperature" : "gated";
}

}  // namespace vibrheo::rheology
