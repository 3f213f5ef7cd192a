#include "fourier.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace vibrheo::scenario::detail {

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
  const double sign = inverse ? 1.0 : -1.0;
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double angle = sign * 2.0 * std::numbers::pi / static_cast<double>(len);
    for (std::size_t start = 0; start < n; start += len)
      for (std::size_t k = 0; k < len / 2; ++k) {
        // The twiddle factor from its angle directly (no recurrence), so rounding does not accumulate.
        const std::complex<double> w = std::polar(1.0, angle * static_cast<double>(k));
        const std::complex<double> even = x[start + k];
        const std::complex<double> odd = w * x[start + k + len / 2];
        x[start + k] = even + odd;
        x[start + k + len / 2] = even - odd;
      }
  }
  if (inverse)
    for (auto& v : x) v /= static_cast<double>(n);
}

double fourier_amplitude(const std::vector<double>& x, double dt, double f) {
  // sum_n x_n exp(-i n phi), phi = 2 pi f dt, with the phasor advanced by a rotation (re-anchored every 64
  // samples to bound the rounding drift).
  const double phi = 2.0 * std::numbers::pi * f * dt;
  const std::complex<double> step = std::polar(1.0, -phi);
  std::complex<double> phasor = 1.0, sum = 0.0;
  for (std::size_t n = 0; n < x.size(); ++n) {
    if (n % 64 == 0) phasor = std::polar(1.0, -phi * static_cast<double>(n));
    sum += x[n] * phasor;
    phasor *= step;
  }
  return std::abs(sum);
}

}  // namespace vibrheo::scenario::detail
