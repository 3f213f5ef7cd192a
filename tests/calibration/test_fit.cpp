// The fits (calibration/fit.hpp, least_squares.hpp) on synthetic data drawn from the law with noise.

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <random>
#include <set>

#include "vibrheo/calibration/cross_validation.hpp"
#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/fit.hpp"
#include "vibrheo/rheology/law_file.hpp"
#include "test_support.hpp"

#include <nlohmann/json.hpp>

namespace cal = vibrheo::calibration;
namespace rh = vibrheo::rheology;

namespace {

constexpr double sigma_mu = 0.002;

rh::VibrationLawParameters true_law() {
  auto P = rh::VibrationLawParameters::paper_figures();
  P.anchors = {{0.2, 0.76, 1e2}, {0.5, 0.92, 1e1}, {0.8, 0.90, 1e0}};
  return P;
}

// true_law() with gates away from the paper-figures ones the fit starts from.
rh::VibrationLawParameters gated_true_law() {
  auto P = true_law();
  P.Gamma_on = 0.3;
  P.Gamma_full = 10.0;
  P.f_tilde_full = 0.2;
  P.f_tilde_off = 1.5;
  return P;
}

cal::DatasetRow row(double I, double p, double en, double A, double Gamma, double f, double mu) {
  cal::DatasetRow r;
  r.name = "run" + std::to_string(I) + "_" + std::to_string(p) + "_" + std::to_string(en) + "_" + std::to_string(A) +
           "_" + std::to_string(Gamma) + "_" + std::to_string(f);
  r.vibration_input = A > 0.0 ? "Gamma" : "none";
  r.I_target = r.I = I;
  r.p_tilde = p;
  r.e_n = en;
  r.A_tilde = A;
  r.Gamma = Gamma;
  r.f_tilde = f;
  r.A2_over_p = A > 0.0 ? A * A / p : 0.0;
  r.mu = mu;
  r.mu_stderr = sigma_mu;
  return r;
}

// Rows drawn from the law: a mu(I) curve, per (e_n, p_tilde) a sigmoid of 7 amplitudes at Gamma = 100,
// f_tilde = 0.1, and (with gates) a Gamma scan and an f_tilde scan per e_n at a weakening amplitude.
cal::Dataset synthetic(const rh::VibrationLawParameters& P, std::uint64_t seed, bool gates) {
  const rh::VibrationLaw law(P);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_mu);
  cal::Dataset d;
  d.source = "synthetic";
  auto add = [&](double I, double p, double en, double A, double Gamma, double f) {
    const double mu = law.mu(I, {Gamma, f, A, p, en}).value + noise(rng);
    d.rows.push_back(row(I, p, en, A, Gamma, f, mu));
  };
  for (double I : {1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1, 3e-1}) add(I, 1e-3, 0.5, 0.0, 0.0, 0.0);
  const double I_vib = 1e-3;
  for (const auto& a : P.anchors)
    for (double p : {1e-4, 1e-3, 1e-2}) {
      const double log_half = std::log10(law.A2_over_p_half(p, a.e_n) * p);  // log10 A*^2
      for (double dz : {-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5}) add(I_vib, p, a.e_n, std::pow(10.0, 0.5 * (log_half + dz)), 100.0, 0.1);
      if (gates && p == 1e-3) {
        const double A = std::pow(10.0, 0.5 * (log_half + 1.5));  // weakened: S ~ 0.05
        for (double lg = -2.0; lg <= 3.01; lg += 0.5) add(I_vib, p, a.e_n, A, std::pow(10.0, lg), 0.05);
        for (double lf = -2.0; lf <= 0.51; lf += 0.25) add(I_vib, p, a.e_n, A, 100.0, std::pow(10.0, lf));
      }
    }
  return d;
}

// A sigmoid fit standing for log10 A*^2 = y +- se at p_tilde.
cal::SigmoidFit fake_sigmoid(double p, double y, double se) {
  cal::SigmoidFit s;
  s.p_tilde = p;
  s.e_n = 0.5;
  s.n = 7;
  s.identifiable = true;
  cal::ParameterEstimate e;
  e.name = "log10_A2_star";
  e.value = y;
  e.standard_error = se;
  e.ci_lo = y - 2 * se;
  e.ci_hi = y + 2 * se;
  s.fit.parameters = {e};
  return s;
}

}  // namespace

TEST_CASE("Student-t quantiles match the tables", "[fit]") {
  CHECK(cal::student_t_quantile(0.975, 1) == Approx(12.7062).epsilon(1e-4));
  CHECK(cal::student_t_quantile(0.975, 4) == Approx(2.7764).epsilon(1e-4));
  CHECK(cal::student_t_quantile(0.975, 10) == Approx(2.2281).epsilon(1e-4));
  CHECK(cal::student_t_quantile(0.975, 1000) == Approx(1.9623).epsilon(1e-4));
  CHECK(cal::student_t_quantile(0.025, 10) == Approx(-2.2281).epsilon(1e-4));
}

TEST_CASE("least squares flags a product of two parameters as not identifiable", "[fit]") {
  // y = a b x: only the product is determined, J has a zero singular value.
  std::vector<double> x{1, 2, 3, 4, 5}, y{2.1, 3.9, 6.2, 7.9, 10.1};
  cal::LeastSquaresProblem problem;
  problem.parameters = {{"a", 1.0, 0.1, 10.0}, {"b", 1.5, 0.1, 10.0}};
  problem.n_residuals = x.size();
  problem.residuals = [&](std::span<const double> q, std::span<double> r) {
    for (std::size_t i = 0; i < x.size(); ++i) r[i] = y[i] - q[0] * q[1] * x[i];
  };
  const auto f = cal::least_squares(problem);
  CHECK(f.value("a") * f.value("b") == Approx(2.0).epsilon(0.02));
  CHECK(f.min_relative_singular_value < 1e-8);
  CHECK_FALSE(f.at("a").identifiable);
  CHECK_FALSE(f.at("b").identifiable);
  CHECK_FALSE(f.at("a").ci_lo.has_value());
}

