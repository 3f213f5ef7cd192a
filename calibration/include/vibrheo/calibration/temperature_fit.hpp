#pragma once
/// \file temperature_fit.hpp
/// Calibration of the temperature law (rheology/temperature_law.hpp; docs/calibration.md, "The temperature law")
/// from the same dataset as the gated law, in three stages:
///
///   (a) mu_0(I, p_tilde): mu_s0, p_c, m and the power-law rate part from the unvibrated runs;
///   (b) the weakening K, I_c, n: each run with a height profile, its measured Theta(z) taken as given, predicts its
///       wall friction (TemperatureLaw::cell_friction: the local rates add up to the walls' velocity) and the fit
///       matches the measured mu, residuals [mu_predicted - mu] / mu_s0;
///   (c) the heat equation and its sources (ell, c_s, the wall's and the bulk's six and two parameters) from the
///       profiles themselves: residuals ln(model bin mean) - ln(measured T) in every bin of the gap, each run's bins
///       weighted 1/sqrt(bins) so that every run counts alike;
///   (d) the sources (and ell) again, on what the law is for: every vibrated run's wall friction predicted through the
///       heat equation, with the profiles' residuals kept at a weight so that Theta stays the DEM's temperature.
///
/// The law's prediction of a run then uses no profile: Theta(z) from the heat equation, mu from cell_friction.

#include <functional>
#include <string>
#include <vector>

#include "vibrheo/calibration/cross_validation.hpp"
#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/least_squares.hpp"
#include "vibrheo/rheology/temperature_law.hpp"

namespace vibrheo::calibration {

/// Start values of the fit, near the project's reference dataset (label and source empty).
rheology::TemperatureLawParameters temperature_fit_start();

struct TemperatureFitOptions {
  /// Where stages (b) and (c) start.
  rheology::TemperatureLawParameters start = temperature_fit_start();
  /// Stage (d)'s weight of the profiles' ln T residuals beside the friction's (a factor e in T costs as much as
  /// this in mu/mu_s0).
  double profile_weight = 0.1;
};

struct TemperatureCalibration {
  rheology::TemperatureLawParameters law;   ///< with its calibration record (parameters, notes)
  LeastSquaresResult unvibrated, weakening, heat, sources;  ///< stages (a), (b), (c), (d)
  std::size_t n_rows = 0, n_unvibrated = 0, n_profiles = 0, n_bins = 0;
  std::vector<std::string> notes;
};

/// Stages (a) - (c) on the dataset. Throws std::runtime_error naming what is missing (no unvibrated runs at two
/// pressures, no run with a profile).
TemperatureCalibration calibrate_temperature(const Dataset& dataset, const TemperatureFitOptions& options = {});

/// The temperature law's prediction of a run (no profile used), beside its measurement, both as mu / the law's mu_s0.
CrossValidationPrediction temperature_law_prediction(const DatasetRow& row, const rheology::TemperatureLaw& law);

/// The local law alone: the run's wall friction from its measured profile (stage (b)'s prediction); NaN for a row
/// without a profile.
double friction_from_measured_profile(const DatasetRow& row, const rheology::TemperatureLaw& law);

/// Leave-one-group-out of the whole temperature calibration (the folds of cross_validation_group).
CrossValidation cross_validate_temperature(const Dataset& dataset, const TemperatureFitOptions& options = {},
                                           const std::function<void(std::size_t, std::size_t)>& progress = {},
                                           std::size_t threads = 0);

}  // namespace vibrheo::calibration
