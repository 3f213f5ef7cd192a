#pragma once
/// \file toml_table.hpp
/// Strict reading of one table of a TOML input file (a sweep, a scene, a field scene, a command's config):
/// unknown keys are refused with the list of allowed ones, every value is checked for its type, and every
/// error is an InputError that names the key by its full name (TABLE.KEY, or KEY at the top level) and the
/// file and line it came from. The one TOML reader every module uses.

#include <toml++/toml.h>

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace vibrheo::rheology {

class TomlTable {
public:
  /// `table` (may be null: an absent table, whose getters return nothing), named `name` in fields ("" at the
  /// top level, where a key is its own field), `origin` the file name in messages, `shown` how the
  /// "unknown key; allowed in ..." message shows the table (its name when empty).
  TomlTable(const toml::table* table, std::string name, std::string origin, std::string shown = "");
  /// The table `name` of `root`, shown as [name]; absent is allowed, a value that is not a table is refused.
  static TomlTable in(const toml::table& root, const std::string& name, const std::string& origin);

  /// Refuses any key of the table that is not in `keys`, listing them.
  void allow(const std::set<std::string>& keys) const;

  /// A number (integers that a double holds exactly included), finite; `unit` named in the message of a value that
  /// is not a number.
  std::optional<double> number(const char* key, const std::string& unit = "") const;
  /// An integer in [lo, hi].
  std::optional<std::int64_t> integer(const char* key, std::int64_t lo, std::int64_t hi) const;
  std::optional<bool> boolean(const char* key) const;
  std::optional<std::string> text(const char* key) const;
  /// The same getters writing into `out` when the key is present (and leaving it alone otherwise).
  void read(const char* key, double& out) const;
  void read(const char* key, unsigned int& out) const;
  void read(const char* key, bool& out) const;
  void read(const char* key, std::string& out) const;

  const toml::node* get(const char* key) const { return table_ ? table_->get(key) : nullptr; }
  bool has(const char* key) const { return get(key) != nullptr; }
  bool present() const { return table_ != nullptr; }
  /// The key's full name: "name.key", or "key" at the top level.
  std::string field(const char* key) const;
  /// "file:line" of the key (the file alone when the key is absent), and of the table itself.
  std::string where(const char* key) const;
  std::string where() const;
  const std::string& name() const { return name_; }
  const std::string& origin() const { return origin_; }

private:
  const toml::table* table_;
  std::string name_, origin_, shown_;
};

/// Refuses any top-level key of `root` that is not one of `tables` (field: the key; "unknown table; allowed: ..."
/// in the order given).
void require_known_tables(const toml::table& root, const std::vector<std::string>& tables, const std::string& origin);

/// Parses TOML text, turning a syntax error into an InputError (field `field`) with file, line and column.
toml::table parse_toml(const std::string& text, const std::string& origin, const std::string& field);

/// "file:line" of a node.
std::string toml_line(const std::string& origin, const toml::node& node);

}  // namespace vibrheo::rheology
