// The 1D layer: the Bagnold profile and its convergence rates, no flow below yield, flow just above it, a slope
// that flows while shaken and stops after, and bad scenes.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>


#include "vibrheo/fem/layer_1d.hpp"
#include "vibrheo/rheology/input_error.hpp"

#include "test_support.hpp"

using namespace vibrheo;

namespace {

const rheology::VibrationLaw& paper_law() {
  static const rheology::VibrationLaw law(rheology::VibrationLawParameters::paper_figures());
  return law;
}

fem::Layer1DScene incline(double angle_deg, unsigned degree, unsigned cells) {
  fem::Layer1DScene s;
  s.thickness = 0.05;  // 50 grains of 1 mm
  s.angle = angle_deg * M_PI / 180.0;
  s.degree = degree;
  s.cells = cells;
  s.grading = 2.0;
  s.regularisation.lambda = 1e-7;
  return s;
}

}  // namespace

TEST_CASE("steady Bagnold profile: Q1 and Q2 converge at their rates on a graded mesh", "[fem][layer1d]") {
  for (const unsigned degree : {1u, 2u}) {
    std::vector<double> errors;
    for (const unsigned cells : {4u, 8u, 16u, 32u}) {
      const auto scene = incline(10.0, degree, cells);
      fem::Layer1D layer(scene, paper_law());
      const auto result = layer.run();
      INFO("degree " << degree << ", cells " << cells << ": " << result.diagnosis);
      REQUIRE(result.converged);
      CHECK(result.newton_iterations < 80);
      errors.push_back(layer.relative_l2_error([&](double z) { return fem::bagnold_velocity(scene, paper_law(), z); }));
    }
    for (std::size_t k = 1; k < errors.size(); ++k) {
      const double rate = std::log2(errors[k - 1] / errors[k]);
      INFO("degree " << degree << ": errors " << errors[k - 1] << " -> " << errors[k] << ", rate " << rate);
      CHECK(rate > degree + 1 - 0.35);
    }
    CHECK(errors.back() < (degree == 1 ? 2e-3 : 1e-4));
  }
}

TEST_CASE("the bulk velocity is the mass median of u: the Bagnold profile's value at mid-depth", "[fem][layer1d]") {
  // u(z) rises monotonically from the base, and the density is uniform: half the mass lies below z = h/2, so
  // the mass-weighted median of u is u(h/2) (to a quadrature point's spacing, h/128 here).
  const auto scene = incline(10.0, 2, 32);
  fem::Layer1D layer(scene, paper_law());
  const auto result = layer.run();
  REQUIRE(result.converged);
  const double mid = fem::bagnold_velocity(scene, paper_law(), 0.5 * scene.thickness);
  const double top = fem::bagnold_velocity(scene, paper_law(), scene.thickness);
  INFO("bulk " << result.history.back().bulk_velocity << ", u(h/2) " << mid << ", u(h) " << top);
  CHECK(result.history.back().bulk_velocity == Approx(mid).epsilon(0.02));
  CHECK(result.history.back().slip_rate == Approx(top).epsilon(1e-3));
}

TEST_CASE("a JFP law 11 % above yield: the steady Newton solve finds the Bagnold flow", "[fem][layer1d]") {
  // A calibrated law's static and rate parts (mu_s0 0.108, mu_2 0.238, I_0 0.043) on the near-yield slope
  // of examples/fem/near-yield.toml (tan theta = 0.1201). A line search that asks the residual's max norm to
  // fall stalls in the continuation, since the Newton direction does not promise that; the solver's line
  // search asks it of the 2-norm, and the solve converges.
  const rheology::VibrationLaw jfp(vibrheo::test::near_yield_jfp_parameters());
  auto scene = incline(std::atan(1.001 * 0.12) * 180.0 / M_PI, 2, 32);
  scene.regularisation.lambda = 1e-10;
  fem::Layer1D layer(scene, jfp);
  const auto result = layer.run();
  INFO(result.diagnosis);
  REQUIRE(result.converged);
  CHECK(result.newton_iterations < 80);
  CHECK(layer.relative_l2_error([&](double z) { return fem::bagnold_velocity(scene, jfp, z); }) < 1e-5);
}

