#pragma once
// Private to vibrheo::scenario: a small radix-2 FFT and the direct evaluation of a sampled signal's Fourier sum,
// for the record analysis (windowed spectra, octave bands) and the synthetic records (spectral shaping).

#include <complex>
#include <cstddef>
#include <vector>

namespace vibrheo::scenario::detail {

/// The smallest power of two >= n (n >= 1).
std::size_t next_power_of_two(std::size_t n);

/// In-place discrete Fourier transform X_k = sum_n x_n exp(-+2 pi i k n / N) (minus sign forward), N a power of
/// two; the inverse divides by N, so fft(fft(x), inverse) = x.
void fft(std::vector<std::complex<double>>& x, bool inverse = false);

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
