#include "vibrheo/rheology/numeric_csv.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::rheology {

namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

// The whole field as a finite double, or the reason it is not one.
bool parse_field(const std::string& field, double& value, std::string& why) {
  if (field.empty()) {
    why = "an empty field is not a number";
    return false;
  }
  const char* begin = field.data();
  const char* end = begin + field.size();
  if (*begin == '+') ++begin;  // from_chars refuses a leading '+', which a CSV writer may emit
  const auto result = std::from_chars(begin, end, value);
  if (result.ec != std::errc{} || result.ptr != end) {
    why = "'" + field + "' is not a number";
    return false;
  }
  if (!std::isfinite(value)) {
    why = "'" + field + "' is not a finite number";
    return false;
  }
  return true;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

}  // namespace

std::string NumericCsv::where(std::size_t r) const { return path + ":" + std::to_string(lines.at(r)); }

int NumericCsv::column(const std::string& name) const {
  for (std::size_t c = 0; c < header.size(); ++c)
    if (header[c] == name) return static_cast<int>(c);
  return -1;
}

std::vector<std::string> split_csv_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t begin = 0;
  while (true) {
    const auto comma = line.find(',', begin);
    fields.push_back(trim(line.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin)));
    if (comma == std::string::npos) return fields;
    begin = comma + 1;
  }
}

NumericCsv read_numeric_csv(const std::string& key, const std::string& path, const NumericCsvOptions& options) {
  std::istringstream in(read_text_file(key, path, options.what));
  NumericCsv csv;
  csv.path = path;
  std::string line;
  std::size_t number = 0;
  auto where = [&] { return path + ":" + std::to_string(number) + ": "; };
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string content = trim(line);
    if (content.empty() || content[0] == '#') continue;
    const auto fields = split_csv_fields(content);
    if (csv.header_line == 0) {
      csv.header = fields;
      csv.header_text = content;
      csv.header_line = number;
      if (options.check_header) options.check_header(csv);
      continue;
    }
    if (fields.size() != csv.header.size())
      throw InputError(key, where() + "expected " + std::to_string(csv.header.size()) + " columns (" + joined(csv.header) +
                                "), got " + std::to_string(fields.size()));
    std::vector<double> values(fields.size());
    for (std::size_t c = 0; c < fields.size(); ++c) {
      std::string why;
      if (!parse_field(fields[c], values[c], why))
        throw InputError(key, where() + (c < options.labels.size() ? options.labels[c] : "column " + csv.header[c]) +
                                  ": " + why);
    }
    csv.rows.push_back(std::move(values));
    csv.lines.push_back(number);
  }
  if (csv.header_line == 0)
    throw InputError(key, path + ": no header" +
                              (options.expected_header.empty() ? std::string() : " " + options.expected_header) +
                              " and no data");
  return csv;
}

}  // namespace vibrheo::rheology
