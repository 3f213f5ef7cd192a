#include "vibrheo/calibration/least_squares.hpp"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <Eigen/SVD>
#include <limits>
#include <nlopt.hpp>
#include <stdexcept>

namespace vibrheo::calibration {

namespace {

// The RSS, and the best point evaluated: BOBYQA stopped by its evaluation limit hands back its last trust-region
// centre, which can be worse than where it started.
struct Objective {
  const LeastSquaresProblem* problem;
  std::vector<double> r;
  int evaluations = 0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_x{};
  double operator()(const std::vector<double>& x) {
    ++evaluations;
    problem->residuals(std::span<const double>(x), std::span<double>(r));
    double s = 0.0;
    for (double v : r) s += v * v;
    s = std::isfinite(s) ? s : std::numeric_limits<double>::max();
    if (s < best) {
      best = s;
      best_x = x;
    }
    return s;
  }
};

double nlopt_objective(unsigned, const double* x, double*, void* data) {
  auto* o = static_cast<Objective*>(data);
  return (*o)(std::vector<double>(x, x + o->problem->parameters.size()));
}

// One local run from x (clipped into the bounds); returns the RSS and updates x.
double local_minimise(Objective& objective, std::vector<double>& x, const LeastSquaresOptions& options,
                      std::string& algorithm) {
  const auto& pars = objective.problem->parameters;
  const unsigned p = static_cast<unsigned>(pars.size());
  std::vector<double> lo(p), hi(p), step(p);
  for (unsigned j = 0; j < p; ++j) {
    lo[j] = pars[j].lo;
    hi[j] = pars[j].hi;
    x[j] = std::clamp(x[j], lo[j], hi[j]);
    step[j] = 0.1 * (hi[j] - lo[j]);
    // BOBYQA moves a start closer than its first step to a bound onto that step: keep the step inside.
    if (options.steps_within_bounds) {
      const double room = std::min(x[j] - lo[j], hi[j] - x[j]);
      step[j] = room > 0.0 ? std::min(step[j], 0.5 * room) : 1e-3 * (hi[j] - lo[j]);
    }
  }
  auto run = [&](nlopt::algorithm which, std::vector<double>& xx) {
    nlopt::opt opt(which, p);
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_min_objective(nlopt_objective, &objective);
    opt.set_xtol_rel(options.xtol_rel);
    opt.set_ftol_abs(1e-300);
    opt.set_maxeval(options.max_evaluations);
    opt.set_initial_step(step);
    double f = 0.0;
    objective.best = std::numeric_limits<double>::infinity();
    opt.optimize(xx, f);
    if (objective.best < f) {
      xx = objective.best_x;
      f = objective.best;
    }
    return f;
  };
  std::vector<double> trial = x;
  try {
    if (p < 2) throw std::runtime_error("BOBYQA needs two parameters");
    const double f = run(nlopt::LN_BOBYQA, trial);
    x = trial;
    algorithm = "LN_BOBYQA";
    return f;
  } catch (const std::exception&) {
    trial = x;
    const double f = run(nlopt::LN_SBPLX, trial);  // roundoff_limited and friends are thrown too
    x = trial;
    algorithm = "LN_SBPLX";
    return f;
  }
}

}  // namespace

double student_t_quantile(double q, double dof) {
  if (!(q > 0.0 && q < 1.0) || !(dof > 0.0)) throw std::invalid_argument("student_t_quantile: q in (0, 1), dof > 0");
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), q);
}

const ParameterEstimate& LeastSquaresResult::at(const std::string& name) const {
  for (const auto& e : parameters)
    if (e.name == name) return e;
  throw std::out_of_range("no fitted parameter '" + name + "'");
}

