#pragma once
/// \file input_error.hpp
/// The one error type for bad user input, and the range checks that raise it.
///
/// Every check names the field (as the user typed it: a flag, a config key or a
/// law-file key), the value it got and the range that is allowed, so that the
/// command-line tool can print one clear line and exit with code 2.

#include <stdexcept>
#include <string>

namespace vibrheo::rheology {

/// Bad input: a value outside its allowed range, a malformed or unknown key.
class InputError : public std::invalid_argument {
public:
  InputError(std::string field, const std::string& message);
  /// The offending field, e.g. "E" or "gates.Gamma_on".
  const std::string& field() const noexcept { return field_; }

private:
  std::string field_;
};

/// Formats a double for messages: shortest round-trip form ("0.25", "7e+10").
std::string format_number(double value);
/// Formats a double with 3 significant digits for reports ("4.18e-06").
std::string format_short(double value);

/// Throws InputError unless `value` is finite and > 0.
void require_positive(const std::string& field, double value, const std::string& unit = "");
/// Throws InputError unless `value` is finite and >= 0.
void require_non_negative(const std::string& field, double value, const std::string& unit = "");
/// Throws InputError unless `value` is finite and in the interval; each end open or closed.
void require_in_interval(const std::string& field, double value, double lo, bool lo_closed,
                         double hi, bool hi_closed);
/// The restitution coefficient must lie in (0, 1].
void require_restitution(const std::string& field, double e_n);

/// The error for an integer given where a number is expected that no double holds exactly (|n| > 2^53 and not a
/// multiple of the spacing there, e.g. 9007199254740993): the TOML readers call it when toml++ declines the
/// conversion, so that such a value is refused by field instead of read as garbage. `where` is "file:line".
InputError inexact_integer_error(const std::string& field, const std::string& where, long long value);

/// Throws InputError naming `field` when an input implies more than `limit` of something (outputs, samples,
/// steps) that would be allocated: "<detail>: implies 1e+13 outputs; allowed: at most 1e+05". Checked before
/// the allocation, so that a typo is a clear refusal rather than std::bad_alloc or a run that never ends.
void require_count_at_most(const std::string& field, const std::string& detail, double count, double limit,
                           const std::string& what);

/// Throws InputError naming `field` unless `path` is a regular file this process can read ("'DIR' is a
/// directory; allowed: a sweep file", "'x.toml' does not exist; ..."). `what` names the kind of file.
void require_readable_file(const std::string& field, const std::string& path, const std::string& what);
/// require_readable_file, then the whole file as text.
std::string read_text_file(const std::string& field, const std::string& path, const std::string& what);

}  // namespace vibrheo::rheology
