#pragma once
/// \file order_statistics.hpp
/// The project's sample quantiles: one definition for the bootstrap intervals of the fits, the field scenario's
/// Monte-Carlo ranges and adaptive sampling's typical error bar.

#include <cstddef>
#include <vector>

namespace vibrheo::rheology {

/// The nearest rank of the p-quantile in a sorted sample of n: round(p (n - 1)), halves rounded up (for a
/// caller that needs which element it is, not only its value). std::invalid_argument for n = 0 or p outside
/// [0, 1].
std::size_t quantile_rank(std::size_t n, double p);

/// The p-quantile of the sample v (p in [0, 1]) by nearest rank: the sorted sample's element at
/// quantile_rank(n, p). std::invalid_argument for an empty sample or p outside [0, 1].
double quantile(std::vector<double> v, double p);

/// The sample median: the middle element, or the mean of the two middle ones for an even count.
/// std::invalid_argument for an empty sample.
double median(std::vector<double> v);

}  // namespace vibrheo::rheology
