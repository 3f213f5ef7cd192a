#pragma once
/// \file fft.hpp
/// The project's one discrete Fourier transform: an in-place iterative radix-2 FFT, used by the DEM's
/// statistics (autocovariance sums for the error bars) and the scenario library's record analysis and
/// synthetic records. Here because every module may use rheology/.

#include <complex>
#include <cstddef>
#include <vector>

namespace vibrheo::rheology {

/// The smallest power of two >= n (1 for n = 0).
std::size_t next_power_of_two(std::size_t n);

/// In-place discrete Fourier transform X_k = sum_n x_n exp(-+2 pi i k n / N) (minus sign forward), N = x.size()
/// a power of two (std::logic_error otherwise); the inverse divides by N, so fft(fft(x), true) = x.
void fft(std::vector<std::complex<double>>& x, bool inverse = false);

}  // namespace vibrheo::rheology
