#pragma once
// Private to vibrheo::scenario: the direct evaluation of a sampled signal's Fourier sum,
// and a zero-phase filter (on rheology::fft), for the record analysis (windowed spectra, octave bands) and the
// synthetic records (spectral shaping).

#include <complex>
#include <cstddef>
#include <vector>

#include "vibrheo/rheology/fft.hpp"

namespace vibrheo::scenario::detail {

using rheology::fft;
using rheology::next_power_of_two;

/// |sum_n x_n exp(-2 pi i f n dt)|: the amplitude of the Fourier sum of the samples x at any frequency f [Hz].
double fourier_amplitude(const std::vector<double>& x, double dt, double f);

/// Real samples x filtered by a zero-phase gain G(f) >= 0: zero-padded to a power of two >= 2 x.size() (so that
/// the filter's response does not wrap around), each frequency bin multiplied by G(|f|), transformed back.
template <class Gain>
std::vector<double> filter_zero_phase(const std::vector<double>& x, double dt, Gain gain) {
  const std::size_t m = next_power_of_two(2 * x.size());
  std::vector<std::complex<double>> X(m, 0.0);
  for (std::size_t n = 0; n < x.size(); ++n) X[n] = x[n];
  fft(X);
  const double df = 1.0 / (static_cast<double>(m) * dt);
  // Bin k holds frequency k df for k <= m/2 and (k - m) df above: G depends on |f| only, so the filtered
  // spectrum stays Hermitian and the result real.
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t j = k <= m / 2 ? k : m - k;
    X[k] *= gain(static_cast<double>(j) * df);
  }
  fft(X, true);
  std::vector<double> y(x.size());
  for (std::size_t n = 0; n < x.size(); ++n) y[n] = X[n].real();
  return y;
}

}  // namespace vibrheo::scenario::detail
