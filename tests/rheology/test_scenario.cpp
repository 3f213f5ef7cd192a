#include <catch2/catch.hpp>

#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/scenario.hpp"

using namespace vibrheo::rheology;

TEST_CASE("the paper's example: Melosh says fluidised, the law says not weakened", "[scenario][paper]") {
  const VibrationLaw law(VibrationLawParameters::paper_figures());
  const auto pt = evaluate_scenario(paper_example_inputs(), law);
  CHECK(pt.verdicts.melosh);
  CHECK_FALSE(pt.verdicts.dijksman);
  CHECK_FALSE(pt.verdicts.vibrheo);
  CHECK(pt.weakening.value > 0.95);
  CHECK(pt.vibration_active);
  CHECK_FALSE(pt.mu.has_value());
  // Outside the envelope of the paper's simulations (p_tilde < 1e-5, Gamma tiny): said so.
  CHECK_FALSE(pt.envelope_notes.empty());
}

TEST_CASE("strong shaking of a shallow, soft layer weakens under all three criteria", "[scenario]") {
  const VibrationLaw law(VibrationLawParameters::paper_figures());
  PhysicalInputs in;
  // Gamma ~ 100, A/d = 0.1, p/E = 1e-4 (A~^2/p~ = 100), e_n = 0.8, f_tilde ~ 0.3.
  in.d = 1e-3, in.rho = 2500, in.E = 1e8, in.p = 1e4, in.e_n = 0.8, in.A = 1e-4;
  in.f = frequency_from_Gamma(100.0, in.A, in.rho, in.d, in.p);
  in.gamma_dot = 1.0;
  const auto pt = evaluate_scenario(in, law);
  CHECK(pt.groups.Gamma == Approx(100.0));
  CHECK(pt.verdicts.dijksman);
  CHECK(pt.verdicts.melosh);
  CHECK(pt.verdicts.vibrheo);
  REQUIRE(pt.mu.has_value());
  CHECK(*pt.mu > pt.mu_s);  // the rate part adds friction
}

TEST_CASE("no vibration: the weakening terms are off and said to be", "[scenario]") {
  const VibrationLaw law(VibrationLawParameters::paper_figures());
  auto in = paper_example_inputs();
  in.A = 0.0;
  const auto pt = evaluate_scenario(in, law);
  CHECK_FALSE(pt.vibration_active);
  CHECK(pt.weakening.value == 1.0);
  CHECK(pt.mu_s == law.parameters().mu_s0);
  CHECK_THAT(pt.active.front(), Catch::Contains("vibration: off (A = 0)"));
}

TEST_CASE("depth profile: overburden, rows and weakened intervals", "[scenario][depth]") {
  const VibrationLaw law(VibrationLawParameters::paper_figures());
  PhysicalInputs top;
  top.d = 1e-3, top.rho = 2650, top.E = 1e9, top.p = 100.0, top.e_n = 0.8, top.A = 1e-4, top.f = 100.0;
  DepthGrid grid;
  grid.from = 0.0, grid.to = 10.0, grid.step = 0.5, grid.rho_bulk = 1800.0;
  const auto profile = evaluate_depth_profile(top, grid, law);
  REQUIRE(profile.rows.size() == 21);
  CHECK(profile.rows.back().z == Approx(10.0));
  CHECK(profile.rows.back().point.inputs.p == Approx(100.0 + 1800.0 * 9.80665 * 10.0));
  // Gamma falls with depth: the Dijksman interval, if any, starts at the top.
  for (std::size_t i = 1; i < profile.rows.size(); ++i)
    CHECK(profile.rows[i].point.groups.Gamma < profile.rows[i - 1].point.groups.Gamma);
  // Each interval lists exactly the rows whose verdict holds.
  auto count = [](const DepthIntervals& iv, double step) {
    double n = 0;
    for (const auto& [a, b] : iv) n += (b - a) / step + 1;
    return n;
  };
  std::size_t dijksman = 0, vibrheo = 0;
  for (const auto& r : profile.rows) {
    dijksman += r.point.verdicts.dijksman;
    vibrheo += r.point.verdicts.vibrheo;
  }
  CHECK(dijksman > 0);
  CHECK(dijksman < profile.rows.size());
  CHECK(count(profile.dijksman, 0.5) == Approx(double(dijksman)));
  CHECK(count(profile.vibrheo, 0.5) == Approx(double(vibrheo)));
  REQUIRE_FALSE(profile.dijksman.empty());
  CHECK(profile.dijksman.front().first == 0.0);
}

TEST_CASE("depth grid errors name the field", "[scenario][errors]") {
  DepthGrid grid;
  grid.from = 5, grid.to = 1, grid.step = 1, grid.rho_bulk = 1800;
  CHECK_THROWS_WITH(grid.validate(), Catch::StartsWith("depth:"));
  grid.to = 10, grid.step = 0;
  CHECK_THROWS_WITH(grid.validate(), Catch::StartsWith("depth:"));
  grid.step = 1, grid.rho_bulk = -1;
  CHECK_THROWS_WITH(grid.validate(), Catch::StartsWith("rho-bulk:"));
}

TEST_CASE("weakened depths are worded one way: ranges, single depths, nowhere", "[scenario]") {
  using vibrheo::rheology::depth_intervals_text;
  CHECK(depth_intervals_text({}) == "nowhere in the column");
  CHECK(depth_intervals_text({}, "nowhere") == "nowhere");
  CHECK(depth_intervals_text({{0.001, 50.0}}) == "0.001 - 50 m");
  CHECK(depth_intervals_text({{0.001, 0.00398}, {3.0, 3.0}}) == "0.001 - 0.00398 m, 3 m");
}
