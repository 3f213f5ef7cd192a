// The law's forms (vibration_law.hpp, docs/theory.md "Law forms"): each of the 64 combinations keeps what the
// FEM needs (analytic derivatives, C^1, no weakening as Gamma -> 0 or f_tilde -> f_tilde_off, monotone in A_tilde),
// and each new piece does what it is for.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

using namespace vibrheo::rheology;

namespace {

// Every form: the six choices as bits of i.
std::vector<LawForm> all_forms() {
  std::vector<LawForm> forms;
  for (int i = 0; i < 64; ++i) {
    LawForm f;
    f.gates = (i & 1) ? LawForm::Gates::shift : LawForm::Gates::multiply;
    f.beta = (i & 2) ? LawForm::Beta::log_linear : LawForm::Beta::constant;
    f.mu_s0 = (i & 4) ? LawForm::StaticFriction::pressure : LawForm::StaticFriction::constant;
    f.rate = (i & 8) ? LawForm::RateCoupling::fade : LawForm::RateCoupling::independent;
    f.f_gate = (i & 16) ? LawForm::FrequencyGate::by_e_n : LawForm::FrequencyGate::fixed;
    f.onset = (i & 32) ? LawForm::Onset::V2 : LawForm::Onset::Gamma;
    forms.push_back(f);
  }
  return forms;
}

// The paper-figures law in a form, its extra parameters set to values that make every term matter.
VibrationLawParameters parameters_of(const LawForm& form) {
  auto P = VibrationLawParameters::paper_figures();
  P.form = form;
  P.Gamma_shift = 0.8;
  P.f_tilde_shift = 1.3;
  P.mu_s0_p_tilde_c = 0.04;
  P.mu_s0_exponent = 1.2;
  P.I_fade = 0.03;
  P.fade_exponent = 2.5;
  P.beta_p_tilde_range = {1e-5, 1e-2};
  if (form.f_gate == LawForm::FrequencyGate::by_e_n) P.f_tilde_e_n_slope = 0.9;
  P.V2_on = 0.003;
  P.V2_full = 1.0;
  if (form.beta == LawForm::Beta::log_linear) {
    const double slopes[] = {-0.25, -0.1, 0.05};
    for (std::size_t i = 0; i < P.anchors.size(); ++i) P.anchors[i].beta_slope = slopes[i];
  }
  return P;
}

VibrationState state(double Gamma, double f_tilde, double A_tilde, double p_tilde, double e_n) {
  return {Gamma, f_tilde, A_tilde, p_tilde, e_n};
}

}  // namespace

TEST_CASE("form names round-trip and bad names are refused by field", "[law][forms]") {
  for (const auto& f : all_forms()) CHECK(LawForm::parse(f.name()) == f);
  CHECK(LawForm::parse("paper") == LawForm::paper());
  CHECK(LawForm::parse("paper").name() ==
        "gates=multiply,beta=constant,mu_s0=constant,rate=independent,f_gate=fixed,onset=Gamma");
  CHECK(LawForm::parse("onset=V2").onset == LawForm::Onset::V2);
  // A name of four keys (a law file written before f_gate) keeps the fixed frequency gate.
  CHECK(LawForm::parse("gates=multiply,beta=constant,mu_s0=pressure,rate=independent").f_gate ==
        LawForm::FrequencyGate::fixed);
  CHECK(LawForm::parse("mu_s0=pressure,f_gate=by-e_n").f_gate == LawForm::FrequencyGate::by_e_n);
  CHECK(LawForm::parse("gates=shift").gates == LawForm::Gates::shift);
  CHECK(LawForm::parse("gates=shift").beta == LawForm::Beta::constant);
  CHECK(LawForm::parse("shifted-curved").beta == LawForm::Beta::log_linear);
  CHECK(LawForm::parse("full").rate == LawForm::RateCoupling::fade);
  for (const char* bad : {"", "gates=sideways", "gates=shift,gates=multiply", "colour=red", "gates=shift,"}) {
    INFO(bad);
    CHECK_THROWS_WITH(LawForm::parse(bad, "--form"), Catch::Contains("--form"));
  }
  CHECK_THROWS_WITH(LawForm::parse("gates=sideways"), Catch::Contains("multiply or shift"));
}

