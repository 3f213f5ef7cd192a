#include "vibrheo/rheology/input_error.hpp"

#include <charconv>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace vibrheo::rheology {

InputError::InputError(std::string field, const std::string& message)
    : std::invalid_argument(field + ": " + message), field_(std::move(field)) {}

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return result.ec == std::errc{} ? std::string(buffer, result.ptr) : std::to_string(value);
}

std::string format_short(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", value);
  return buffer;
}

namespace {
std::string with_unit(const std::string& unit) { return unit.empty() ? "" : " " + unit; }
}  // namespace

void require_positive(const std::string& field, double value, const std::string& unit) {
  if (!(std::isfinite(value) && value > 0.0))
    throw InputError(field, "got " + format_number(value) + with_unit(unit) +
                                "; allowed: a finite number > 0" + with_unit(unit));
}

void require_non_negative(const std::string& field, double value, const std::string& unit) {
  if (!(std::isfinite(value) && value >= 0.0))
    throw InputError(field, "got " + format_number(value) + with_unit(unit) +
                                "; allowed: a finite number >= 0" + with_unit(unit));
}

void require_in_interval(const std::string& field, double value, double lo, bool lo_closed,
                         double hi, bool hi_closed) {
  const bool above = lo_closed ? value >= lo : value > lo;
  const bool below = hi_closed ? value <= hi : value < hi;
  if (!(std::isfinite(value) && above && below))
    throw InputError(field, "got " + format_number(value) + "; allowed: " + (lo_closed ? "[" : "(") +
                                format_number(lo) + ", " + format_number(hi) + (hi_closed ? "]" : ")"));
}

void require_restitution(const std::string& field, double e_n) {
  require_in_interval(field, e_n, 0.0, false, 1.0, true);
}

void require_count_at_most(const std::string& field, const std::string& detail, double count, double limit,
                           const std::string& what) {
  if (std::isfinite(count) && count <= limit) return;
  throw InputError(field, detail + ": implies " + format_short(count) + " " + what + "; allowed: at most " +
                              format_short(limit));
}

void require_readable_file(const std::string& field, const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::status(path, ec);
  const std::string allowed = "; allowed: a readable " + what;
  if (path.empty()) throw InputError(field, "no file named" + allowed);
  if (!fs::exists(status)) throw InputError(field, "'" + path + "' does not exist" + allowed);
  if (fs::is_directory(status)) throw InputError(field, "'" + path + "' is a directory" + allowed);
  if (!fs::is_regular_file(status)) throw InputError(field, "'" + path + "' is not a regular file" + allowed);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(field, "cannot read '" + path + "': " + std::strerror(errno) + allowed);
}

std::string read_text_file(const std::string& field, const std::string& path, const std::string& what) {
  require_readable_file(field, path, what);
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(field, "cannot read '" + path + "': " + std::strerror(errno));
  return text.str();
}

InputError inexact_integer_error(const std::string& field, const std::string& where, long long value) {
  return InputError(field, where + ": got the integer " + std::to_string(value) +
                               ", which no double holds exactly; allowed: integers within +-2^53 (9007199254740992) "
                               "or a floating-point number");
}

}  // namespace vibrheo::rheology
