#pragma once
/// \file fit.hpp
/// The calibration of the vibration-weakening law from a DEM dataset (docs/calibration.md, "Fits"):
///
///  (a) mu(I) of the unvibrated runs: power law (mu_s, b, a) and JFP (mu_s, mu_2, I_0); the lower AIC wins
///      and its mu_s is mu_s0;
///  (b) per (p_tilde, e_n): mu_min of each Gamma scan (lowest mu, less the rate part, with Gamma in the
///      window and f_tilde below the cut) against A_tilde^2, as the ratio w = mu_min/mu_s0(p_tilde, e_n) to
///      the unvibrated static friction of its own group (at the scan's I; the global mu_s0 where the group
///      has no unvibrated run there), fitted with the law at that point, the gates held fixed:
///      w = 1 - G(Gamma) F(f_tilde) [1 - S], S = {1 - tanh[log10 (A_tilde^2/A*^2)]}/2: log10 A*^2;
///  (c) per e_n: log10 A*^2 = log10 C + beta log10 p_tilde (weights from (b)): C, beta, and
///      A2_over_p_half = C p_ref^(beta - 1);
///  (d) a joint fit of the whole law to every run from the staged estimates (LN_BOBYQA), with a global
///      check (GN_DIRECT_L); its values go in the law when it converged and determined every parameter.
/// Weights are 1/mu_stderr of each run.  Intervals: least_squares.hpp.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/least_squares.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::calibration {

/// The law's gates, as stage (b) holds them fixed (default: the paper-figures law's).
struct GateParameters {
  double Gamma_on = 0.1, Gamma_full = 10.0;
  double f_tilde_full = 0.3, f_tilde_off = 1.0;
};

struct CalibrationOptions {
  double Gamma_window_lo = 30.0;   ///< the paper's Gamma window for mu_min
  double Gamma_window_hi = 300.0;
  double f_tilde_max = 1.0;        ///< mu_min only from points with f_tilde below this
  /// Relative tolerance of the window test: records store Gamma and f_tilde recomputed from each other
  /// (29.999999999999996 for a run designed at Gamma = 30), so the window is widened, and the f_tilde cut
  /// narrowed, by this fraction.
  double window_rel_tol = 1e-9;
  /// Stage (b): normalise each scan's mu_min by the unvibrated mu_s0 of its own (p_tilde, e_n) at the
  /// scan's I where there is one (else the global mu_s0 of stage (a)); false: the global mu_s0 for all.
  bool mu_s0_by_group = true;
  /// Stage (b): model each scan minimum with the law's gates at its (Gamma, f_tilde), w = 1 - G F (1 - S);
  /// false: the paper's sigmoid alone, w = S.
  bool gated_sigmoid = true;
  GateParameters gates;            ///< the gates stage (b) holds fixed
  /// When set (restaging), stage (b) holds this law's gates instead, in its form's variables (the onset in Gamma
  /// or V2, the frequency gate at each scan's e_n); `gates` is then only reported.
  std::optional<rheology::VibrationLawParameters> stage_b_law;
  /// Stage (a): each (p_tilde, e_n) group of unvibrated runs gets its own static offset from the mu(I)
  /// curve's (the group with the most distinct I), the rate part being shared. Pooled without offsets, the
  /// single-I runs of the other groups (whose mu differs with p_tilde: 0.096 at 1e-2 against 0.12 below)
  /// are read as rate dependence: on the reference sweep's first 94 runs that put 0.03 of rate part at
  /// I = 1e-3 (the curve itself: 0.003) and pushed scan minima below zero.
  bool mu_of_I_group_offsets = true;
  double p_tilde_ref = 1e-3;       ///< where A2_over_p_half is given
  double min_stderr = 1e-4;        ///< floor on a run's mu_stderr (weights)
  bool joint = true;               ///< run stage (d)
  /// The law's form (vibration_law.hpp): stage (d) fits its parameters; stages (a) - (c) are the paper's and
  /// give the starts.
  rheology::LawForm form;
  /// Stage (d): an e_n whose sigmoid is identifiable at one pressure only (no stage-(c) line) gets an anchor,
  /// started at the other anchors' mean beta; false: only e_n with a stage-(c) line are anchors.
  bool anchor_single_pressure = false;
  /// Stage (d) again with the parameters its first pass could not determine held at their staged values
  /// (the paper's, for gates the data do not reach), when that leaves every other parameter determined.
  bool joint_hold_undetermined = true;
  bool global_check = true;        ///< GN_DIRECT_L in stage (d)
  int global_max_evaluations = 2000;
  std::size_t bootstrap = 0;       ///< resamples of the runs for percentile intervals (0: none)
  std::uint64_t seed = 1;          ///< of the bootstrap
  /// Passes of the whole fit after the first, each reading stage (b)'s sigmoids through the gates of the
  /// previous pass's joint fit instead of `gates`, until the gates settle (every gate within 1 %) or the joint
  /// fit is not used; 0: one pass through `gates`.
  unsigned int restage_passes = 0;
  std::function<void(const std::string&)> note;  ///< skipped scans and other notes
};

