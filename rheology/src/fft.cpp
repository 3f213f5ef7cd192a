#include "vibrheo/rheology/fft.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace vibrheo::rheology {

std::size_t next_power_of_two(std::size_t n) {
  std::size_t m = 1;
  while (m < n) m <<= 1;
  return m;
}

void fft(std::vector<std::complex<double>>& x, bool inverse) {
  const std::size_t n = x.size();
  if (n == 0 || (n & (n - 1)) != 0) throw std::logic_error("fft: the length must be a power of two");
  // Bit-reversal permutation, then log2(n) stages of butterflies (iterative Cooley-Tukey): at stage `len` the
  // transforms of length len/2 of the even and odd samples combine as E_k +- w^k O_k, w = exp(-+2 pi i / len).
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(x[i], x[j]);
  }
  // The twiddles w_N^i = exp(-+2 pi i i / N) once, each from its angle (no recurrence, so rounding does not
  // accumulate); stage `len` takes every (N/len)-th.
  const double sign = inverse ? 1.0 : -1.0;
  std::vector<std::complex<double>> w(n / 2);
  for (std::size_t i = 0; i < n / 2; ++i)
    w[i] = std::polar(1.0, sign * 2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n));
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::size_t half = len / 2, stride = n / len;
    for (std::size_t start = 0; start < n; start += len)
      for (std::size_t k = 0; k < half; ++k) {
        const std::complex<double> even = x[start + k];
        const std::complex<double> odd = w[k * stride] * x[start + k + half];
        x[start + k] = even + odd;
        x[start + k + half] = even - odd;
      }
  }
  if (inverse)
    for (auto& v : x) v /= static_cast<double>(n);
}

}  // namespace vibrheo::rheology