TEST_CASE("the mu(I) model choice picks the true form", "[fit]") {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, sigma_mu);
  const std::vector<double> Is{1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.2, 0.4, 0.7, 1.0};
  const rh::PowerLaw power(0.12, 0.5, 0.5);
  const rh::JopForterrePouliquenLaw jfp(0.12, 0.5, 0.05);
  std::vector<cal::DatasetRow> pr, jr;
  for (double I : Is) {
    pr.push_back(row(I, 1e-3, 0.5, 0.0, 0.0, 0.0, power.mu(I) + noise(rng)));
    jr.push_back(row(I, 1e-3, 0.5, 0.0, 0.0, 0.0, jfp.mu(I) + noise(rng)));
  }
  const auto fp = cal::fit_mu_of_I(pr);
  CHECK(fp.better == "power");
  CHECK(fp.power->value("mu_s") == Approx(0.12).margin(0.005));
  CHECK(fp.power->value("a") == Approx(0.5).margin(0.05));
  const auto fj = cal::fit_mu_of_I(jr);
  CHECK(fj.better == "jfp");
  CHECK(fj.jfp->value("mu_2") == Approx(0.5).margin(0.02));
  CHECK(std::pow(10.0, fj.jfp->value("log10_I_0")) == Approx(0.05).epsilon(0.15));
}

TEST_CASE("mu(I) with group offsets is not fooled by a plateau that falls with pressure", "[fit]") {
  // The reference sweep's unvibrated runs: a curve of 5 I at p_tilde 1e-3 (mu_s 0.12, rate 0.5 I^0.5 up to
  // I = 0.1: 0.016 at I = 1e-3), and single runs at I = 1e-3 of 8 other (p_tilde, e_n) groups whose static
  // friction is 0.12 (p_tilde 1e-4) or 0.096 (p_tilde 1e-2, softer grains).
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<cal::DatasetRow> rows;
  for (double I : {1e-3, 3.16e-3, 1e-2, 3.16e-2, 1e-1})
    rows.push_back(row(I, 1e-3, 0.5, 0.0, 0.0, 0.0, 0.12 + 0.5 * std::sqrt(I) + noise(rng)));
  for (double en : {0.2, 0.5, 0.8})
    for (double p : {1e-4, 1e-2}) rows.push_back(row(1e-3, p, en, 0.0, 0.0, 0.0, (p > 5e-3 ? 0.096 : 0.12) + 0.5 * std::sqrt(1e-3) + noise(rng)));
  for (double en : {0.2, 0.8}) rows.push_back(row(1e-3, 1e-3, en, 0.0, 0.0, 0.0, 0.12 + 0.5 * std::sqrt(1e-3) + noise(rng)));
  const auto rate_at = [](const cal::MuOfIFit& f, double I) {
    const auto& r = f.better == "jfp" ? *f.jfp : *f.power;
    if (f.better == "jfp") {
      const double I0 = std::pow(10.0, r.value("log10_I_0"));
      return (r.value("mu_2") - r.value("mu_s")) * I / (I0 + I);
    }
    return r.value("b") * std::pow(I, r.value("a"));
  };
  const auto grouped = cal::fit_mu_of_I(rows, 1e-4, true);
  const auto& g = grouped.better == "jfp" ? *grouped.jfp : *grouped.power;
  CHECK(g.value("mu_s") == Approx(0.12).margin(0.006));
  CHECK(rate_at(grouped, 1e-3) == Approx(0.5 * std::sqrt(1e-3)).margin(0.006));
  CHECK_THAT(grouped.note, Catch::Contains("p_tilde 0.001, e_n 0.5"));
  // Pooled, the low plateau of p_tilde 1e-2 at I = 1e-3 is read as rate dependence: mu_s is pulled down and
  // the rate part at I = 1e-3 up, by more than the grouped fit's error.
  const auto pooled = cal::fit_mu_of_I(rows, 1e-4, false);
  const auto& q = pooled.better == "jfp" ? *pooled.jfp : *pooled.power;
  CHECK(q.value("mu_s") < g.value("mu_s") - 0.006);
  CHECK(rate_at(pooled, 1e-3) > rate_at(grouped, 1e-3) + 0.006);
}

TEST_CASE("staged fits recover the law's parameters from noisy synthetic data", "[fit]") {
  const auto P = true_law();
  cal::CalibrationOptions o;
  o.joint = false;
  auto d = synthetic(P, 11, false);
  d.rows.push_back(row(1e-3, 1e-3, 0.5, 0.05, 100.0, 3.0, 0.12));  // a scan with no f_tilde < 1: skipped
  const auto c = cal::calibrate(d, o);
  CHECK(c.mu_s0 == Approx(P.mu_s0).margin(0.005));
  CHECK(c.mu_of_I.better == "power");
  CHECK(c.skipped_scans.size() == 1);
  CHECK(c.sigmoids.size() == 9);
  REQUIRE(c.by_en.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& r = c.by_en[i];
    INFO("e_n = " << r.e_n);
    REQUIRE(r.identifiable);
    CHECK(r.e_n == Approx(P.anchors[i].e_n));
    CHECK(r.beta == Approx(P.anchors[i].beta).margin(0.08));
    CHECK(*r.beta_lo < P.anchors[i].beta);
    CHECK(*r.beta_hi > P.anchors[i].beta);
    CHECK(std::pow(10.0, r.log10_h) == Approx(P.anchors[i].A2_over_p_half).epsilon(0.3));
  }
  REQUIRE(c.law.calibration.has_value());
  CHECK(c.law.calibration->n_runs == static_cast<long long>(c.n_runs));
  CHECK(c.law.envelope.p_tilde.lo == Approx(1e-4));
  CHECK(c.law.envelope.p_tilde.hi == Approx(1e-2));
  CHECK_NOTHROW(rh::VibrationLaw(c.law));
}

TEST_CASE("the law's e_n envelope spans the calibrated anchors, not every e_n with a run", "[fit]") {
  // The unvibrated runs are at e_n = 0.5, the sigmoids only at e_n = 0.2: the law holds e_n = 0.2's weakening
  // for every e_n, so its envelope must say that only 0.2 was calibrated.
  auto P = true_law();
  P.anchors = {{0.2, 0.76, 1e2}};
  cal::CalibrationOptions o;
  o.joint = false;
  const auto c = cal::calibrate(synthetic(P, 5, false), o);
  REQUIRE(c.law.anchors.size() == 1);
  CHECK(c.law.envelope.e_n.lo == Approx(0.2));
  CHECK(c.law.envelope.e_n.hi == Approx(0.2));
  CHECK_FALSE(c.law.envelope.e_n.contains(0.5));
}

