#pragma once
// Internal building blocks of the vibration law: a smooth step and a monotone
// cubic interpolant, each returning its value and first derivative.

#include <vector>

namespace vibrheo::rheology::detail {

struct ValueSlope {
  double value = 0.0;
  double slope = 0.0;
};

/// Quintic smooth step in t: 0 for t <= 0, 1 for t >= 1, s = t^3 (10 - 15 t + 6 t^2)
/// between; s' = 30 t^2 (1 - t)^2 vanishes at both ends, so s is C^2 (C^1 suffices
/// for Newton).  Returns ds/dt.
ValueSlope smooth_step(double t);

/// Smooth step in log10 x between x = x0 (value 0) and x = x1 (value 1), x0 < x1;
/// x <= 0 gives 0.  Returns the derivative with respect to x (not log x).
ValueSlope log_smooth_step(double x, double x0, double x1);

/// Monotone piecewise-cubic Hermite interpolant (Fritsch and Carlson 1980, with the
/// Fritsch-Butland harmonic-mean slopes), C^1.  Outside the nodes it either continues
/// linearly with the end slopes (Outside::linear) or holds the end values, its end slopes
/// then set to zero so that it stays C^1 (Outside::hold).  One node gives a constant.
class MonotoneCubic {
public:
  enum class Outside { linear, hold };
  MonotoneCubic(std::vector<double> x, std::vector<double> y, Outside outside = Outside::linear);
  ValueSlope operator()(double x) const;

private:
  std::vector<double> x_, y_, m_;
  Outside outside_;
};

}  // namespace vibrheo::rheology::detail
