#include "vibrheo/dem/statistics.hpp"

#include "vibrheo/rheology/fft.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vibrheo::dem::stats {
namespace {

[[noreturn]] void fail(const char* function, const std::string& reason) {
  throw std::invalid_argument(std::string("vibrheo::dem::stats::") + function + ": " + reason);
}

/// The checks every entry point shares: length >= min_samples, all finite.
void validate_series(std::span<const double> x, const char* function) {
  if (x.size() < min_samples) {
    fail(function, "the series has " + std::to_string(x.size()) + " samples; at least " +
                       std::to_string(min_samples) + " are required");
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      std::ostringstream os;
      os << "sample " << i << " is not finite (" << x[i] << ")";
      fail(function, os.str());
    }
  }
}

double mean_of(std::span<const double> x) {
  double s = 0.0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

/// MSER search shared by mser_truncation and detect_steady_state: returns the
/// minimising truncation d* in batches and the upper bound d_max.
struct MserResult {
  std::size_t d_star = 0;
  std::size_t d_max = 0;
};

MserResult mser_search(std::span<const double> x, std::size_t batch, double max_fraction,
                       const char* function) {
  validate_series(x, function);
  if (batch == 0) fail(function, "batch must be >= 1 (got 0)");
  if (!(max_fraction > 0.0 && max_fraction < 1.0)) {
    std::ostringstream os;
    os << "max_fraction must lie in (0, 1) (got " << max_fraction << ")";
    fail(function, os.str());
  }
  const std::size_t k = x.size() / batch;
  if (k < 4) {
    fail(function, "the series has " + std::to_string(x.size()) + " samples, i.e. " +
                       std::to_string(k) + " batches of " + std::to_string(batch) +
                       "; at least 4 batches are required");
  }
  // Batch means z_j.
  std::vector<double> z(k);
  for (std::size_t j = 0; j < k; ++j) {
    double s = 0.0;
    for (std::size_t i = 0; i < batch; ++i) s += x[j * batch + i];
    z[j] = s / static_cast<double>(batch);
  }
  // Search bound, kept so that at least 2 batches remain.
  auto d_max = static_cast<std::size_t>(std::floor(max_fraction * static_cast<double>(k)));
  d_max = std::min(d_max, k - 2);

  // Welford's update run backwards from the end gives, for every d, the mean
  // and the sum of squared deviations of z_d .. z_{k-1} in one O(k) pass
  // (no cancellation, unlike sum z^2 - (sum z)^2 / m).
  std::vector<double> mser(d_max + 1);
  double mean = 0.0;
  double m2 = 0.0;
  for (std::size_t j = k; j-- > 0;) {
    const double m = static_cast<double>(k - j);
    const double delta = z[j] - mean;
    mean += delta / m;
    m2 += delta * (z[j] - mean);
    if (j <= d_max) mser[j] = m2 / (m * m);
  }
  MserResult r;
  r.d_max = d_max;
  r.d_star = static_cast<std::size_t>(std::min_element(mser.begin(), mser.end()) - mser.begin());
  return r;
}

/// All autocovariance sums S(k) = sum_{t=0}^{n-1-k} y_t y_{t+k}, k = 0..n-1,
/// of the (centred) series y, by zero-padded FFT: S = IFFT(|FFT(y)|^2).
std::vector<double> autocovariance_sums_fft(const std::vector<double>& y) {
  const std::size_t n = y.size();
  const std::size_t size = rheology::next_power_of_two(2 * n);
  std::vector<std::complex<double>> a(size);
  for (std::size_t i = 0; i < n; ++i) a[i] = y[i];
  rheology::fft(a);
  for (auto& v : a) v = std::norm(v);
  // |FFT(y)|^2 is real and even, so its forward transform equals N times the inverse.
  rheology::fft(a);
  std::vector<double> s(n);
  for (std::size_t k = 0; k < n; ++k) s[k] = a[k].real() / static_cast<double>(size);
  return s;
}

/// Unbiased integer in [0, range) from a 64-bit generator: modulo with
/// rejection of the lowest 2^64 mod range outputs (as OpenBSD's arc4random_uniform).
std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t range) {
  const std::uint64_t reject_below = (0 - range) % range;  // 2^64 mod range
  for (;;) {
    const std::uint64_t r = rng();
    if (r >= reject_below) return r % range;
  }
}

