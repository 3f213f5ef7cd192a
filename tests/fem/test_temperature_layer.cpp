// The 1D layer with the temperature law: Theta as a second field. Its viscosity derivatives against differences, the
// exact solution of a layer whose temperature is set by the vibrated base alone (both fields at their elements' rates),
// the coupled problem's self-convergence and a manufactured solution with every term on, the shear cell against the law's own cell solution, a transient in which the
// shaking switches on, and the refusal of a regularisation the law cannot take.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <vector>

#include "vibrheo/fem/granular_rheology.hpp"
#include "vibrheo/fem/layer_1d.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"

#include "test_support.hpp"

using namespace vibrheo;

namespace {

// A plane-shear layer of 20 grains (d = 1 mm) under sigma_top = 1e5 Pa (p_tilde 1e-4), no gravity (the pressure is
// uniform), its base shaken at A_tilde 0.1 and f = 2e4 Hz (Gamma ~ 40, f_tilde ~ 0.2).
fem::Layer1DScene shaken_cell(unsigned degree, unsigned cells) {
  fem::Layer1DScene s;
  s.thickness = 0.02;
  s.gravity = 0.0;
  s.sigma_top = 1e5;
  s.drive = fem::LayerDrive::top_stress;
  s.top_value = 0.15 * s.sigma_top;  // above the unweakened yield (mu_s0 ~ 0.11): the whole layer flows
  s.shaking.A = 1e-4;
  s.shaking.f = 2e4;
  s.degree = degree;
  s.cells = cells;
  s.regularisation.lambda = 1e-6;
  s.resolution_check = false;
  return s;
}

rheology::VibrationState base_groups(const fem::Layer1DScene& s) {
  const auto& m = s.material;
  rheology::VibrationState g;
  g.Gamma = rheology::Gamma(s.shaking.A, s.shaking.f, m.rho_s, m.d, s.sigma_top);
  g.f_tilde = rheology::f_tilde(s.shaking.f, m.d, m.rho_s, m.E);
  g.A_tilde = rheology::A_tilde(s.shaking.A, m.d);
  g.p_tilde = rheology::p_tilde(s.sigma_top, m.E);
  g.e_n = m.e_n;
  return g;
}

// The relative L2 difference of `h` from `ref` on the layer's error quadrature.
double relative_l2(const std::vector<double>& w, const std::vector<double>& h, const std::vector<double>& ref) {
  double e2 = 0.0, n2 = 0.0;
  for (std::size_t q = 0; q < w.size(); ++q) {
    e2 += w[q] * (h[q] - ref[q]) * (h[q] - ref[q]);
    n2 += w[q] * ref[q] * ref[q];
  }
  return std::sqrt(e2 / n2);
}

}  // namespace

