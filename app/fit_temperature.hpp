#pragma once
// `vibrheo fit DATASET --form temperature --out law.json [--cross-validate] [--json]`: the temperature law
// (calibration/temperature_fit.hpp) from the same dataset as the gated law.

#include <string>

#include "vibrheo/calibration/dataset.hpp"

namespace vibrheo::app {

struct TemperatureFitRequest {
  std::string dataset_path, dataset_hash, out;
  bool cross_validate = false, json = false;
};

/// Fits, writes the law file atomically, prints the result; returns the exit code.
int fit_temperature_law(const calibration::Dataset& dataset, const TemperatureFitRequest& request);

}  // namespace vibrheo::app