TEST_CASE("below yield the answer is no flow, not creep of order one", "[fem][layer1d]") {
  const auto flowing = incline(10.0, 2, 16);
  const double u_scale = fem::bagnold_velocity(flowing, paper_law(), flowing.thickness);
  auto scene = incline(5.0, 2, 16);  // tan 5 deg = 0.087 < mu_s = 0.12
  fem::Layer1D layer(scene, paper_law());
  const auto result = layer.run();
  REQUIRE(result.converged);
  // Bercovier-Engelman creep: gamma_dot ~ lambda tan(theta) / sqrt(mu_s^2 - tan^2): u(h) ~ lambda h.
  CHECK(std::abs(layer.velocity(scene.thickness)) < 10.0 * scene.regularisation.lambda * scene.thickness);
  CHECK(std::abs(layer.velocity(scene.thickness)) < 1e-6 * u_scale);
}

TEST_CASE("0.1 % above yield the slow Bagnold flow is found without stalling", "[fem][layer1d]") {
  const double mu_s = paper_law().parameters().mu_s0;
  auto scene = incline(std::atan(mu_s * 1.001) * 180.0 / M_PI, 2, 32);
  scene.regularisation.lambda = 1e-10;  // far below the flow's shear rates (~3e-5 1/s)
  fem::Layer1D layer(scene, paper_law());
  const auto result = layer.run();
  INFO(result.diagnosis);
  REQUIRE(result.converged);
  const double u_top = fem::bagnold_velocity(scene, paper_law(), scene.thickness);
  CHECK(u_top > 0.0);
  CHECK(layer.velocity(scene.thickness) == Approx(u_top).epsilon(0.02));
}

TEST_CASE("a slope below yield flows while it is shaken and stops after the shaking", "[fem][layer1d][transient]") {
  auto scene = incline(std::atan(0.10) * 180.0 / M_PI, 2, 16);  // tan theta = 0.10 < mu_s = 0.12
  scene.regularisation.lambda = 1e-4;  // creep ~ lambda h = 5e-6 m/s, far below the shaken flow
  scene.steady = false;
  scene.shaking.A = 1e-4;   // A_tilde = 0.1
  scene.shaking.f = 500.0;  // Gamma ~ 3 at the base
  scene.shaking.t_start = 0.05;
  scene.shaking.t_end = 0.25;
  scene.t_end = 1.5;
  scene.output_every = 0.005;
  fem::Layer1D layer(scene, paper_law());
  const auto result = layer.run();
  INFO(result.diagnosis);
  REQUIRE(result.converged);
  double peak = 0.0, before = 0.0, final_rate = 0.0;
  for (const auto& row : result.history) {
    if (row.t < 0.049) before = std::max(before, std::abs(row.slip_rate));
    peak = std::max(peak, row.slip_rate);
    final_rate = row.slip_rate;
  }
  // At rest before the shaking: only the regularisation's creep, ~ lambda h tan / sqrt(mu_s^2 - tan^2).
  CHECK(before < 3.0 * scene.regularisation.lambda * scene.thickness);
  CHECK(before < 1e-3 * peak);
  CHECK(peak > 1e-2);             // flows while shaken (cm/s)
  CHECK(std::abs(final_rate) < 1e-3 * peak);  // and stops after
  CHECK(result.history.back().slip > 0.0);
}

TEST_CASE("bad scenes are refused with the key that is wrong", "[fem][layer1d]") {
  auto scene = incline(10.0, 2, 8);
  scene.thickness = -1.0;
  CHECK_THROWS_WITH(fem::Layer1D(scene, paper_law()), Catch::Contains("geometry.thickness"));
  scene = incline(10.0, 2, 8);
  scene.degree = 7;
  CHECK_THROWS_WITH(fem::Layer1D(scene, paper_law()), Catch::Contains("numerics.degree"));
  scene = incline(10.0, 2, 8);
  scene.gravity = 0.0;
  CHECK_THROWS_WITH(fem::Layer1D(scene, paper_law()), Catch::Contains("loading.sigma_top"));
}

