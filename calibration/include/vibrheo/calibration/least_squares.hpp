#pragma once
/// \file least_squares.hpp
/// A small bounded, weighted least-squares layer on NLopt (docs/calibration.md, "Fits").
///
/// Minimises RSS(x) = sum_i r_i(x)^2 over box bounds, where the caller's r_i are already weighted
/// ((y_i - model_i)/sigma_i).  Local method LN_BOBYQA, LN_SBPLX when BOBYQA fails; optionally a global
/// check with GN_DIRECT_L.  At the minimum: a central finite-difference Jacobian J and its SVD (Eigen), the residual variance
/// s^2 = RSS/(n - p), the covariance s^2 (J^T J)^-1 and linearised 95 % intervals with Student-t quantiles.
/// A parameter in a weak direction of J (singular value relative to the largest below a threshold, with
/// J's columns scaled to unit length), with no effect at all, or whose interval is wider than its bounds
/// is flagged not identifiable: it has no interval.

#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace vibrheo::calibration {

/// One fitted parameter: its name, start value and bounds.  A `held` parameter is not fitted: it stays at its
/// start value, and its estimate is reported as held (not identifiable, no interval, zero covariance).
struct FitParameter {
  std::string name;
  double start = 0.0;
  double lo = 0.0;
  double hi = 1.0;
  bool held = false;
};

/// The problem: parameters and a function filling the n weighted residuals for a parameter vector.
struct LeastSquaresProblem {
  std::vector<FitParameter> parameters;
  std::size_t n_residuals = 0;
  std::function<void(std::span<const double> x, std::span<double> r)> residuals;
};

struct LeastSquaresOptions {
  int max_evaluations = 20000;
  double xtol_rel = 1e-10;
  double rank_tolerance = 1e-8;  ///< relative singular value below which a direction is "weak"
  bool global_check = false;     ///< also run GN_DIRECT_L over the bounds
  int global_max_evaluations = 3000;
  /// With no residual degree of freedom (n = p), take the residuals' weights as known standard errors:
  /// covariance (J^T J)^-1 (s^2 = 1) and normal 1.96-sigma intervals, instead of no interval. For a fit whose
  /// data carry their own errors (stage (c): the sigmoids' A*^2 intervals).
  bool known_errors_when_exact = false;
  /// First steps of at most half the distance from the start to its nearer bound (BOBYQA otherwise moves a start
  /// that lies closer to a bound than a tenth of the range): for a good start in a wide range.
  bool steps_within_bounds = false;
};

/// A parameter's estimate.  `identifiable` false: the value is meaningless and ci95 is empty.
struct ParameterEstimate {
  std::string name;
  double value = 0.0;
  double standard_error = 0.0;
  std::optional<double> ci_lo, ci_hi;  ///< linearised 95 % interval, when identifiable and n > p (or known errors)
  bool identifiable = true;
  bool at_bound = false;               ///< within 1e-6 of the bound range of a bound
  bool held = false;                   ///< held at its start value, not fitted (identifiable is then false)
};

struct LeastSquaresResult {
  std::vector<ParameterEstimate> parameters;
  std::vector<std::vector<double>> covariance;  ///< s^2 (J^T J)^+ over the identifiable directions
  double rss = 0.0;               ///< weighted residual sum of squares
  std::size_t n = 0, p = 0;
  double s2 = 0.0;                ///< RSS/(n - p) (0 when n <= p)
  double aic = 0.0;               ///< n ln(RSS/n) + 2p
  double min_relative_singular_value = 0.0;
  std::string algorithm;          ///< "LN_BOBYQA" or "LN_SBPLX"
  int evaluations = 0;
  bool global_checked = false;
  bool global_found_lower = false;  ///< GN_DIRECT_L (then polished locally) found a lower RSS
  double global_rss = 0.0;          ///< the global search's RSS (polished)

  /// The estimate called `name`; throws std::out_of_range naming it when there is none.
  const ParameterEstimate& at(const std::string& name) const;
  double value(const std::string& name) const { return at(name).value; }
};

/// Fits the problem.  Throws std::invalid_argument for an empty or inconsistent problem
/// (no parameters, lo >= hi, no residual function).
LeastSquaresResult least_squares(const LeastSquaresProblem& problem, const LeastSquaresOptions& options = {});

/// The Student-t quantile t_{q, dof} (q in (0, 1), dof > 0).
double student_t_quantile(double q, double dof);

}  // namespace vibrheo::calibration