TEST_CASE("every form's analytic derivatives match central differences", "[law][forms][derivatives]") {
  std::mt19937_64 rng(18);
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
  for (const auto& form : all_forms()) {
    const VibrationLaw law(parameters_of(form));
    int checked = 0;
    for (int i = 0; i < 150; ++i) {
      // Where the gates are partly open (and beyond the beta range), so that every term matters.
      const VibrationState s = state(std::pow(10.0, U(-0.9, 1.2)), std::pow(10.0, U(-0.7, -0.02)),
                                     std::pow(10.0, U(-3.5, -0.5)), std::pow(10.0, U(-5.5, -1.7)), U(0.1, 0.95));
      const double I = std::pow(10.0, U(-4, -0.5));
      const LawValue analytic = law.mu(I, s);
      const LawValue analytic_s = law.mu_s(s);
      for (const auto& c : components) {
        const double x = s.*(c.member);
        const double h = 1e-6 * x;
        VibrationState plus = s, minus = s;
        plus.*(c.member) = x + h;
        minus.*(c.member) = x - h;
        INFO(form.name() << ": " << c.name << " at Gamma=" << s.Gamma << " f=" << s.f_tilde << " A=" << s.A_tilde
                         << " p=" << s.p_tilde << " e=" << s.e_n << " I=" << I);
        const double numeric = (law.mu(I, plus).value - law.mu(I, minus).value) / (2 * h);
        CHECK(analytic.*(c.derivative) == Approx(numeric).epsilon(2e-5).margin(1e-8 / x));
        const double numeric_s = (law.mu_s(plus).value - law.mu_s(minus).value) / (2 * h);
        CHECK(analytic_s.*(c.derivative) == Approx(numeric_s).epsilon(2e-5).margin(1e-8 / x));
        ++checked;
      }
      const double h = 1e-6 * I;
      INFO(form.name() << ": I at " << I);
      CHECK(analytic.d_I == Approx((law.mu(I + h, s).value - law.mu(I - h, s).value) / (2 * h)).epsilon(1e-5));
    }
    CHECK(checked == 750);
  }
}

TEST_CASE("every form: no weakening as Gamma -> 0 or at f_tilde >= f_tilde_off, monotone in A_tilde",
          "[law][forms][limits]") {
  std::mt19937_64 rng(5);
  auto U = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  for (const auto& form : all_forms()) {
    const VibrationLaw law(parameters_of(form));
    INFO(form.name());
    for (int i = 0; i < 300; ++i) {
      const double A = std::pow(10.0, U(-5, 1)), p = std::pow(10.0, U(-6, -1)), e = U(0.05, 1.0);
      CHECK(law.weakening(state(0.0, 1e-3, A, p, e)).value == 1.0);
      // The onset gate closed: Gamma <= Gamma_on, or Gamma A_tilde <= V2_on (onset=V2).
      const double Gamma_closed = law.onset_closed_at() / (form.onset == LawForm::Onset::V2 ? A : 1.0);
      CHECK(law.weakening(state(Gamma_closed * U(1e-6, 1.0), 1e-3, A, p, e)).value == 1.0);
      CHECK(law.weakening(state(100.0, law.f_tilde_off_at(e) * U(1.0, 1e3), A, p, e)).value == 1.0);
      CHECK(law.weakening(state(100.0, 1e-3, 0.0, p, e)).value == 1.0);
      // Non-increasing in A_tilde at a state with both gates partly open.
      const double G = std::pow(10.0, U(-0.9, 1.2)), f = std::pow(10.0, U(-0.7, -0.01));
      double previous = 1.0;
      for (double lA = -5.0; lA <= 0.5; lA += 0.05) {
        const double w = law.weakening(state(G, f, std::pow(10.0, lA), p, e)).value;
        CHECK(w <= previous + 1e-15);
        CHECK(w >= 0.0);
        previous = w;
      }
    }
  }
}

