#pragma once
/// \file cross_validation.hpp
/// The out-of-sample error of a calibrated law (docs/calibration.md, "Cross-validation"): the runs are split
/// into groups that are not independent of each other, each group is left out in turn, the law is refitted
/// (calibrate(), the same options) on the rest, and the left-out runs are predicted.
///
///   groups: a vibrated run's Gamma scan (e_n, p_tilde, A_tilde, I_target, seed: neighbours in a scan share
///           their state and their mu_min); the unvibrated runs of one (e_n, p_tilde) together (one mu_s0 and
///           mu(I) curve)
///   error:  d = [mu_predicted - mu_measured] / mu_s0, mu_s0 the refitted law's, per left-out run
///
/// RMS and max |d| overall, per e_n and per p_tilde. A fold whose refit fails (the rest cannot determine the
/// law) predicts nothing; it is counted and named in the notes.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/fit.hpp"

namespace vibrheo::calibration {

struct CrossValidationOptions {
  CalibrationOptions fit;   ///< the refits' options (bootstrap forced to 0)
  /// Called after each fold with (folds done, folds in all), one call at a time.
  std::function<void(std::size_t, std::size_t)> progress;
  /// Folds refitted at once (0: one per hardware thread); the result does not depend on it.
  std::size_t threads = 0;
};

/// One left-out run.
struct CrossValidationPrediction {
  std::string name, group;
  double e_n = 0.0, p_tilde = 0.0, A2_over_p = 0.0, Gamma = 0.0, f_tilde = 0.0, I = 0.0;
  double measured = 0.0, predicted = 0.0;   ///< mu / mu_s0 (the refitted law's mu_s0)
  double stderr_ = 0.0;                      ///< of measured, in the same units
};

/// A law's prediction of one run beside its measurement, both as mu / mu_s0 with the law's mu_s0 parameter (the
/// fit's own figures and every cross-validation fold; `group` is left empty).
CrossValidationPrediction law_prediction(const DatasetRow& row, const rheology::VibrationLaw& law);
/// A run's measurement beside a predicted mu, both divided by mu_s0 (any law's prediction; `group` left empty).
CrossValidationPrediction run_prediction(const DatasetRow& row, double mu_predicted, double mu_s0);

/// RMS and max |d| of a set of predictions.
struct CrossValidationError {
  std::string group;        ///< "all", "e_n 0.2", "p_tilde 0.0001"
  std::size_t n = 0;
  double rms = 0.0, max = 0.0;
};

struct CrossValidation {
  std::size_t folds = 0, folds_failed = 0;
  CrossValidationError all;
  std::vector<CrossValidationError> by_group;   ///< per e_n, then per p_tilde, each increasing
  std::vector<CrossValidationPrediction> predictions;
  std::vector<std::string> notes;
};

/// The fold group of a row (the keys above, as text: "scan e_n 0.2, p_tilde 0.0001, A_tilde 0.01, I 0.001, seed 1"
/// or "unvibrated e_n 0.2, p_tilde 0.0001").
std::string cross_validation_group(const DatasetRow& row);

/// RMS and max of the predictions' |predicted - measured|.
CrossValidationError cross_validation_error(const std::string& group,
                                            const std::vector<const CrossValidationPrediction*>& predictions);

/// Refits a law on `train` and predicts each run of `left_out` (mu / the law's mu_s0); throws when the refit fails.
using RefitAndPredict = std::function<std::vector<CrossValidationPrediction>(
    const Dataset& train, const std::vector<const DatasetRow*>& left_out)>;

/// Leave-one-group-out with any law: the folds of cross_validation_group, refitted on `threads` threads (0: one
/// per hardware thread; the result does not depend on it), the errors all, per e_n and per p_tilde. A fold whose
/// refit throws predicts nothing and is named in the notes. Throws std::runtime_error for fewer than 2 groups.
CrossValidation leave_groups_out(const Dataset& dataset, const RefitAndPredict& refit_and_predict,
                                 const std::function<void(std::size_t, std::size_t)>& progress = {},
                                 std::size_t threads = 0);

/// Leave-one-group-out over the dataset's rows with the gated law (calibrate()). Throws std::runtime_error for a
/// dataset with fewer than 2 groups.
CrossValidation cross_validate(const Dataset& dataset, const CrossValidationOptions& options);

/// One law form's score: its cross-validated error on the folds every form shares, and the parameters its fit to
/// every run determines (the joint fit's, less those held).
struct FormScore {
  rheology::LawForm form;
  std::size_t n_parameters = 0;
  bool fitted = false;            ///< the fit to every run succeeded and its joint fit was used
  std::string why_not;            ///< when not fitted
  /// Why the form may not become the default although it was compared (default_refusal); empty when it may.
  std::string not_a_default;
  CrossValidation cv;
};

/// The forms compared and the one chosen: among the fitted forms that may be a default (default_refusal), the
/// lowest cross-validated RMS, except that a form with more parameters must beat one with fewer by more than `tie`
/// (fewer parameters win a tie).
struct FormComparison {
  std::vector<FormScore> scores;
  std::size_t best = 0;
  double tie = 0.0;
};

/// The forms `vibrheo fit --compare-forms` compares (docs/calibration.md, "Law forms"): the paper's; the shifted
/// gates; a pressure-dependent mu_s0 alone and with the shifted gates; and these with a log-linear beta, then with
/// the rate fade as well.
std::vector<rheology::LawForm> candidate_forms();

/// Why a form may be compared but not chosen as the default, or empty. The paper's law has no weakening for Gamma
/// below its onset whatever the amplitude; an onset in V2 = Gamma A_tilde breaks that where a field scene's
/// amplitudes (A_tilde 1e3 - 1e5, far beyond the DEM's 1) meet its accelerations (Gamma 1e-4 - 1e-2).
std::string default_refusal(const rheology::LawForm& form);

/// The index of the form FormComparison keeps among `scores` (the rule above); throws when no score qualifies.
std::size_t choose_form(const std::vector<FormScore>& scores, double tie);

/// The cross-validated RMS within which two forms tie.
inline constexpr double form_tie_rms = 0.005;

/// Cross-validates each form on the same folds (options.fit with its form replaced); `on_form(i, n, name)` is
/// called before each. The best is chosen among the fitted forms (std::runtime_error when none is).
FormComparison compare_forms(const Dataset& dataset, const std::vector<rheology::LawForm>& forms,
                             const CrossValidationOptions& options,
                             const std::function<void(std::size_t, std::size_t, const std::string&)>& on_form = {});

}  // namespace vibrheo::calibration
