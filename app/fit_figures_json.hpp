#pragma once
// The figures' part of `vibrheo fit --json` (calibration/fit_figures.hpp): what scripts/plot_calibration.py and
// compare_with_paper.py draw and tabulate, so that they compute none of it.

#include <nlohmann/json.hpp>

#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/fit.hpp"

namespace vibrheo::app {

/// Adds to j: "stage_b" (the window, the gates held fixed, the normalisation), "rate_part", "runs" (each row's
/// mu_s and normaliser), "minima" (each scan minimum, its opening, the sigmoid read through the gates and the
/// model), a "curve" to mu_of_I.power / .jfp, to each of "sigmoids" and each of "staged_by_en", "local_betas",
/// and "A2_over_p_tenth" (where the sigmoid falls to 0.1) beside each A2_over_p_half.
void add_figure_data(nlohmann::ordered_json& j, const calibration::Dataset& dataset, const calibration::Calibration& c,
                     const calibration::CalibrationOptions& options);

}  // namespace vibrheo::app
