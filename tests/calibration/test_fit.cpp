// The fits (calibration/fit.hpp, least_squares.hpp) on synthetic data drawn from the law with noise.

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <random>
#include <unistd.h>

#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/fit.hpp"
#include "vibrheo/rheology/law_file.hpp"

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
  auto P = true_law();
  P.Gamma_on = 0.3;
  P.Gamma_full = 10.0;
  P.f_tilde_full = 0.2;
  P.f_tilde_off = 1.5;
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

TEST_CASE("a calibrated law file and a written HDF5 dataset round-trip", "[fit]") {
  namespace fs = std::filesystem;
  const auto dir = fs::temp_directory_path() / ("vibrheo_fit_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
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
  fs::remove_all(dir);
}
