#include "vibrheo/calibration/least_squares.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <stdexcept>

namespace vibrheo::calibration {

namespace {

using Matrix = std::vector<std::vector<double>>;

// Regularised incomplete beta I_x(a, b) by its continued fraction (modified Lentz).
double incomplete_beta(double x, double a, double b) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  if (x > (a + 1.0) / (a + b + 2.0)) return 1.0 - incomplete_beta(1.0 - x, b, a);
  const double log_front = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) +
                           b * std::log1p(-x);
  constexpr double tiny = 1e-300;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::abs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double f = d;
  for (int m = 1; m <= 500; ++m) {
    const double dm = m;
    for (int half = 0; half < 2; ++half) {
      const double num = half == 0 ? dm * (b - dm) * x / ((a + 2 * dm - 1) * (a + 2 * dm))
                                   : -(a + dm) * (a + b + dm) * x / ((a + 2 * dm) * (a + 2 * dm + 1));
      d = 1.0 + num * d;
      if (std::abs(d) < tiny) d = tiny;
      c = 1.0 + num / c;
      if (std::abs(c) < tiny) c = tiny;
      d = 1.0 / d;
      f *= c * d;
    }
    if (std::abs(c * d - 1.0) < 1e-15) break;
  }
  return std::exp(log_front) * f / a;
}

double student_t_cdf(double t, double dof) {
  const double tail = 0.5 * incomplete_beta(dof / (dof + t * t), 0.5 * dof, 0.5);
  return t >= 0.0 ? 1.0 - tail : tail;
}

// Eigen-decomposition of a symmetric matrix by cyclic Jacobi rotations: A = V diag(w) V^T.
void symmetric_eigen(Matrix a, std::vector<double>& w, Matrix& v) {
  const std::size_t n = a.size();
  v.assign(n, std::vector<double>(n, 0.0));
  for (std::size_t i = 0; i < n; ++i) v[i][i] = 1.0;
  for (int sweep = 0; sweep < 100; ++sweep) {
    double off = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) (i == j ? scale : off) += a[i][j] * a[i][j];
    if (off <= 1e-30 * scale) break;
    for (std::size_t p = 0; p < n; ++p)
      for (std::size_t q = p + 1; q < n; ++q) {
        if (a[p][q] == 0.0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (std::size_t k = 0; k < n; ++k) {
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (std::size_t k = 0; k < n; ++k) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (std::size_t k = 0; k < n; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  w.resize(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = a[i][i];
}

struct Objective {
  const LeastSquaresProblem* problem;
  std::vector<double> r;
  int evaluations = 0;
  double operator()(const std::vector<double>& x) {
    ++evaluations;
    problem->residuals(std::span<const double>(x), std::span<double>(r));
    double s = 0.0;
    for (double v : r) s += v * v;
    return std::isfinite(s) ? s : std::numeric_limits<double>::max();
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
    opt.optimize(xx, f);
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
  if (q < 0.5) return -student_t_quantile(1.0 - q, dof);
  double lo = 0.0, hi = 1.0;
  while (student_t_cdf(hi, dof) < q) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-14 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, dof) < q ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

const ParameterEstimate& LeastSquaresResult::at(const std::string& name) const {
  for (const auto& e : parameters)
    if (e.name == name) return e;
  throw std::out_of_range("no fitted parameter '" + name + "'");
}

LeastSquaresResult least_squares(const LeastSquaresProblem& problem, const LeastSquaresOptions& options) {
  const std::size_t p = problem.parameters.size(), n = problem.n_residuals;
  if (p == 0 || n == 0 || !problem.residuals)
    throw std::invalid_argument("least_squares: needs parameters, residuals and a residual function");
  for (const auto& par : problem.parameters)
    if (!(par.lo < par.hi)) throw std::invalid_argument("least_squares: parameter '" + par.name + "' needs lo < hi");

  // Held parameters: fit the free ones (a problem of their own, whose residuals see the held values), then
  // report the result in the full layout, the held ones at their start values without interval or covariance.
  std::vector<std::size_t> free;
  for (std::size_t j = 0; j < p; ++j)
    if (!problem.parameters[j].held) free.push_back(j);
  if (free.size() < p) {
    if (free.empty()) throw std::invalid_argument("least_squares: every parameter is held");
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
  Matrix J(n, std::vector<double>(p, 0.0));
  std::vector<double> rp(n), rm(n);
  for (std::size_t j = 0; j < p; ++j) {
    const auto& par = problem.parameters[j];
    const double h = 1e-6 * std::max(std::abs(x[j]), 1e-3 * (par.hi - par.lo));
    std::vector<double> xp = x, xm = x;
    xp[j] = std::min(x[j] + h, par.hi);
    xm[j] = std::max(x[j] - h, par.lo);
    problem.residuals(std::span<const double>(xp), std::span<double>(rp));
    problem.residuals(std::span<const double>(xm), std::span<double>(rm));
    for (std::size_t i = 0; i < n; ++i) J[i][j] = (rp[i] - rm[i]) / (xp[j] - xm[j]);
  }
  // J^T J with J's columns scaled to unit length, its eigenpairs, and the weak directions.
  std::vector<double> norm(p, 0.0);
  for (std::size_t j = 0; j < p; ++j) {
    for (std::size_t i = 0; i < n; ++i) norm[j] += J[i][j] * J[i][j];
    norm[j] = std::sqrt(norm[j]);
  }
  Matrix A(p, std::vector<double>(p, 0.0));
  for (std::size_t a = 0; a < p; ++a)
    for (std::size_t b = 0; b < p; ++b) {
      if (norm[a] == 0.0 || norm[b] == 0.0) continue;
      double s = 0.0;
      for (std::size_t i = 0; i < n; ++i) s += J[i][a] * J[i][b];
      A[a][b] = s / (norm[a] * norm[b]);
    }
  std::vector<double> w;
  Matrix V;
  symmetric_eigen(A, w, V);
  const double wmax = std::max(*std::max_element(w.begin(), w.end()), 0.0);
  std::vector<bool> weak_parameter(p, false);
  std::vector<bool> weak_direction(p, false);
  res.min_relative_singular_value = 1.0;
  for (std::size_t k = 0; k < p; ++k) {
    const double rel = wmax > 0.0 ? std::sqrt(std::max(w[k], 0.0) / wmax) : 0.0;
    res.min_relative_singular_value = std::min(res.min_relative_singular_value, rel);
    if (rel < options.rank_tolerance) {
      weak_direction[k] = true;
      for (std::size_t j = 0; j < p; ++j)
        if (std::abs(V[j][k]) > 0.1) weak_parameter[j] = true;
    }
  }
  res.covariance.assign(p, std::vector<double>(p, 0.0));
  for (std::size_t a = 0; a < p; ++a)
    for (std::size_t b = 0; b < p; ++b) {
      if (norm[a] == 0.0 || norm[b] == 0.0) continue;
      double s = 0.0;
      for (std::size_t k = 0; k < p; ++k)
        if (!weak_direction[k]) s += V[a][k] * V[b][k] / w[k];
      res.covariance[a][b] = (n > p || !options.known_errors_when_exact ? res.s2 : 1.0) * s / (norm[a] * norm[b]);
    }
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
