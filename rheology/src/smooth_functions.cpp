#include "smooth_functions.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vibrheo::rheology::detail {

ValueSlope smooth_step(double t) {
  if (t <= 0.0) return {0.0, 0.0};
  if (t >= 1.0) return {1.0, 0.0};
  const double t2 = t * t;
  const double u = 1.0 - t;
  return {t2 * t * (10.0 - 15.0 * t + 6.0 * t2), 30.0 * t2 * u * u};
}

ValueSlope log_smooth_step(double x, double x0, double x1) {
  if (x <= 0.0) return {0.0, 0.0};
  const double span = std::log10(x1) - std::log10(x0);
  const ValueSlope s = smooth_step((std::log10(x) - std::log10(x0)) / span);
  // d/dx of t(x) = log10(x / x0) / span is 1 / (x ln 10 span).
  return {s.value, s.slope / (x * std::log(10.0) * span)};
}

MonotoneCubic::MonotoneCubic(std::vector<double> x, std::vector<double> y, Outside outside)
    : x_(std::move(x)), y_(std::move(y)), m_(x_.size(), 0.0), outside_(outside) {
  if (x_.empty() || x_.size() != y_.size()) throw std::invalid_argument("MonotoneCubic: bad nodes");
  const std::size_t n = x_.size();
  if (n == 1) return;
  std::vector<double> secant(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) secant[i] = (y_[i + 1] - y_[i]) / (x_[i + 1] - x_[i]);
  // Interior slopes: weighted harmonic mean of neighbouring secants, zero at a local extremum.
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double s0 = secant[i - 1], s1 = secant[i];
    if (s0 * s1 <= 0.0) continue;
    const double h0 = x_[i] - x_[i - 1], h1 = x_[i + 1] - x_[i];
    const double w0 = 2.0 * h1 + h0, w1 = h1 + 2.0 * h0;
    m_[i] = (w0 + w1) / (w0 / s0 + w1 / s1);
  }
  // End slopes: the one-sided three-point formula, limited to keep monotonicity.
  auto end_slope = [](double h0, double h1, double s0, double s1) {
    double m = ((2.0 * h0 + h1) * s0 - h0 * s1) / (h0 + h1);
    if (m * s0 <= 0.0) return 0.0;
    if (s0 * s1 <= 0.0 && std::abs(m) > 3.0 * std::abs(s0)) m = 3.0 * s0;
    return m;
  };
  if (n == 2) {
    m_[0] = m_[1] = secant[0];
  } else {
    m_[0] = end_slope(x_[1] - x_[0], x_[2] - x_[1], secant[0], secant[1]);
    m_[n - 1] = end_slope(x_[n - 1] - x_[n - 2], x_[n - 2] - x_[n - 3], secant[n - 2], secant[n - 3]);
  }
  // Held outside: flat ends, so the constant continuation joins with a continuous slope (zero end
  // slopes keep the Fritsch-Carlson monotonicity conditions).
  if (outside_ == Outside::hold) m_.front() = m_.back() = 0.0;
}

ValueSlope MonotoneCubic::operator()(double x) const {
  const std::size_t n = x_.size();
  if (n == 1) return {y_[0], 0.0};
  // With Outside::hold the end slopes are zero, so these are the held end values.
  if (x <= x_.front()) return {y_.front() + m_.front() * (x - x_.front()), m_.front()};
  if (x >= x_.back()) return {y_.back() + m_.back() * (x - x_.back()), m_.back()};
  const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(x_.begin(), x_.end(), x) - x_.begin()) - 1;
  const double h = x_[i + 1] - x_[i];
  const double t = (x - x_[i]) / h;
  const double t2 = t * t, t3 = t2 * t;
  // Cubic Hermite basis and its derivative in t.
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  const double d00 = 6 * t2 - 6 * t, d10 = 3 * t2 - 4 * t + 1, d01 = -6 * t2 + 6 * t, d11 = 3 * t2 - 2 * t;
  const double value = h00 * y_[i] + h10 * h * m_[i] + h01 * y_[i + 1] + h11 * h * m_[i + 1];
  const double slope = (d00 * y_[i] + d01 * y_[i + 1]) / h + d10 * m_[i] + d11 * m_[i + 1];
  return {value, slope};
}

}  // namespace vibrheo::rheology::detail
