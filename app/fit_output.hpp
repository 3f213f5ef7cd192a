#pragma once
// The parts of `vibrheo fit`'s output that every law form shares: a least-squares stage as JSON, the
// cross-validation as the law file's record and as --json keys, and the folds' progress on a terminal.

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>

#include "vibrheo/calibration/cross_validation.hpp"
#include "vibrheo/calibration/least_squares.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::app {

/// {"parameters": {name: {value, ci95, at_bound} or {identifiable: false}}, "rss", "n", "aic", "algorithm"}.
nlohmann::ordered_json fit_json(const calibration::LeastSquaresResult& fit);
/// The law file's calibration.cross_validation.
rheology::CrossValidationRecord cross_validation_record(const calibration::CrossValidation& cv);
/// Adds cv_rms, cv_max, cv_n, cv_folds, cv_folds_failed, cv_by_group, every prediction (cv_predictions) and cv_notes.
void add_cross_validation(nlohmann::ordered_json& j, const calibration::CrossValidation& cv);
/// "cross-validation: fold k/n" on stderr when it is a terminal (an empty function otherwise).
std::function<void(std::size_t, std::size_t)> fold_progress();

}  // namespace vibrheo::app
