#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <random>

#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

using namespace vibrheo::rheology;

namespace {

const VibrationLaw& paper_law() {
  static const VibrationLaw law(VibrationLawParameters::paper_figures());
  return law;
}

VibrationState state(double Gamma, double f_tilde, double A_tilde, double p_tilde, double e_n) {
  return {Gamma, f_tilde, A_tilde, p_tilde, e_n};
}

// The paper's sigmoid, written out independently of the library:
// mu_min / mu_s0 = 1/2 {1 - tanh[log10 (A/A*)^2]}.
double paper_sigmoid(double A_tilde, double A_star_squared) {
  return 0.5 * (1.0 - std::tanh(std::log10(A_tilde * A_tilde / A_star_squared)));
}

}  // namespace

TEST_CASE("at Gamma ~ 100 and f_tilde << 1 the law is the paper's sigmoid", "[law][paper]") {
  const auto& law = paper_law();
  // At an anchor (e_n = 0.5, beta = 0.92, half point A~^2/p~ = 10 at p~ = 1e-3) the
  // threshold is known in closed form: (A*)^2 = 10 * 1e-3 * (p / 1e-3)^0.92.
  for (double p : {1e-5, 1e-4, 1e-3, 1e-2}) {
    const double A_star_sq = 10.0 * 1e-3 * std::pow(p / 1e-3, 0.92);
    CHECK(law.A_tilde_star_squared(p, 0.5) == Approx(A_star_sq).epsilon(1e-12));
    for (double A : {1e-4, 1e-3, 3e-3, 1e-2, 0.03, 0.1, 0.3}) {
      const double w = law.weakening(state(100.0, 1e-3, A, p, 0.5)).value;
      CHECK(w == Approx(paper_sigmoid(A, A_star_sq)).epsilon(1e-12));
    }
    // By construction: half weakening exactly at A = A*.
    CHECK(law.weakening(state(100.0, 1e-3, std::sqrt(A_star_sq), p, 0.5)).value == Approx(0.5).epsilon(1e-12));
  }
  // The other anchors: half points 1e2 (e_n = 0.2) and 1e0 (e_n = 0.8) at p_ref, betas 0.76 and 0.90.
  CHECK(law.A2_over_p_half(1e-3, 0.2) == Approx(1e2).epsilon(1e-12));
  CHECK(law.A2_over_p_half(1e-3, 0.8) == Approx(1.0).epsilon(1e-12));
  CHECK(law.beta(0.2) == Approx(0.76));
  CHECK(law.beta(0.8) == Approx(0.90));
}

TEST_CASE("limits of the weakening law", "[law][limits]") {
  const auto& law = paper_law();
  std::mt19937_64 rng(7);
  auto U = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  for (int i = 0; i < 2000; ++i) {
    const double A = std::pow(10.0, U(-5, 1)), p = std::pow(10.0, U(-6, -1)), e = U(0.05, 1.0);
    // Gamma -> 0 and Gamma < 0.1: no weakening.
    CHECK(law.weakening(state(0.0, 1e-3, A, p, e)).value == 1.0);
    CHECK(law.weakening(state(std::pow(10.0, U(-8, -1)), 1e-3, A, p, e)).value > 0.95);
    // f_tilde > 1 and f_tilde -> infinity: no weakening.
    CHECK(law.weakening(state(100.0, std::pow(10.0, U(0, 6)), A, p, e)).value > 0.95);
    CHECK(law.weakening(state(100.0, 1e30, A, p, e)).value == 1.0);
  }
  for (double p : {1e-5, 1e-3, 1e-2})
    for (double e : {0.2, 0.5, 0.8}) {
      // A -> 0: no weakening; A -> infinity at Gamma ~ 100, f << 1: mu_s -> 0.
      CHECK(law.weakening(state(100.0, 1e-3, 0.0, p, e)).value == 1.0);
      CHECK(law.weakening(state(100.0, 1e-3, 1e-8, p, e)).value == Approx(1.0).margin(1e-6));
      CHECK(law.weakening(state(100.0, 1e-3, 1e4, p, e)).value == Approx(0.0).margin(1e-6));
    }
}

TEST_CASE("weakening grows monotonically with amplitude", "[law][monotone]") {
  const auto& law = paper_law();
  for (double G : {0.3, 3.0, 100.0})
    for (double p : {1e-5, 1e-3})
      for (double e : {0.2, 0.35, 0.5, 0.8, 0.95}) {
        double previous = 2.0;
        for (double logA = -6; logA <= 1; logA += 0.01) {
          const auto w = law.weakening(state(G, 0.1, std::pow(10.0, logA), p, e));
          CHECK(w.value <= previous);
          CHECK(w.d_A_tilde <= 0.0);
          previous = w.value;
        }
      }
}