namespace {

// A problem with held parameters: fits the free ones (a problem of their own, whose residuals see the held
// values), then reports the result in the full layout, the held ones at their start values without interval or
// covariance.
LeastSquaresResult fit_free_parameters(const LeastSquaresProblem& problem, const std::vector<std::size_t>& free,
                                       const LeastSquaresOptions& options) {
  const std::size_t p = problem.parameters.size(), n = problem.n_residuals;
  std::vector<double> full(p);
  for (std::size_t j = 0; j < p; ++j) full[j] = problem.parameters[j].start;
  LeastSquaresProblem reduced;
  reduced.n_residuals = n;
  for (std::size_t j : free) reduced.parameters.push_back(problem.parameters[j]);
  reduced.residuals = [&problem, &free, full](std::span<const double> x, std::span<double> r) mutable {
    for (std::size_t k = 0; k < free.size(); ++k) full[free[k]] = x[k];
    problem.residuals(full, r);
  };
  const auto fit = least_squares(reduced, options);
  LeastSquaresResult res = fit;
  res.parameters.clear();
  res.covariance.assign(p, std::vector<double>(p, 0.0));
  for (std::size_t j = 0, k = 0; j < p; ++j) {
    if (k < free.size() && free[k] == j) {
      res.parameters.push_back(fit.parameters[k]);
      for (std::size_t l = 0; l < free.size(); ++l) res.covariance[j][free[l]] = fit.covariance[k][l];
      ++k;
    } else {
      ParameterEstimate e;
      e.name = problem.parameters[j].name;
      e.value = problem.parameters[j].start;
      e.identifiable = false;
      e.held = true;
      res.parameters.push_back(e);
    }
  }
  return res;
}

}  // namespace

