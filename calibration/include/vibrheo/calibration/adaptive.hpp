#pragma once
/// \file adaptive.hpp
/// Adaptive sampling of a sweep (`vibrheo sweep --adaptive --budget N`, docs/calibration.md "Adaptive
/// sampling"): from a coarse start, each next round of runs is chosen where it most narrows the law's
/// parameters, refitting (fit_staged) after every round, until `budget` runs of the design are done.
///
/// - Candidates: the runs of the sweep file's design. Done and failed runs count toward the budget,
///   whoever ran them (an ordinary sweep of the same folder included).
/// - The coarse start (coarse_start()): every unvibrated run, and for each Gamma-scan family of a grid
///   (the scans sharing block, e_n, p_tilde, I and seed) `coarse_levels` amplitude levels spread evenly over
///   the scans the fit can read (a run with Gamma in the window and f_tilde below the cut: the first, the
///   last, and evenly between), one run each: the readable run with the lowest f_tilde.
/// - The criterion (select_runs()): the linearised model of stages (b) - (c) at the current fit. A run adds,
///   to its (p_tilde, e_n)'s sigmoid, a point at log10 A_tilde^2 with Fisher information
///   (d mu_min/d log10 A*^2)^2 / sigma^2 (sigma: the median stderr of the done runs at its p_tilde), if it
///   is the first readable run of its scan (the fit reads one mu_min per scan, the least of its readable
///   runs); a further readable run of a scan makes that point's variance the least of k normal values'
///   (x 0.68, 0.56, 0.49, ... for k = 2, 3, 4); other runs add nothing. The
///   criterion is the sum, over the main parameters (log10 A*^2 per (p_tilde, e_n), beta and log10
///   A2_over_p_half per e_n), of the log of each predicted 95 % interval width before over after the run
///   (the runs' stderr taken as known: for one A*^2 this is the D-optimal gain, half the log of its
///   information's growth). A parameter that is not identifiable (as the fits would judge it) counts with
///   the width of its bounds in the fits, so runs that can make it identifiable come first; an A*^2 not yet
///   identifiable is averaged over the values the data leave open (between the last point above mu_s0/2
///   and the first below). A round takes `batch` runs greedily (each pick updates the model); ties and
///   runs of zero criterion go in design order. Given the same records the choice is the same.
/// - The log: adaptive.json (AdaptiveOptions::log_path), rewritten atomically after every round; a run of the
///   loop on a folder with a log continues it (an unfinished round is completed first).
///
/// Results come from a RunSource: SweepFolderSource (the DEM through run_sweep, with its resumability,
/// locks and checkpoints, or a replay of another sweep folder's records) or SyntheticSource (the law
/// with noise, for tests and the study of bench/adaptive_sampling.cpp).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/fit.hpp"
#include "vibrheo/calibration/known_runs.hpp"
#include "vibrheo/calibration/sweep_design.hpp"
#include "vibrheo/calibration/sweep_runner.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::calibration {

struct AdaptiveRound;

struct AdaptiveOptions {
  std::size_t budget = 0;         ///< runs of the design done (or failed) at the end, the coarse start's included
  std::size_t batch = 1;          ///< runs per round (the workers), >= 1
  std::size_t coarse_levels = 3;  ///< amplitude levels per scan family in the coarse start, >= 2
  CalibrationOptions fit;         ///< the fit's window, cut and stderr floor (the joint fit is not used)
  std::string log_path;           ///< adaptive.json, read to resume and rewritten atomically ("" : none)
  std::string sweep_file;         ///< for the log
  /// Called after each round is chosen (before its runs), and with the final widths at the end.
  std::function<void(const AdaptiveRound&)> on_round;
};

/// 95 % interval widths of the main parameters from one fit (nullopt: not identifiable or no interval).
struct ParameterWidths {
  struct Sigmoid {
    double p_tilde = 0.0, e_n = 0.0;
    std::optional<double> log10_A2_star;    ///< decades
  };
  struct Restitution {
    double e_n = 0.0;
    std::optional<double> beta;
    std::optional<double> log10_A2_over_p_half;  ///< decades, at the fit's p_tilde_ref
  };
  bool fitted = false;                      ///< false: no fit was possible (no unvibrated run done)
  std::optional<double> mu_s0;
  std::vector<Sigmoid> sigmoids;            ///< every (p_tilde, e_n) of the design's vibrated runs
  std::vector<Restitution> by_en;           ///< every e_n of the design's vibrated runs
};

/// The widths of a staged fit over the groups of `design`.
ParameterWidths parameter_widths(const StagedFit& fit, const SweepDesign& design);

/// One round of the log.
struct AdaptiveRound {
  std::size_t round = 0;                ///< 0: the coarse start
  std::string kind;                     ///< "coarse", "adaptive" or "final" (no runs: the widths at the end)
  std::size_t done_before = 0;          ///< runs of the design done or failed when it was chosen
  std::vector<std::size_t> runs;        ///< design indices, in the order chosen
  std::vector<std::string> names;
  std::vector<double> criterion;        ///< per chosen run, its gain when picked (adaptive rounds)
  ParameterWidths widths;               ///< of the fit it was chosen from
};

