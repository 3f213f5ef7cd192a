// The temperature law's calibration (calibration/temperature_fit.hpp) on synthetic runs made by a known law:
// the fit recovers the law's parameters and its predictions of runs it did not see.
#include <catch2/catch.hpp>
#include <cmath>
#include <sstream>
#include <string>

#include "vibrheo/calibration/temperature_fit.hpp"
#include "vibrheo/rheology/temperature_law.hpp"

using namespace vibrheo;
using calibration::DatasetRow;

namespace {

rheology::TemperatureLawParameters truth() {
  auto P = calibration::temperature_fit_start();
  P.label = "truth";
  P.source = "test";
  P.mu_s0 = 0.115;
  P.mu_s0_p_tilde_c = 0.04;
  P.mu_s0_exponent = 0.8;
  P.rate = {"power", 0.30, 0.55};
  P.Theta_scale = 5.0;
  P.I_c = 1e-3;
  P.weakening_exponent = 1.2;
  P.diffusion_length = 1.1;
  P.shear_temperature = 0.12;
  P.wall_c0 = 0.004;
  P.wall_en_slope = 4.5;
  P.wall_V2_exponent = 0.65;
  P.wall_A2p_exponent = 0.05;
  P.wall_f_tilde = 0.9;
  P.wall_f_exponent = 4.5;
  P.bulk_c = 0.3;
  P.bulk_f_tilde = 0.06;
  P.envelope = {{0, 1e4}, {0, 10}, {0, 1}, {1e-5, 1e-2}, {0.2, 0.8}, {0, 1e4}, {1e-5, 0.2}};
  return P;
}

// A run of the known law: its wall friction and, for a vibrated one, its profile in 1 d bins (the law's bin means).
DatasetRow synthetic_run(const rheology::TemperatureLaw& law, double e_n, double p, double I, double A2p, double f) {
  DatasetRow r;
  r.e_n = e_n;
  r.p_tilde = p;
  r.I = r.I_target = I;
  r.H_mean = 18.5;
  r.mu_stderr = 0.002;
  r.seed = 1;
  if (A2p > 0.0) {
    r.A_tilde = std::sqrt(A2p * p);
    r.A2_over_p = A2p;
    r.f_tilde = f;
    r.Gamma = r.A_tilde * f * f / p;
    r.vibration_input = "f_tilde";
  } else {
    r.vibration_input = "none";
  }
  const rheology::VibrationState s{r.Gamma, r.f_tilde, r.A_tilde, r.p_tilde, r.e_n};
  r.mu = law.cell_friction(s, I, r.H_mean);
  std::ostringstream name;  // (a literal assigned to r.name trips GCC 12's false -Wrestrict)
  name << "e" << e_n << "_p" << p << "_I" << I << "_A" << A2p << "_f" << f;
  r.name = name.str();
  const auto T = law.profile(s, I, r.H_mean);
  r.has_profile = true;
  for (double z = 0.5; z < r.H_mean; z += 1.0) {
    r.profile_z.push_back(z);
    r.profile_T.push_back(T.mean(z - 0.5, std::min(z + 0.5, r.H_mean)));
  }
  return r;
}

}  // namespace

TEST_CASE("temperature fit: recovers a known law from its runs and predicts runs it did not see", "[temperature_fit]") {
  const rheology::TemperatureLaw law(truth());
  calibration::Dataset d;
  for (double p : {1e-5, 1e-4, 1e-3, 1e-2})
    for (double I : {1e-3, 1e-2, 1e-1}) d.rows.push_back(synthetic_run(law, 0.5, p, I, 0.0, 0.0));
  for (double e_n : {0.2, 0.8})
    for (double p : {1e-4, 1e-3})
      for (double A2p : {1.0, 10.0, 100.0})
        for (double f : {0.03, 0.25, 0.6, 1.5}) d.rows.push_back(synthetic_run(law, e_n, p, 1e-3, A2p, f));
  const auto c = calibration::calibrate_temperature(d);
  const auto& P = c.law;
  CHECK(c.n_unvibrated == 12);
  CHECK(c.n_profiles == d.rows.size());
  // Stage (a) is exact data: the unvibrated law is recovered.
  CHECK(P.mu_s0 == Approx(0.115).epsilon(0.02));
  CHECK(P.rate.a == Approx(0.55).epsilon(0.05));
  // Stages (b) - (d): the weakening, the heat equation and the sources. (b) reads Theta in 1 d bins where the
  // runs were made on a fine grid: a few per cent of bias is the bins'.
  CHECK(P.Theta_scale == Approx(5.0).epsilon(0.15));
  CHECK(P.weakening_exponent == Approx(1.2).epsilon(0.15));
  CHECK(P.diffusion_length == Approx(1.1).epsilon(0.1));
  CHECK(P.wall_en_slope == Approx(4.5).epsilon(0.1));
  CHECK(P.wall_V2_exponent == Approx(0.65).epsilon(0.1));
  CHECK(P.wall_f_exponent == Approx(4.5).epsilon(0.15));
  CHECK(P.wall_c0 == Approx(0.004).epsilon(0.15));
  CHECK(P.bulk_c == Approx(0.3).epsilon(0.1));
  // Runs it did not see (e_n 0.5, other amplitudes and frequencies): the fitted law predicts them.
  const rheology::TemperatureLaw fitted(P);
  double worst = 0.0;
  for (double A2p : {3.0, 30.0})
    for (double f : {0.1, 0.4, 1.0}) {
      const auto run = synthetic_run(law, 0.5, 3e-4, 1e-3, A2p, f);
      const auto prediction = calibration::temperature_law_prediction(run, fitted);
      worst = std::max(worst, std::abs(prediction.predicted - prediction.measured));
    }
  CHECK(worst < 0.05);
}

TEST_CASE("temperature fit: refuses a dataset without profiles, naming what is missing", "[temperature_fit]") {
  const rheology::TemperatureLaw law(truth());
  calibration::Dataset d;
  for (double p : {1e-4, 1e-3})
    for (double I : {1e-3, 1e-2, 1e-1}) d.rows.push_back(synthetic_run(law, 0.5, p, I, 0.0, 0.0));
  for (auto& r : d.rows) r.has_profile = false;
  try {
    (void)calibration::calibrate_temperature(d);
    FAIL("a dataset without profiles was calibrated");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find("height profiles") != std::string::npos);
  }
}
