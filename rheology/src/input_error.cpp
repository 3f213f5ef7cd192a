#include "vibrheo/rheology/input_error.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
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

}  // namespace vibrheo::rheology