/// Stage (a).
struct MuOfIFit {
  std::size_t n = 0;
  std::optional<LeastSquaresResult> power, jfp;  ///< absent with fewer than 4 unvibrated runs
  std::string better;                            ///< "power", "jfp" or "" (not fitted)
  std::string note;                              ///< how the groups entered (with group offsets)
};

/// mu_min of one Gamma scan (fixed p_tilde, e_n, A_tilde).
struct ScanMinimum {
  std::string run;      ///< the run it was read from (its dataset name)
  double p_tilde = 0.0, e_n = 0.0, A_tilde = 0.0, Gamma = 0.0, f_tilde = 0.0;
  double mu_min = 0.0, stderr_ = 0.0;  ///< less the rate part at the run's I
  double I = 0.0;       ///< the run's inertial number (its target where it has one)
  /// The unvibrated static friction mu_min is normalised by (its group's at I, else the global mu_s0);
  /// 0: fit_sigmoid's mu_s0 argument.
  double mu_s0 = 0.0;
  bool own_mu_s0 = false;   ///< mu_s0 is its (p_tilde, e_n) group's own
  double open = 1.0;        ///< G(Gamma) F(f_tilde) of the gates held fixed (1: the paper's sigmoid alone)
};

/// The unvibrated static friction of one (p_tilde, e_n) at one I: the weighted mean of mu less the rate
/// part of stage (a) over the group's unvibrated runs there (stage (b)'s normaliser).
struct GroupMuS0 {
  double p_tilde = 0.0, e_n = 0.0, I = 0.0;
  double mu_s0 = 0.0, stderr_ = 0.0;  ///< stderr from the runs' mu_stderr (floored)
  std::size_t n = 0;                  ///< unvibrated runs
};

/// Stage (b) for one (p_tilde, e_n).
struct SigmoidFit {
  double p_tilde = 0.0, e_n = 0.0;
  std::size_t n = 0;
  LeastSquaresResult fit;       ///< parameter "log10_A2_star"
  bool identifiable = false;    ///< the fit's flag and the half point inside the data's A_tilde^2 range
};

/// Stage (c) for one e_n.
struct RestitutionFit {
  double e_n = 0.0;
  std::size_t n_pressures = 0;
  std::optional<LeastSquaresResult> fit;   ///< parameters "log10_C", "beta"; absent below 2 pressures
  bool identifiable = false;
  double beta = 0.0, log10_C = 0.0, log10_h = 0.0;  ///< h = A2_over_p_half at p_ref
  std::optional<double> beta_lo, beta_hi, log10_C_lo, log10_C_hi, log10_h_lo, log10_h_hi;
};

/// Stage (d).
struct JointFit {
  std::optional<LeastSquaresResult> fit;
  bool used = false;   ///< its values are the law's
  std::string why_not; ///< when not used
  std::vector<std::string> held;  ///< parameters held at their staged values in the fit that was used
};

/// Bootstrap percentiles (2.5 %, 97.5 %) of the staged estimates.
struct BootstrapInterval {
  std::string name;
  std::size_t n = 0;   ///< resamples where it was identifiable
  double lo = 0.0, hi = 0.0;
};

struct Calibration {
  std::size_t n_runs = 0;
  double mu_s0 = 0.0;                      ///< stage (a)'s: the law's single mu_s0 (before stage (d))
  MuOfIFit mu_of_I;
  rheology::RatePart rate;                 ///< stage (a)'s rate part, that stage (b) subtracts
  /// The gates stage (b) held fixed in the pass kept (options.gates, or the previous pass's joint fit's when
  /// restaged); absent when stage (b) fitted the bare sigmoid (options.gated_sigmoid false).
  std::optional<GateParameters> stage_b_gates;
  std::vector<GroupMuS0> mu_s0_by_group;   ///< stage (b)'s normalisers, per (p_tilde, e_n, I) with unvibrated runs
  std::vector<ScanMinimum> minima;
  std::vector<std::string> skipped_scans;  ///< scans without a point in the window
  std::vector<SigmoidFit> sigmoids;
  std::vector<RestitutionFit> by_en;
  JointFit joint;
  std::vector<BootstrapInterval> bootstrap;
  rheology::VibrationLawParameters law;    ///< the calibrated law, with law.calibration filled
  std::vector<std::string> notes;
};