TEST_CASE("more dissipation needs more amplitude: the threshold rises as e_n falls", "[law][restitution]") {
  const auto& law = paper_law();
  for (double p : {1e-5, 1e-4, 1e-3, 1e-2}) {
    double previous = INFINITY;
    for (double e = 0.05; e <= 1.0; e += 0.05) {
      const double h = law.A2_over_p_half(p, e);
      CHECK(h < previous);
      previous = h;
    }
  }
}

namespace {
using Input = std::function<void(VibrationState&, double)>;
}

TEST_CASE("analytic derivatives match central differences", "[law][derivatives]") {
  const auto& law = paper_law();
  std::mt19937_64 rng(2024);
  auto U = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  struct Component {
    const char* name;
    double VibrationState::*member;
    double LawValue::*derivative;
  };
  const Component components[] = {{"Gamma", &VibrationState::Gamma, &LawValue::d_Gamma},
                                  {"f_tilde", &VibrationState::f_tilde, &LawValue::d_f_tilde},
                                  {"A_tilde", &VibrationState::A_tilde, &LawValue::d_A_tilde},
                                  {"p_tilde", &VibrationState::p_tilde, &LawValue::d_p_tilde},
                                  {"e_n", &VibrationState::e_n, &LawValue::d_e_n}};
  int checked = 0;
  for (int i = 0; i < 400; ++i) {
    // Sample where every gate is partly open, so that every term matters.
    const VibrationState s = state(std::pow(10.0, U(-1, 1)), std::pow(10.0, U(-0.6, 0.05)),
                                   std::pow(10.0, U(-4, 0)), std::pow(10.0, U(-5, -2)), U(0.1, 0.95));
    const double I = std::pow(10.0, U(-5, -1));
    const LawValue analytic = law.mu(I, s);
    for (const auto& c : components) {
      const double x = s.*(c.member);
      const double h = 1e-6 * x;
      VibrationState plus = s, minus = s;
      plus.*(c.member) = x + h;
      minus.*(c.member) = x - h;
      const double numeric = (law.mu(I, plus).value - law.mu(I, minus).value) / (2 * h);
      INFO(c.name << " at Gamma=" << s.Gamma << " f=" << s.f_tilde << " A=" << s.A_tilde << " p=" << s.p_tilde
                  << " e=" << s.e_n);
      CHECK(analytic.*(c.derivative) == Approx(numeric).epsilon(1e-5).margin(1e-9 / x));
      ++checked;
    }
    const double h = 1e-6 * I;
    CHECK(analytic.d_I == Approx((law.mu(I + h, s).value - law.mu(I - h, s).value) / (2 * h)).epsilon(1e-6));
    // mu_s and w agree with mu at I = 0 and with each other.
    CHECK(law.mu_s(s).value == Approx(law.parameters().mu_s0 * law.weakening(s).value));
  }
  CHECK(checked == 2000);
}

TEST_CASE("the gates are C^1 across their knots", "[law][smoothness]") {
  const auto& law = paper_law();
  const auto& P = law.parameters();
  // Value and first derivative are continuous at each knot: compare one-sided
  // values at knot*(1 -+ eps) and the analytic derivative on both sides.
  for (double e : {0.2, 0.5, 0.8}) {
    const double A = 0.05, p = 1e-3;
    for (double knot : {P.Gamma_on, P.Gamma_full}) {
      const double eps = 1e-7;
      const auto below = law.weakening(state(knot * (1 - eps), 0.01, A, p, e));
      const auto above = law.weakening(state(knot * (1 + eps), 0.01, A, p, e));
      CHECK(std::abs(below.value - above.value) < 1e-10);
      CHECK(std::abs(below.d_Gamma - above.d_Gamma) < 1e-6);
      CHECK(std::abs(below.d_Gamma) < 1e-6);  // the smooth step is flat at its knots
    }
    for (double knot : {P.f_tilde_full, P.f_tilde_off}) {
      const double eps = 1e-7;
      const auto below = law.weakening(state(100.0, knot * (1 - eps), A, p, e));
      const auto above = law.weakening(state(100.0, knot * (1 + eps), A, p, e));
      CHECK(std::abs(below.value - above.value) < 1e-10);
      CHECK(std::abs(below.d_f_tilde - above.d_f_tilde) < 1e-5);
    }
  }
  // Interpolation in e_n is C^1 across the anchors.
  for (double anchor : {0.2, 0.5, 0.8}) {
    const double eps = 1e-8;
    const auto below = law.weakening(state(100.0, 1e-3, 0.03, 1e-4, anchor - eps));
    const auto above = law.weakening(state(100.0, 1e-3, 0.03, 1e-4, anchor + eps));
    CHECK(std::abs(below.value - above.value) < 1e-7);
    CHECK(below.d_e_n == Approx(above.d_e_n).epsilon(1e-5));
  }
  // Inside the Gamma gate the derivative is not trivially zero (the test above can fail).
  CHECK(law.weakening(state(1.0, 0.01, 0.05, 1e-3, 0.5)).d_Gamma < -1e-3);
}

