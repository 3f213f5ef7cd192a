#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "vibrheo/dem/statistics.hpp"

namespace st = vibrheo::dem::stats;

namespace {

/// Standard normal deviates by Box-Muller on std::mt19937_64 (whose output the
/// standard fixes), so the test series are the same with every standard library.
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : rng_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * std::numbers::pi * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

 private:
  double uniform() {  // in (0, 1)
    return (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53;
  }
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

std::vector<double> white_noise(std::size_t n, std::uint64_t seed) {
  Normal g(seed);
  std::vector<double> x(n);
  for (auto& v : x) v = g();
  return x;
}

/// AR(1) x_t = phi x_{t-1} + e_t, e_t ~ N(0,1), started from its stationary
/// distribution N(0, 1/(1-phi^2)) so that there is no transient.
std::vector<double> ar1(std::size_t n, double phi, std::uint64_t seed) {
  Normal g(seed);
  std::vector<double> x(n);
  x[0] = g() / std::sqrt(1.0 - phi * phi);
  for (std::size_t t = 1; t < n; ++t) x[t] = phi * x[t - 1] + g();
  return x;
}

double sample_sd(const std::vector<double>& x) {
  double m = 0.0;
  for (double v : x) m += v;
  m /= static_cast<double>(x.size());
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

/// Reference Sokal estimator written out the slow, obvious way (direct sums
/// for every lag), to check the library's FFT path against.
double reference_tau(const std::vector<double>& x) {
  const std::size_t n = x.size();
  double m = 0.0;
  for (double v : x) m += v;
  m /= static_cast<double>(n);
  auto C = [&](std::size_t k) {
    double s = 0.0;
    for (std::size_t t = 0; t + k < n; ++t) s += (x[t] - m) * (x[t + k] - m);
    return s;
  };
  const double c0 = C(0);
  double tau = 1.0;
  for (std::size_t M = 1; M < n; ++M) {
    tau += 2.0 * C(M) / c0;
    if (static_cast<double>(M) >= 5.0 * tau) break;
  }
  return tau;
}

}  // namespace

TEST_CASE("white noise: tau_int ~ 1 and stderr ~ 1/sqrt(n)", "[statistics]") {
  const std::size_t n = 20000;
  const auto x = white_noise(n, 12345);
  const double tau = st::integrated_autocorrelation_time(x);
  CHECK(tau >= 0.8);
  CHECK(tau <= 1.25);

  const auto e = st::block_bootstrap_mean(x, 7, 2000);
  const double expected = 1.0 / std::sqrt(static_cast<double>(n));
  CHECK(e.standard_error == Approx(expected).epsilon(0.10));
  CHECK(e.n == n);
  CHECK(e.n_resamples == 2000);
  CHECK(e.tau_int == tau);
  // Automatic rule: max(1, ceil(2 tau), round(n^(1/3))) = round(27.14) = 27.
  CHECK(e.block_length == 27);
  // The mean of N(0,1) noise lies within a few standard errors of 0.
  CHECK(std::abs(e.mean) < 4.0 * expected);

  // Blocks of one sample are the iid bootstrap: sd(x)/sqrt(n) within a few %.
  const auto iid = st::block_bootstrap_mean(x, 7, 1000, 1);
  CHECK(iid.block_length == 1);
  CHECK(iid.standard_error == Approx(sample_sd(x) / std::sqrt(static_cast<double>(n))).epsilon(0.06));
}

TEST_CASE("AR(1), phi = 0.9: tau_int = 19 and the block bootstrap sees it", "[statistics]") {
  const double phi = 0.9;
  const std::size_t n = 200000;
  const auto x = ar1(n, phi, 2024);
  const double tau_theory = (1 + phi) / (1 - phi);  // 19
  const double var = 1.0 / (1 - phi * phi);

  const double tau = st::integrated_autocorrelation_time(x);
  CHECK(tau == Approx(tau_theory).epsilon(0.15));

  const auto e = st::block_bootstrap_mean(x, 99);
  const double se_theory = std::sqrt(tau_theory * var / static_cast<double>(n));
  CHECK(e.standard_error == Approx(se_theory).epsilon(0.20));
  // L = max(ceil(4 tau), round(200000^(1/3)) = 58) = ceil(4 * 18.79) = 76.
  CHECK(e.block_length == static_cast<std::size_t>(std::ceil(4.0 * tau)));

  // The naive iid standard error misses the correlation by ~sqrt(tau) ~ 4.4.
  const double naive = sample_sd(x) / std::sqrt(static_cast<double>(n));
  CHECK(naive < 0.4 * e.standard_error);
  CHECK(e.standard_error / naive == Approx(std::sqrt(tau_theory)).epsilon(0.20));
}

TEST_CASE("mean +- 1.96 stderr covers the true mean ~95% of the time (AR(1), phi = 0.8)", "[statistics]") {
  const std::size_t n_series = 200;
  const std::size_t n = 4000;
  std::size_t covered = 0;
  for (std::size_t s = 0; s < n_series; ++s) {
    const auto x = ar1(n, 0.8, 1000 + s);
    const auto e = st::block_bootstrap_mean(x, 5000 + s, 500);
    if (std::abs(e.mean - 0.0) <= 1.96 * e.standard_error) ++covered;
  }
  // Expected coverage with the automatic block length (L = ceil(4 tau) ~ 36 for tau = 9) is
  // ~0.92, not 0.95: the moving-block variance is biased low by sum_k |k| rho_k / (L tau)
  // (Kuensch 1989); with L = 2 tau it was ~0.90 (measured over 2000 series), hence 4 tau.
  const double coverage = static_cast<double>(covered) / static_cast<double>(n_series);
  INFO("coverage = " << coverage);
  CHECK(coverage >= 0.88);
  CHECK(coverage <= 0.99);
}

TEST_CASE("MSER on a hand-checkable series", "[statistics]") {
  // batch = 1: one outlier, then 0,1,0,1,... (19 samples).  By hand,
  // MSER(0) = 90.95/400 = 0.227, MSER(1) = (9 - 81/19)/361 = 0.0131,
  // MSER(2) = 4.5/324 = 0.0139, MSER(3) = (8 - 64/17)/289 = 0.0147, and the
  // tail's MSER keeps growing (~1/(4 (20-d))): the minimum is d = 1.
  std::vector<double> x = {10.0};
  for (int i = 0; i < 19; ++i) x.push_back(i % 2 == 0 ? 0.0 : 1.0);
  CHECK(st::mser_truncation(x, 1) == 1);
  const auto s = st::detect_steady_state(x, 1);
  CHECK(s.start == 1);
  CHECK(s.reached);

  // Constant series: every MSER(d) is 0; the first minimum (d = 0) is taken.
  const std::vector<double> flat(50, 3.0);
  CHECK(st::mser_truncation(flat) == 0);
  CHECK(st::detect_steady_state(flat).reached);
}

TEST_CASE("MSER finds the end of an exponential transient", "[statistics]") {
  // x_t = 5 exp(-t/300) + N(0,1), n = 10000.  MSER-m trades bias against noise:
  // dropping batch d lowers MSER while its squared bias b_d^2 exceeds the
  // batch-mean variance 1/m, so the expected truncation is where
  // 5 exp(-t/300) = 1/sqrt(m): t* = 300 ln(5 sqrt(5)) = 724 samples for MSER-5.
  // (Over 400 seeds the detected start ranged 515..930, median 705.)
  const std::size_t n = 10000;
  auto x = white_noise(n, 77);
  for (std::size_t t = 0; t < n; ++t) x[t] += 5.0 * std::exp(-static_cast<double>(t) / 300.0);
  const auto s = st::detect_steady_state(x);
  INFO("start = " << s.start << ", expected ~ " << 300.0 * std::log(5.0 * std::sqrt(5.0)));
  CHECK(s.reached);
  CHECK(s.start >= 480);
  CHECK(s.start <= 1000);
  CHECK(s.start % 5 == 0);  // in original samples, a whole number of batches
  CHECK(st::mser_truncation(x) == s.start);
}

TEST_CASE("MSER keeps (almost) all of a stationary series", "[statistics]") {
  const std::size_t n = 10000;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto x = ar1(n, 0.5, seed);
    const auto s = st::detect_steady_state(x);
    INFO("seed " << seed << ": start = " << s.start);
    CHECK(s.reached);
    CHECK(s.start < n / 10);
  }
}

TEST_CASE("MSER reports no steady state for a pure ramp", "[statistics]") {
  const std::size_t n = 1000;
  std::vector<double> x(n);
  for (std::size_t t = 0; t < n; ++t) x[t] = static_cast<double>(t) / static_cast<double>(n);
  const auto s = st::detect_steady_state(x);
  CHECK_FALSE(s.reached);
  CHECK(s.start == 500);  // the bound: floor(0.5 * 200) batches of 5
  const auto s2 = st::detect_steady_state(x, 10, 0.3);
  CHECK_FALSE(s2.reached);
  CHECK(s2.start == 300);
}

TEST_CASE("tau_int: the FFT path agrees with direct sums", "[statistics]") {
  // phi = 0.99 (tau ~ 199) needs a window of ~1000 lags, past the 128 summed directly.
  const auto x = ar1(20000, 0.99, 31);
  const double tau = st::integrated_autocorrelation_time(x);
  CHECK(tau > 100.0);
  CHECK(tau == Approx(reference_tau(x)).epsilon(1e-9));
  // A short window (direct path only) agrees too.
  const auto y = ar1(5000, 0.5, 32);
  CHECK(st::integrated_autocorrelation_time(y) == Approx(reference_tau(y)).epsilon(1e-12));
}

TEST_CASE("the bootstrap is deterministic for a given seed", "[statistics]") {
  const auto x = ar1(5000, 0.7, 8);
  const auto a = st::block_bootstrap_mean(x, 42);
  const auto b = st::block_bootstrap_mean(x, 42);
  const auto c = st::block_bootstrap_mean(x, 43);
  CHECK(a.standard_error == b.standard_error);  // bit for bit
  CHECK(a.mean == b.mean);
  CHECK(a.tau_int == b.tau_int);
  CHECK(a.block_length == b.block_length);
  CHECK(a.standard_error != c.standard_error);
  CHECK(a.mean == c.mean);  // the mean does not depend on the seed
}

TEST_CASE("bad input throws std::invalid_argument", "[statistics]") {
  const std::vector<double> empty;
  const std::vector<double> short_series(7, 1.0);
  std::vector<double> with_nan = white_noise(100, 3);
  with_nan[50] = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> with_inf = white_noise(100, 3);
  with_inf[10] = -std::numeric_limits<double>::infinity();
  const auto ok = white_noise(100, 3);

  const std::vector<const std::vector<double>*> bad_inputs = {&empty, &short_series, &with_nan, &with_inf};
  for (const auto* bad : bad_inputs) {
    CHECK_THROWS_AS(st::mser_truncation(*bad), std::invalid_argument);
    CHECK_THROWS_AS(st::detect_steady_state(*bad), std::invalid_argument);
    CHECK_THROWS_AS(st::integrated_autocorrelation_time(*bad), std::invalid_argument);
    CHECK_THROWS_AS(st::block_bootstrap_mean(*bad, 1), std::invalid_argument);
  }
  CHECK_THROWS_WITH(st::integrated_autocorrelation_time(short_series),
                    Catch::Contains("7 samples") && Catch::Contains("at least 8"));
  CHECK_THROWS_WITH(st::block_bootstrap_mean(with_nan, 1), Catch::Contains("sample 50 is not finite"));

  CHECK_THROWS_AS(st::mser_truncation(ok, 0), std::invalid_argument);         // batch 0
  CHECK_THROWS_AS(st::mser_truncation(ok, 30), std::invalid_argument);        // 3 batches < 4
  CHECK_THROWS_AS(st::mser_truncation(ok, 5, 0.0), std::invalid_argument);    // max_fraction
  CHECK_THROWS_AS(st::mser_truncation(ok, 5, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(st::block_bootstrap_mean(ok, 1, 1), std::invalid_argument);       // n_resamples
  CHECK_THROWS_AS(st::block_bootstrap_mean(ok, 1, 100, 101), std::invalid_argument);  // L > n
  const std::vector<double> eight = {1, 2, 3, 4, 5, 6, 7, 8};  // the shortest accepted
  CHECK_NOTHROW(st::block_bootstrap_mean(eight, 1));
  CHECK_NOTHROW(st::integrated_autocorrelation_time(eight));
}
