#include "inputs.hpp"

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <set>

#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/toml_table.hpp"

namespace vibrheo::app {

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 120) return fmt::format("{:.0f}s", s);
  if (s < 7200) return fmt::format("{:.0f}m{:02.0f}s", std::floor(s / 60), std::fmod(s, 60));
  return fmt::format("{:.0f}h{:02.0f}m", std::floor(s / 3600), std::fmod(s / 60, 60));
}

using rheology::InputError;

const char* to_string(Origin o) {
  switch (o) {
    case Origin::flag: return "flag";
    case Origin::config: return "config";
    case Origin::embedded_default: return "default";
  }
  return "?";
}

double parse_number(const std::string& field, const std::string& text) {
  double value = 0.0;
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (!text.empty() && *begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc{} || ptr != end || !std::isfinite(value))
    throw InputError(field, "'" + text + "' is not a number; allowed: a finite decimal number such as 2.5e5");
  return value;
}

void InputSet::add_number(CLI::App& app, const std::string& name, const std::string& unit,
                          const std::string& help, std::optional<double> fallback) {
  InputField f;
  f.name = name;
  f.unit = unit;
  f.help = help;
  fields_.push_back(std::move(f));
  InputField& stored = fields_.back();
  stored.option = app.add_option("--" + name, stored.flag_text, help + (unit.empty() ? "" : " [" + unit + "]"));
  number_defaults_[name] = fallback;
}

void InputSet::add_text(CLI::App& app, const std::string& name, const std::string& help,
                        std::optional<std::string> fallback) {
  InputField f;
  f.name = name;
  f.help = help;
  f.is_text = true;
  fields_.push_back(std::move(f));
  InputField& stored = fields_.back();
  stored.option = app.add_option("--" + name, stored.flag_text, help);
  text_defaults_[name] = std::move(fallback);
}

InputField& InputSet::find(const std::string& name) {
  for (auto& f : fields_)
    if (f.name == name) return f;
  throw std::logic_error("no input field " + name);
}

const InputField& InputSet::field(const std::string& name) const {
  for (const auto& f : fields_)
    if (f.name == name) return f;
  throw std::logic_error("no input field " + name);
}

void InputSet::resolve(const std::string& config_path) {
  toml::table config;
  if (!config_path.empty())
    config = rheology::parse_toml(rheology::read_text_file("config", config_path, "config file (TOML)"), config_path,
                                  "config");
  const rheology::TomlTable table(&config, "", config_path, "the config file");
  std::set<std::string> names;
  for (const auto& f : fields_) names.insert(f.name);
  table.allow(names);
  for (auto& f : fields_) {
    const std::string flag = "--" + f.name;
    if (f.option != nullptr && f.option->count() > 0) {
      f.origin = Origin::flag;
      if (f.is_text)
        f.text_value = f.flag_text;
      else
        f.value = parse_number(flag, f.flag_text);
      continue;
    }
    if (table.has(f.name.c_str())) {
      f.origin = Origin::config;
      if (f.is_text)
        f.text_value = table.text(f.name.c_str());
      else
        f.value = table.number(f.name.c_str(), f.unit);
      continue;
    }
    f.origin = Origin::embedded_default;
    if (f.is_text)
      f.text_value = text_defaults_[f.name];
    else
      f.value = number_defaults_[f.name];
  }
}

}  // namespace vibrheo::app

namespace vibrheo::app {

std::size_t integer_input(const InputSet& inputs, const std::string& name, double lo, double hi) {
  const double v = *inputs.number(name);
  if (!(v >= lo && v <= hi && std::floor(v) == v))
    throw rheology::InputError(name, "got " + rheology::format_number(v) + "; allowed: an integer in [" +
                                         rheology::format_number(lo) + ", " + rheology::format_number(hi) + "]");
  return static_cast<std::size_t>(v);
}

int thread_count(const InputSet& inputs, const std::string& name) {
  const std::string text = *inputs.text(name);
  if (text == "auto") return 0;
  char* end = nullptr;
  const long t = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || t < 1 || t > 64)
    throw rheology::InputError(name, "got '" + text + "'; allowed: auto or an integer in [1, 64]");
  return static_cast<int>(t);
}

bool given(const InputSet& inputs, const std::string& name) {
  return inputs.field(name).origin != Origin::embedded_default;
}

}  // namespace vibrheo::app
