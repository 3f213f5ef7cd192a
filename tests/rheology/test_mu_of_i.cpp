#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/mu_of_i.hpp"

using namespace vibrheo::rheology;

namespace {
double central_difference(const MuOfILaw& law, double I) {
  const double h = 1e-4 * I;
  return (law.mu(I + h) - law.mu(I - h)) / (2 * h);
}
}  // namespace

TEST_CASE("power law: value, derivative, inverse", "[mu_of_i]") {
  const PowerLaw law(0.12, 0.6, 0.45);
  CHECK(law.mu(0.0) == 0.12);
  CHECK(law.mu(1e-2) == Approx(0.12 + 0.6 * std::pow(1e-2, 0.45)));
  for (double I : {1e-6, 1e-4, 1e-2, 0.3, 2.0}) {
    CHECK(law.dmu_dI(I) == Approx(central_difference(law, I)).epsilon(2e-6));
    CHECK(law.I_of_mu(law.mu(I)) == Approx(I).epsilon(1e-12));
  }
  CHECK(law.I_of_mu(0.1) == 0.0);  // below yield: no flow
  CHECK(std::isinf(law.dmu_dI(0.0)));  // a < 1: infinite slope at I = 0
  CHECK(PowerLaw(0.1, 1.0, 2.0).dmu_dI(0.0) == 0.0);
}

TEST_CASE("Jop-Forterre-Pouliquen law: value, derivative, inverse", "[mu_of_i]") {
  // Glass beads (Jop, Forterre, Pouliquen 2006).
  const JopForterrePouliquenLaw law(0.383, 0.643, 0.279);
  CHECK(law.mu(0.0) == Approx(0.383));
  CHECK(law.mu(0.279) == Approx((0.383 + 0.643) / 2));  // half way at I = I_0
  CHECK(law.mu(1e9) == Approx(0.643).epsilon(1e-8));
  for (double I : {1e-6, 1e-3, 0.1, 0.279, 3.0}) {
    CHECK(law.dmu_dI(I) == Approx(central_difference(law, I)).epsilon(2e-6));
    CHECK(law.I_of_mu(law.mu(I)) == Approx(I).epsilon(1e-10));
  }
  CHECK(law.I_of_mu(0.3) == 0.0);
  CHECK(std::isinf(law.I_of_mu(0.7)));  // beyond mu_2: no steady flow
  CHECK(law.dmu_dI(0.0) == Approx((0.643 - 0.383) / 0.279));
}

TEST_CASE("with_mu_s keeps the rate part", "[mu_of_i]") {
  const JopForterrePouliquenLaw jfp(0.4, 0.6, 0.3);
  const auto weakened = jfp.with_mu_s(0.1);
  for (double I : {1e-3, 0.3, 2.0}) CHECK(weakened->mu(I) - 0.1 == Approx(jfp.mu(I) - 0.4));
  const PowerLaw pl(0.12, 0.5, 0.5);
  CHECK(pl.with_mu_s(0.06)->mu(1e-2) == Approx(0.06 + 0.05));
}

TEST_CASE("mu(I) parameters out of range are refused", "[mu_of_i][errors]") {
  CHECK_THROWS_AS(PowerLaw(0.1, -1.0, 0.5), InputError);
  CHECK_THROWS_AS(PowerLaw(0.1, 1.0, 0.0), InputError);
  CHECK_THROWS_AS(JopForterrePouliquenLaw(0.5, 0.4, 0.3), InputError);  // mu_2 < mu_s
  CHECK_THROWS_AS(JopForterrePouliquenLaw(0.3, 0.5, -0.1), InputError);
}
