#include "vibrheo/rheology/law_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string_view>

#include "default_law_text.hpp"
#include "law_json.hpp"
#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::rheology {

namespace {

using detail::json;
using detail::StrictObject;
constexpr const char* format_name = detail::law_format_name;
// Version 2 adds "form" (LawForm) and the keys of the forms beyond the paper's; a version-1 file is the paper's
// form and still loads. Version 3 is the temperature law's (temperature_law.hpp): this reader refuses it by name.
constexpr int format_version = 2;

}  // namespace

std::string to_law_json(const VibrationLawParameters& P) {
  json j;
  j["format"] = format_name;
  j["version"] = format_version;
  j["label"] = P.label;
  j["source"] = P.source;
  j["form"] = P.form.name();
  j["mu_s0"] = P.mu_s0;
  if (P.form.mu_s0 == LawForm::StaticFriction::pressure)
    j["mu_s0_pressure"] = {{"p_tilde_c", P.mu_s0_p_tilde_c}, {"exponent", P.mu_s0_exponent}};
  j["weakened_below"] = P.weakened_below;
  if (P.form.onset == LawForm::Onset::V2)
    j["gates"] = {{"V2_on", P.V2_on}, {"V2_full", P.V2_full}};
  else
    j["gates"] = {{"Gamma_on", P.Gamma_on}, {"Gamma_full", P.Gamma_full}};
  j["gates"]["f_tilde_full"] = P.f_tilde_full;
  j["gates"]["f_tilde_off"] = P.f_tilde_off;
  if (P.form.gates == LawForm::Gates::shift) {
    j["gates"]["Gamma_shift"] = P.Gamma_shift;
    j["gates"]["f_tilde_shift"] = P.f_tilde_shift;
  }
  if (P.form.f_gate == LawForm::FrequencyGate::by_e_n) j["gates"]["f_tilde_e_n_slope"] = P.f_tilde_e_n_slope;
  const bool log_linear = P.form.beta == LawForm::Beta::log_linear;
  json by_en = json::array();
  for (const auto& a : P.anchors) {
    by_en.push_back({{"en", a.e_n}, {"beta", a.beta}, {"A2_over_p_half", a.A2_over_p_half}});
    if (log_linear) by_en.back()["beta_slope"] = a.beta_slope;
  }
  j["amplitude"] = {{"p_tilde_ref", P.p_tilde_ref}};
  if (log_linear) j["amplitude"]["beta_p_tilde_range"] = detail::range_json(P.beta_p_tilde_range);
  j["amplitude"]["by_en"] = by_en;
  j["rate"] = detail::rate_json(P.rate);
  if (P.form.rate == LawForm::RateCoupling::fade) {
    j["rate"]["I_fade"] = P.I_fade;
    j["rate"]["fade_exponent"] = P.fade_exponent;
  }
  j["envelope"] = detail::envelope_json(P.envelope);
  if (P.calibration) j["calibration"] = detail::calibration_json(*P.calibration);
  // max_digits10 round trip: nlohmann prints doubles with 17 significant digits where needed.
  return j.dump(2) + "\n";
}

VibrationLawParameters parse_law_json(const std::string& text, const std::string& origin) {
  const json j = detail::parse_law_text(text, origin);
  return detail::with_origin(origin, [&] {
    StrictObject root(j, "");
    if (root.string("format") != format_name)
      throw InputError("format", "expected \"" + std::string(format_name) + "\"");
    if (root.has("form") && j["form"] == "temperature")
      throw InputError("form", "this file holds a temperature law (version 3, docs/law-file.md); this use needs a "
                               "gated law (form gates=...): give it where a temperature law is read (--law of "
                               "`vibrheo law`, `vibrheo predict`) or name a gated law file");
    const int version = detail::read_version(root, {1, format_version});
    VibrationLawParameters P;
    P.label = root.string("label");
    P.source = root.string("source");
    // Version 1 has no "form": it is the paper's.
    if (version >= 2) P.form = LawForm::parse(root.string("form"), "form");
    P.mu_s0 = root.number("mu_s0");
    if (P.form.mu_s0 == LawForm::StaticFriction::pressure) {
      StrictObject m = root.object("mu_s0_pressure");
      P.mu_s0_p_tilde_c = m.number("p_tilde_c");
      P.mu_s0_exponent = m.number("exponent");
      m.finish();
    }
    P.weakened_below = root.number("weakened_below");
    {
      StrictObject g = root.object("gates");
      if (P.form.onset == LawForm::Onset::V2) {
        P.V2_on = g.number("V2_on");
        P.V2_full = g.number("V2_full");
      } else {
        P.Gamma_on = g.number("Gamma_on");
        P.Gamma_full = g.number("Gamma_full");
      }
      P.f_tilde_full = g.number("f_tilde_full");
      P.f_tilde_off = g.number("f_tilde_off");
      if (P.form.gates == LawForm::Gates::shift) {
        P.Gamma_shift = g.number("Gamma_shift");
        P.f_tilde_shift = g.number("f_tilde_shift");
      }
      if (P.form.f_gate == LawForm::FrequencyGate::by_e_n) P.f_tilde_e_n_slope = g.number("f_tilde_e_n_slope");
      g.finish();
    }
    {
      const bool log_linear = P.form.beta == LawForm::Beta::log_linear;
      StrictObject a = root.object("amplitude");
      P.p_tilde_ref = a.number("p_tilde_ref");
      if (log_linear) P.beta_p_tilde_range = a.range("beta_p_tilde_range");
      const json& list = a.member("by_en");
      if (!list.is_array()) throw InputError("amplitude.by_en", "expected a list of {en, beta, A2_over_p_half}");
      for (std::size_t i = 0; i < list.size(); ++i) {
        StrictObject entry(list[i], "amplitude.by_en[" + std::to_string(i) + "]");
        P.anchors.push_back({entry.number("en"), entry.number("beta"), entry.number("A2_over_p_half"),
                             log_linear ? entry.number("beta_slope") : 0.0});
        entry.finish();
      }
      a.finish();
    }
    {
      StrictObject r = root.object("rate");
      detail::read_rate(r, P.rate);
      if (P.form.rate == LawForm::RateCoupling::fade) {
        P.I_fade = r.number("I_fade");
        P.fade_exponent = r.number("fade_exponent");
      }
      r.finish();
    }
    P.envelope = detail::read_envelope(root.object("envelope"));
    if (root.has("calibration")) P.calibration = detail::read_calibration(root.object("calibration"));
    root.finish();
    P.validate();
    return P;
  });
}

