#pragma once
/// \file statistics.hpp
/// Steady-state statistics of simulation time series (e.g. the top-wall shear
/// force F_tau(t) of the shear cell, sampled at regular intervals): where the
/// initial transient ends, the integrated autocorrelation time, and the
/// steady-state mean with a standard error that respects autocorrelation.
///
/// Every function takes the series as a span of samples in time order and
/// throws std::invalid_argument (naming the function and the reason) when it
/// has fewer than 8 samples or holds a NaN or an infinity.  Nothing here keeps
/// state between calls; the bootstrap is deterministic for a given seed.

#include <cstddef>
#include <cstdint>
#include <span>

namespace vibrheo::dem::stats {

/// Smallest series length the functions accept.
inline constexpr std::size_t min_samples = 8;

/// MSER-m truncation point (White 1997; White, Cobb & Spratt 2000; Franklin &
/// White 2008), in ORIGINAL samples.
///
/// Rule: the series is cut into k = floor(n / batch) consecutive batches (a
/// trailing incomplete batch is dropped) and z_j is the mean of batch j.  For a
/// truncation of d batches,
///     MSER(d) = 1/(k-d)^2 * sum_{j=d}^{k-1} (z_j - zbar_d)^2,
///     zbar_d  = mean of z_d .. z_{k-1},
/// i.e. the squared standard error of the truncated mean (with batch means
/// treated as independent).  The returned truncation is d* * batch, where d*
/// minimises MSER(d) over d in [0, floor(max_fraction * k)] (the first minimum
/// on ties).  batch = 5 is MSER-5.  The upper bound keeps the heuristic from
/// its known failure of "truncating" onto a few end points.
///
/// Requires batch >= 1, 0 < max_fraction < 1 and at least 4 batches
/// (std::invalid_argument otherwise).
///
/// White, K. P. (1997) Simulation 69(6), 323-334.
/// White, K. P., Cobb, M. J., Spratt, S. C. (2000) Proc. Winter Simulation Conf., 625-630.
/// Franklin, W. W., White, K. P. (2008) Proc. Winter Simulation Conf., 541-546.
std::size_t mser_truncation(std::span<const double> x, std::size_t batch = 5,
                            double max_fraction = 0.5);

/// Where the steady state starts, and whether one was found.
struct SteadyState {
  std::size_t start = 0;  ///< first steady sample (mser_truncation's result)
  /// False when the MSER minimum lies on the upper search bound
  /// floor(max_fraction * k) batches: the series still drifts there, so no
  /// steady state was found inside the allowed window.
  bool reached = false;
};

/// MSER-m truncation (see mser_truncation) with the bound check.
SteadyState detect_steady_state(std::span<const double> x, std::size_t batch = 5,
                                double max_fraction = 0.5);

/// Integrated autocorrelation time, in samples, with Sokal's automatic
/// windowing (Madras & Sokal 1988; Sokal 1997):
///     rho_k  = C(k)/C(0),  C(k) = 1/n sum_{t=0}^{n-1-k} (x_t - xbar)(x_{t+k} - xbar),
///     tau(M) = 1 + 2 sum_{k=1}^{M} rho_k,
/// and the window M is the smallest M >= 1 with M >= c * tau(M), c = 5.
/// Convention: white noise gives tau = 1, and var(xbar) ~ tau * var(x) / n.
/// C(k) is summed directly (O(n M)); if the window passes 128 lags, all C(k)
/// are computed at once by a zero-padded radix-2 FFT (O(n log n)).
/// A constant series returns 1; the result is clamped at 0 from below (a
/// strongly anti-correlated series can give a negative windowed sum).
///
/// Madras, N., Sokal, A. D. (1988) J. Stat. Phys. 50, 109-186.
/// Sokal, A. D. (1997) in Functional Integration, NATO ASI Ser. B 361, 131-192.
double integrated_autocorrelation_time(std::span<const double> x);

/// Steady-state mean with its moving-block-bootstrap standard error.
struct MeanEstimate {
  double mean = 0.0;            ///< sample mean of the series
  double standard_error = 0.0;  ///< bootstrap standard deviation of the mean
  double tau_int = 0.0;         ///< integrated_autocorrelation_time(x)
  std::size_t block_length = 0; ///< block length L actually used
  std::size_t n = 0;            ///< number of samples
  std::size_t n_resamples = 0;  ///< number of bootstrap resamples
};

/// Moving-block bootstrap of the mean (Kuensch 1989; Liu & Singh 1992).
///
/// Each resample joins ceil(n/L) blocks x[s, s+L), their starts s drawn
/// uniformly with replacement from the n-L+1 overlapping blocks, and truncates
/// the result to n samples; standard_error is the standard deviation (n-1
/// denominator) of the n_resamples resampled means.
///
/// block_length = 0 picks L automatically:
///     L = min(max(1, ceil(4 tau_int), round(n^(1/3))), floor(n/4)),
/// blocks long compared with the correlation time, and never shorter than the
/// n^(1/3) growth that is optimal for variance estimation (Hall, Horowitz &
/// Jing 1995).  A given block_length must lie in [1, n]; n_resamples >= 2.
///
/// Block starts come from std::mt19937_64 seeded with `seed`, mapped to a range
/// by modulo with rejection (unbiased; independent of the standard library's
/// distributions), so the result is the same bit for bit on every platform.
///
/// Kuensch, H. R. (1989) Ann. Statist. 17(3), 1217-1241.
/// Liu, R. Y., Singh, K. (1992) in Exploring the Limits of Bootstrap, 225-248.
/// Hall, P., Horowitz, J. L., Jing, B.-Y. (1995) Biometrika 82(3), 561-574.
MeanEstimate block_bootstrap_mean(std::span<const double> x, std::uint64_t seed,
                                  std::size_t n_resamples = 1000,
                                  std::size_t block_length = 0);

}  // namespace vibrheo::dem::stats
