#include "vibrheo/rheology/law_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>

#include "default_law_text.hpp"
#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::rheology {

namespace {

using json = nlohmann::ordered_json;
constexpr const char* format_name = "vibrheo-law";
// Version 2 adds "form" (LawForm) and the keys of the forms beyond the paper's; a version-1 file is the paper's
// form and still loads.
constexpr int format_version = 2;

json range_json(const Range& r) { return json::array({r.lo, r.hi}); }
json optional_range_json(const std::optional<Range>& r) { return r ? range_json(*r) : json(nullptr); }

// A strict view of one JSON object: every access names the full key path, and
// finish() rejects keys nobody asked for.
class StrictObject {
public:
  StrictObject(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object()) throw InputError(path_.empty() ? "law file" : path_, "expected a JSON object");
  }

  const json& member(const std::string& key) {
    seen_.push_back(key);
    const auto it = j_.find(key);
    if (it == j_.end()) throw InputError(name(key), "missing key");
    return *it;
  }
  bool has(const std::string& key) const { return j_.contains(key); }

  double number(const std::string& key) {
    const json& v = member(key);
    if (!v.is_number()) throw InputError(name(key), "expected a number, got " + v.dump());
    return v.get<double>();
  }
  std::string string(const std::string& key) {
    const json& v = member(key);
    if (!v.is_string()) throw InputError(name(key), "expected a string, got " + v.dump());
    return v.get<std::string>();
  }
  Range range(const std::string& key) {
    const json& v = member(key);
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      throw InputError(name(key), "expected [low, high] (two numbers), got " + v.dump());
    return {v[0].get<double>(), v[1].get<double>()};
  }
  StrictObject object(const std::string& key) { return StrictObject(member(key), name(key)); }
  bool boolean(const std::string& key) {
    const json& v = member(key);
    if (!v.is_boolean()) throw InputError(name(key), "expected true or false, got " + v.dump());
    return v.get<bool>();
  }
  std::optional<double> optional_number(const std::string& key) {
    if (member(key).is_null()) return std::nullopt;
    return number(key);
  }
  std::optional<Range> optional_range(const std::string& key) {
    if (member(key).is_null()) return std::nullopt;
    return range(key);
  }

  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (std::find(seen_.begin(), seen_.end(), it.key()) == seen_.end())
        throw InputError(name(it.key()), "unknown key (see docs/law-file.md for the allowed keys)");
  }
  std::string name(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

private:
  const json& j_;
  std::string path_;
  std::vector<std::string> seen_;
};

// Byte offset -> "line L, column C" for parse errors.
std::string line_and_column(const std::string& text, std::size_t byte) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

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
  j["gates"] = {{"Gamma_on", P.Gamma_on},
                {"Gamma_full", P.Gamma_full},
                {"f_tilde_full", P.f_tilde_full},
                {"f_tilde_off", P.f_tilde_off}};
  if (P.form.gates == LawForm::Gates::shift) {
    j["gates"]["Gamma_shift"] = P.Gamma_shift;
    j["gates"]["f_tilde_shift"] = P.f_tilde_shift;
  }
  const bool log_linear = P.form.beta == LawForm::Beta::log_linear;
  json by_en = json::array();
  for (const auto& a : P.anchors) {
    by_en.push_back({{"en", a.e_n}, {"beta", a.beta}, {"A2_over_p_half", a.A2_over_p_half}});
    if (log_linear) by_en.back()["beta_slope"] = a.beta_slope;
  }
  j["amplitude"] = {{"p_tilde_ref", P.p_tilde_ref}};
  if (log_linear) j["amplitude"]["beta_p_tilde_range"] = range_json(P.beta_p_tilde_range);
  j["amplitude"]["by_en"] = by_en;
  if (P.rate.form == "power")
    j["rate"] = {{"form", "power"}, {"b", P.rate.b}, {"a", P.rate.a}};
  else
    j["rate"] = {{"form", P.rate.form}, {"mu_2", P.rate.mu_2}, {"I_0", P.rate.I_0}};
  if (P.form.rate == LawForm::RateCoupling::fade) {
    j["rate"]["I_fade"] = P.I_fade;
    j["rate"]["fade_exponent"] = P.fade_exponent;
  }
  const auto& e = P.envelope;
  j["envelope"] = {{"Gamma", range_json(e.Gamma)},     {"f_tilde", range_json(e.f_tilde)},
                   {"A_tilde", range_json(e.A_tilde)}, {"p_tilde", range_json(e.p_tilde)},
                   {"en", range_json(e.e_n)},          {"A2_over_p", range_json(e.A2_over_p)},
                   {"I", range_json(e.I)}};
  if (P.calibration) {
    const auto& c = *P.calibration;
    json pars = json::array();
    for (const auto& u : c.parameters)
      pars.push_back({{"name", u.name},
                      {"value", u.value ? json(*u.value) : json(nullptr)},
                      {"ci95", optional_range_json(u.ci95)},
                      {"bootstrap95", optional_range_json(u.bootstrap95)},
                      {"identifiable", u.identifiable},
                      {"at_bound", u.at_bound}});
    j["calibration"] = {{"dataset", c.dataset}, {"dataset_hash", c.dataset_hash}, {"n_runs", c.n_runs},
                        {"method", c.method},   {"parameters", pars},            {"notes", c.notes}};
    if (c.cross_validation) {
      const auto& cv = *c.cross_validation;
      auto group = [](const CrossValidationRecord::Group& g) {
        return json{{"group", g.group}, {"n", g.n}, {"rms", g.rms}, {"max", g.max}};
      };
      json groups = json::array();
      for (const auto& g : cv.by_group) groups.push_back(group(g));
      j["calibration"]["cross_validation"] = {{"method", cv.method},   {"folds", cv.folds},
                                              {"folds_failed", cv.folds_failed}, {"all", group(cv.all)},
                                              {"by_group", groups}};
    }
  }
  // max_digits10 round trip: nlohmann prints doubles with 17 significant digits where needed.
  return j.dump(2) + "\n";
}