VibrationLawParameters read_law_file(const std::string& path) {
  return parse_law_json(read_text_file("law", path, "law file (JSON)"), path);
}

void write_law_file(const std::string& path, const VibrationLawParameters& parameters) {
  parameters.validate();
  write_file_atomically(path, to_law_json(parameters));
}

namespace {
// The parameter a law-file key names, as a reference into the parameters (const or not): the one mapping of
// keys to members that set_law_parameter and law_parameter share.
template <class Parameters>
auto& parameter_slot(Parameters& P, const std::string& key) {
  if (key == "mu_s0") return P.mu_s0;
  if (key == "rate.b") return P.rate.b;
  if (key == "rate.a") return P.rate.a;
  if (key == "rate.mu_2") return P.rate.mu_2;
  if (key == "rate.I_0") return P.rate.I_0;
  if (key == "gates.Gamma_on") return P.Gamma_on;
  if (key == "gates.Gamma_full") return P.Gamma_full;
  if (key == "gates.V2_on") return P.V2_on;
  if (key == "gates.V2_full") return P.V2_full;
  if (key == "gates.f_tilde_full") return P.f_tilde_full;
  if (key == "gates.f_tilde_off") return P.f_tilde_off;
  if (key == "gates.Gamma_shift") return P.Gamma_shift;
  if (key == "gates.f_tilde_shift") return P.f_tilde_shift;
  if (key == "gates.f_tilde_e_n_slope") return P.f_tilde_e_n_slope;
  if (key == "mu_s0_pressure.p_tilde_c") return P.mu_s0_p_tilde_c;
  if (key == "mu_s0_pressure.exponent") return P.mu_s0_exponent;
  if (key == "rate.I_fade") return P.I_fade;
  if (key == "rate.fade_exponent") return P.fade_exponent;
  const std::string prefix = "amplitude.by_en[";
  const auto close = key.find("].");
  if (key.rfind(prefix, 0) != 0 || close == std::string::npos) throw InputError(key, "not a parameter of the law file");
  std::size_t i = 0;
  try {
    i = std::stoul(key.substr(prefix.size(), close - prefix.size()));
  } catch (const std::exception&) {
    throw InputError(key, "not a parameter of the law file");
  }
  if (i >= P.anchors.size())
    throw InputError(key, "the law has " + std::to_string(P.anchors.size()) + " restitution anchors");
  const std::string field = key.substr(close + 2);
  if (field == "beta") return P.anchors[i].beta;
  if (field == "A2_over_p_half") return P.anchors[i].A2_over_p_half;
  if (field == "beta_slope") return P.anchors[i].beta_slope;
  throw InputError(key, "not a parameter of the law file");
}
}  // namespace

void set_law_parameter(VibrationLawParameters& P, const std::string& key, double value) {
  parameter_slot(P, key) = value;
}

double law_parameter(const VibrationLawParameters& P, const std::string& key) { return parameter_slot(P, key); }

// ------------------------------------------------------------ built-in laws
namespace {
constexpr const char* builtin_prefix = "builtin:";
constexpr std::string_view builtin_calibrated = "builtin:calibrated", builtin_paper_figures = "builtin:paper-figures";
}  // namespace

VibrationLawParameters default_law() {
  return parse_law_json(detail::default_law_text(),
                        std::string("the built-in law (") + detail::default_law_path() + ")");
}

bool names_builtin_law(const std::string& spec) { return spec.rfind(builtin_prefix, 0) == 0; }

VibrationLawParameters load_law(const std::string& spec) {
  if (spec.empty() || spec == builtin_calibrated) return default_law();
  if (spec == builtin_paper_figures) return VibrationLawParameters::paper_figures();
  if (names_builtin_law(spec))
    throw InputError("law", "no built-in law '" + spec + "'; allowed: " + std::string(builtin_calibrated) +
                                " (the default) or " + std::string(builtin_paper_figures) + ", or a law file's path");
  return read_law_file(spec);
}

std::string law_origin(const std::string& spec) {
  if (spec.empty() || spec == builtin_calibrated)
    return std::string("built-in \"calibrated\" (") + detail::default_law_path() + ", the default)";
  if (spec == builtin_paper_figures) return "built-in \"paper figures\" (the paper's values, not a calibration)";
  return spec;
}

}  // namespace vibrheo::rheology