TEST_CASE("the 95 percent intervals of beta and C cover the truth about 95 percent of the time", "[fit]") {
  const double beta = 0.9, log10_C = 1.0;
  const std::vector<double> ps{1e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2};
  const std::vector<double> se{0.05, 0.08, 0.05, 0.1, 0.06, 0.07};
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> z(0.0, 1.0);
  int covered_beta = 0, covered_C = 0;
  const int draws = 200;
  for (int k = 0; k < draws; ++k) {
    std::vector<cal::SigmoidFit> s;
    for (std::size_t i = 0; i < ps.size(); ++i)
      s.push_back(fake_sigmoid(ps[i], log10_C + beta * std::log10(ps[i]) + se[i] * z(rng), se[i]));
    const auto r = cal::fit_restitution(0.5, s, 1e-3);
    REQUIRE(r.identifiable);
    covered_beta += (*r.beta_lo <= beta && beta <= *r.beta_hi) ? 1 : 0;
    covered_C += (*r.log10_C_lo <= log10_C && log10_C <= *r.log10_C_hi) ? 1 : 0;
  }
  const double cb = covered_beta / double(draws), cc = covered_C / double(draws);
  INFO("coverage beta " << cb << ", C " << cc);
  CHECK(cb >= 0.90);
  CHECK(cb <= 0.99);
  CHECK(cc >= 0.90);
  CHECK(cc <= 0.99);
}

TEST_CASE("a sigmoid with every point on one plateau is not identifiable", "[fit]") {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, sigma_mu);
  const double mu_s0 = 0.12, log_star = -1.0;  // A*^2 = 0.1
  std::vector<cal::ScanMinimum> weakened, intact;
  for (double dz : {2.0, 2.5, 3.0, 3.5, 4.0}) {  // all well above the half point: mu_min ~ 0
    cal::ScanMinimum m;
    m.p_tilde = 1e-3;
    m.e_n = 0.5;
    m.A_tilde = std::pow(10.0, 0.5 * (log_star + dz));
    m.mu_min = 0.5 * mu_s0 * (1.0 - std::tanh(dz)) + noise(rng);
    m.stderr_ = sigma_mu;
    weakened.push_back(m);
    m.A_tilde = std::pow(10.0, 0.5 * (log_star - dz));  // all well below: mu_min ~ mu_s0
    m.mu_min = 0.5 * mu_s0 * (1.0 - std::tanh(-dz)) + noise(rng);
    intact.push_back(m);
  }
  for (const auto* set : {&weakened, &intact}) {
    const auto f = cal::fit_sigmoid(*set, mu_s0);
    CHECK_FALSE(f.identifiable);
    CHECK_FALSE(f.fit.parameters[0].identifiable);
    CHECK_FALSE(f.fit.parameters[0].ci_lo.has_value());
  }
  // And a pressure with only such scans does not enter C and beta.
  std::vector<cal::SigmoidFit> s{cal::fit_sigmoid(weakened, mu_s0)};
  const auto r = cal::fit_restitution(0.5, s, 1e-3);
  CHECK(r.n_pressures == 0);
  CHECK_FALSE(r.identifiable);
}

TEST_CASE("the joint fit of the whole law recovers the gates and the amplitude law", "[fit]") {
  auto P = gated_true_law();
  cal::CalibrationOptions o;
  o.global_max_evaluations = 1500;
  const auto c = cal::calibrate(synthetic(P, 3, true), o);
  REQUIRE(c.joint.fit.has_value());
  INFO(c.joint.why_not);
  REQUIRE(c.joint.used);
  CHECK(c.joint.fit->global_checked);
  CHECK(c.law.mu_s0 == Approx(P.mu_s0).margin(0.005));
  CHECK(c.law.Gamma_on == Approx(P.Gamma_on).epsilon(0.3));
  CHECK(c.law.Gamma_full == Approx(P.Gamma_full).epsilon(0.3));
  CHECK(c.law.f_tilde_full == Approx(P.f_tilde_full).epsilon(0.3));
  CHECK(c.law.f_tilde_off == Approx(P.f_tilde_off).epsilon(0.3));
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(c.law.anchors[i].beta == Approx(P.anchors[i].beta).margin(0.08));
    CHECK(c.law.anchors[i].A2_over_p_half == Approx(P.anchors[i].A2_over_p_half).epsilon(0.3));
  }
  // Every law parameter has an interval in the calibration record.
  for (const auto& u : c.law.calibration->parameters) {
    INFO(u.name);
    CHECK(u.identifiable);
    CHECK(u.ci95.has_value());
  }
}

TEST_CASE("the joint fit leaves out vibrated runs at an e_n without a calibrated amplitude law", "[fit]") {
  // e_n = 0.5 and 0.8 keep one pressure each (p_tilde 1e-3): no beta, no anchor. Their runs weaken at a far
  // lower A2/p than e_n = 0.2's law says; fitted with it, they would pull mu_s0, the gates and e_n 0.2's
  // parameters off their values.
  auto P = gated_true_law();
  auto d = synthetic(P, 3, true);
  std::erase_if(d.rows, [](const cal::DatasetRow& r) { return r.A_tilde > 0.0 && r.e_n > 0.3 && r.p_tilde != 1e-3; });
  cal::CalibrationOptions o;
  o.global_max_evaluations = 1500;
  const auto c = cal::calibrate(d, o);
  REQUIRE(c.law.anchors.size() == 1);
  REQUIRE(c.joint.used);
  bool noted = false;
  for (const auto& n : c.notes) noted = noted || (n.find("left out") != std::string::npos && n.find("0.5, 0.8") != std::string::npos);
  CHECK(noted);
  CHECK(c.law.mu_s0 == Approx(P.mu_s0).margin(0.005));
  CHECK(c.law.Gamma_on == Approx(P.Gamma_on).epsilon(0.3));
  CHECK(c.law.f_tilde_off == Approx(P.f_tilde_off).epsilon(0.3));
  CHECK(c.law.anchors[0].beta == Approx(P.anchors[0].beta).margin(0.08));
  CHECK(c.law.anchors[0].A2_over_p_half == Approx(P.anchors[0].A2_over_p_half).epsilon(0.3));
}

