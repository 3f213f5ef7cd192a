// Well-posedness of incompressible mu(I) (Barker et al. 2015) and the Barker-Gray partial regularisation.
#include <catch2/catch.hpp>

#include <cmath>

#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/mu_of_i.hpp"
#include "vibrheo/rheology/well_posedness.hpp"

using namespace vibrheo::rheology;

TEST_CASE("JFP glass beads are well posed only inside Barker et al.'s window 0.0194 < I < 0.852") {
  // Their constants: mu_s = tan 20.9 deg, mu_2 = tan 32.76 deg, I_0 = 0.279.
  const double deg = M_PI / 180.0;
  const JopForterrePouliquenLaw jfp(std::tan(20.9 * deg), std::tan(32.76 * deg), 0.279);
  const double mu_s = jfp.mu_s();
  // Signs inside and outside the published window.
  CHECK(well_posedness_indicator(mu_s, jfp, 1e-4) > 0.0);
  CHECK(well_posedness_indicator(mu_s, jfp, 0.0192) > 0.0);
  CHECK(well_posedness_indicator(mu_s, jfp, 0.0196) < 0.0);
  CHECK(well_posedness_indicator(mu_s, jfp, 0.1) < 0.0);
  CHECK(well_posedness_indicator(mu_s, jfp, 0.850) < 0.0);
  CHECK(well_posedness_indicator(mu_s, jfp, 0.855) > 0.0);
  // The branch joins at the lower root, to the published three digits.
  const auto branch = barker_gray_branch(mu_s, jfp, 1.9);
  REQUIRE(branch);
  CHECK(branch->I_1N == Approx(0.0194).epsilon(5e-3));
  CHECK(std::abs(well_posedness_indicator(mu_s, jfp, branch->I_1N)) < 1e-10);
}

TEST_CASE("The Barker-Gray branch is continuous, well posed below I_1N, and creeps instead of yielding") {
  const PowerLaw paper(0.12, 0.5, 0.5);  // the built-in law's rate part
  const auto branch = barker_gray_branch(paper.mu_s(), paper, 1.9);
  REQUIRE(branch);
  CHECK(branch->I_1N > 1e-8);
  CHECK(branch->I_1N < 1e-3);
  CHECK(branch->mu(branch->I_1N) == Approx(paper.mu(branch->I_1N)).epsilon(1e-12));
  // Below the join the branch itself satisfies C < 0 (n = mu^2 / (2 alpha) along it).
  for (double f : {0.9, 0.5, 1e-2, 1e-6, 1e-20}) {
    const double I = f * branch->I_1N;
    const double mu = branch->mu(I);
    const double n = I * branch->dmu_dI(I) / mu;
    CHECK(well_posedness_indicator(mu, n) < 0.0);
    if (f <= 1e-2) CHECK(mu < paper.mu_s());  // below the yield value: it creeps
    // The derivative against a central difference in I.
    const double h = 1e-6 * I;
    CHECK(branch->dmu_dI(I) == Approx((branch->mu(I + h) - branch->mu(I - h)) / (2.0 * h)).epsilon(1e-6));
  }
  CHECK(branch->mu(0.0) == 0.0);
  // A weakened static friction moves the join (C depends on mu).
  const auto weak = barker_gray_branch(0.06, paper, 1.9);
  REQUIRE(weak);
  CHECK(weak->I_1N < branch->I_1N);
  CHECK_THROWS_AS(barker_gray_branch(0.12, paper, 2.5), InputError);
}

TEST_CASE("the Barker-Gray branch of a strongly weakened curve stays finite and continuous", "[well_posedness]") {
  // mu(I_1N) = 0.01: alpha / mu_1N^2 = 1.9e4, so A_minus = I_1N exp(1.9e4) overflows a double. The branch keeps
  // ln A_minus: mu is mu_1N at the join, positive and rising below it, with a finite, positive slope.
  const auto b = BarkerGrayBranch::joined_at(1e-6, 0.01, 1.9);
  CHECK(std::isfinite(b.log_A_minus));
  CHECK(b.mu(1e-6) == Approx(0.01).epsilon(1e-12));
  for (double I : {1e-7, 1e-9, 1e-12}) {
    INFO("I = " << I);
    CHECK(b.mu(I) > 0.0);
    CHECK(b.mu(I) < 0.01);
    CHECK(std::isfinite(b.dmu_dI(I)));
    CHECK(b.dmu_dI(I) > 0.0);
    const double h = 1e-6 * I;
    CHECK(b.dmu_dI(I) == Approx((b.mu(I + h) - b.mu(I - h)) / (2 * h)).epsilon(1e-5));
  }
}