TEST_CASE("temperature-law viscosity: derivatives in gamma_dot, p and Theta match differences, and so do Theta_b's",
          "[fem][rheology][temperature]") {
  const rheology::TemperatureLaw law(test::reference_like_temperature_parameters());
  for (const auto kind : {fem::RegularisationKind::bercovier_engelman, fem::RegularisationKind::viscosity_cap}) {
    fem::Regularisation reg;
    reg.kind = kind;
    reg.lambda = 1e-3;
    reg.eta_max = 1e4;
    const fem::GranularRheology r(law, fem::GrainMaterial{}, reg);
    REQUIRE(r.has_temperature());
    // (gamma_dot, p, A, f, Theta): slow and fast, cold and hot, shaken and not.
    const double cases[][5] = {{0.5, 800.0, 0.0, 0.0, 0.0},   {20.0, 300.0, 0.0, 0.0, 2e-3},
                               {0.5, 800.0, 1e-4, 500.0, 0.02}, {5.0, 2e4, 2e-4, 3e3, 0.1},
                               {1e-2, 1500.0, 1e-4, 800.0, 5e-3}};
    for (const auto& c : cases) {
      INFO("regularisation " << static_cast<int>(kind) << ", gamma_dot " << c[0] << ", p " << c[1] << ", Theta " << c[4]);
      const auto v = r.viscosity(c[0], c[1], c[2], c[3], c[4]);
      const double hg = 1e-6 * c[0], hp = 1e-6 * c[1], ht = 1e-6 * std::max(c[4], 1e-3);
      auto eta = [&](double g, double p, double T) { return r.viscosity(g, p, c[2], c[3], T).eta; };
      CHECK(v.d_eta_d_gamma_dot == Approx((eta(c[0] + hg, c[1], c[4]) - eta(c[0] - hg, c[1], c[4])) / (2 * hg)).epsilon(1e-5));
      CHECK(v.d_eta_d_p == Approx((eta(c[0], c[1] + hp, c[4]) - eta(c[0], c[1] - hp, c[4])) / (2 * hp)).epsilon(1e-5));
      if (c[4] > 0.0)
        CHECK(v.d_eta_d_Theta ==
              Approx((eta(c[0], c[1], c[4] + ht) - eta(c[0], c[1], c[4] - ht)) / (2 * ht)).epsilon(1e-5));
      CHECK(v.tangent == Approx(v.eta + c[0] * v.d_eta_d_gamma_dot));
      if (c[4] > 0.0) CHECK(v.mu_s_ratio < 1.0);  // a temperature weakens
      if (c[4] == 0.0) CHECK(v.mu_s_ratio == Approx(1.0));
      const auto b = r.bulk_temperature(c[0], c[1], c[2], c[3]);
      auto bulk = [&](double g, double p) { return r.bulk_temperature(g, p, c[2], c[3]).value; };
      CHECK(b.d_gamma_dot == Approx((bulk(c[0] + hg, c[1]) - bulk(c[0] - hg, c[1])) / (2 * hg)).epsilon(1e-5));
      CHECK(b.d_p == Approx((bulk(c[0], c[1] + hp) - bulk(c[0], c[1] - hp)) / (2 * hp)).epsilon(1e-5).margin(1e-14));
    }
  }
}

TEST_CASE("temperature layer heated by its base alone: u and Theta converge to the exact solution at the elements' rates",
          "[fem][layer1d][temperature]") {
  // With c_s = 0 the temperature does not depend on the flow: Theta = Theta_v + Theta_w cosh((h - z)/ell)/cosh(h/ell)
  // exactly, the stress is uniform, and u(z) = int_0^z I(tau/p, Theta(z')) sqrt(p/rho_s)/d dz' (the law's own inversion,
  // by composite Gauss quadrature). Both fields are smooth: Q_k converges at rate k + 1 in L2.
  auto P = test::reference_like_temperature_parameters();
  P.shear_temperature = 0.0;
  const rheology::TemperatureLaw law(P);
  const auto probe = shaken_cell(1, 8);
  const auto& m = probe.material;
  const auto exact = test::base_heated_shear(law, probe.thickness, probe.sigma_top, probe.top_value, probe.shaking.A,
                                             probe.shaking.f, m.d, m.rho_s, m.E, m.e_n);
  REQUIRE(exact.Theta_w > 1e-2);  // the base heats the layer enough to weaken it
  for (const unsigned degree : {1u, 2u}) {
    std::vector<double> eu, eT;
    for (const unsigned cells : {8u, 16u, 32u, 64u}) {
      fem::Layer1D layer(shaken_cell(degree, cells), law);
      const auto result = layer.run();
      INFO("degree " << degree << ", cells " << cells << ": " << result.diagnosis);
      REQUIRE(result.converged);
      CHECK(result.newton_iterations < 120);
      std::vector<double> z, w;
      layer.error_quadrature(z, w);
      std::vector<double> ue(z.size()), Te(z.size());
      for (std::size_t q = 0; q < z.size(); ++q) {
        ue[q] = exact.u(z[q]);
        Te[q] = exact.Theta(z[q]);
      }
      eu.push_back(relative_l2(w, layer.values_at(z), ue));
      eT.push_back(relative_l2(w, layer.temperature_values_at(z), Te));
    }
    for (std::size_t k = 2; k < eu.size(); ++k) {
      INFO("degree " << degree << ": u errors " << eu[k - 1] << " -> " << eu[k] << ", Theta errors " << eT[k - 1] << " -> "
                     << eT[k]);
      CHECK(std::log2(eu[k - 1] / eu[k]) > degree + 1 - 0.3);
      CHECK(std::log2(eT[k - 1] / eT[k]) > degree + 1 - 0.3);
    }
    CHECK(eT.back() < (degree == 1 ? 2e-3 : 1e-4));
    CHECK(eu.back() < (degree == 1 ? 2e-3 : 1e-4));
  }
}