TEST_CASE("shaking that fades with height weakens a basal band that carries a plug", "[fem][layer1d]") {
  // tan theta = 0.10 < mu_s: only where the attenuated shaking weakens the grains below 0.10 does the layer
  // shear; above, the unweakened grains ride as a rigid plug on the band.
  auto scene = incline(std::atan(0.10) * 180.0 / M_PI, 2, 32);
  scene.grading = 1.0;
  scene.regularisation.lambda = 1e-6;
  scene.shaking.A = 1e-4;
  scene.shaking.f = 500.0;
  scene.shaking.attenuation_length = 0.005;  // the amplitude falls e-fold every 5 mm
  fem::Layer1D layer(scene, paper_law());
  const auto result = layer.run();
  INFO(result.diagnosis);
  REQUIRE(result.converged);
  const auto& s = result.snapshots.back();
  double g_base = 0.0, g_top = 0.0;
  for (std::size_t k = 0; k < s.z.size(); ++k) {
    if (s.z[k] < 0.005) g_base = std::max(g_base, s.gamma_dot[k]);
    if (s.z[k] > 0.025) g_top = std::max(g_top, std::abs(s.gamma_dot[k]));
    if (s.z[k] < 0.002) CHECK(s.mu_s_ratio[k] < 0.8);      // weakened at the base
    if (s.z[k] > 0.03) CHECK(s.mu_s_ratio[k] > 0.99);      // not in the plug
  }
  CHECK(g_base > 1.0);                // a flowing band (1/s)
  CHECK(g_top < 1e-3 * g_base);       // a plug above it
  CHECK(layer.velocity(scene.thickness) > 0.5 * layer.velocity(0.012));  // the plug moves with the band's top
  CHECK(result.history.back().band_width < 0.5 * scene.thickness);
}

TEST_CASE("plane-shear reference: the quadrature matches the JFP closed form, and the 1D layer converges to it",
          "[fem][layer1d]") {
  auto parameters = rheology::VibrationLawParameters::paper_figures();
  parameters.mu_s0 = 0.383;  // Jop et al.'s glass beads
  parameters.rate = rheology::RatePart{"jfp", 0.0, 1.0, 0.643, 0.279};
  const rheology::VibrationLaw jfp(parameters);
  fem::Layer1DScene s;
  s.thickness = 0.05;
  s.sigma_top = 1000.0;
  s.drive = fem::LayerDrive::top_stress;
  s.top_value = 0.383 * 1400.0;  // yields where p < 1400 Pa: the top ~19 mm flow over a plug
  s.regularisation.lambda = 1e-7;
  s.degree = 2;
  const auto& m = s.material;
  const double tau = s.top_value, mu_s = 0.383, mu_2 = 0.643, I_0 = 0.279, dmu = mu_2 - mu_s;
  const double rho_b = m.phi * m.rho_s;
  auto F = [&](double p) {
    return -(2.0 * mu_s / (3.0 * mu_2)) * std::pow(p, 1.5) + (2.0 * tau * dmu / (mu_2 * mu_2)) * std::sqrt(p) +
           (std::pow(tau, 1.5) * dmu / std::pow(mu_2, 2.5)) *
               std::log((std::sqrt(mu_2 * p) - std::sqrt(tau)) / (std::sqrt(mu_2 * p) + std::sqrt(tau)));
  };
  const double p_c = tau / mu_s;
  for (const double z : {0.04, 0.045, 0.05}) {
    const double closed = I_0 / (m.d * std::sqrt(m.rho_s) * rho_b * s.gravity) * (F(p_c) - F(s.pressure(z)));
    CHECK(fem::plane_shear_velocity(s, jfp, z) == Approx(closed).epsilon(1e-8));
  }
  CHECK(fem::plane_shear_velocity(s, jfp, 0.02) == 0.0);  // in the plug
  std::vector<double> errors;
  for (const unsigned cells : {8u, 16u, 32u}) {
    s.cells = cells;
    fem::Layer1D layer(s, jfp);
    const auto result = layer.run();
    INFO(cells << " cells: " << result.diagnosis);
    REQUIRE(result.converged);
    errors.push_back(layer.relative_l2_error([&](double z) { return fem::plane_shear_velocity(s, jfp, z); }));
  }
  INFO("errors " << errors[0] << ", " << errors[1] << ", " << errors[2]);
  // With JFP, gamma_dot rises linearly from the yield height, so u'' jumps there (u in H^(5/2 - eps)): Q2
  // converges at 5/2 in L2 once the mesh resolves the layer, not 3 (the power law's u ~ (z - z_c)^3 is
  // smoother: the 2D plane-shear test sees 3).
  for (std::size_t k = 1; k < errors.size(); ++k) CHECK(std::log2(errors[k - 1] / errors[k]) > 2.0);
  CHECK(errors.back() < 3e-4);
}

