// The one strict TOML table reader: every error names the key's full name, its file and line, and what is allowed.
#include <catch2/catch.hpp>
#include <tuple>
#include <utility>

#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/toml_table.hpp"

using vibrheo::rheology::InputError;
using vibrheo::rheology::parse_toml;
using vibrheo::rheology::TomlTable;
using Catch::Contains;

namespace {
// The field an InputError names, and its message.
template <class Read>
std::pair<std::string, std::string> error_of(Read&& read) {
  try {
    read();
  } catch (const InputError& e) {
    return {e.field(), e.what()};
  }
  return {"", "no error"};
}
}  // namespace

TEST_CASE("toml table: values are read by type, absent keys and absent tables leave the output alone", "[toml]") {
  const toml::table root = parse_toml("[cell]\nL = 6\nstrain = 2.5\nname = 'a'\nresume = true\n", "s.toml", "sweep");
  const auto cell = TomlTable::in(root, "cell", "s.toml");
  CHECK(cell.present());
  CHECK(*cell.number("L") == 6.0);  // an integer is a number
  CHECK(*cell.number("strain") == 2.5);
  CHECK(*cell.integer("L", 0, 10) == 6);
  CHECK(*cell.text("name") == "a");
  CHECK(*cell.boolean("resume"));
  CHECK_FALSE(cell.number("missing").has_value());
  double out = 7.0;
  cell.read("missing", out);
  CHECK(out == 7.0);
  cell.read("strain", out);
  CHECK(out == 2.5);
  CHECK(cell.field("L") == "cell.L");
  CHECK(cell.where("strain") == "s.toml:3");
  CHECK(cell.where("missing") == "s.toml");

  const auto absent = TomlTable::in(root, "law", "s.toml");
  CHECK_FALSE(absent.present());
  CHECK_NOTHROW(absent.allow({"anything"}));
  unsigned int n = 3;
  absent.read("n", n);
  CHECK(n == 3);

  const TomlTable top(&root, "", "s.toml", "the config file");
  CHECK(top.field("cell") == "cell");
}

TEST_CASE("toml table: unknown keys, wrong types, ranges and inexact integers name the key and its line", "[toml]") {
  const toml::table root = parse_toml(
      "scalar = 1\n[cell]\nL = 'six'\nn = -1\nbig = 9007199254740993\nx = inf\nflag = 1\ntypo = 2\n", "b.toml", "s");
  const auto cell = TomlTable::in(root, "cell", "b.toml");

  auto [field, what] = error_of([&] { cell.allow({"L", "n", "big", "x", "flag"}); });
  CHECK(field == "cell.typo");
  CHECK_THAT(what, Contains("b.toml:8") && Contains("unknown key; allowed in [cell]: L, big, flag, n, x"));

  std::tie(field, what) = error_of([&] { (void)cell.number("L"); });
  CHECK(field == "cell.L");
  CHECK_THAT(what, Contains("b.toml:3: expected a number"));
  std::tie(field, what) = error_of([&] { (void)cell.number("L", "m"); });
  CHECK_THAT(what, Contains("b.toml:3: expected a number in m"));

  std::tie(field, what) = error_of([&] { (void)cell.integer("n", 0, 10); });
  CHECK(field == "cell.n");
  CHECK_THAT(what, Contains("got -1; allowed: an integer in [0, 10]"));
  unsigned int n = 0;
  std::tie(field, what) = error_of([&] { cell.read("n", n); });
  CHECK(field == "cell.n");

  std::tie(field, what) = error_of([&] { (void)cell.number("big"); });
  CHECK(field == "cell.big");
  CHECK_THAT(what, Contains("9007199254740993"));

  std::tie(field, what) = error_of([&] { (void)cell.number("x"); });
  CHECK_THAT(what, Contains("expected a finite number"));

  std::tie(field, what) = error_of([&] { (void)cell.boolean("flag"); });
  CHECK_THAT(what, Contains("expected true or false"));

  std::tie(field, what) = error_of([&] { (void)TomlTable::in(root, "scalar", "b.toml"); });
  CHECK(field == "scalar");
  CHECK_THAT(what, Contains("b.toml:1: expected a table [scalar]"));

  std::tie(field, what) = error_of([&] { vibrheo::rheology::require_known_tables(root, {"cell"}, "b.toml"); });
  CHECK(field == "scalar");
  CHECK_THAT(what, Contains("b.toml:1: unknown table; allowed: cell"));
  CHECK_NOTHROW(vibrheo::rheology::require_known_tables(root, {"cell", "scalar"}, "b.toml"));

  std::tie(field, what) = error_of([&] { (void)parse_toml("[cell\n", "m.toml", "scene"); });
  CHECK(field == "scene");
  CHECK_THAT(what, Contains("m.toml:1:") && Contains("malformed TOML"));
}