TEST_CASE("restaging reads the sigmoids through the joint fit's gates, and recovers the amplitude law", "[fit]") {
  // The data's frequency gate is wide (0.05 - 8) and the sigmoids' points lie at f_tilde = 0.6, where the
  // fixed gates stage (b) starts from (the paper-figures 0.3 - 1) are 0.39 open, not 0.51: read through them, the
  // sigmoids misplace A*. The joint fit finds the data's gates; a second pass reads the sigmoids through them.
  auto P = gated_true_law();
  P.f_tilde_full = 0.05;
  P.f_tilde_off = 8.0;
  const rh::VibrationLaw law(P);
  auto d = synthetic(P, 7, true);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, sigma_mu);
  for (auto& r : d.rows)
    if (r.Gamma == 100.0 && r.f_tilde == 0.1) {
      r.f_tilde = 0.6;
      r.mu = law.mu(r.I, {r.Gamma, r.f_tilde, r.A_tilde, r.p_tilde, r.e_n}).value + noise(rng);
    }
  cal::CalibrationOptions o;
  o.global_max_evaluations = 1500;
  const auto one = cal::calibrate(d, o);
  o.restage_passes = 5;
  const auto restaged = cal::calibrate(d, o);
  REQUIRE(restaged.joint.used);
  bool noted = false;
  for (const auto& n : restaged.notes) noted = noted || n.find("restaging pass") != std::string::npos;
  CHECK(noted);
  CHECK(restaged.law.f_tilde_full == Approx(P.f_tilde_full).epsilon(0.3));
  CHECK(restaged.law.f_tilde_off == Approx(P.f_tilde_off).epsilon(0.3));
  REQUIRE(restaged.law.anchors.size() == 3);
  double err_one = 0.0, err_restaged = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    INFO("e_n " << P.anchors[i].e_n << ": true A2/p half " << P.anchors[i].A2_over_p_half << ", restaged "
                << restaged.law.anchors[i].A2_over_p_half << ", beta " << restaged.law.anchors[i].beta);
    CHECK(restaged.law.anchors[i].beta == Approx(P.anchors[i].beta).margin(0.1));
    CHECK(restaged.law.anchors[i].A2_over_p_half == Approx(P.anchors[i].A2_over_p_half).epsilon(0.3));
    err_restaged += std::abs(std::log(restaged.law.anchors[i].A2_over_p_half / P.anchors[i].A2_over_p_half));
    if (i < one.law.anchors.size())
      err_one += std::abs(std::log(one.law.anchors[i].A2_over_p_half / P.anchors[i].A2_over_p_half));
  }
  // The staged sigmoids themselves: read through the data's gates they sit where the law puts them.
  for (const auto& sg : restaged.sigmoids) {
    if (!sg.identifiable) continue;
    const double truth = std::log10(law.A2_over_p_half(sg.p_tilde, sg.e_n) * sg.p_tilde);
    INFO("sigmoid e_n " << sg.e_n << ", p_tilde " << sg.p_tilde);
    CHECK(sg.fit.parameters[0].value == Approx(truth).margin(0.15));
  }
  INFO("summed |ln| error of A2/p half: one pass " << err_one << ", restaged " << err_restaged);
  CHECK(err_restaged <= err_one + 1e-9);
}

TEST_CASE("the joint fit holds the gate the data do not reach and fits the rest", "[fit]") {
  // No Gamma scan: every vibrated run is at Gamma = 100, so the acceleration gate is not determined, while the
  // f_tilde scans determine the frequency gate. The joint fit holds the Gamma gate at its staged value (the
  // paper's 0.1 and 10, not this law's 0.3) and fits everything else.
  auto P = true_law();
  P.Gamma_on = 0.3;
  P.f_tilde_full = 0.2;
  P.f_tilde_off = 1.5;
  auto d = synthetic(P, 3, true);
  std::erase_if(d.rows, [](const cal::DatasetRow& r) { return r.A_tilde > 0.0 && r.Gamma != 100.0; });
  cal::CalibrationOptions o;
  o.global_max_evaluations = 1500;
  const auto c = cal::calibrate(d, o);
  INFO(c.joint.why_not);
  REQUIRE(c.joint.used);
  CHECK(std::find(c.joint.held.begin(), c.joint.held.end(), "gates.log10_Gamma_on") != c.joint.held.end());
  for (const auto& h : c.joint.held) CHECK(h.rfind("gates.log10_Gamma", 0) == 0);
  CHECK(c.law.Gamma_on == Approx(rh::VibrationLawParameters::paper_figures().Gamma_on));
  CHECK(c.law.f_tilde_full == Approx(P.f_tilde_full).epsilon(0.3));
  CHECK(c.law.f_tilde_off == Approx(P.f_tilde_off).epsilon(0.3));
  for (std::size_t i = 0; i < 3; ++i) CHECK(c.law.anchors[i].beta == Approx(P.anchors[i].beta).margin(0.08));
  bool gamma_on_listed = false;
  for (const auto& u : c.law.calibration->parameters) {
    INFO(u.name);
    if (u.name == "gates.Gamma_on" || u.name == "gates.Gamma_full") {
      CHECK_FALSE(u.identifiable);
      CHECK_FALSE(u.ci95.has_value());
      gamma_on_listed = gamma_on_listed || u.name == "gates.Gamma_on";
    } else {
      CHECK(u.identifiable);
      CHECK(u.ci95.has_value());
    }
  }
  CHECK(gamma_on_listed);
  CHECK(c.law.calibration->method.find("held") != std::string::npos);
}