TEST_CASE("shifted gates: stronger shaking weakens closer to the elastic frequency, multiplied gates cannot",
          "[law][forms][shift]") {
  auto shift_P = parameters_of(LawForm::parse("shifted"));
  auto multiply_P = parameters_of(LawForm::paper());
  const VibrationLaw shifted(shift_P), multiplied(multiply_P);
  // f_tilde 0.5 lies inside the frequency gate (0.3 -> 1): the multiplied gates cap the weakening at 1 - F(0.5);
  // the shifted ones move the sigmoid's centre, so that a large enough amplitude still weakens fully.
  const double p = 1e-4, e = 0.5, f = 0.5, Gamma = 100.0;
  const double floor_multiplied = 1.0 - multiplied.f_tilde_gate(f, e);
  CHECK(floor_multiplied > 0.2);
  CHECK(multiplied.weakening(state(Gamma, f, 3.0, p, e)).value >= floor_multiplied - 1e-12);
  CHECK(shifted.weakening(state(Gamma, f, 3.0, p, e)).value < 0.01);
  // The half point rises by the gate's shift: s(u) = 2 D u^2/(1 - u) decades in A_tilde^2.
  const double u = std::log10(f / shift_P.f_tilde_full) / std::log10(shift_P.f_tilde_off / shift_P.f_tilde_full);
  const double s = 2.0 * shift_P.f_tilde_shift * u * u / (1.0 - u);
  const double A_half = std::sqrt(shifted.A_tilde_star_squared(p, e) * std::pow(10.0, s));
  CHECK(shifted.weakening(state(Gamma, f, A_half, p, e)).value == Approx(0.5).epsilon(1e-10));
  // With both gates open the two forms are the paper's sigmoid alike.
  for (double A : {1e-3, 1e-2, 0.1})
    CHECK(shifted.weakening(state(Gamma, 0.1, A, p, e)).value ==
          Approx(multiplied.weakening(state(Gamma, 0.1, A, p, e)).value).epsilon(1e-12));
}

TEST_CASE("the new pieces are C^1 where they switch", "[law][forms][smoothness]") {
  const VibrationLaw law(parameters_of(LawForm::parse("full")));
  const auto& P = law.parameters();
  // One-sided differences of w on each side of a knot agree (to the step's order) with each other.
  auto one_sided = [](auto&& g, double x, double h) {
    return std::pair{(g(x) - g(x - h)) / h, (g(x + h) - g(x)) / h};
  };
  const double A = 0.02, p = 1e-4, e = 0.5;
  // The acceleration gate's open end (Gamma_full, u = 0) and the frequency gate's (f_tilde_full).
  {
    auto g = [&](double lG) { return law.weakening(state(std::pow(10.0, lG), 0.1, A, p, e)).value; };
    const auto [left, right] = one_sided(g, std::log10(P.Gamma_full), 1e-6);
    CHECK(left == Approx(right).margin(1e-5));
  }
  {
    auto g = [&](double lf) { return law.weakening(state(100.0, std::pow(10.0, lf), A, p, e)).value; };
    const auto [left, right] = one_sided(g, std::log10(P.f_tilde_full), 1e-6);
    CHECK(left == Approx(right).margin(1e-5));
    // At the closed end the weakening has vanished smoothly: w and its slope tend to 1 and 0.
    CHECK(g(std::log10(P.f_tilde_off) - 1e-4) == Approx(1.0).margin(1e-12));
  }
  // The beta range's ends, in log10 p_tilde: the local beta is continuous and held outside.
  for (double pe : {P.beta_p_tilde_range.lo, P.beta_p_tilde_range.hi}) {
    const double x = std::log10(pe);
    CHECK(law.local_beta(std::pow(10.0, x - 1e-7), e) == Approx(law.local_beta(std::pow(10.0, x + 1e-7), e)).margin(1e-6));
    CHECK(law.local_beta(std::pow(10.0, x + (pe == P.beta_p_tilde_range.hi ? 1.0 : -1.0)), e) ==
          Approx(law.local_beta(pe, e)).epsilon(1e-12));
  }
}

