#pragma once
/// \file known_runs.hpp
/// Runs a sweep takes as done from committed datasets (`[sweep] known = "reference-dataset.h5"` in the sweep
/// file; docs/calibration.md, "Known runs"): a fresh clone has the dataset but not the run records, and must not
/// run again what the dataset already holds.
///
/// A dataset row stands for a design run when
///   - its name is the run's (the name carries a hash of every input: sweep_design.hpp, run_name()),
///   - the inputs the row records equal the run's (I, p_tilde, e_n, A_tilde, mu_g, L, strain, n_particles,
///     seed, steps_per_collision and which vibration group was given, that group to 1e-9),
///   - and it was measured by the DEM results version of this engine (dem::results_version()).
/// A run none of whose rows (of its name, in any known dataset) stands for it is pending, and the first row's
/// mismatch says why. Where several known datasets hold rows that stand for a run, one with a granular-temperature profile is taken before one without
/// (a run measured again for its profile supersedes the older row); with `need_profile`, a run whose rows all
/// lack a profile is pending (`vibrheo sweep --rerun-without-profiles`: every run gets one).

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/sweep_design.hpp"

namespace vibrheo::calibration {

/// Why `row` does not stand for `run` (nullopt: it does).
std::optional<std::string> known_row_mismatch(const RunSpec& run, const DatasetRow& row);

class KnownRuns {
public:
  KnownRuns() = default;
  /// Reads the datasets; throws rheology::InputError ("sweep.known") naming a file that is not a dataset.
  explicit KnownRuns(const std::vector<std::string>& datasets);

  /// What the known datasets say of one run.
  struct Match {
    const DatasetRow* row = nullptr;   ///< the row that stands for it, or nullptr
    std::string dataset;               ///< the file it is in ("" without a row)
    std::string mismatch;              ///< why a row of its name does not stand for it ("" if none)
  };
  Match find(const RunSpec& run, bool need_profile = false) const;

  bool empty() const { return datasets_.empty(); }
  /// The datasets, in the order given, and their rows.
  const std::vector<std::pair<std::string, Dataset>>& datasets() const { return datasets_; }

private:
  std::vector<std::pair<std::string, Dataset>> datasets_;
  std::map<std::string, std::vector<std::pair<std::size_t, std::size_t>>> by_name_;  // (dataset, row), in order
};

}  // namespace vibrheo::calibration