TEST_CASE("temperature layer with the shear's own heating: the coupled solution self-converges at the elements' rates",
          "[fem][layer1d][temperature]") {
  // c_s I couples Theta to the flow (Theta_b moves with the local shear rate, at the base too): no closed form, so the
  // differences between successive meshes must fall by 2^(k+1) (they are dominated by the coarser mesh's error).
  const rheology::TemperatureLaw law(test::reference_like_temperature_parameters());
  for (const unsigned degree : {1u, 2u}) {
    std::vector<std::vector<double>> u, T;
    std::vector<double> z, w;
    // Cells 8 ... 64: each coarse solution compared at the finest mesh's error quadrature (interpolated).
    std::vector<std::unique_ptr<fem::Layer1D>> layers;
    for (const unsigned cells : {8u, 16u, 32u, 64u}) {
      layers.push_back(std::make_unique<fem::Layer1D>(shaken_cell(degree, cells), law));
      const auto result = layers.back()->run();
      INFO("degree " << degree << ", cells " << cells << ": " << result.diagnosis);
      REQUIRE(result.converged);
    }
    layers.back()->error_quadrature(z, w);
    for (const auto& layer : layers) {
      std::vector<double> uk(z.size()), Tk(z.size());
      for (std::size_t q = 0; q < z.size(); ++q) {
        uk[q] = layer->velocity(z[q]);
        Tk[q] = layer->temperature(z[q]);
      }
      u.push_back(uk);
      T.push_back(Tk);
    }
    const double du1 = relative_l2(w, u[1], u[2]), du2 = relative_l2(w, u[2], u[3]);
    const double dT1 = relative_l2(w, T[1], T[2]), dT2 = relative_l2(w, T[2], T[3]);
    INFO("degree " << degree << ": u differences " << du1 << " -> " << du2 << ", Theta " << dT1 << " -> " << dT2);
    CHECK(std::log2(du1 / du2) > degree + 1 - 0.35);
    CHECK(std::log2(dT1 / dT2) > degree + 1 - 0.35);
    // The shear's heating is there: the far field is hotter than Theta_v alone by c_s I.
    const auto g = base_groups(shaken_cell(degree, 8));
    CHECK(T[3].back() > law.bulk_temperature(g).value + 0.5 * law.parameters().shear_temperature * 1e-2);
  }
}

