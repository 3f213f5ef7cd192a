#include "law_json.hpp"

#include <cmath>
#include <initializer_list>

namespace vibrheo::rheology::detail {

double StrictObject::number(const std::string& key) {
  const json& v = member(key);
  if (!v.is_number()) throw InputError(name(key), "expected a number, got " + v.dump());
  return v.get<double>();
}

std::string StrictObject::string(const std::string& key) {
  const json& v = member(key);
  if (!v.is_string()) throw InputError(name(key), "expected a string, got " + v.dump());
  return v.get<std::string>();
}

Range StrictObject::range(const std::string& key) {
  const json& v = member(key);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    throw InputError(name(key), "expected [low, high] (two numbers), got " + v.dump());
  return {v[0].get<double>(), v[1].get<double>()};
}

bool StrictObject::boolean(const std::string& key) {
  const json& v = member(key);
  if (!v.is_boolean()) throw InputError(name(key), "expected true or false, got " + v.dump());
  return v.get<bool>();
}

std::optional<double> StrictObject::optional_number(const std::string& key) {
  if (member(key).is_null()) return std::nullopt;
  return number(key);
}

std::optional<Range> StrictObject::optional_range(const std::string& key) {
  if (member(key).is_null()) return std::nullopt;
  return range(key);
}

void StrictObject::finish() const {
  for (auto it = j_.begin(); it != j_.end(); ++it)
    if (std::find(seen_.begin(), seen_.end(), it.key()) == seen_.end())
      throw InputError(name(it.key()), "unknown key (see docs/law-file.md for the allowed keys)");
}

namespace {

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

// A count read from a JSON number: a whole number in [0, 2^53] (every such number converts to long long exactly;
// a larger one, 9223372036854775807 read as the double 2^63, would not).
long long whole_count(double v, const std::string& field, const char* what = "expected a whole number in [0, 2^53]") {
  if (!(v >= 0.0 && v <= 9007199254740992.0) || v != std::floor(v)) throw InputError(field, what);
  return static_cast<long long>(v);
}

json optional_range_json(const std::optional<Range>& r) { return r ? range_json(*r) : json(nullptr); }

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

json parse_law_text(const std::string& text, const std::string& origin) {
  try {
    return json::parse(text);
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
}

int read_version(StrictObject& root, std::initializer_list<int> allowed) {
  const double version = root.number("version");
  std::string list;
  for (int v : allowed) {
    if (version == v) return v;
    list += (list.empty() ? "" : ", ") + std::to_string(v);
  }
  throw InputError("version", "got " + format_number(version) + "; allowed here: " + list);
}

json range_json(const Range& r) { return json::array({r.lo, r.hi}); }

json rate_json(const RatePart& rate) {
  if (rate.form == "power") return {{"form", "power"}, {"b", rate.b}, {"a", rate.a}};
  return {{"form", rate.form}, {"mu_2", rate.mu_2}, {"I_0", rate.I_0}};
}

void read_rate(StrictObject& r, RatePart& rate) {
  rate.form = r.string("form");
  if (rate.form == "power") {
    rate.b = r.number("b");
    rate.a = r.number("a");
  } else if (rate.form == "jfp") {
    rate.mu_2 = r.number("mu_2");
    rate.I_0 = r.number("I_0");
  } else {
    throw InputError(r.name("form"), "got '" + rate.form + "'; allowed: \"power\" or \"jfp\"");
  }
}

json envelope_json(const ValidityEnvelope& e) {
  return {{"Gamma", range_json(e.Gamma)},     {"f_tilde", range_json(e.f_tilde)},
          {"A_tilde", range_json(e.A_tilde)}, {"p_tilde", range_json(e.p_tilde)},
          {"en", range_json(e.e_n)},          {"A2_over_p", range_json(e.A2_over_p)},
          {"I", range_json(e.I)}};
}

ValidityEnvelope read_envelope(StrictObject e) {
  ValidityEnvelope out;
  out.Gamma = e.range("Gamma");
  out.f_tilde = e.range("f_tilde");
  out.A_tilde = e.range("A_tilde");
  out.p_tilde = e.range("p_tilde");
  out.e_n = e.range("en");
  out.A2_over_p = e.range("A2_over_p");
  out.I = e.range("I");
  e.finish();
  return out;
}

json calibration_json(const CalibrationRecord& c) {
  json pars = json::array();
  for (const auto& u : c.parameters)
    pars.push_back({{"name", u.name},
                    {"value", u.value ? json(*u.value) : json(nullptr)},
                    {"ci95", optional_range_json(u.ci95)},
                    {"bootstrap95", optional_range_json(u.bootstrap95)},
                    {"identifiable", u.identifiable},
                    {"at_bound", u.at_bound}});
  json out = {{"dataset", c.dataset}, {"dataset_hash", c.dataset_hash}, {"n_runs", c.n_runs},
              {"method", c.method},   {"parameters", pars},            {"notes", c.notes}};
  if (c.cross_validation) {
    const auto& cv = *c.cross_validation;
    auto group = [](const CrossValidationRecord::Group& g) {
      return json{{"group", g.group}, {"n", g.n}, {"rms", g.rms}, {"max", g.max}};
    };
    json groups = json::array();
    for (const auto& g : cv.by_group) groups.push_back(group(g));
    out["cross_validation"] = {{"method", cv.method},   {"folds", cv.folds},
                               {"folds_failed", cv.folds_failed}, {"all", group(cv.all)},
                               {"by_group", groups}};
  }
  return out;
}

CalibrationRecord read_calibration(StrictObject c) {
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
    if (pu.ci95 && !(pu.ci95->lo <= pu.ci95->hi)) throw InputError(u.name("ci95"), "expected low <= high");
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
  return rec;
}

}  // namespace vibrheo::rheology::detail
