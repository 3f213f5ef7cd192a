// The FEM's prediction of a DEM shear cell (fem/shear_cell_prediction.hpp): the steady 1D layer with no gravity
// and a top velocity must give back the local law where the vibration is uniform, and localise where it decays.
#include <catch2/catch.hpp>
#include <cmath>

#include "vibrheo/fem/shear_cell_prediction.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"

using vibrheo::fem::predict_shear_cell;
using vibrheo::fem::ShearCellState;

namespace {
const vibrheo::rheology::VibrationLaw& calibrated() {
  static const vibrheo::rheology::VibrationLaw law(vibrheo::rheology::load_law(""));
  return law;
}
}  // namespace

TEST_CASE("an unshaken cell shears uniformly at the law's mu_0(I), at every height", "[fem][shear-cell]") {
  const auto& law = calibrated();
  for (double H : {20.0, 160.0}) {
    ShearCellState s;
    s.I = 1e-2;
    s.p_tilde = 1e-3;
    s.H = H;
    const auto r = predict_shear_cell(s, law);
    CAPTURE(H);
    const double mu_0 = law.static_friction(s.p_tilde) + law.rate_part(s.I);
    CHECK(r.mu == Approx(mu_0).epsilon(1e-6));
    CHECK(r.lower_half_share == Approx(0.5).epsilon(1e-6));
    CHECK(r.v_top == Approx(s.I * H));
    for (double I : r.I) CHECK(I == Approx(s.I).epsilon(1e-6));
  }
}

TEST_CASE("a uniformly shaken cell is the law at the base's groups, whatever its height", "[fem][shear-cell]") {
  const auto& law = calibrated();
  ShearCellState s;  // e_n 0.5, p_tilde 1e-3, A2/p 100, Gamma 64.6: strongly weakened
  s.A_tilde = std::sqrt(0.1);
  s.Gamma = 64.633040701;
  vibrheo::rheology::VibrationState v;
  v.Gamma = s.Gamma;
  v.f_tilde = vibrheo::rheology::f_tilde_from_groups(s.Gamma, s.A_tilde, s.p_tilde);
  v.A_tilde = s.A_tilde;
  v.p_tilde = s.p_tilde;
  v.e_n = s.e_n;
  const double expected = law.mu(s.I, v).value;
  for (double H : {20.0, 80.0}) {
    s.H = H;
    const auto r = predict_shear_cell(s, law);
    CHECK(r.mu == Approx(expected).epsilon(1e-5));
    CHECK(r.lower_half_share == Approx(0.5).epsilon(1e-4));
    for (double G : r.Gamma) CHECK(G == Approx(s.Gamma).epsilon(1e-12));
  }
  // A decay length far beyond the gap is the uniform case again.
  s.H = 20.0;
  s.decay_length = 1e6;
  CHECK(predict_shear_cell(s, law).mu == Approx(expected).epsilon(1e-4));
}

TEST_CASE("vibration decaying from the base localises the shear there and raises the wall friction",
          "[fem][shear-cell]") {
  const auto& law = calibrated();
  ShearCellState s;
  s.A_tilde = std::sqrt(0.1);
  s.Gamma = 64.633040701;
  s.H = 80.0;
  const double uniform = predict_shear_cell(s, law).mu;
  s.decay_length = 5.0;
  const auto r = predict_shear_cell(s, law);
  CHECK(r.lower_half_share > 0.95);   // the unweakened upper half hardly shears
  CHECK(r.mu > 1.5 * uniform);        // the weakened band carries the whole rate, at a higher local I
  CHECK(r.Gamma.back() < 1e-6 * r.Gamma.front());
  CHECK(r.A_tilde.front() == Approx(s.A_tilde * std::exp(-r.z.front() / 5.0)).epsilon(1e-9));
  // The band's local rate is many times the mean.
  CHECK(r.I.front() > 5.0 * s.I);
}

TEST_CASE("a bad shear-cell state names its flag", "[fem][shear-cell]") {
  ShearCellState s;
  s.e_n = 1.5;
  CHECK_THROWS_WITH(predict_shear_cell(s, calibrated()), Catch::Contains("en"));
  s = ShearCellState{};
  s.A_tilde = 0.1;  // no Gamma
  CHECK_THROWS_WITH(predict_shear_cell(s, calibrated()), Catch::Contains("Gamma"));
  s = ShearCellState{};
  s.H = 1.0;
  CHECK_THROWS_WITH(predict_shear_cell(s, calibrated()), Catch::Contains("H"));
}