TEST_CASE("least squares holds a held parameter at its start and fits the others", "[fit]") {
  // y = a x + b with b held at 0.5: a is the slope through the shifted points, b keeps its start, no interval.
  std::vector<double> x{1, 2, 3, 4, 5}, y;
  for (double v : x) y.push_back(2.0 * v + 0.5 + 0.01 * (v - 3.0) * (v - 3.0));
  cal::LeastSquaresProblem problem;
  problem.parameters = {{"a", 1.0, 0.0, 10.0}, {"b", 0.5, -5.0, 5.0, true}};
  problem.n_residuals = x.size();
  problem.residuals = [&](std::span<const double> q, std::span<double> r) {
    for (std::size_t i = 0; i < x.size(); ++i) r[i] = y[i] - (q[0] * x[i] + q[1]);
  };
  const auto f = cal::least_squares(problem);
  REQUIRE(f.parameters.size() == 2);
  CHECK(f.p == 1);
  CHECK(f.parameters[1].held);
  CHECK_FALSE(f.parameters[1].identifiable);
  CHECK(f.parameters[1].value == 0.5);
  CHECK(f.covariance[1][1] == 0.0);
  CHECK(f.covariance[0][1] == 0.0);
  CHECK(f.parameters[0].identifiable);
  CHECK(f.parameters[0].value == Approx(2.0).epsilon(0.01));
  REQUIRE(f.parameters[0].ci_lo);
  CHECK(*f.parameters[0].ci_lo < 2.0);
  CHECK(f.covariance[0][0] > 0.0);
}

TEST_CASE("a calibrated law file and a written HDF5 dataset round-trip", "[fit]") {
  namespace fs = std::filesystem;
  const vibrheo::test::TempDir tmp("vibrheo-fit-test");
  const auto& dir = tmp.path();
  const auto d = synthetic(true_law(), 19, false);
  const std::string path = (dir / "synthetic.h5").string();
  cal::write_dataset(path, d);
  const auto back = cal::read_dataset(path);
  REQUIRE(back.rows.size() == d.rows.size());
  cal::CalibrationOptions o;
  o.joint = false;
  o.bootstrap = 20;
  const auto a = cal::calibrate(d, o), b = cal::calibrate(back, o);
  CHECK(a.mu_s0 == b.mu_s0);
  CHECK(a.by_en[1].beta == b.by_en[1].beta);
  CHECK_FALSE(a.bootstrap.empty());
  const auto hash = cal::file_hash(path);
  CHECK(hash.rfind("fnv1a64:", 0) == 0);
  CHECK(hash.size() == 8 + 16);
  CHECK_THROWS(cal::file_hash((dir / "missing.h5").string()));

  auto law = a.law;
  law.calibration->dataset_hash = hash;
  const std::string law_path = (dir / "law.json").string();
  rh::write_law_file(law_path, law);
  const auto read = rh::read_law_file(law_path);
  REQUIRE(read.calibration.has_value());
  CHECK(read.calibration->dataset_hash == hash);
  CHECK(read.calibration->n_runs == law.calibration->n_runs);
  REQUIRE(read.calibration->parameters.size() == law.calibration->parameters.size());
  for (std::size_t i = 0; i < read.calibration->parameters.size(); ++i) {
    const auto& x = read.calibration->parameters[i];
    const auto& y = law.calibration->parameters[i];
    CHECK(x.name == y.name);
    CHECK(x.identifiable == y.identifiable);
    CHECK(x.value == y.value);
    CHECK(x.ci95.has_value() == y.ci95.has_value());
    CHECK(x.bootstrap95.has_value() == y.bootstrap95.has_value());
  }
  // A parameter that is not identifiable (the gates, in staged fits) is never written as a number.
  const auto j = nlohmann::json::parse(rh::to_law_json(law));
  int gates = 0;
  for (const auto& u : j["calibration"]["parameters"])
    if (u["name"].get<std::string>().rfind("gates.", 0) == 0) {
      ++gates;
      CHECK_FALSE(u["identifiable"].get<bool>());
      CHECK(u["value"].is_null());
      CHECK(u["ci95"].is_null());
    }
  CHECK(gates == 4);
  // The strict parser refuses a number for a parameter marked not identifiable.
  auto bad = j;
  for (auto& u : bad["calibration"]["parameters"])
    if (u["name"] == "gates.Gamma_on") u["value"] = 0.1;
  CHECK_THROWS_WITH(rh::parse_law_json(bad.dump()), Catch::Contains("calibration.parameters["));
}

namespace {

// A row of a Gamma scan as the dataset stores it: the input group kept, the other recomputed from
// f_tilde^2 = Gamma p_tilde / A_tilde (so Gamma = 30 may come back as 29.999999999999996).
cal::DatasetRow scan_row(const rh::VibrationLaw& law, double I, double p, double en, double A, double Gamma_in,
                         double f_in, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, sigma_mu);
  const double f = f_in > 0.0 ? f_in : std::sqrt(Gamma_in * p / A);
  const double Gamma = f_in > 0.0 ? f * f * A / p : Gamma_in;
  auto r = row(I, p, en, A, Gamma, f, law.mu(I, {Gamma, f, A, p, en}).value + noise(rng));
  r.vibration_input = f_in > 0.0 ? "f_tilde" : "Gamma";
  return r;
}

// The reference sweep's design (data/reference-sweep.toml, with p_tilde = 1e-5 ... 1e-2 in half decades so that
// every e_n has three or more pressures whose scans reach f_tilde < 1 in the window) drawn from a law: per (e_n, p_tilde) Gamma scans
// at Gamma = 30 ... 300 and f_tilde = 0.5, 2 over A_tilde^2/p_tilde = 1e-2 ... 1e3, one unvibrated run per
// (p_tilde, e_n) at the scans' I and a mu(I) curve.  mu_s0_at(p) gives the unvibrated static friction of
// each pressure (the DEM's grains are softer at p_tilde = 1e-2).
template <class MuS0>
cal::Dataset reference_design(const rh::VibrationLawParameters& P, std::uint64_t seed, int n_amplitudes, MuS0 mu_s0_at) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_mu);
  cal::Dataset d;
  d.source = "synthetic reference design";
  const double I_vib = 1e-3;
  const rh::VibrationLaw base(P);
  for (double I : {1e-3, 3e-3, 1e-2, 3e-2, 1e-1}) d.rows.push_back(row(I, 1e-3, 0.5, 0.0, 0.0, 0.0, base.mu(I, {}).value + noise(rng)));
  for (const auto& a : P.anchors)
    for (double p : {1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2}) {
      auto Pp = P;
      Pp.mu_s0 = mu_s0_at(p);
      const rh::VibrationLaw law(Pp);
      if (!(p == 1e-3 && a.e_n == 0.5))
        d.rows.push_back(row(I_vib, p, a.e_n, 0.0, 0.0, 0.0, law.mu(I_vib, {}).value + noise(rng)));
      for (int k = 0; k < n_amplitudes; ++k) {
        const double A2p = std::pow(10.0, -2.0 + 5.0 * k / (n_amplitudes - 1.0));
        const double A = std::sqrt(A2p * p);
        for (double G : {30.0, 30.0 * std::pow(10.0, 1.0 / 3.0), 30.0 * std::pow(10.0, 2.0 / 3.0), 300.0})
          d.rows.push_back(scan_row(law, I_vib, p, a.e_n, A, G, 0.0, rng));
        for (double f : {0.5, 2.0}) d.rows.push_back(scan_row(law, I_vib, p, a.e_n, A, 0.0, f, rng));
      }
    }
  return d;
}

}  // namespace

