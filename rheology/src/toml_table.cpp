#include "vibrheo/rheology/toml_table.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::rheology {

std::string toml_line(const std::string& origin, const toml::node& node) {
  return origin + ":" + std::to_string(node.source().begin.line);
}

TomlTable::TomlTable(const toml::table* table, std::string name, std::string origin, std::string shown)
    : table_(table), name_(std::move(name)), origin_(std::move(origin)), shown_(std::move(shown)) {
  if (shown_.empty()) shown_ = name_;
}

TomlTable TomlTable::in(const toml::table& root, const std::string& name, const std::string& origin) {
  const toml::node* n = root.get(name);
  if (n && !n->is_table()) throw InputError(name, toml_line(origin, *n) + ": expected a table [" + name + "]");
  return TomlTable(n ? n->as_table() : nullptr, name, origin, "[" + name + "]");
}

void TomlTable::allow(const std::set<std::string>& keys) const {
  if (!table_) return;
  for (const auto& [key, node] : *table_) {
    const std::string k(key.str());
    if (keys.count(k)) continue;
    std::string list;
    for (const auto& a : keys) list += (list.empty() ? "" : ", ") + a;
    throw InputError(field(k.c_str()), toml_line(origin_, node) + ": unknown key; allowed in " + shown_ + ": " + list);
  }
}

std::optional<double> TomlTable::number(const char* key, const std::string& unit) const {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_number())
    throw InputError(field(key), where(key) + ": expected a number" + (unit.empty() ? "" : " in " + unit));
  const auto v = n->value<double>();  // empty for an integer that no double holds exactly
  if (!v) throw inexact_integer_error(field(key), where(key), *n->value<std::int64_t>());
  if (!std::isfinite(*v)) throw InputError(field(key), where(key) + ": expected a finite number");
  return *v;
}

std::optional<std::int64_t> TomlTable::integer(const char* key, std::int64_t lo, std::int64_t hi) const {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_integer()) throw InputError(field(key), where(key) + ": expected an integer");
  const auto v = *n->value<std::int64_t>();
  if (v < lo || v > hi)
    throw InputError(field(key), where(key) + ": got " + std::to_string(v) + "; allowed: an integer in [" +
                                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

std::optional<bool> TomlTable::boolean(const char* key) const {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_boolean()) throw InputError(field(key), where(key) + ": expected true or false");
  return *n->value<bool>();
}

std::optional<std::string> TomlTable::text(const char* key) const {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_string()) throw InputError(field(key), where(key) + ": expected a string");
  return *n->value<std::string>();
}

void TomlTable::read(const char* key, double& out) const {
  if (const auto v = number(key)) out = *v;
}
void TomlTable::read(const char* key, unsigned int& out) const {
  if (const auto v = integer(key, 0, std::numeric_limits<unsigned int>::max())) out = static_cast<unsigned int>(*v);
}
void TomlTable::read(const char* key, bool& out) const {
  if (const auto v = boolean(key)) out = *v;
}
void TomlTable::read(const char* key, std::string& out) const {
  if (const auto v = text(key)) out = *v;
}

std::string TomlTable::field(const char* key) const { return name_.empty() ? key : name_ + "." + key; }

std::string TomlTable::where(const char* key) const {
  const toml::node* n = get(key);
  return n ? toml_line(origin_, *n) : origin_;
}

std::string TomlTable::where() const { return table_ ? toml_line(origin_, *table_) : origin_; }

void require_known_tables(const toml::table& root, const std::vector<std::string>& tables, const std::string& origin) {
  for (const auto& [key, node] : root) {
    const std::string k(key.str());
    if (std::find(tables.begin(), tables.end(), k) != tables.end()) continue;
    std::string list;
    for (const auto& t : tables) list += (list.empty() ? "" : ", ") + t;
    throw InputError(k, toml_line(origin, node) + ": unknown table; allowed: " + list);
  }
}

toml::table parse_toml(const std::string& text, const std::string& origin, const std::string& field) {
  try {
    return toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    throw InputError(field, origin + ":" + std::to_string(e.source().begin.line) + ":" +
                                std::to_string(e.source().begin.column) + ": malformed TOML: " +
                                std::string(e.description()));
  }
}

}  // namespace vibrheo::rheology