double tau_int_impl(std::span<const double> x) {
  constexpr double c = 5.0;             // Sokal's window constant
  constexpr std::size_t direct_max = 128;  // lags summed directly before switching to the FFT
  const std::size_t n = x.size();
  const double xbar = mean_of(x);
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = x[i] - xbar;

  auto direct_sum = [&y, n](std::size_t k) {
    double s = 0.0;
    for (std::size_t t = 0; t + k < n; ++t) s += y[t] * y[t + k];
    return s;
  };
  const double c0 = direct_sum(0);
  if (c0 == 0.0) return 1.0;  // constant series: no correlation information

  double tau = 1.0;
  std::vector<double> sums;  // filled by the FFT once the window passes direct_max
  for (std::size_t m = 1; m < n; ++m) {
    double ck = 0.0;
    if (m <= direct_max) {
      ck = direct_sum(m);
    } else {
      if (sums.empty()) sums = autocovariance_sums_fft(y);
      ck = sums[m];
    }
    tau += 2.0 * ck / c0;
    if (static_cast<double>(m) >= c * tau) break;
  }
  // The loop always ends by m = n-1, where the centred sums add up to zero.
  return std::max(tau, 0.0);
}

}  // namespace

std::size_t mser_truncation(std::span<const double> x, std::size_t batch, double max_fraction) {
  return mser_search(x, batch, max_fraction, "mser_truncation").d_star * batch;
}

SteadyState detect_steady_state(std::span<const double> x, std::size_t batch, double max_fraction) {
  const MserResult r = mser_search(x, batch, max_fraction, "detect_steady_state");
  return SteadyState{r.d_star * batch, r.d_star < r.d_max};
}

double integrated_autocorrelation_time(std::span<const double> x) {
  validate_series(x, "integrated_autocorrelation_time");
  return tau_int_impl(x);
}

MeanEstimate block_bootstrap_mean(std::span<const double> x, std::uint64_t seed,
                                  std::size_t n_resamples, std::size_t block_length) {
  const char* function = "block_bootstrap_mean";
  validate_series(x, function);
  const std::size_t n = x.size();
  if (n_resamples < 2) {
    fail(function, "n_resamples must be >= 2 (got " + std::to_string(n_resamples) + ")");
  }
  if (block_length > n) {
    fail(function, "block_length must lie in [1, n = " + std::to_string(n) + "] or be 0 (automatic); got " +
                       std::to_string(block_length));
  }

  MeanEstimate e;
  e.n = n;
  e.n_resamples = n_resamples;
  e.mean = mean_of(x);
  e.tau_int = tau_int_impl(x);

  std::size_t L = block_length;
  if (L == 0) {
    const double from_tau = std::ceil(4.0 * e.tau_int);  // 2 tau left the error ~13 % low (coverage 0.90)
    const double from_n = std::round(std::cbrt(static_cast<double>(n)));
    L = static_cast<std::size_t>(std::max({1.0, from_tau, from_n}));
    L = std::min(L, n / 4);  // n >= 8, so n/4 >= 2
  }
  e.block_length = L;

  // Prefix sums of the centred series: any block sum is P[s+len] - P[s] in O(1).
  std::vector<double> P(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) P[i + 1] = P[i] + (x[i] - e.mean);

  const std::size_t n_starts = n - L + 1;
  const std::size_t n_blocks = (n + L - 1) / L;
  const std::size_t last_len = n - (n_blocks - 1) * L;  // in [1, L]: the truncated last block
  std::mt19937_64 rng(seed);

  // Welford over resampled (centred) means.
  double mean = 0.0;
  double m2 = 0.0;
  for (std::size_t b = 0; b < n_resamples; ++b) {
    double s = 0.0;
    for (std::size_t j = 0; j + 1 < n_blocks; ++j) {
      const std::size_t start = uniform_below(rng, n_starts);
      s += P[start + L] - P[start];
    }
    const std::size_t start = uniform_below(rng, n_starts);
    s += P[start + last_len] - P[start];
    const double resampled = s / static_cast<double>(n);
    const double delta = resampled - mean;
    mean += delta / static_cast<double>(b + 1);
    m2 += delta * (resampled - mean);
  }
  e.standard_error = std::sqrt(m2 / static_cast<double>(n_resamples - 1));
  return e;
}

}  // namespace vibrheo::dem::stats