TEST_CASE("the Gamma window keeps runs whose recomputed Gamma is off by rounding", "[fit]") {
  const cal::CalibrationOptions o;
  CHECK(cal::reads_scan_minimum(29.999999999999996, 0.5, o));
  CHECK(cal::reads_scan_minimum(300.00000000000006, 0.5, o));
  CHECK(cal::reads_scan_minimum(30.0, 0.5, o));
  CHECK_FALSE(cal::reads_scan_minimum(29.99, 0.5, o));
  CHECK_FALSE(cal::reads_scan_minimum(300.01, 0.5, o));
  CHECK_FALSE(cal::reads_scan_minimum(100.0, 1.0, o));
  CHECK_FALSE(cal::reads_scan_minimum(100.0, 0.9999999999999999, o));
  // A scan whose only point in the window is at Gamma = 30, stored as 29.999999999999996, is read.
  std::vector<cal::DatasetRow> rows;
  for (double I : {1e-3, 3e-3, 1e-2, 3e-2}) rows.push_back(row(I, 1e-3, 0.5, 0.0, 0.0, 0.0, 0.12 + 0.5 * std::sqrt(I)));
  rows.push_back(row(1e-3, 1e-3, 0.5, 0.1, 29.999999999999996, 0.5, 0.07));
  rows.push_back(row(1e-3, 1e-3, 0.5, 0.1, 10.0, 0.3, 0.09));
  rows.push_back(row(1e-3, 1e-3, 0.5, 0.1, 1000.0, 3.0, 0.13));
  const auto s = cal::fit_staged(rows);
  CHECK(s.skipped_scans.empty());
  REQUIRE(s.minima.size() == 1);
  CHECK(s.minima[0].Gamma == 29.999999999999996);
}

TEST_CASE("each scan's mu_min is normalised by the unvibrated mu_s0 of its own pressure", "[fit]") {
  // The paper-figures law with mu_s0 = 0.096 at p_tilde = 1e-2 and 0.12 below; gates open at every scan
  // minimum (f_tilde = 0.1, Gamma = 100) so that only the normalisation matters.
  const auto P = true_law();
  auto mu_s0_at = [](double p) { return p > 5e-3 ? 0.096 : 0.12; };
  std::mt19937_64 rng(23);
  std::normal_distribution<double> noise(0.0, sigma_mu);
  cal::Dataset d;
  d.source = "synthetic";
  const rh::VibrationLaw base(P);
  // A well-measured mu(I) curve at p_tilde = 1e-3 (stderr 5e-4), which sets stage (a)'s rate part: the group
  // normalisers are mu less that rate part, so a rate part pulled off by the pooled pressures would bias them.
  std::normal_distribution<double> fine(0.0, 5e-4);
  for (double I : {1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1}) {
    d.rows.push_back(row(I, 1e-3, 0.5, 0.0, 0.0, 0.0, base.mu(I, {}).value + fine(rng)));
    d.rows.back().mu_stderr = 5e-4;
  }
  for (const auto& a : P.anchors)
    for (double p : {1e-4, 1e-3, 1e-2}) {
      auto Pp = P;
      Pp.mu_s0 = mu_s0_at(p);
      const rh::VibrationLaw law(Pp);
      for (int k = 0; k < 2; ++k) d.rows.push_back(row(1e-3, p, a.e_n, 0.0, 0.0, 0.0, law.mu(1e-3, {}).value + noise(rng)));
      const double log_star = std::log10(law.A_tilde_star_squared(p, a.e_n));
      for (double dz : {-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5}) {
        const double A = std::pow(10.0, 0.5 * (log_star + dz));
        d.rows.push_back(row(1e-3, p, a.e_n, A, 100.0, 0.1, law.mu(1e-3, {100.0, 0.1, A, p, a.e_n}).value + noise(rng)));
      }
    }
  cal::CalibrationOptions o;
  o.joint = false;
  const auto c = cal::calibrate(d, o);
  CHECK(c.mu_s0 == Approx(0.12).margin(0.005));  // the law's single mu_s0: stage (a), at low p_tilde
  REQUIRE(c.mu_s0_by_group.size() == 9);
  for (const auto& g : c.mu_s0_by_group) {
    INFO("p_tilde = " << g.p_tilde << ", e_n = " << g.e_n);
    CHECK(g.mu_s0 == Approx(mu_s0_at(g.p_tilde)).margin(0.005));
    CHECK(g.I == Approx(1e-3));
    CHECK(g.stderr_ > 0.0);
  }
  for (const auto& m : c.minima) CHECK(m.own_mu_s0);
  // The sigmoids at p_tilde = 1e-2 start from their own plateau: A*^2 within its interval of the truth.
  const rh::VibrationLaw law(P);
  REQUIRE(c.sigmoids.size() == 9);
  int covered = 0;
  for (const auto& s : c.sigmoids) {
    INFO("p_tilde = " << s.p_tilde << ", e_n = " << s.e_n);
    REQUIRE(s.identifiable);
    const auto& e = s.fit.parameters[0];
    const double truth = std::log10(law.A_tilde_star_squared(s.p_tilde, s.e_n));
    CHECK(e.value == Approx(truth).margin(0.1));
    covered += (*e.ci_lo <= truth && truth <= *e.ci_hi) ? 1 : 0;
  }
  CHECK(covered >= 7);  // 95 % intervals: 9 of 9 expected, up to 2 misses by chance
  // One mu_s0 for all: the sigmoids at p_tilde = 1e-2 are biased (the plateau 0.096 reads as weakening).
  o.mu_s0_by_group = false;
  const auto global = cal::calibrate(d, o);
  int biased = 0;
  for (const auto& s : global.sigmoids)
    if (s.p_tilde > 5e-3 && s.identifiable) {
      const auto& e = s.fit.parameters[0];
      const double truth = std::log10(law.A_tilde_star_squared(s.p_tilde, s.e_n));
      biased += (*e.ci_hi < truth || *e.ci_lo > truth) ? 1 : 0;
    }
  CHECK(biased == 3);
}

