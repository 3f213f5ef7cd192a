#pragma once
/// \file numeric_csv.hpp
/// The one reader of the project's numeric CSV files (ground-motion series, acceleration records, the states of
/// `vibrheo law --eval`): a header line naming the columns, then rows of finite numbers, one per header column.
/// Lines that are blank or start with '#' are skipped, a trailing '\r' (CRLF) is dropped, fields are trimmed of
/// blanks, a leading '+' is accepted. Every refusal is an InputError naming the key and "file:line".

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace vibrheo::rheology {

/// A numeric CSV file, read.
struct NumericCsv {
  std::string path;
  std::vector<std::string> header;   ///< the column names, trimmed
  std::string header_text;           ///< the header line, trimmed
  std::size_t header_line = 0;       ///< its line number (1-based)
  std::vector<std::vector<double>> rows;  ///< header.size() values each
  std::vector<std::size_t> lines;    ///< the line number of each row

  /// "path:line" of row r.
  std::string where(std::size_t r) const;
  /// The index of the column called `name`, or -1.
  int column(const std::string& name) const;
};

struct NumericCsvOptions {
  /// What the file is, for "'P' does not exist; allowed: <what>" and "no header (expected <expected_header>)".
  std::string what = "CSV file";
  std::string expected_header;
  /// Called with the file as read so far (path, header, header_line) before any row is read: throws to refuse
  /// a header (the caller's own message, with where the header is).
  std::function<void(const NumericCsv&)> check_header;
  /// Names of the columns in messages, in header order ("time", "acceleration"); default "column <name>".
  std::vector<std::string> labels;
};

/// Reads `path` (a regular readable file, else an InputError naming `key`).
NumericCsv read_numeric_csv(const std::string& key, const std::string& path, const NumericCsvOptions& options = {});

/// Splits one CSV line at every comma, keeping empty fields ("1,2," has three), each trimmed of blanks and tabs.
std::vector<std::string> split_csv_fields(const std::string& line);

}  // namespace vibrheo::rheology
