#pragma once
/// \file fit_figures.hpp
/// The numbers the calibration figures and tables show (scripts/plot_calibration.py, compare_with_paper.py),
/// derived from a Calibration here so that the scripts only draw them (`vibrheo fit --json` writes them):
/// each run's static part and its stage-(b) normaliser, each scan minimum's sigmoid read through the gates and
/// the fitted model at it, the fitted mu(I), sigmoid and C p_tilde^beta curves, and the local exponents between
/// adjacent pressures.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/fit.hpp"

namespace vibrheo::calibration {

/// A curve y(x) sampled at points logarithmically spaced in x.
struct Curve {
  std::vector<double> x, y;
};

/// One run as stage (b) sees it: mu_s = mu - [mu_0(I) - mu_s0] (the rate part of stage (a)) and the unvibrated
/// static friction that normalises it, its (p_tilde, e_n, I) group's where there is one, else the global mu_s0.
struct RunStaticPart {
  std::string name;
  /// The Gamma scan of a vibrated run as stage (b) groups them (equal p_tilde, e_n, A_tilde): an identifier,
  /// the same for every run of one scan; empty for an unvibrated run.
  std::string scan;
  double mu_s = 0.0;
  double mu_s0 = 0.0;
  bool own_mu_s0 = false;
};

/// One scan minimum with what the figures read from it.
struct MinimumReading {
  double ratio = 0.0, ratio_stderr = 0.0;  ///< mu_min/mu_s0 and its standard error (mu_s0 taken as exact)
  /// The sigmoid read through the gates, S = 1 - (1 - mu_min/mu_s0)/(G F), and its standard error, where the
  /// gates are open enough (G F > min_readable_opening) to read it.
  std::optional<double> S, S_stderr;
  /// Stage (b)'s fitted model at the scan, mu_s0 {1 - G F [1 - S(A_tilde^2)]}, where its (p_tilde, e_n) has an
  /// identifiable sigmoid.
  std::optional<double> model;
};

/// The slope of log10 A*^2 against log10 p_tilde between two adjacent pressures of one e_n with identifiable
/// sigmoids, and its 95 % interval (each A*^2 interval is symmetric in log10, half-width / 1.96 taken as its
/// standard error, the two combined in quadrature). Where one power law holds, every slope holds its beta.
struct LocalBeta {
  double e_n = 0.0, p_tilde_lo = 0.0, p_tilde_hi = 0.0;
  double beta = 0.0, lo = 0.0, hi = 0.0;
};

/// G F below which a scan minimum does not determine the sigmoid (fit_sigmoid's start skips such points).
inline constexpr double min_readable_opening = 0.05;

/// S = 1 - (1 - mu_min/mu_s0)/open: the sigmoid a scan minimum gives through gates of opening open.
double sigmoid_read_through_gates(double mu_min, double mu_s0, double open);

/// Every row of the dataset as stage (b) of this calibration normalises it.
std::vector<RunStaticPart> run_static_parts(const Dataset& dataset, const Calibration& c);

/// The readings of c.minima, in their order.
std::vector<MinimumReading> minimum_readings(const Calibration& c);

/// The fitted mu(I) of stage (a) in `form` ("power" or "jfp") over the unvibrated runs' I, 0.3 decades
/// beyond each end; empty when that form was not fitted or has a parameter the data do not determine.
Curve mu_of_I_curve(const Dataset& dataset, const Calibration& c, const std::string& form, std::size_t n = 200);

/// One stage-(b) sigmoid as the figures draw it: S(A_tilde^2) over its scans' A_tilde^2 and its half point, a
/// decade beyond each end (empty when not identifiable), and the normaliser of its scans (their median mu_s0:
/// the scans of one (p_tilde, e_n) at one I share it).
struct SigmoidDrawing {
  Curve S;
  std::optional<double> mu_s0;
};
/// Each of c.sigmoids, in their order.
std::vector<SigmoidDrawing> sigmoid_drawings(const Calibration& c, std::size_t n = 200);

/// (A*)^2 = C p_tilde^beta of each of c.by_en (in their order) over the sigmoids' pressures, half a decade
/// beyond each end (empty where not identifiable).
std::vector<Curve> restitution_curves(const Calibration& c, std::size_t n = 50);

/// The local exponents of every e_n, ordered by e_n then pressure.
std::vector<LocalBeta> local_betas(const std::vector<SigmoidFit>& sigmoids);

/// A_tilde^2/p_tilde where the sigmoid {1 - tanh[log10 (x/x_half)]}/2 falls to S (in (0, 1)), for half point
/// x_half: x_half 10^atanh(1 - 2 S) (12.5 x_half at S = 0.1).
double sigmoid_point(double x_half, double S);

}  // namespace vibrheo::calibration
