// Jibson's (2007) regression at points worked by hand, its band, and its validity range.
#include <catch2/catch.hpp>

#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/scenario/jibson2007.hpp"

using namespace vibrheo;

TEST_CASE("the Jibson 2007 regression gives the hand-computed displacements", "[scenario][jibson]") {
  // a_c/a_max = 0.5: log10 D = 0.215 + (2.341 - 1.438) log10 0.5 = 0.215 - 0.903 x 0.30103 = -0.05683,
  //   D = 10^-0.05683 = 0.8773 cm.
  CHECK(scenario::jibson2007_log10_displacement_cm(0.5) == Approx(-0.05683).margin(1e-5));
  // a_c/a_max = 0.1: log10 D = 0.215 + 2.341 log10 0.9 + 1.438 = 0.215 - 2.341 x 0.045757 + 1.438 = 1.54588,
  //   D = 35.15 cm.
  CHECK(scenario::jibson2007_log10_displacement_cm(0.1) == Approx(1.54588).margin(1e-5));
  // In SI, with a_c = 0.1 g and a_max = 1 g (the ratio is what counts), and the +-1 sigma band, sigma = 0.510:
  // 35.15 cm x 10^(-+0.510) = 10.86 cm and 113.7 cm.
  const auto e = scenario::jibson2007_displacement(0.1 * 9.80665, 9.80665);
  CHECK(e.critical_ratio == Approx(0.1));
  CHECK(e.median == Approx(0.3515).epsilon(1e-3));
  CHECK(e.lower == Approx(0.1086).epsilon(1e-3));
  CHECK(e.upper == Approx(1.137).epsilon(1e-3));
  // +-2 sigma at a_c/a_max = 0.5: 0.8773 cm x 10^(-+1.02) = 0.0838 cm and 9.19 cm.
  const auto two = scenario::jibson2007_displacement(0.2, 0.4, 2.0);
  CHECK(two.lower == Approx(0.0838e-2).epsilon(1e-3));
  CHECK(two.upper == Approx(9.187e-2).epsilon(1e-3));
  // The displacement falls as the critical acceleration approaches the peak.
  CHECK(scenario::jibson2007_displacement(0.9, 1.0).median < scenario::jibson2007_displacement(0.8, 1.0).median);
}

TEST_CASE("the Jibson 2007 regression is refused outside 0 < a_c/a_max < 1", "[scenario][jibson]") {
  CHECK_THROWS_WITH(scenario::jibson2007_log10_displacement_cm(1.0), Catch::Contains("a_c/a_max") && Catch::Contains("does not slide"));
  CHECK_THROWS_WITH(scenario::jibson2007_log10_displacement_cm(1.3), Catch::Contains("(0, 1)"));
  CHECK_THROWS_WITH(scenario::jibson2007_log10_displacement_cm(0.0), Catch::Contains("a_c/a_max"));
  CHECK_THROWS_AS(scenario::jibson2007_log10_displacement_cm(-0.2), rheology::InputError);
  CHECK_THROWS_WITH(scenario::jibson2007_displacement(0.0, 1.0), Catch::Contains("a_c"));
  CHECK_THROWS_WITH(scenario::jibson2007_displacement(0.5, 0.0), Catch::Contains("a_max"));
  CHECK_THROWS_WITH(scenario::jibson2007_displacement(2.0, 1.0), Catch::Contains("a_c/a_max"));
  CHECK_THROWS_WITH(scenario::jibson2007_displacement(0.5, 1.0, -1.0), Catch::Contains("n_sigma"));
}
