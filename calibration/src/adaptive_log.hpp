#pragma once
// The adaptive sampling log (format "vibrheo-adaptive-1"): every round's runs, criterion values and predicted
// parameter widths, written atomically after each round so that an interrupted sweep resumes from it
// (read_adaptive_log in adaptive.hpp reads it back).
#include <string>
#include <vector>

#include "vibrheo/calibration/adaptive.hpp"

namespace vibrheo::calibration {

/// Writes the log to `path` (nothing when empty); `final_round` and `result` once the sampling has ended.
void write_log(const std::string& path, const SweepDesign& d, const AdaptiveOptions& o,
               const std::vector<std::size_t>& coarse, const std::vector<AdaptiveRound>& rounds,
               const AdaptiveRound* final_round, const AdaptiveResult* result);

}  // namespace vibrheo::calibration