TEST_CASE("staged beta through the law's gates recovers the paper-figures law from the reference design", "[fit]") {
  const auto P = rh::VibrationLawParameters::paper_figures();
  cal::CalibrationOptions o;
  o.joint = false;
  // This design's unvibrated runs share one plateau (0.12 at every p_tilde), so stage (a) may pool them:
  // the test is about stages (b) and (c). With the default group offsets (the real DEM's plateau falls at
  // p_tilde = 1e-2), the rate part comes from the 5-run curve alone; its error, common to every scan and not
  // in the linearised intervals, moved the betas by +0.00 - 0.03 here (3 of 9 intervals then missed, by
  // 0.006 - 0.034): checked below on the means.
  o.mu_of_I_group_offsets = false;
  std::vector<double> offsets_sum(3, 0.0);
  std::vector<double> gated_sum(3, 0.0), plain_sum(3, 0.0);
  int covered = 0, checks = 0;
  const std::vector<std::uint64_t> seeds{101, 202, 303};
  for (auto seed : seeds) {
    const auto d = reference_design(P, seed, 11, [](double) { return 0.12; });
    o.gated_sigmoid = true;
    const auto c = cal::calibrate(d, o);
    {
      auto with_offsets = o;
      with_offsets.mu_of_I_group_offsets = true;
      const auto c2 = cal::calibrate(d, with_offsets);
      REQUIRE(c2.by_en.size() == 3);
      for (std::size_t i = 0; i < 3; ++i) offsets_sum[i] += c2.by_en[i].beta;
    }
    o.gated_sigmoid = false;
    const auto plain = cal::fit_staged(d.rows, o);
    REQUIRE(c.by_en.size() == 3);
    for (std::size_t i = 0; i < 3; ++i) {
      const auto& r = c.by_en[i];
      INFO("seed " << seed << ", e_n = " << r.e_n << ": beta " << r.beta << " [" << r.beta_lo.value_or(-1) << ", "
                   << r.beta_hi.value_or(-1) << "], sigmoid alone " << plain.by_en[i].beta);
      INFO("pressures " << r.n_pressures);
      REQUIRE(r.identifiable);
      REQUIRE(r.beta_lo.has_value());
      ++checks;
      covered += (*r.beta_lo <= P.anchors[i].beta && P.anchors[i].beta <= *r.beta_hi) ? 1 : 0;
      gated_sum[i] += r.beta;
      plain_sum[i] += plain.by_en[i].beta;
    }
  }
  // Seeds 101, 202, 303: 7 of the 9 intervals (each about +- 0.03 - 0.13) cover the truth; the two misses are
  // by 0.02 (the lowest of a scan's noisy points, read as its mu_min, leans low).
  CHECK(covered >= checks - 2);
  for (std::size_t i = 0; i < 3; ++i) {
    INFO("e_n = " << P.anchors[i].e_n << ": mean beta " << gated_sum[i] / 3 << " (sigmoid alone " << plain_sum[i] / 3 << ")");
    CHECK(gated_sum[i] / 3 == Approx(P.anchors[i].beta).margin(0.05));
    CHECK(offsets_sum[i] / 3 == Approx(P.anchors[i].beta).margin(0.05));
  }
  // The sigmoid alone (w = S) reads the partly closed frequency gate as a larger A*^2 at the low pressures.
  CHECK(plain_sum[1] / 3 - P.anchors[1].beta > 0.15);
  CHECK(plain_sum[2] / 3 - P.anchors[2].beta > 0.4);
}

TEST_CASE("with n = p and known errors, a line through two points gets the propagated interval", "[fit]") {
  // y = c + b x through (0, 1 +- 0.1) and (2, 2 +- 0.2): b = 0.5 with sigma_b = sqrt(0.1^2 + 0.2^2) / 2.
  const std::vector<double> x{0.0, 2.0}, y{1.0, 2.0}, s{0.1, 0.2};
  cal::LeastSquaresProblem problem;
  problem.parameters = {{"c", 0.0, -10.0, 10.0}, {"b", 0.0, -10.0, 10.0}};
  problem.n_residuals = 2;
  problem.residuals = [&](std::span<const double> q, std::span<double> r) {
    for (std::size_t i = 0; i < 2; ++i) r[i] = (y[i] - (q[0] + q[1] * x[i])) / s[i];
  };
  const auto plain = cal::least_squares(problem);
  CHECK_FALSE(plain.parameters[1].ci_lo.has_value());  // no residual variance to scale by
  cal::LeastSquaresOptions o;
  o.known_errors_when_exact = true;
  const auto known = cal::least_squares(problem, o);
  const double sigma_b = std::sqrt(0.1 * 0.1 + 0.2 * 0.2) / 2.0;
  CHECK(known.parameters[1].value == Approx(0.5).margin(1e-6));
  REQUIRE(known.parameters[1].ci_lo.has_value());
  CHECK(*known.parameters[1].ci_hi - 0.5 == Approx(1.96 * sigma_b).epsilon(1e-3));
  CHECK(0.5 - *known.parameters[1].ci_lo == Approx(1.96 * sigma_b).epsilon(1e-3));
}