TEST_CASE("a mesh or a time step far too coarse is refused with a diagnosis, not answered with garbage",
          "[fem][layer1d]") {
  fem::Layer1DScene s;
  s.thickness = 0.05;
  s.sigma_top = 1000.0;
  s.drive = fem::LayerDrive::top_stress;
  s.top_value = 168.0;
  s.degree = 1;
  s.cells = 1;
  s.regularisation.lambda = 1e-7;
  fem::Layer1D coarse(s, paper_law());
  const auto bad = coarse.run();
  CHECK_FALSE(bad.converged);
  CHECK(bad.diagnosis.find("mesh far too coarse") != std::string::npos);
  CHECK(bad.resolution_estimate > 0.1);
  s.degree = 2;
  s.cells = 32;
  fem::Layer1D fine(s, paper_law());
  const auto good = fine.run();
  REQUIRE(good.converged);
  CHECK(good.resolution_estimate < 1e-3);
  // A transient whose output interval is longer than half its shaking window could step over the shaking.
  auto shaken = incline(6.0, 2, 16);
  shaken.steady = false;
  shaken.t_end = 1.0;
  shaken.output_every = 0.5;
  shaken.shaking.A = 1e-4;
  shaken.shaking.f = 300.0;
  shaken.shaking.t_start = 0.2;
  shaken.shaking.t_end = 0.4;
  CHECK_THROWS_WITH(fem::Layer1D(shaken, paper_law()), Catch::Contains("numerics.output_every"));
}

TEST_CASE("a ground-motion record drives the layer as the equivalent sinusoid does", "[fem][layer1d][transient]") {
  auto scene = incline(std::atan(0.10) * 180.0 / M_PI, 2, 16);
  scene.regularisation.lambda = 1e-4;
  scene.steady = false;
  scene.t_end = 0.6;
  scene.output_every = 0.005;
  auto sinusoid = scene;
  sinusoid.shaking.A = 1e-4;
  sinusoid.shaking.f = 500.0;
  sinusoid.shaking.t_start = 0.05;
  sinusoid.shaking.t_end = 0.25;
  // The same window as a record with sharp (1e-6 s) edges.
  const vibrheo::test::TempDir tmp("vibrheo-record");
  const auto& dir = tmp.path();
  const std::string file = (dir / "motion.csv").string();
  {
    std::ofstream out(file);
    out << "t_s,A_m,f_Hz\n# quiet, then 0.1 mm at 500 Hz for 0.2 s\n0,0,500\n0.049999,0,500\n0.050001,1e-4,500\n"
           "0.249999,1e-4,500\n0.250001,0,500\n1,0,500\n";
  }
  fem::read_ground_motion_record(file, "shaking.file", scene.shaking);
  REQUIRE(scene.shaking.record_t.size() == 6);
  CHECK(scene.shaking.frequency_at(0.1) == 500.0);
  CHECK(scene.shaking.amplitude_at(0.1, 0.0) == Approx(1e-4));
  CHECK(scene.shaking.amplitude_at(0.3, 0.0) == 0.0);
  CHECK(scene.shaking.amplitude_at(2.0, 0.0) == 0.0);  // no shaking beyond the record
  fem::Layer1D a(sinusoid, paper_law()), b(scene, paper_law());
  const auto ra = a.run(), rb = b.run();
  REQUIRE(ra.converged);
  REQUIRE(rb.converged);
  CHECK(ra.history.back().slip > 1e-3);
  CHECK(rb.history.back().slip == Approx(ra.history.back().slip).epsilon(0.02));
  // Bad records name the file and the line.
  auto bad = [&](const std::string& name, const std::string& text, const std::string& what) {
    const std::string path = (dir / name).string();
    std::ofstream(path) << text;
    fem::GroundMotion m;
    CHECK_THROWS_WITH(fem::read_ground_motion_record(path, "shaking.file", m),
                      Catch::Contains("shaking.file") && Catch::Contains(what));
  };
  bad("order.csv", "t_s,A_m,f_Hz\n0,0,1\n0.2,1e-4,1\n0.1,0,1\n", "order.csv:4: time 0.1 s is not after");
  bad("nan.csv", "t_s,A_m,f_Hz\n0,0,1\n0.2,nan,1\n", "nan.csv:3");
  bad("columns.csv", "t_s,A_m,f_Hz\n0,0\n", "columns.csv:2: expected 3 columns");
  bad("header.csv", "time,acc\n0,0,1\n", "header.csv:1: expected the header");
  bad("short.csv", "t_s,A_m,f_Hz\n0,0,1\n", "at least two rows");
}

