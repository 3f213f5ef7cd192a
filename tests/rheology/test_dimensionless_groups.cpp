#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>

#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/scenario.hpp"

using namespace vibrheo::rheology;

TEST_CASE("the paper's field example gives the paper's numbers", "[groups][paper]") {
  // f = 10 Hz, A = 1 mm, d = 0.1 mm, E = 70 GPa, p = 0.25 MPa, rho = 2650 kg/m^3.
  const auto g = DimensionlessGroups::from(paper_example_inputs());
  // The paper: Gamma ~ 4e-6, A~^2/p~ ~ 3e7, Melosh ratio ~ 3 (each quoted to one digit).
  CHECK(g.Gamma == Approx(4e-6).epsilon(0.125));
  CHECK(g.A2_over_p == Approx(3e7).epsilon(0.17));
  CHECK(g.melosh_ratio == Approx(3.0).epsilon(0.17));
  CHECK(g.A_tilde == Approx(10.0));
  CHECK(g.p_tilde == Approx(0.25e6 / 70e9));
  // Independent arithmetic for Gamma: A omega^2 / (p / (rho d)).
  const double omega = 2 * std::numbers::pi * 10.0;
  CHECK(g.Gamma == Approx(1e-3 * omega * omega / (0.25e6 / (2650.0 * 1e-4))).epsilon(1e-14));
}

TEST_CASE("f_tilde^2 = Gamma p_tilde / A_tilde follows from the definitions", "[groups][identity]") {
  std::mt19937_64 rng(42);
  auto log_uniform = [&rng](double lo, double hi) {
    return std::pow(10.0, std::uniform_real_distribution<double>(std::log10(lo), std::log10(hi))(rng));
  };
  for (int i = 0; i < 1000; ++i) {
    const double A = log_uniform(1e-7, 1e-1), f = log_uniform(1e-2, 1e5), d = log_uniform(1e-6, 1e-1);
    const double rho = log_uniform(500, 2e4), E = log_uniform(1e5, 1e12), p = log_uniform(1, 1e9);
    const double G = Gamma(A, f, rho, d, p), pt = p_tilde(p, E), At = A_tilde(A, d);
    const double ft = f_tilde(f, d, rho, E);
    CHECK(ft * ft == Approx(G * pt / At).epsilon(1e-12));
    CHECK(f_tilde_from_groups(G, At, pt) == Approx(ft).epsilon(1e-12));
    // The paper's printed (Gamma / (A_tilde p_tilde))^(1/2) is a different quantity:
    // it equals f_tilde / p_tilde, so it agrees only when p_tilde = 1.
    CHECK(std::sqrt(G / (At * pt)) == Approx(ft / pt).epsilon(1e-12));
    // Melosh ratio squared is Gamma A_tilde / p_tilde.
    CHECK(std::pow(melosh_ratio(At, G, pt), 2) == Approx(G * At / pt).epsilon(1e-12));
  }
}

TEST_CASE("inverse formulas round-trip", "[groups]") {
  const double d = 1e-3, rho = 2500, p = 1e4, A = 2e-5;
  CHECK(Gamma(A, frequency_from_Gamma(37.0, A, rho, d, p), rho, d, p) == Approx(37.0).epsilon(1e-14));
  CHECK(inertial_number(shear_rate_from_inertial_number(1e-3, d, rho, p), d, rho, p) ==
        Approx(1e-3).epsilon(1e-14));
  // The design inverses of the sweeps: A_tilde from A_tilde^2/p_tilde, Gamma from f_tilde.
  CHECK(A2_over_p(A_tilde_from_A2_over_p(250.0, 3e-4), 3e-4) == Approx(250.0).epsilon(1e-14));
  CHECK(A_tilde_from_A2_over_p(1e2, 1e-4) == Approx(0.1).epsilon(1e-14));
  CHECK(f_tilde_from_groups(Gamma_from_groups(0.7, 0.05, 1e-3), 0.05, 1e-3) == Approx(0.7).epsilon(1e-14));
  CHECK(Gamma_from_groups(1.0, 0.1, 1e-3) == Approx(100.0).epsilon(1e-14));  // f_tilde = 1 at Gamma = A_tilde/p_tilde
  // I = gamma_dot d sqrt(rho/p) by hand.
  CHECK(inertial_number(2.0, d, rho, p) == Approx(2.0 * d * std::sqrt(rho / p)));
}

TEST_CASE("inputs out of range are refused with the field's name", "[groups][errors]") {
  auto base = paper_example_inputs();
  auto expect_error = [](PhysicalInputs in, const std::string& field) {
    try {
      (void)DimensionlessGroups::from(in);
      FAIL("no error for " << field);
    } catch (const InputError& e) {
      CHECK(e.field() == field);
      CHECK(std::string(e.what()).find("allowed") != std::string::npos);
    }
  };
  auto in = base;
  in.E = -1;
  expect_error(in, "E");
  in = base, in.E = 0;
  expect_error(in, "E");
  in = base, in.d = 0;
  expect_error(in, "d");
  in = base, in.rho = -2650;
  expect_error(in, "rho");
  in = base, in.p = 0;
  expect_error(in, "p");
  in = base, in.p = std::nan("");
  expect_error(in, "p");
  in = base, in.e_n = 0.0;
  expect_error(in, "en");
  in = base, in.e_n = 1.0001;
  expect_error(in, "en");
  in = base, in.A = -1e-3;
  expect_error(in, "A");
  in = base, in.gamma_dot = 1.0, in.I = 1e-3;
  expect_error(in, "gamma-dot");
  in = base, in.e_n = 1.0;  // e_n = 1 (elastic) is allowed
  CHECK_NOTHROW(DimensionlessGroups::from(in));
}
