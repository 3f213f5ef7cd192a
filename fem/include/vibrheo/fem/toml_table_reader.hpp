#pragma once
/// \file toml_table_reader.hpp
/// Strict reading of one table of a TOML scene file: unknown keys are refused with the list of allowed ones,
/// every value is checked for its type, and every error (rheology::InputError) names the key as TABLE.KEY
/// and the file and line it came from. Used by the FEM scene files and the field scenes of scenario/.

#include <toml++/toml.h>

#include <initializer_list>
#include <set>
#include <string>

namespace vibrheo::fem {

class TomlTableReader {
public:
  /// The table `name` of `root` (absent is allowed: every getter then leaves its output alone);
  /// `origin` is the file name used in messages.
  TomlTableReader(const toml::table& root, const std::string& name, const std::string& origin);
  /// Declares the allowed keys and refuses any other key present in the table.
  void allow(std::initializer_list<const char*> keys);
  void number(const char* key, double& out) const;
  void integer(const char* key, unsigned int& out) const;
  void boolean(const char* key, bool& out) const;
  void text(const char* key, std::string& out) const;
  bool has(const char* key) const;
  bool present() const { return table_ != nullptr; }
  /// "file:line" of the key (of the file when absent).
  std::string where_key(const char* key) const;

private:
  std::string where(const toml::node& n) const;
  std::string name_, origin_;
  const toml::table* table_ = nullptr;
  std::set<std::string> allowed_;
};

/// Parses TOML text, turning a syntax error into rheology::InputError (field `field`) with file, line and
/// column.
toml::table parse_toml(const std::string& text, const std::string& origin, const std::string& field);

}  // namespace vibrheo::fem