TEST_CASE("cross-validation: noise-level error on the law's own data, and the run it cannot predict stands out",
          "[fit][cv]") {
  const auto P = gated_true_law();
  auto d = synthetic(P, 11, true);
  cal::CrossValidationOptions o;
  const auto cv = cal::cross_validate(d, o);
  std::set<std::string> groups;
  for (const auto& r : d.rows) groups.insert(cal::cross_validation_group(r));
  CHECK(cv.folds == groups.size());
  // The mu(I) curve is the only unvibrated group: without it no mu_s0 can be fitted, and the fold says so.
  CHECK(cv.folds_failed == 1);
  REQUIRE(cv.notes.size() == 1);
  CHECK_THAT(cv.notes[0], Catch::Contains("unvibrated e_n 0.5, p_tilde 0.001"));
  CHECK(cv.predictions.size() == d.rows.size() - 8);
  // Every left-out run is predicted to within a few noise levels; not better than the noise itself.
  const double noise = sigma_mu / P.mu_s0;
  INFO("cv RMS " << cv.all.rms << ", max " << cv.all.max << ", noise " << noise);
  CHECK(cv.all.rms < 3.0 * noise);
  CHECK(cv.all.rms > 0.5 * noise);
  CHECK(cv.by_group.size() == P.anchors.size() + 3);  // per e_n, then the three pressures
  // One run moved off the law by 0.03: the largest error, at about its offset.
  std::size_t k = 0;
  while (!(d.rows[k].A_tilde > 0.0 && d.rows[k].p_tilde == 1e-3)) ++k;
  d.rows[k].mu += 0.03;
  const auto bad = cal::cross_validate(d, o);
  const auto worst = std::max_element(bad.predictions.begin(), bad.predictions.end(), [](const auto& a, const auto& b) {
    return std::abs(a.predicted - a.measured) < std::abs(b.predicted - b.measured);
  });
  CHECK(worst->name == d.rows[k].name);
  CHECK(bad.all.max == Approx(0.03 / P.mu_s0).epsilon(0.3));
}

TEST_CASE("cross-validation gives the same folds on any number of threads, and a comparison keeps the simplest form within the tie",
          "[fit][cv][forms]") {
  // Data made by the paper's (multiplied-gates) form: refitting in that form predicts the left-out scans best; the
  // shifted-gates form, with fewer parameters, comes within the tie of it, so the comparison keeps the simpler one.
  const auto P = gated_true_law();
  const auto d = synthetic(P, 11, true);
  cal::CrossValidationOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const auto a = cal::cross_validate(d, one);
  const std::vector<vibrheo::rheology::LawForm> forms{vibrheo::rheology::LawForm::paper(),
                                                      vibrheo::rheology::LawForm::parse("gates=shift")};
  const auto fc = cal::compare_forms(d, forms, two);
  REQUIRE(fc.scores.size() == 2);
  // The paper form's folds on two threads are those on one, prediction for prediction.
  const auto& b = fc.scores[0].cv;
  REQUIRE(a.predictions.size() == b.predictions.size());
  for (std::size_t i = 0; i < a.predictions.size(); ++i) {
    CHECK(a.predictions[i].name == b.predictions[i].name);
    CHECK(a.predictions[i].predicted == b.predictions[i].predicted);
  }
  CHECK(a.notes == b.notes);
  INFO("paper: " << fc.scores[0].n_parameters << " parameters, RMS " << fc.scores[0].cv.all.rms << "; shifted: "
                 << fc.scores[1].n_parameters << " parameters, RMS " << fc.scores[1].cv.all.rms);
  CHECK(fc.scores[0].fitted);
  CHECK(fc.scores[1].fitted);
  CHECK(fc.scores[0].cv.all.rms < fc.scores[1].cv.all.rms);
  // The choice: within the tie of the lowest RMS, and the fewest parameters among the forms that are.
  const double lowest = std::min(fc.scores[0].cv.all.rms, fc.scores[1].cv.all.rms);
  CHECK(fc.scores[fc.best].cv.all.rms <= lowest + fc.tie);
  for (const auto& s : fc.scores)
    if (s.cv.all.rms <= lowest + fc.tie) CHECK(fc.scores[fc.best].n_parameters <= s.n_parameters);
  CHECK(fc.scores[1].n_parameters < fc.scores[0].n_parameters);
  CHECK(fc.best == 1);
}

TEST_CASE("the form chosen: fewest parameters within the tie, never a form that may not be a default", "[fit][forms]") {
  using vibrheo::rheology::LawForm;
  auto score = [](const char* form, std::size_t n, double rms) {
    cal::FormScore s;
    s.form = LawForm::parse(form);
    s.not_a_default = cal::default_refusal(s.form);
    s.n_parameters = n;
    s.fitted = true;
    s.cv.all.n = 10;
    s.cv.all.rms = rms;
    return s;
  };
  // The paper's Gamma onset may be a default; an onset in V2 = Gamma A_tilde may not, and the reason names Gamma.
  CHECK(cal::default_refusal(LawForm::paper()).empty());
  CHECK(cal::default_refusal(LawForm::parse("mu_s0=pressure,f_gate=by-e_n")).empty());
  CHECK_THAT(cal::default_refusal(LawForm::parse("onset=V2")), Catch::Contains("Gamma") && Catch::Contains("field"));
  std::vector<cal::FormScore> scores{score("paper", 13, 0.167), score("mu_s0=pressure", 15, 0.129),
                                     score("mu_s0=pressure,f_gate=by-e_n", 16, 0.120),
                                     score("mu_s0=pressure,f_gate=by-e_n,onset=V2", 16, 0.112)};
  // The lowest RMS belongs to the V2 form: it is compared, not chosen.
  CHECK(cal::choose_form(scores, cal::form_tie_rms) == 2);
  // Within the tie the fewer parameters win; beyond it the lower RMS does.
  scores[2].cv.all.rms = 0.126;
  CHECK(cal::choose_form(scores, cal::form_tie_rms) == 1);
  scores[1].fitted = false;
  CHECK(cal::choose_form(scores, cal::form_tie_rms) == 2);
  // No form that may be a default: an error, not the V2 form.
  std::vector<cal::FormScore> only_v2{scores[3]};
  CHECK_THROWS_WITH(cal::choose_form(only_v2, cal::form_tie_rms), Catch::Contains("may be a default"));
}