namespace {

// A count read from a JSON number: a whole number in [0, 2^53] (every such number converts to long long exactly;
// a larger one, 9223372036854775807 read as the double 2^63, would not).
long long whole_count(double v, const std::string& field, const char* what = "expected a whole number in [0, 2^53]") {
  if (!(v >= 0.0 && v <= 9007199254740992.0) || v != std::floor(v)) throw InputError(field, what);
  return static_cast<long long>(v);
}

CrossValidationRecord::Group read_cross_validation_group(StrictObject g) {
  CrossValidationRecord::Group out;
  out.group = g.string("group");
  out.n = whole_count(g.number("n"), g.name("n"));
  out.rms = g.number("rms");
  out.max = g.number("max");
  if (!(out.rms >= 0.0)) throw InputError(g.name("rms"), "expected a number >= 0");
  if (!(out.max >= out.rms)) throw InputError(g.name("max"), "expected a number >= rms");
  g.finish();
  return out;
}

CrossValidationRecord read_cross_validation(StrictObject cv) {
  CrossValidationRecord out;
  out.method = cv.string("method");
  out.folds = whole_count(cv.number("folds"), cv.name("folds"));
  out.folds_failed = whole_count(cv.number("folds_failed"), cv.name("folds_failed"), "expected a whole number in [0, folds]");
  if (out.folds_failed > out.folds) throw InputError(cv.name("folds_failed"), "expected a whole number in [0, folds]");
  out.all = read_cross_validation_group(cv.object("all"));
  const json& list = cv.member("by_group");
  if (!list.is_array()) throw InputError(cv.name("by_group"), "expected a list of group objects");
  for (std::size_t i = 0; i < list.size(); ++i)
    out.by_group.push_back(read_cross_validation_group(StrictObject(list[i], cv.name("by_group") + "[" + std::to_string(i) + "]")));
  cv.finish();
  return out;
}

}  // namespace