TEST_CASE("log-linear beta, pressure-dependent mu_s0 and the rate fade do what they say", "[law][forms]") {
  const auto P = parameters_of(LawForm::parse("full"));
  const VibrationLaw law(P);
  // beta(p) = beta + c (log10 p - log10 p_ref) at an anchor (e_n = 0.2: beta 0.76, c = -0.25).
  for (double p : {1e-5, 1e-4, 1e-3, 1e-2})
    CHECK(law.local_beta(p, 0.2) == Approx(0.76 - 0.25 * (std::log10(p) + 3.0)).epsilon(1e-12));
  // The half point at p_ref is the anchor's, whatever the slope.
  CHECK(law.A2_over_p_half(1e-3, 0.2) == Approx(1e2).epsilon(1e-12));
  // mu_s0(p) = mu_s0 / [1 + (p/p_c)^m]: the unvibrated static friction at each pressure.
  for (double p : {1e-5, 1e-3, 1e-2, 0.04}) {
    const double expected = P.mu_s0 / (1.0 + std::pow(p / P.mu_s0_p_tilde_c, P.mu_s0_exponent));
    CHECK(law.static_friction(p) == Approx(expected).epsilon(1e-12));
    CHECK(law.mu(1e-3, state(0.0, 0.0, 0.0, p, 0.5)).value == Approx(expected + law.rate_part(1e-3)).epsilon(1e-12));
  }
  CHECK(law.static_friction(P.mu_s0_p_tilde_c) == Approx(P.mu_s0 / 2));
  // The fade: at I = I_fade half of the weakening deficit survives; at I << I_fade all of it.
  const auto s = state(100.0, 0.1, 0.1, 1e-4, 0.5);
  const double w = law.weakening(s).value;
  REQUIRE(w < 0.5);
  const double m = law.static_friction(s.p_tilde);
  CHECK(law.mu(P.I_fade, s).value == Approx(m * (1.0 - 0.5 * (1.0 - w)) + law.rate_part(P.I_fade)).epsilon(1e-12));
  CHECK(law.mu(1e-6, s).value == Approx(m * w + law.rate_part(1e-6)).epsilon(1e-6));
  CHECK(law.weakening_survival(10.0 * P.I_fade) < 0.01);
}

TEST_CASE("f_gate=by-e_n: the frequency gate moves k (e_n - 0.5) decades", "[law][forms][f_gate]") {
  const auto moved_P = parameters_of(LawForm::parse("f_gate=by-e_n"));
  const auto fixed_P = parameters_of(LawForm::paper());
  const VibrationLaw moved(moved_P), fixed(fixed_P);
  const double k = moved_P.f_tilde_e_n_slope, p = 1e-4, Gamma = 100.0, A = 0.05;
  REQUIRE(k > 0.0);
  for (double e : {0.2, 0.5, 0.8}) {
    const double factor = std::pow(10.0, k * (e - f_gate_e_n_ref));
    INFO("e_n " << e);
    // The gate at e_n is the fixed gate at f_tilde / 10^(k (e_n - 0.5)): its ends move by that factor.
    CHECK(moved.f_tilde_off_at(e) == Approx(fixed_P.f_tilde_off * factor).epsilon(1e-12));
    for (double f : {0.1, 0.3, 0.6, 1.0, 2.0}) {
      CHECK(moved.f_tilde_gate(f, e) == Approx(fixed.f_tilde_gate(f / factor, e)).epsilon(1e-12).margin(1e-15));
      CHECK(moved.weakening(state(Gamma, f, A, p, e)).value ==
            Approx(fixed.weakening(state(Gamma, f / factor, A, p, e)).value).epsilon(1e-12));
    }
  }
  // At f_tilde 0.8 the elastic grains (e_n 0.8) still weaken, the dissipative ones (e_n 0.2) no longer do.
  CHECK(moved.f_tilde_gate(0.8, 0.8) > 0.5);
  CHECK(moved.f_tilde_gate(0.8, 0.2) == 0.0);
  CHECK(fixed.f_tilde_gate(0.8, 0.8) == fixed.f_tilde_gate(0.8, 0.2));
  // Its slope belongs to this form only, inside [-10, 10].
  auto P = fixed_P;
  P.f_tilde_e_n_slope = 0.5;
  CHECK_THROWS_WITH(P.validate(), Catch::Contains("gates.f_tilde_e_n_slope") && Catch::Contains("f_gate=by-e_n"));
  P = moved_P;
  P.f_tilde_e_n_slope = 12.0;
  CHECK_THROWS_WITH(P.validate(), Catch::Contains("gates.f_tilde_e_n_slope") && Catch::Contains("[-10, 10]"));
}