/// Stages (a) - (c), from which calibrate() builds the law.
struct StagedFit {
  double mu_s0 = 0.0;
  rheology::RatePart rate;
  MuOfIFit mu_of_I;
  std::vector<GroupMuS0> mu_s0_by_group;   ///< stage (b)'s normalisers
  std::vector<ScanMinimum> minima;
  std::vector<std::string> skipped_scans;  ///< scans without a point in the window
  std::vector<SigmoidFit> sigmoids;        ///< per (p_tilde, e_n) with two or more scan minima
  std::vector<RestitutionFit> by_en;       ///< per e_n with a sigmoid fit
  std::vector<std::string> notes;
};

/// Whether a vibrated run's mu counts for its scan's mu_min (stage (b)): Gamma in the window and
/// f_tilde below the cut, both to the relative tolerance options.window_rel_tol.  The one window test.
bool reads_scan_minimum(double Gamma, double f_tilde, const CalibrationOptions& options);

/// Stage (b)'s bounds on log10 A*^2: the data's log10 A_tilde^2 range widened by this many decades each side.
inline constexpr double sigmoid_bound_margin = 3.0;
/// Stage (b) calls an A*^2 more than this many decades outside the data's log10 A_tilde^2 range not
/// identifiable (a sigmoid whose points all sit on one plateau).
inline constexpr double sigmoid_identifiable_margin = 0.5;
/// Stage (c)'s bounds on beta and log10 C.
inline constexpr double restitution_beta_min = 0.01, restitution_beta_max = 5.0;
inline constexpr double restitution_log10_C_min = -12.0, restitution_log10_C_max = 12.0;

/// Stage (b)'s model, the paper's sigmoid: mu_min = mu_s0/2 {1 - tanh[log10 A_tilde^2 - log10 A*^2]}.
double sigmoid_mu_min(double log10_A2, double log10_A2_star, double mu_s0);
/// The same with the gates: mu_min = mu_s0 {1 - open [1 - S]}, open = G(Gamma) F(f_tilde) (open = 1: the sigmoid).
double gated_sigmoid_mu_min(double log10_A2, double log10_A2_star, double mu_s0, double open);
/// G(Gamma) F(f_tilde) of the law with these gates.
double gate_opening(double Gamma, double f_tilde, const GateParameters& gates);

/// The rate part mu_0(I) - mu_s0 of a mu(I) form with static friction mu_s0 (stage (a)'s, that stage (b)
/// subtracts from every run's mu): b I^a, or (mu_2 - mu_s0) I/(I_0 + I).
double rate_part(const rheology::RatePart& rate, double mu_s0, double I);

/// Stage (a) alone: fits both mu(I) forms to the rows (I, mu, mu_stderr).
MuOfIFit fit_mu_of_I(const std::vector<DatasetRow>& unvibrated, double min_stderr = 1e-4, bool group_offsets = false);

/// Stage (b) alone: fits log10 A*^2 to scan minima of one (p_tilde, e_n), each modelled as
/// gated_sigmoid_mu_min with its own mu_s0 and open (mu_s0 <= 0: this mu_s0).
SigmoidFit fit_sigmoid(const std::vector<ScanMinimum>& minima, double mu_s0);

/// Stage (c) alone: fits log10 C and beta to the identifiable sigmoid fits of one e_n.
RestitutionFit fit_restitution(double e_n, const std::vector<SigmoidFit>& sigmoids, double p_tilde_ref);

/// Stages (a) - (c) on the rows. Unlike calibrate() it does not need an identifiable amplitude law (the
/// flags of the sigmoids and by_en say what the rows determine); throws std::runtime_error when the rows
/// have no unvibrated run (mu_s0).
StagedFit fit_staged(const std::vector<DatasetRow>& rows, const CalibrationOptions& options = {});

/// The whole pipeline.  Throws std::runtime_error when the dataset has no unvibrated run (mu_s0) or no
/// identifiable amplitude fit.
Calibration calibrate(const Dataset& dataset, const CalibrationOptions& options = {});

/// The inertial number a fit reads for a row: the measured one, else its target.
double inertial_number(const DatasetRow& row);
/// Whether a row is an unvibrated run (vibration_input "none", or no Gamma and no amplitude).
bool is_unvibrated(const DatasetRow& row);
/// The inertial number a run was designed at (its target; the measured one without): groups runs.
double design_I(const DatasetRow& row);
/// Stage (b)'s normaliser of a row: the entry of `groups` with the row's (p_tilde, e_n, design I), or nullptr.
const GroupMuS0* group_normaliser(const std::vector<GroupMuS0>& groups, const DatasetRow& row);

/// FNV-1a (64 bit) of a file's bytes, as "fnv1a64:" and 16 hex digits; throws std::runtime_error
/// naming the file when it cannot be read.
std::string file_hash(const std::string& path);

}  // namespace vibrheo::calibration