TEST_CASE("temperature layer, manufactured solution: u and Theta converge at the elements' rates with the shear's "
          "heating and a shaken base",
          "[fem][layer1d][temperature]") {
  // u_m = U [z/h + 0.2 sin(2 pi z/h)/(2 pi)] (gamma_dot > 0 everywhere: the layer flows) and Theta_m = 0.05 + 0.03
  // cos(pi z/h) (insulating top), with the law's every term on (c_s I, Theta_v, Theta_w): the source terms that make
  // them the solution come from the rheology's own functions, tau_m = eta(gamma_dot_m, p, A, f, Theta_m) gamma_dot_m.
  const rheology::TemperatureLaw law(test::reference_like_temperature_parameters());
  const auto base = shaken_cell(1, 8);
  const fem::GranularRheology r(law, base.material, base.regularisation);
  const double h = base.thickness, p = base.sigma_top, A = base.shaking.A, f = base.shaking.f, U = 1.26;
  const double ell = r.diffusion_length(), k = 2.0 * M_PI / h, kt = M_PI / h;
  auto u_m = [=](double z) { return U * (z / h + 0.2 * std::sin(k * z) / (2.0 * M_PI)); };
  auto g_m = [=](double z) { return U / h * (1.0 + 0.2 * std::cos(k * z)); };
  auto T_m = [=](double z) { return 0.05 + 0.03 * std::cos(kt * z); };
  auto tau_m = [&](double z) { return r.viscosity(g_m(z), p, A, f, T_m(z)).eta * g_m(z); };
  const double dz = 1e-6 * h;
  auto force = [&](double z) { return -(tau_m(z + dz) - tau_m(z - dz)) / (2.0 * dz); };
  auto heat = [&](double z) {
    return T_m(z) + ell * ell * 0.03 * kt * kt * std::cos(kt * z) - r.bulk_temperature(g_m(z), p, A, f).value;
  };
  const double base_extra =
      T_m(0.0) - r.bulk_temperature(g_m(0.0), p, A, f).value - r.wall_temperature(p, A, f).value;
  REQUIRE(r.wall_temperature(p, A, f).value > 0.01);  // the shaken base's term is on
  for (const unsigned degree : {1u, 2u}) {
    std::vector<double> eu, eT;
    for (const unsigned cells : {8u, 16u, 32u, 64u}) {
      auto s = shaken_cell(degree, cells);
      s.top_value = tau_m(h);
      s.extra_body_force = force;
      s.extra_heat_source = heat;
      s.extra_base_temperature = base_extra;
      fem::Layer1D layer(s, law);
      const auto result = layer.run();
      INFO("degree " << degree << ", cells " << cells << ": " << result.diagnosis);
      REQUIRE(result.converged);
      std::vector<double> z, w;
      layer.error_quadrature(z, w);
      std::vector<double> ue(z.size()), Te(z.size());
      for (std::size_t q = 0; q < z.size(); ++q) {
        ue[q] = u_m(z[q]);
        Te[q] = T_m(z[q]);
      }
      eu.push_back(relative_l2(w, layer.values_at(z), ue));
      eT.push_back(relative_l2(w, layer.temperature_values_at(z), Te));
    }
    for (std::size_t k2 = 2; k2 < eu.size(); ++k2) {
      INFO("degree " << degree << ": u errors " << eu[k2 - 1] << " -> " << eu[k2] << ", Theta errors " << eT[k2 - 1]
                     << " -> " << eT[k2]);
      CHECK(std::log2(eu[k2 - 1] / eu[k2]) > degree + 1 - 0.3);
      CHECK(std::log2(eT[k2 - 1] / eT[k2]) > degree + 1 - 0.3);
    }
    CHECK(eu.back() < (degree == 1 ? 1e-3 : 1e-5));
  }
}