/// A run's state and, when done, its row.
struct RunOutcome {
  RunState state = RunState::pending;
  std::optional<DatasetRow> row;
};

/// Where the loop gets results from.
class RunSource {
public:
  virtual ~RunSource() = default;
  /// One entry per design run.
  virtual std::vector<RunOutcome> outcomes() = 0;
  /// Takes these runs to done or failed (a run left pending, e.g. busy in another process, is not chosen
  /// again in this session).
  virtual void run(const std::vector<std::size_t>& runs) = 0;
};

/// The runs of the coarse start (design indices, in design order). Throws rheology::InputError naming
/// "config" for a design without unvibrated runs and "coarse_levels" below 2.
std::vector<std::size_t> coarse_start(const SweepDesign& design, const AdaptiveOptions& options);

/// A choice of runs and each one's criterion value.
struct Selection {
  std::vector<std::size_t> runs;
  std::vector<double> criterion;
  ParameterWidths widths;   ///< of the fit the choice was made from
};

/// Chooses up to `count` pending runs (not in `excluded`) from the outcomes, greedily by the criterion.
Selection select_runs(const SweepDesign& design, const std::vector<RunOutcome>& outcomes,
                      const AdaptiveOptions& options, std::size_t count,
                      const std::vector<std::size_t>& excluded = {});

struct AdaptiveResult {
  std::vector<AdaptiveRound> rounds;  ///< the whole log (earlier sessions' rounds first), the final entry last
  std::size_t rounds_this_session = 0;
  std::size_t done = 0, failed = 0;   ///< design runs at the end
  bool budget_reached = false;
  bool exhausted = false;             ///< no run left to choose
  std::vector<std::size_t> chosen_failed;  ///< runs the loop chose that are failed
  std::vector<std::string> notes;
};

/// The options' checks that run_adaptive makes first: rheology::InputError for a batch of 0 ("batch"), a budget
/// below the coarse start's size ("budget"), and coarse_start()'s.
void validate_adaptive(const SweepDesign& design, const AdaptiveOptions& options);

/// The loop. Throws rheology::InputError for bad options (validate_adaptive) and a log written for another
/// design ("log"); std::runtime_error when no fit is possible after the coarse start.
AdaptiveResult run_adaptive(const SweepDesign& design, RunSource& source, const AdaptiveOptions& options);

/// Reads a log written by run_adaptive: its rounds (indices resolved in `design`); throws
/// rheology::InputError ("log") naming a run the design does not have.
std::vector<AdaptiveRound> read_adaptive_log(const std::string& path, const SweepDesign& design);

/// The DEM in a sweep folder (run_sweep on the chosen runs: records, checkpoints, locks, sweep.json), or
/// with `replay_from` a replay: a chosen run takes the record (or failure record) of the same run in that
/// sweep folder, copied atomically, and the DEM is not run; a run it lacks is an error. With
/// options.retry_failed a failed run counts as pending (a candidate again; once per session).
class SweepFolderSource final : public RunSource {
public:
  /// Holds DIR/adaptive.lock while it lives: throws rheology::InputError ("out") when another adaptive
  /// sweep holds it, ("replay") when replay_from has no runs/ folder.
  SweepFolderSource(const SweepDesign& design, SweepOptions options, std::string replay_from = "");
  ~SweepFolderSource() override;
  SweepFolderSource(const SweepFolderSource&) = delete;
  SweepFolderSource& operator=(const SweepFolderSource&) = delete;

  std::vector<RunOutcome> outcomes() override;
  void run(const std::vector<std::size_t>& runs) override;

  /// This session's counts: runs run (or replayed), failed now, busy in another process.
  std::size_t ran() const { return ran_; }
  std::size_t failed_now() const { return failed_now_; }
  std::size_t busy() const { return busy_; }

private:
  const SweepDesign& design_;
  SweepOptions options_;
  std::string replay_from_;
  KnownRuns known_;   // the design's known datasets: their runs are done without a record here
  int lock_fd_ = -1;
  std::vector<std::optional<DatasetRow>> rows_;  // records read so far (a record does not change)
  std::size_t ran_ = 0, failed_now_ = 0, busy_ = 0;
};

/// The synthetic oracle: each run's mu is the law's at its groups (measured I = the target) plus normal
/// noise of sd mu_stderr, drawn uniformly in [stderr_lo, stderr_hi]; both from a generator seeded by the
/// run's name and `seed`, so a run's result does not depend on when it is asked for.
class SyntheticSource final : public RunSource {
public:
  SyntheticSource(const SweepDesign& design, rheology::VibrationLawParameters law, std::uint64_t seed,
                  double stderr_lo = 0.002, double stderr_hi = 0.004);
  std::vector<RunOutcome> outcomes() override;
  void run(const std::vector<std::size_t>& runs) override;
  /// The row a run gets (whether or not it has been run).
  DatasetRow row(std::size_t run) const;
  /// Forgets every result.
  void reset();

private:
  const SweepDesign& design_;
  rheology::VibrationLaw law_;
  std::uint64_t seed_;
  double stderr_lo_, stderr_hi_;
  std::vector<bool> done_;
};

}  // namespace vibrheo::calibration