TEST_CASE("beyond its anchors beta is held and log10 h continues linearly, C^1 at the end anchors", "[law][smoothness]") {
  // Two anchors as the reference calibration has them: a linear continuation of beta would give
  // 0.1 - 0.2 = -0.1 at e_n 0.8, outside beta's range.
  auto P = VibrationLawParameters::paper_figures();
  P.anchors = {{0.2, 0.3, 16.0}, {0.5, 0.1, 2.7}};
  const VibrationLaw law(P);
  CHECK(law.beta(0.8) == Approx(0.1));
  CHECK(law.beta(1.0) == Approx(0.1));
  CHECK(law.beta(0.1) == Approx(0.3));
  CHECK(law.beta(0.35) == Approx(0.2));  // the midpoint of a flat-ended cubic between two anchors
  // The threshold at p_ref keeps its linear trend in log10 h: h(0.8) = 2.7 (2.7 / 16)^(0.3 / 0.3).
  CHECK(law.A_tilde_star_squared(P.p_tilde_ref, 0.8) / P.p_tilde_ref == Approx(2.7 * 2.7 / 16.0).epsilon(1e-9));
  // Away from p_ref the held beta shows: at p_tilde 1e-5, (A*)^2 = h p_ref (p / p_ref)^0.1 at e_n 0.8.
  CHECK(law.A_tilde_star_squared(1e-5, 0.8) ==
        Approx(2.7 * 2.7 / 16.0 * P.p_tilde_ref * std::pow(1e-5 / P.p_tilde_ref, 0.1)).epsilon(1e-9));
  // C^1 across the end anchors, with d_e_n checked against a central difference outside.
  for (double anchor : {0.2, 0.5}) {
    const double eps = 1e-8;
    const auto below = law.weakening(state(100.0, 1e-3, 0.03, 1e-5, anchor - eps));
    const auto above = law.weakening(state(100.0, 1e-3, 0.03, 1e-5, anchor + eps));
    CHECK(std::abs(below.value - above.value) < 1e-7);
    CHECK(below.d_e_n == Approx(above.d_e_n).epsilon(1e-5).margin(1e-9));
  }
  const double e = 0.7, h = 1e-6;
  const auto s = law.weakening(state(100.0, 1e-3, 0.03, 1e-5, e));
  const double fd = (law.weakening(state(100.0, 1e-3, 0.03, 1e-5, e + h)).value -
                     law.weakening(state(100.0, 1e-3, 0.03, 1e-5, e - h)).value) / (2 * h);
  CHECK(s.d_e_n == Approx(fd).epsilon(1e-5).margin(1e-9));
}

TEST_CASE("the rate part is added to the weakened static friction", "[law][rate]") {
  const auto& law = paper_law();
  const auto s = state(100.0, 1e-3, 0.1, 1e-3, 0.8);
  const double w = law.weakening(s).value;
  for (double I : {0.0, 1e-4, 1e-2})
    CHECK(law.mu(I, s).value == Approx(0.12 * w + 0.5 * std::sqrt(I)));
}

TEST_CASE("bad law parameters are refused with their law-file key", "[law][errors]") {
  auto check_key = [](VibrationLawParameters P, const std::string& key) {
    try {
      VibrationLaw law(P);
      FAIL("accepted bad " << key);
    } catch (const InputError& e) {
      CHECK(e.field() == key);
    }
  };
  auto P = VibrationLawParameters::paper_figures();
  P.mu_s0 = -0.1;
  check_key(P, "mu_s0");
  P = VibrationLawParameters::paper_figures();
  P.Gamma_full = 0.05;
  check_key(P, "gates.Gamma_full");
  P = VibrationLawParameters::paper_figures();
  P.anchors[1].e_n = 0.1;
  check_key(P, "amplitude.by_en[1].en");
  P = VibrationLawParameters::paper_figures();
  P.anchors[2].A2_over_p_half = 0.0;
  check_key(P, "amplitude.by_en[2].A2_over_p_half");
  P = VibrationLawParameters::paper_figures();
  P.rate.form = "bingham";
  check_key(P, "rate.form");
  P = VibrationLawParameters::paper_figures();
  P.rate.a = -1;
  check_key(P, "rate.a");
}
