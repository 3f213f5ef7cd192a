#include "vibrheo/rheology/order_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

namespace vibrheo::rheology {

std::size_t quantile_rank(std::size_t n, double p) {
  if (n == 0) throw std::invalid_argument("quantile: an empty sample");
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("quantile: p outside [0, 1]");
  return static_cast<std::size_t>(std::floor(p * static_cast<double>(n - 1) + 0.5));
}

double quantile(std::vector<double> v, double p) {
  const std::size_t k = quantile_rank(v.size(), p);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double median(std::vector<double> v) {
  if (v.empty()) throw std::invalid_argument("median: an empty sample");
  const std::size_t n = v.size();
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n / 2), v.end());
  const double upper = v[n / 2];
  if (n % 2) return upper;
  // The lower middle element is the largest of those before the upper one.
  return 0.5 * (*std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n / 2)) + upper);
}

}  // namespace vibrheo::rheology