TEST_CASE("temperature layer as a shear cell: the wall friction is the law's own cell solution",
          "[fem][layer1d][temperature]") {
  // A cell driven at v = I_mean H (units d = rho = p = 1) with c_s = 0: the FEM's wall friction tau/p against
  // TemperatureLaw::cell_friction (Newton on mu over the analytic temperature profile's piece means), weakened and not.
  auto P = test::reference_like_temperature_parameters();
  P.shear_temperature = 0.0;
  const rheology::TemperatureLaw law(P);
  for (const double A : {0.0, 3e-5, 1e-4}) {
    for (const double I_mean : {1e-3, 1e-2}) {
      auto s = shaken_cell(2, 32);
      s.shaking.A = A;
      if (A == 0.0) s.shaking.f = 0.0;
      const auto& m = s.material;
      const double H = s.thickness / m.d;
      s.drive = fem::LayerDrive::top_velocity;
      s.top_value = I_mean * H * std::sqrt(s.sigma_top / m.rho_s);
      fem::Layer1D layer(s, law);
      const auto result = layer.run();
      INFO("A " << A << ", I_mean " << I_mean << ": " << result.diagnosis);
      REQUIRE(result.converged);
      const auto g = A > 0.0 ? base_groups(s) : [&] {
        rheology::VibrationState u;
        u.p_tilde = rheology::p_tilde(s.sigma_top, m.E);
        u.e_n = m.e_n;
        return u;
      }();
      // The cell solution on pieces d/200 wide (its own default grid, pieces growing to one d, is within 0.5 %).
      const auto profile = law.profile(g, I_mean, H);
      std::vector<double> z, width, Theta;
      const int pieces = static_cast<int>(200 * H);
      for (int k = 0; k < pieces; ++k) {
        const double z0 = H * k / pieces, z1 = H * (k + 1) / pieces;
        z.push_back(0.5 * (z0 + z1));
        width.push_back(z1 - z0);
        Theta.push_back(profile.mean(z0, z1));
      }
      const double expected = law.cell_friction(I_mean, H, g.p_tilde, z, width, Theta);
      CHECK(law.cell_friction(g, I_mean, H) == Approx(expected).epsilon(5e-3));
      // The wall stress: the layer's mean tau, which the weak form (tested with z/h, a function of the space) makes the
      // discrete reaction at the driven top, converging faster than tau at a point of the boundary layer.
      const auto& snap = result.snapshots.back();
      double tau_mean = 0.0;
      for (std::size_t q = 0; q < snap.z.size(); ++q) tau_mean += snap.tau[q] * snap.weight[q] / s.thickness;
      CHECK(tau_mean / s.sigma_top == Approx(expected).epsilon(2e-4));
      CHECK(result.history.back().effective_friction == Approx(expected).epsilon(5e-3));
      if (A == 1e-4) CHECK(expected < 0.8 * law.unvibrated(I_mean, g.p_tilde));  // a weakened cell, not a trivial one
    }
  }
}

TEST_CASE("temperature layer transient: the shaking switches on, Theta follows at once and the friction drops to the "
          "steady shaken value",
          "[fem][layer1d][temperature][transient]") {
  const rheology::TemperatureLaw law(test::reference_like_temperature_parameters());
  auto base = shaken_cell(2, 16);
  base.drive = fem::LayerDrive::top_velocity;
  base.top_value = 1e-3 * 20.0 * std::sqrt(base.sigma_top / base.material.rho_s);  // I_mean 1e-3
  auto steady_friction = [&](bool shaken) {
    auto s = base;
    if (!shaken) s.shaking = fem::GroundMotion{};
    fem::Layer1D layer(s, law);
    const auto r = layer.run();
    REQUIRE(r.converged);
    return r.history.back().effective_friction;
  };
  const double mu_off = steady_friction(false), mu_on = steady_friction(true);
  REQUIRE(mu_on < 0.8 * mu_off);
  auto s = base;
  s.steady = false;
  s.shaking.t_start = 0.05;
  s.t_end = 0.15;
  s.output_every = 0.01;
  fem::Layer1D layer(s, law);
  const auto result = layer.run();
  INFO(result.diagnosis);
  REQUIRE(result.converged);
  CHECK(result.restarts >= 1);
  double before = 0.0;
  for (const auto& row : result.history)
    if (row.t < 0.045) before = row.effective_friction;
  CHECK(before == Approx(mu_off).epsilon(2e-3));
  CHECK(result.history.back().effective_friction == Approx(mu_on).epsilon(2e-3));
  // Theta in the snapshots: hot at the base once shaken, cold (the shear's own) before.
  CHECK(result.snapshots.front().Theta.front() < 0.2 * result.snapshots.back().Theta.front());
}

TEST_CASE("temperature layer: the Barker-Gray branch is refused by name", "[fem][layer1d][temperature]") {
  const rheology::TemperatureLaw law(test::reference_like_temperature_parameters());
  auto s = shaken_cell(2, 8);
  s.regularisation.kind = fem::RegularisationKind::barker_gray;
  try {
    fem::Layer1D layer(s, law);
    FAIL("accepted barker_gray");
  } catch (const rheology::InputError& e) {
    CHECK(std::string(e.what()).find("numerics.regularisation") != std::string::npos);
  }
}
