#include "vibrheo/fem/toml_table_reader.hpp"

#include <cstdint>

#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::fem {

using rheology::InputError;

TomlTableReader::TomlTableReader(const toml::table& root, const std::string& name, const std::string& origin)
    : name_(name), origin_(origin) {
  if (const toml::node* n = root.get(name)) {
    if (!n->is_table()) throw InputError(name, where(*n) + ": expected a table [" + name + "]");
    table_ = n->as_table();
  }
}

void TomlTableReader::allow(std::initializer_list<const char*> keys) {
  for (const char* k : keys) allowed_.insert(k);
  if (!table_) return;
  for (const auto& [key, node] : *table_) {
    const std::string k(key.str());
    if (!allowed_.count(k)) {
      std::string list;
      for (const auto& a : allowed_) list += (list.empty() ? "" : ", ") + a;
      throw InputError(name_ + "." + k, where(node) + ": unknown key; allowed in [" + name_ + "]: " + list);
    }
  }
}

void TomlTableReader::number(const char* key, double& out) const {
  if (!table_) return;
  if (const toml::node* n = table_->get(key)) {
    if (!n->is_number()) throw InputError(name_ + "." + key, where(*n) + ": expected a number");
    const auto v = n->value<double>();  // empty for an integer no double holds exactly
    if (!v) throw rheology::inexact_integer_error(name_ + "." + key, where(*n), *n->value<std::int64_t>());
    out = *v;
  }
}

void TomlTableReader::integer(const char* key, unsigned int& out) const {
  if (!table_) return;
  if (const toml::node* n = table_->get(key)) {
    if (!n->is_integer() || *n->value<std::int64_t>() < 0)
      throw InputError(name_ + "." + key, where(*n) + ": expected a non-negative integer");
    out = static_cast<unsigned int>(*n->value<std::int64_t>());
  }
}

void TomlTableReader::boolean(const char* key, bool& out) const {
  if (!table_) return;
  if (const toml::node* n = table_->get(key)) {
    if (!n->is_boolean()) throw InputError(name_ + "." + key, where(*n) + ": expected true or false");
    out = *n->value<bool>();
  }
}

void TomlTableReader::text(const char* key, std::string& out) const {
  if (!table_) return;
  if (const toml::node* n = table_->get(key)) {
    if (!n->is_string()) throw InputError(name_ + "." + key, where(*n) + ": expected a string");
    out = *n->value<std::string>();
  }
}

bool TomlTableReader::has(const char* key) const { return table_ && table_->get(key); }

std::string TomlTableReader::where_key(const char* key) const {
  const toml::node* n = table_ ? table_->get(key) : nullptr;
  return n ? where(*n) : origin_;
}

std::string TomlTableReader::where(const toml::node& n) const {
  return origin_ + ":" + std::to_string(n.source().begin.line);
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

}  // namespace vibrheo::fem