TEST_CASE("onset=V2: the onset gate opens with Gamma A_tilde, the wall's velocity squared", "[law][forms][onset]") {
  const auto P = parameters_of(LawForm::parse("onset=V2"));
  const VibrationLaw law(P), paper(parameters_of(LawForm::paper()));
  const double p = 1e-4, e = 0.5, f = 0.1;
  // The gate is the paper's smooth step, in V2 = Gamma A_tilde between V2_on and V2_full.
  for (double Gamma : {0.3, 3.0, 30.0})
    for (double A : {1e-3, 1e-2, 0.1}) {
      const double V2 = Gamma * A;
      const double u = std::clamp(std::log10(V2 / P.V2_on) / std::log10(P.V2_full / P.V2_on), 0.0, 1.0);
      INFO("Gamma " << Gamma << ", A_tilde " << A);
      CHECK(law.onset_gate(Gamma, A) == Approx(u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)).margin(1e-12));
    }
  // At one Gamma a larger amplitude opens the gate: Gamma 30 weakens at A_tilde 0.1 (V2 3) fully and at
  // 1e-4 (V2 0.003) not at all, where the paper's gate in Gamma alone is open for both.
  CHECK(law.onset_gate(30.0, 0.1) == 1.0);
  CHECK(law.onset_gate(30.0, 1e-4) == 0.0);
  CHECK(paper.onset_gate(30.0, 1e-4) == paper.onset_gate(30.0, 0.1));
  // No weakening where the wall's velocity is too small, however large Gamma.
  CHECK(law.weakening(state(300.0, f, P.V2_on / 300.0, p, e)).value == 1.0);
  CHECK(law.gates_open(state(30.0, f, 0.1, p, e)) == Approx(law.f_tilde_gate(f, e)).epsilon(1e-15));
  // Its keys belong to its form: V2_on and V2_full refused out of order, by key.
  auto Q = P;
  Q.V2_full = 0.5 * Q.V2_on;
  CHECK_THROWS_WITH(Q.validate(), Catch::Contains("gates.V2_full"));
  const std::string text = to_law_json(P);
  CHECK_THAT(text, Catch::Contains("\"V2_on\"") && !Catch::Contains("\"Gamma_on\""));
}

TEST_CASE("law files carry their form: every form round-trips, version 1 loads as the paper's", "[law][forms][law-file]") {
  for (const auto& form : all_forms()) {
    const auto P = parameters_of(form);
    const std::string text = to_law_json(P);
    INFO(form.name());
    CHECK_THAT(text, Catch::Contains("\"version\": 2"));
    const auto Q = parse_law_json(text);
    CHECK(Q.form == form);
    CHECK(to_law_json(Q) == text);
    const VibrationLaw a(P), b(Q);
    const auto s = state(20.0, 0.5, 0.01, 3e-5, 0.6);
    CHECK(a.mu(0.01, s).value == b.mu(0.01, s).value);
  }
  // A version-1 file (no "form"): the paper's form.
  std::string v1 = to_law_json(VibrationLawParameters::paper_figures());
  const auto form_line = v1.find("  \"form\"");
  REQUIRE(form_line != std::string::npos);
  v1.erase(form_line, v1.find('\n', form_line) - form_line + 1);
  v1.replace(v1.find("\"version\": 2"), 12, "\"version\": 1");
  CHECK(parse_law_json(v1).form == LawForm::paper());
  // A form's keys are refused in a file of another form, and a form without its keys is refused by key.
  auto shifted = to_law_json(parameters_of(LawForm::parse("shifted")));
  const auto paper_text = to_law_json(parameters_of(LawForm::paper()));
  std::string wrong = paper_text;
  wrong.replace(wrong.find("\"Gamma_on\""), 10, "\"Gamma_shift\": 1.0, \"Gamma_on\"");
  CHECK_THROWS_WITH(parse_law_json(wrong), Catch::Contains("gates.Gamma_shift") && Catch::Contains("unknown key"));
  std::string missing = shifted;
  missing.replace(missing.find("gates=shift"), 11, "gates=multiply");
  CHECK_THROWS_WITH(parse_law_json(missing), Catch::Contains("Gamma_shift") && Catch::Contains("unknown key"));
  std::string bad_form = shifted;
  bad_form.replace(bad_form.find("gates=shift"), 11, "gates=wobbly");
  CHECK_THROWS_WITH(parse_law_json(bad_form), Catch::Contains("form"));
  // Out-of-range parameters of the new pieces, by key.
  auto P = parameters_of(LawForm::parse("full"));
  P.fade_exponent = 0.5;
  CHECK_THROWS_WITH(P.validate(), Catch::Contains("rate.fade_exponent"));
  P = parameters_of(LawForm::parse("full"));
  P.p_tilde_ref = 0.1;
  CHECK_THROWS_WITH(P.validate(), Catch::Contains("amplitude.p_tilde_ref") && Catch::Contains("beta_p_tilde_range"));
  P = parameters_of(LawForm::paper());
  P.anchors[0].beta_slope = 0.1;
  CHECK_THROWS_WITH(P.validate(), Catch::Contains("amplitude.by_en[0].beta_slope"));
}
