// The temperature law's verdict on a field scene: the lift-off number is a/g for a dry column, the bulk term's share
// rises through one half at lift-off, a column shaken harder than gravity heats and weakens where one shaken more
// gently does not, the report and summary carry both laws' verdicts, and a bad law.temperature is refused by name.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/scenario/field_report.hpp"
#include "vibrheo/scenario/field_scenario.hpp"
#include "vibrheo/scenario/temperature_verdict.hpp"

using namespace vibrheo;

namespace {

// A shallow gouge in 2 mm grains under a 50 Hz sinusoid of peak acceleration `a_peak`, both laws asked for.
std::string scene_text(double a_peak) {
  return "[scenario]\nkind = \"shallow_fault\"\n[material]\nd = 2e-3\nE = 70e9\nrho_s = 2650.0\nporosity = 0.4\n"
         "e_n = 0.5\n[site]\ndepth_min = 1e-3\ndepth_max = 1.0\ndepth_points = 21\n[motion]\na_peak = " +
         std::to_string(a_peak) +
         "\nf = 50.0\nstart = 0.2\nduration = 1.0\n[gouge]\ndepth = 0.05\nthickness = 4e-3\nprestress = 0.9\n"
         "[fem]\nlambda = 1e-2\nafter = 0.5\n[law]\ntemperature = \"builtin:temperature\"\n[uncertainty]\nsamples = 0\n";
}

}  // namespace

TEST_CASE("the lift-off number of a dry column is a/g, and the bulk term's share passes one half there",
          "[scenario][temperature]") {
  const auto s = scenario::parse_field_scene(scene_text(5.0), "test");
  for (const double z : {1e-3, 0.1, 10.0}) {
    const double sigma = scenario::effective_stress(s, z);
    CHECK(scenario::lift_off_number(s, z, sigma, 5.0) == Approx(5.0 / s.g));
  }
  CHECK(scenario::bulk_temperature_share(0.0) == 0.0);
  CHECK(scenario::bulk_temperature_share(1.0) == Approx(0.5));
  CHECK(scenario::bulk_temperature_share(0.3) < 0.01);
  CHECK(scenario::bulk_temperature_share(3.0) > 0.98);
  for (double x = 0.1; x < 10.0; x *= 1.3)
    CHECK(scenario::bulk_temperature_share(x * 1.3) > scenario::bulk_temperature_share(x));
}

TEST_CASE("a column shaken harder than gravity heats and weakens under the temperature law, one shaken gently does not",
          "[scenario][temperature]") {
  const auto strong = scenario::run_field_scenario(scenario::parse_field_scene(scene_text(50.0), "strong"));
  const auto gentle = scenario::run_field_scenario(scenario::parse_field_scene(scene_text(2.0), "gentle"));
  REQUIRE(strong.temperature);
  REQUIRE(gentle.temperature);
  const auto& s = *strong.temperature;
  const auto& g = *gentle.temperature;
  REQUIRE(s.column.size() == strong.column.size());
  // 5 g: the column lifts off everywhere (Lambda 5.1); 0.2 g: nowhere (Lambda 0.2, share 2e-3).
  CHECK(s.column.front().lift_off == Approx(50.0 / 9.80665).epsilon(1e-3));
  CHECK(g.column.front().bulk_share < 3e-3);
  CHECK_FALSE(s.weakened.empty());
  CHECK(g.weakened.empty());
  // At every depth the stronger shaking is hotter and weaker.
  for (std::size_t i = 0; i < s.column.size(); ++i) {
    CHECK(s.column[i].Theta > g.column[i].Theta);
    CHECK(s.column[i].mu_ratio < g.column[i].mu_ratio);
  }
  // The FEM layer with the temperature law: it runs, and the strongly shaken gouge slips further than the gentle one.
  REQUIRE(s.fem_converged);
  REQUIRE(g.fem_converged);
  CHECK(s.final_slip > 10.0 * g.final_slip);
  CHECK(s.Theta_base_max > g.Theta_base_max);
  // Both verdicts in the summary and the report.
  const auto j = nlohmann::json::parse(scenario::field_summary_json(strong));
  REQUIRE(j.contains("temperature_law"));
  CHECK(j["temperature_law"]["column"].size() == s.column.size());
  CHECK(j["temperature_law"]["fem"]["converged"] == true);
  const auto md = scenario::field_report_markdown(strong, {});
  CHECK(md.find("## The temperature law's verdict") != std::string::npos);
}

TEST_CASE("a scene that does not ask for the temperature law reports the gated law alone, and a bad law.temperature is refused",
          "[scenario][temperature][errors]") {
  auto text = scene_text(5.0);
  const auto without = text.substr(0, text.find("temperature = ")) + "mu_s0 = 0.3\n[uncertainty]\nsamples = 0\n";
  const auto r = scenario::run_field_scenario(scenario::parse_field_scene(without, "gated only"));
  CHECK_FALSE(r.temperature);
  CHECK(scenario::field_report_markdown(r, {}).find("temperature law's verdict") == std::string::npos);
  const auto bad = text.substr(0, text.find("temperature = ")) + "temperature = \"\"\n";
  CHECK_THROWS_WITH(scenario::parse_field_scene(bad, "bad"), Catch::Contains("law.temperature"));
  const auto unknown = text.substr(0, text.find("temperature = ")) + "temperature = \"builtin:hot\"\n";
  CHECK_THROWS_WITH(scenario::run_field_scenario(scenario::parse_field_scene(unknown, "unknown")),
                    Catch::Contains("builtin:temperature"));
}
