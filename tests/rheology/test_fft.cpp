// The project's FFT (fft.hpp) against the direct sum X_k = sum_n x_n exp(-2 pi i k n / N), its inverse, and
// Parseval's identity; a length that is not a power of two is refused.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "vibrheo/rheology/fft.hpp"

using namespace vibrheo::rheology;

TEST_CASE("fft equals the direct Fourier sum, inverts itself and keeps Parseval's identity", "[fft]") {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (std::size_t n : {1u, 2u, 8u, 64u, 1024u}) {
    std::vector<std::complex<double>> x(n);
    for (auto& v : x) v = {noise(rng), noise(rng)};
    auto X = x;
    fft(X);
    double scale = 0.0, worst = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      std::complex<double> direct = 0.0;
      for (std::size_t j = 0; j < n; ++j)
        direct += x[j] * std::polar(1.0, -2.0 * std::numbers::pi * static_cast<double>((k * j) % n) / static_cast<double>(n));
      worst = std::max(worst, std::abs(X[k] - direct));
      scale = std::max(scale, std::abs(direct));
    }
    INFO("N = " << n);
    CHECK(worst <= 1e-12 * std::max(1.0, scale));
    // Parseval: sum |X_k|^2 = N sum |x_n|^2.
    double ex = 0.0, eX = 0.0;
    for (std::size_t k = 0; k < n; ++k) ex += std::norm(x[k]), eX += std::norm(X[k]);
    CHECK(eX == Approx(static_cast<double>(n) * ex).epsilon(1e-12));
    fft(X, true);
    for (std::size_t k = 0; k < n; ++k) CHECK(std::abs(X[k] - x[k]) <= 1e-13);
  }
  std::vector<std::complex<double>> bad(12);
  CHECK_THROWS_AS(fft(bad), std::logic_error);
  CHECK(next_power_of_two(0) == 1);
  CHECK(next_power_of_two(5) == 8);
  CHECK(next_power_of_two(1024) == 1024);
}