// An accelerating base (the inertial forcing of a seismic slope) against Newmark's rigid sliding block. With
// tan theta = 0.10 below mu_s the layer rests; a slope-parallel pulse a_p above the critical acceleration
// a_c = (mu_s cos theta - sin theta) g for a time T makes it slide. Newmark's block, sliding one way, gains the
// relative velocity (a_p - a_c) T during the pulse and loses it at a_c after: D = (a_p - a_c) T^2 a_p / (2 a_c).
// The continuum layer yields where tau/p exceeds mu(I): with mu = mu_s exactly, du/dt = a_b - a_c at every
// height and the top moves as the block over a thin basal shear band; the rate part of mu(I) resists (the
// flow tends to the Bagnold velocity of the excess stress ratio), so its slip is less than Newmark's and tends
// to it as the rate part vanishes. A pulse below a_c gives no more than the regularisation's creep.
TEST_CASE("an accelerating base makes the layer slide as Newmark's block less its rate strengthening",
          "[fem][layer1d][transient]") {
  const double tan_theta = 0.10;
  const double theta = std::atan(tan_theta);
  const double mu_s = paper_law().parameters().mu_s0;
  const double g = 9.81;
  const double a_c = (mu_s * std::cos(theta) - std::sin(theta)) * g;
  REQUIRE(a_c > 0.0);
  const double T = 0.2, t_on = 0.05;
  auto slide = [&](double a_p, const rheology::VibrationLaw& law) {
    auto scene = incline(theta * 180.0 / M_PI, 2, 16);
    scene.regularisation.lambda = 1e-4;
    scene.steady = false;
    scene.t_end = 1.0;
    scene.output_every = 0.002;
    // A rectangular pulse, its edges 1 ms wide.
    scene.base_acceleration_t = {0.0, t_on, t_on + 1e-3, t_on + T, t_on + T + 1e-3, scene.t_end};
    scene.base_acceleration = {0.0, 0.0, a_p, a_p, 0.0, 0.0};
    fem::Layer1D layer(scene, law);
    const auto result = layer.run();
    INFO(result.diagnosis);
    REQUIRE(result.converged);
    bool mentioned = false;
    for (const auto& a : result.active) mentioned = mentioned || a.find("inertial forcing: an accelerating base") != std::string::npos;
    CHECK(mentioned);
    CHECK(std::abs(result.history.back().slip_rate) < 1e-3);  // it stops again
    return result.history.back();
  };
  const double a_p = 2.0 * a_c;
  const double newmark = (a_p - a_c) * T * T * a_p / (2.0 * a_c);
  // The paper's rate part (mu_s + 0.5 I^0.5) and one a hundred times weaker.
  auto weak_rate = rheology::VibrationLawParameters::paper_figures();
  weak_rate.rate.b *= 0.01;
  const rheology::VibrationLaw weak_law(weak_rate);
  const double strong = slide(a_p, paper_law()).slip;
  const auto weak_row = slide(a_p, weak_law);
  const double weak = weak_row.slip;
  INFO("Newmark " << newmark << " m, layer " << strong << " m (paper rate part), " << weak << " m (1 % of it), its bulk "
                  << weak_row.bulk_displacement << " m");
  CHECK(strong < 0.8 * weak);
  CHECK(weak == Approx(newmark).epsilon(0.02));  // 0.5 % here: the regularisation and the pulse's edges
  // The bulk (the median of u over the mass) rides on the basal band as the block does.
  CHECK(weak_row.bulk_displacement == Approx(newmark).epsilon(0.03));
  CHECK(weak_row.bulk_displacement <= weak * (1.0 + 1e-9));
  // Below the critical acceleration: only the creep of the regularisation.
  const double below = slide(0.8 * a_c, paper_law()).slip;
  CHECK(std::abs(below) < 1e-2 * newmark);
}

TEST_CASE("a base acceleration record out of order or in a steady run is refused by name", "[fem][layer1d]") {
  auto scene = incline(5.0, 2, 8);
  scene.steady = false;
  scene.base_acceleration_t = {0.0, 0.2, 0.1};
  scene.base_acceleration = {0.0, 1.0, 0.0};
  CHECK_THROWS_WITH(scene.validate(), Catch::Contains("loading.base_acceleration") && Catch::Contains("increasing"));
  scene.base_acceleration_t = {0.0, 0.1, 0.2};
  scene.steady = true;
  CHECK_THROWS_WITH(scene.validate(), Catch::Contains("transient"));
  scene.steady = false;
  scene.base_acceleration = {0.0, 1.0};
  CHECK_THROWS_WITH(scene.validate(), Catch::Contains("pair up"));
}
