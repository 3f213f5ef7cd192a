#include "fourier.hpp"

#include <cmath>
#include <numbers>

namespace vibrheo::scenario::detail {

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