VibrationLawParameters parse_law_json(const std::string& text, const std::string& origin) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(origin, "not valid JSON at " + line_and_column(text, e.byte == 0 ? 0 : e.byte - 1) +
                                 " (" + std::string(e.what()).substr(std::string(e.what()).find(':') + 2) + ")");
  } catch (const json::out_of_range& e) {
    // A number beyond double's range (1e999): nlohmann names the token, not where it is.
    const std::string what = e.what();
    const auto q0 = what.find('\''), q1 = q0 == std::string::npos ? q0 : what.find('\'', q0 + 1);
    const std::string token = q1 == std::string::npos ? "" : what.substr(q0 + 1, q1 - q0 - 1);
    const auto at = token.empty() ? std::string::npos : text.find(token);
    throw InputError(origin, "a number out of range" + (token.empty() ? "" : " (" + token + ")") +
                                 (at == std::string::npos ? "" : " at " + line_and_column(text, at)) +
                                 "; allowed: finite numbers within double's range (|x| < 1.8e308)");
  } catch (const json::exception& e) {
    throw InputError(origin, std::string("not a valid law file: ") + e.what());
  }
  try {
    StrictObject root(j, "");
    if (root.string("format") != format_name)
      throw InputError("format", "expected \"" + std::string(format_name) + "\"");
    const double version = root.number("version");
    if (version != 1 && version != format_version)
      throw InputError("version", "got " + format_number(version) + "; this build reads versions 1 and " +
                                      std::to_string(format_version));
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
      P.Gamma_on = g.number("Gamma_on");
      P.Gamma_full = g.number("Gamma_full");
      P.f_tilde_full = g.number("f_tilde_full");
      P.f_tilde_off = g.number("f_tilde_off");
      if (P.form.gates == LawForm::Gates::shift) {
        P.Gamma_shift = g.number("Gamma_shift");
        P.f_tilde_shift = g.number("f_tilde_shift");
      }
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
      P.rate.form = r.string("form");
      if (P.rate.form == "power") {
        P.rate.b = r.number("b");
        P.rate.a = r.number("a");
      } else if (P.rate.form == "jfp") {
        P.rate.mu_2 = r.number("mu_2");
        P.rate.I_0 = r.number("I_0");
      } else {
        throw InputError("rate.form", "got '" + P.rate.form + "'; allowed: \"power\" or \"jfp\"");
      }
      if (P.form.rate == LawForm::RateCoupling::fade) {
        P.I_fade = r.number("I_fade");
        P.fade_exponent = r.number("fade_exponent");
      }
      r.finish();
    }
    {
      StrictObject e = root.object("envelope");
      P.envelope.Gamma = e.range("Gamma");
      P.envelope.f_tilde = e.range("f_tilde");
      P.envelope.A_tilde = e.range("A_tilde");
      P.envelope.p_tilde = e.range("p_tilde");
      P.envelope.e_n = e.range("en");
      P.envelope.A2_over_p = e.range("A2_over_p");
      P.envelope.I = e.range("I");
      e.finish();
    }
    if (root.has("calibration")) {
      StrictObject c = root.object("calibration");
      CalibrationRecord rec;
      rec.dataset = c.string("dataset");
      rec.dataset_hash = c.string("dataset_hash");
      rec.n_runs = whole_count(c.number("n_runs"), "calibration.n_runs");
      rec.method = c.string("method");
      const json& list = c.member("parameters");
      if (!list.is_array()) throw InputError("calibration.parameters", "expected a list of parameter objects");
      for (std::size_t i = 0; i < list.size(); ++i) {
        StrictObject u(list[i], "calibration.parameters[" + std::to_string(i) + "]");
        ParameterUncertainty pu;
        pu.name = u.string("name");
        pu.value = u.optional_number("value");
        pu.ci95 = u.optional_range("ci95");
        pu.bootstrap95 = u.optional_range("bootstrap95");
        pu.identifiable = u.boolean("identifiable");
        pu.at_bound = u.boolean("at_bound");
        if (!pu.identifiable && (pu.value || pu.ci95))
          throw InputError(u.name("value"), "a parameter that is not identifiable has null value and ci95");
        if (pu.ci95 && !(pu.ci95->lo <= pu.ci95->hi))
          throw InputError(u.name("ci95"), "expected low <= high");
        u.finish();
        rec.parameters.push_back(std::move(pu));
      }
      const json& notes = c.member("notes");
      if (!notes.is_array()) throw InputError("calibration.notes", "expected a list of strings");
      for (const auto& note : notes) {
        if (!note.is_string()) throw InputError("calibration.notes", "expected a list of strings");
        rec.notes.push_back(note.get<std::string>());
      }
      if (c.has("cross_validation")) rec.cross_validation = read_cross_validation(c.object("cross_validation"));
      c.finish();
      P.calibration = std::move(rec);
    }
    root.finish();
    P.validate();
    return P;
  } catch (const InputError& e) {
    throw InputError(origin + ": " + e.field(), std::string(e.what()).substr(e.field().size() + 2));
  }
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
  if (key == "gates.f_tilde_full") return P.f_tilde_full;
  if (key == "gates.f_tilde_off") return P.f_tilde_off;
  if (key == "gates.Gamma_shift") return P.Gamma_shift;
  if (key == "gates.f_tilde_shift") return P.f_tilde_shift;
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