LeastSquaresResult least_squares(const LeastSquaresProblem& problem, const LeastSquaresOptions& options) {
  const std::size_t p = problem.parameters.size(), n = problem.n_residuals;
  if (p == 0 || n == 0 || !problem.residuals)
    throw std::invalid_argument("least_squares: needs parameters, residuals and a residual function");
  for (const auto& par : problem.parameters)
    if (!(par.lo < par.hi)) throw std::invalid_argument("least_squares: parameter '" + par.name + "' needs lo < hi");

  std::vector<std::size_t> free;
  for (std::size_t j = 0; j < p; ++j)
    if (!problem.parameters[j].held) free.push_back(j);
  if (free.size() < p) {
    if (free.empty()) throw std::invalid_argument("least_squares: every parameter is held");
    return fit_free_parameters(problem, free, options);
  }

  Objective objective{&problem, std::vector<double>(n)};
  LeastSquaresResult res;
  res.n = n;
  res.p = p;
  std::vector<double> x(p);
  for (std::size_t j = 0; j < p; ++j) x[j] = problem.parameters[j].start;
  double rss = local_minimise(objective, x, options, res.algorithm);

  if (options.global_check) {
    const unsigned up = static_cast<unsigned>(p);
    nlopt::opt opt(nlopt::GN_DIRECT_L, up);
    std::vector<double> lo(p), hi(p);
    for (std::size_t j = 0; j < p; ++j) {
      lo[j] = problem.parameters[j].lo;
      hi[j] = problem.parameters[j].hi;
    }
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_min_objective(nlopt_objective, &objective);
    opt.set_maxeval(options.global_max_evaluations);
    std::vector<double> xg(p);
    for (std::size_t j = 0; j < p; ++j) xg[j] = 0.5 * (lo[j] + hi[j]);
    double fg = 0.0;
    try {
      opt.optimize(xg, fg);
    } catch (const std::exception&) {
      // maxeval reached or roundoff: xg holds the best point found
    }
    std::string algorithm;
    const double polished = local_minimise(objective, xg, options, algorithm);
    res.global_checked = true;
    res.global_rss = polished;
    if (polished < rss * (1.0 - 1e-6) - 1e-300) {
      res.global_found_lower = true;
      rss = polished;
      x = xg;
      res.algorithm = algorithm;
    }
  }
  res.evaluations = objective.evaluations;
  res.rss = objective(x);
  res.s2 = n > p ? res.rss / static_cast<double>(n - p) : 0.0;
  res.aic = static_cast<double>(n) * std::log(std::max(res.rss, 1e-300) / static_cast<double>(n)) +
            2.0 * static_cast<double>(p);

  // Central-difference Jacobian of the residuals (one-sided at a bound).
  Eigen::MatrixXd J(n, p);
  std::vector<double> rp(n), rm(n);
  for (std::size_t j = 0; j < p; ++j) {
    const auto& par = problem.parameters[j];
    const double h = 1e-6 * std::max(std::abs(x[j]), 1e-3 * (par.hi - par.lo));
    std::vector<double> xp = x, xm = x;
    xp[j] = std::min(x[j] + h, par.hi);
    xm[j] = std::max(x[j] - h, par.lo);
    problem.residuals(std::span<const double>(xp), std::span<double>(rp));
    problem.residuals(std::span<const double>(xm), std::span<double>(rm));
    for (std::size_t i = 0; i < n; ++i) J(i, j) = (rp[i] - rm[i]) / (xp[j] - xm[j]);
  }
  // The weak directions and the covariance from the SVD of J with its columns scaled to unit length,
  // J D^-1 = U S V^T (D = diag of the column norms): J^T J = D V S^2 V^T D, so the pseudo-inverse over the
  // strong directions is (J^T J)^+ = D^-1 V S^-2 V^T D^-1. The SVD of J itself, not an eigen-decomposition of
  // J^T J, resolves singular values down to machine precision instead of its square root. A column of zeros
  // (a parameter with no effect) stays zero and is not identifiable.
  const Eigen::VectorXd norm = J.colwise().norm();
  for (std::size_t j = 0; j < p; ++j)
    if (norm[j] > 0.0) J.col(j) /= norm[j];
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
  const Eigen::MatrixXd& V = svd.matrixV();
  Eigen::VectorXd s = Eigen::VectorXd::Zero(p);  // n < p: the p - n missing singular values are 0
  s.head(svd.singularValues().size()) = svd.singularValues();
  const double smax = s.maxCoeff();
  std::vector<bool> weak_parameter(p, false);
  Eigen::VectorXd inverse_s2 = Eigen::VectorXd::Zero(p);
  res.min_relative_singular_value = 1.0;
  for (std::size_t k = 0; k < p; ++k) {
    const double rel = smax > 0.0 ? s[k] / smax : 0.0;
    res.min_relative_singular_value = std::min(res.min_relative_singular_value, rel);
    if (rel < options.rank_tolerance) {
      for (std::size_t j = 0; j < p; ++j)
        if (std::abs(V(j, k)) > 0.1) weak_parameter[j] = true;
    } else {
      inverse_s2[k] = 1.0 / (s[k] * s[k]);
    }
  }
  const double scale = n > p || !options.known_errors_when_exact ? res.s2 : 1.0;
  const Eigen::MatrixXd unscaled = V * inverse_s2.asDiagonal() * V.transpose();
  res.covariance.assign(p, std::vector<double>(p, 0.0));
  for (std::size_t a = 0; a < p; ++a)
    for (std::size_t b = 0; b < p; ++b)
      if (norm[a] > 0.0 && norm[b] > 0.0) res.covariance[a][b] = scale * unscaled(a, b) / (norm[a] * norm[b]);
  const bool known = n <= p && options.known_errors_when_exact;
  const double t = n > p ? student_t_quantile(0.975, static_cast<double>(n - p)) : (known ? 1.959963984540054 : 0.0);
  for (std::size_t j = 0; j < p; ++j) {
    const auto& par = problem.parameters[j];
    ParameterEstimate e;
    e.name = par.name;
    e.value = x[j];
    const double tol = 1e-6 * (par.hi - par.lo);
    e.at_bound = x[j] - par.lo <= tol || par.hi - x[j] <= tol;
    e.identifiable = norm[j] > 0.0 && !weak_parameter[j];
    e.standard_error = std::sqrt(std::max(res.covariance[j][j], 0.0));
    if (e.identifiable && (n > p || known)) {
      const double half = t * e.standard_error;
      if (half > par.hi - par.lo) {
        e.identifiable = false;  // the data do not narrow it within its bounds
      } else {
        e.ci_lo = x[j] - half;
        e.ci_hi = x[j] + half;
      }
    }
    res.parameters.push_back(e);
  }
  return res;
}

}  // namespace vibrheo::calibration
