#pragma once
// Internal: the JSON pieces every law file shares (the gated forms' law_file.cpp and the temperature law's
// temperature_law_file.cpp): a strict object reader that names key paths, the text parser with line and column,
// and the objects both kinds of law file hold (rate part, envelope, calibration record).

#include <algorithm>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::rheology::detail {

using json = nlohmann::ordered_json;
inline constexpr const char* law_format_name = "vibrheo-law";

// A strict view of one JSON object: every access names the full key path, and finish() rejects keys nobody
// asked for.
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
  double number(const std::string& key);
  std::string string(const std::string& key);
  Range range(const std::string& key);
  StrictObject object(const std::string& key) { return StrictObject(member(key), name(key)); }
  bool boolean(const std::string& key);
  std::optional<double> optional_number(const std::string& key);
  std::optional<Range> optional_range(const std::string& key);
  void finish() const;
  std::string name(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

private:
  const json& j_;
  std::string path_;
  std::vector<std::string> seen_;
};

/// Parses a law file's text: malformed JSON and out-of-range numbers become InputError(origin, "... at line L,
/// column C").
json parse_law_text(const std::string& text, const std::string& origin);

/// The law file's "version", checked to be one of `allowed` (InputError naming "version" otherwise).
int read_version(StrictObject& root, std::initializer_list<int> allowed);

json range_json(const Range& r);
json rate_json(const RatePart& rate);
/// Reads "form" and its keys into `rate` (the caller reads any further keys and calls finish()).
void read_rate(StrictObject& r, RatePart& rate);
json envelope_json(const ValidityEnvelope& e);
ValidityEnvelope read_envelope(StrictObject e);
json calibration_json(const CalibrationRecord& c);
CalibrationRecord read_calibration(StrictObject c);

/// Runs `read` and prefixes an InputError's field with the origin ("law.json: gates.Gamma_on").
template <class F>
auto with_origin(const std::string& origin, F&& read) {
  try {
    return read();
  } catch (const InputError& e) {
    throw InputError(origin + ": " + e.field(), std::string(e.what()).substr(e.field().size() + 2));
  }
}

}  // namespace vibrheo::rheology::detail
