#include "fit_temperature.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/core.h>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "fit_output.hpp"
#include "vibrheo/calibration/fit.hpp"
#include "vibrheo/calibration/temperature_fit.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/temperature_law.hpp"

namespace vibrheo::app {

namespace {

using json = nlohmann::ordered_json;

// Every run: measured, the law's prediction (no profile), and the local law on the run's measured profile.
json run_predictions(const calibration::Dataset& d, const rheology::TemperatureLaw& law) {
  json out = json::array();
  for (const auto& r : d.rows) {
    const auto p = calibration::temperature_law_prediction(r, law);
    const double local = calibration::friction_from_measured_profile(r, law);
    out.push_back({{"name", r.name},
                   {"e_n", r.e_n},
                   {"p_tilde", r.p_tilde},
                   {"A2_over_p", r.A2_over_p},
                   {"Gamma", r.Gamma},
                   {"f_tilde", r.f_tilde},
                   {"I", p.I},
                   {"measured", p.measured},
                   {"stderr", p.stderr_},
                   {"predicted", p.predicted},
                   {"from_measured_profile", std::isfinite(local) ? json(local / law.parameters().mu_s0) : json(nullptr)}});
  }
  return out;
}

}  // namespace

int fit_temperature_law(const calibration::Dataset& d, const TemperatureFitRequest& request) {
  calibration::TemperatureCalibration c;
  try {
    c = calibration::calibrate_temperature(d);
  } catch (const std::runtime_error& e) {
    throw rheology::InputError("dataset", std::string(e.what()) + " (" + request.dataset_path + ")");
  }
  auto& record = *c.law.calibration;
  record.dataset = std::filesystem::path(request.dataset_path).filename().string();
  record.dataset_hash = request.dataset_hash;
  c.law.source = "vibrheo fit --form temperature of " + request.dataset_path + " (" + request.dataset_hash + ")";
  std::optional<calibration::CrossValidation> cv;
  if (request.cross_validate) {
    cv = calibration::cross_validate_temperature(d, {}, fold_progress());
    record.cross_validation = cross_validation_record(*cv);
  }
  rheology::write_temperature_law_file(request.out, c.law);
  const rheology::TemperatureLaw law(c.law);

  if (request.json) {
    json j;
    j["dataset"] = request.dataset_path;
    j["dataset_hash"] = request.dataset_hash;
    j["n_runs"] = c.n_rows;
    j["n_unvibrated"] = c.n_unvibrated;
    j["n_profiles"] = c.n_profiles;
    j["n_bins"] = c.n_bins;
    j["law_file"] = request.out;
    j["form"] = "temperature";
    j["stages"] = {{"unvibrated", fit_json(c.unvibrated)}, {"weakening", fit_json(c.weakening)}, {"heat", fit_json(c.heat)}, {"sources", fit_json(c.sources)}};
    j["law"] = json::parse(rheology::to_temperature_law_json(c.law));
    j["notes"] = c.notes;
    j["law_predictions"] = run_predictions(d, law);
    if (cv) add_cross_validation(j, *cv);
    fmt::print("{}\n", j.dump(2));
    return 0;
  }
  const auto& P = c.law;
  fmt::print("vibrheo fit: temperature law from {} runs ({} unvibrated, {} with profiles, {} bins) -> {}\n", c.n_rows,
             c.n_unvibrated, c.n_profiles, c.n_bins, request.out);
  fmt::print("  mu_0(I, p_tilde) = {:.4g} / [1 + (p_tilde/{:.3g})^{:.3g}] + {:.3g} I^{:.3g}\n", P.mu_s0,
             P.mu_s0_p_tilde_c, P.mu_s0_exponent, P.rate.b, P.rate.a);
  fmt::print("  weakening: K = {:.3g}, I_c = {:.3g}, n = {:.3g}\n", P.Theta_scale, P.I_c, P.weakening_exponent);
  fmt::print("  heat: ell = {:.3g} d, c_s = {:.3g}; wall: c0 = {:.3g}, k_w = {:.3g}, a_V = {:.3g}, a_A = {:.3g}, "
             "f_w = {:.3g}, q = {:.3g}; bulk: c_v = {:.3g}, f_v = {:.3g}\n",
             P.diffusion_length, P.shear_temperature, P.wall_c0, P.wall_en_slope, P.wall_V2_exponent,
             P.wall_A2p_exponent, P.wall_f_tilde, P.wall_f_exponent, P.bulk_c, P.bulk_f_tilde);
  for (const auto& n : c.notes) fmt::print("  note: {}\n", n);
  if (cv) {
    fmt::print("  cross-validated |d(mu/mu_s0)|, {} folds ({} failed), {} runs predicted: RMS {:.3f}, max {:.3f}\n",
               cv->folds, cv->folds_failed, cv->all.n, cv->all.rms, cv->all.max);
    for (const auto& g : cv->by_group) fmt::print("    {}: {} runs, RMS {:.3f}, max {:.3f}\n", g.group, g.n, g.rms, g.max);
    for (const auto& n : cv->notes) fmt::print("  note: {}\n", n);
  }
  return 0;
}

}  // namespace vibrheo::app
