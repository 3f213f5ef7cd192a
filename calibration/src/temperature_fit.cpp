#include "vibrheo/calibration/temperature_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "vibrheo/calibration/fit.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::calibration {

namespace {

using rheology::TemperatureLaw;
using rheology::TemperatureLawParameters;

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

rheology::VibrationState state_of(const DatasetRow& r) { return {r.Gamma, r.f_tilde, r.A_tilde, r.p_tilde, r.e_n}; }

// A run's profile as the pieces of its gap: the bins of width w whose centres lie in the gap, the last one cut at H.
struct GapPieces {
  std::vector<double> z, width, lo, hi, Theta;
};

GapPieces gap_pieces(const DatasetRow& r) {
  GapPieces g;
  const auto& z = r.profile_z;
  if (z.size() < 2) return g;
  const double w = z[1] - z[0], H = r.H_mean;
  for (std::size_t i = 0; i < z.size(); ++i) {
    const double lo = std::max(z[i] - 0.5 * w, 0.0), hi = std::min(z[i] + 0.5 * w, H);
    if (!(hi > lo) || !(r.profile_T[i] > 0.0)) continue;
    g.z.push_back(0.5 * (lo + hi));
    g.width.push_back(hi - lo);
    g.lo.push_back(lo);
    g.hi.push_back(hi);
    g.Theta.push_back(r.profile_T[i]);
  }
  return g;
}

// The parameters each stage fits, with their bounds (law-file keys).
std::vector<FitParameter> stage_parameters(const TemperatureLawParameters& P, std::initializer_list<FitParameter> ranges) {
  std::vector<FitParameter> out;
  for (FitParameter f : ranges) {
    f.start = std::clamp(rheology::temperature_law_parameter(P, f.name), f.lo, f.hi);
    out.push_back(f);
  }
  return out;
}

void apply(TemperatureLawParameters& P, const std::vector<FitParameter>& parameters, std::span<const double> x) {
  for (std::size_t k = 0; k < parameters.size(); ++k) rheology::set_temperature_law_parameter(P, parameters[k].name, x[k]);
}

void apply(TemperatureLawParameters& P, const LeastSquaresResult& fit) {
  for (const auto& e : fit.parameters) rheology::set_temperature_law_parameter(P, e.name, e.value);
}

// (a) mu_0(I, p_tilde) = mu_s0 / [1 + (p/p_c)^m] + b I^a from the unvibrated runs.
LeastSquaresResult fit_unvibrated(const std::vector<const DatasetRow*>& rows, TemperatureLawParameters& P) {
  LeastSquaresProblem problem;
  problem.parameters = stage_parameters(P, {{"mu_s0", 0, 0.01, 1.0},
                                            {"mu_s0_pressure.p_tilde_c", 0, 1e-4, 10.0},
                                            {"mu_s0_pressure.exponent", 0, 0.1, 5.0},
                                            {"rate.b", 0, 0.0, 5.0},
                                            {"rate.a", 0, 0.1, 2.0}});
  problem.n_residuals = rows.size();
  const auto parameters = problem.parameters;
  problem.residuals = [&rows, &parameters, P](std::span<const double> x, std::span<double> r) mutable {
    apply(P, parameters, x);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& row = *rows[i];
      const double model = P.mu_s0 / (1.0 + std::pow(row.p_tilde / P.mu_s0_p_tilde_c, P.mu_s0_exponent)) +
                           P.rate.b * std::pow(inertial_number(row), P.rate.a);
      r[i] = (row.mu - model) / std::max(row.mu_stderr, 2e-3);
    }
  };
  P.rate.form = "power";
  const auto fit = least_squares(problem);
  apply(P, fit);
  return fit;
}

// (b) the weakening from the measured profiles.
LeastSquaresResult fit_weakening(const std::vector<const DatasetRow*>& rows, const std::vector<GapPieces>& pieces,
                                 TemperatureLawParameters& P) {
  LeastSquaresProblem problem;
  problem.parameters = stage_parameters(P, {{"weakening.Theta_scale", 0, 0.05, 100.0},
                                            {"weakening.I_c", 0, 1e-5, 0.1},
                                            {"weakening.exponent", 0, 1.0, 4.0}});
  problem.n_residuals = rows.size();
  const auto parameters = problem.parameters;
  problem.residuals = [&, parameters, P](std::span<const double> x, std::span<double> r) mutable {
    apply(P, parameters, x);
    const TemperatureLaw law(P);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& row = *rows[i];
      const auto& g = pieces[i];
      const double mu = law.cell_friction(inertial_number(row), row.H_mean, row.p_tilde, g.z, g.width, g.Theta);
      r[i] = (mu - row.mu) / P.mu_s0;
    }
  };
  const auto fit = least_squares(problem);
  apply(P, fit);
  return fit;
}

// The profiles' residuals ln(model bin mean) - ln(measured T), each run's bins weighted 1/sqrt(bins), times `weight`.
void profile_residuals(const TemperatureLaw& law, const std::vector<const DatasetRow*>& rows,
                       const std::vector<GapPieces>& pieces, double weight, std::span<double> r) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& row = *rows[i];
    const auto& g = pieces[i];
    const auto profile = law.profile(state_of(row), inertial_number(row), row.H_mean);
    const double w = weight / std::sqrt(static_cast<double>(g.z.size()));
    for (std::size_t b = 0; b < g.z.size(); ++b)
      r[k++] = w * (std::log(std::max(profile.mean(g.lo[b], g.hi[b]), 1e-300)) - std::log(g.Theta[b]));
  }
}

// The wall's and the bulk's parameters, which stages (c) and (d) fit.
const std::initializer_list<FitParameter> source_ranges = {
    {"wall.c0", 0, 1e-5, 10.0},       {"wall.en_slope", 0, -10.0, 10.0}, {"wall.V2_exponent", 0, 0.1, 1.5},
    {"wall.A2p_exponent", 0, -0.04, 1.0}, {"wall.f_tilde", 0, 0.05, 10.0}, {"wall.f_exponent", 0, 3.05, 20.0},
    {"bulk.c", 0, 0.0, 5.0},          {"bulk.f_tilde", 0, 1e-3, 1.0}};

// (c) the heat equation and its sources from the profiles alone.
LeastSquaresResult fit_heat(const std::vector<const DatasetRow*>& rows, const std::vector<GapPieces>& pieces,
                            std::size_t n_bins, TemperatureLawParameters& P) {
  LeastSquaresProblem problem;
  problem.parameters = stage_parameters(P, {{"heat.diffusion_length", 0, 0.2, 10.0}, {"heat.shear_temperature", 0, 1e-3, 10.0}});
  for (const auto& f : stage_parameters(P, source_ranges)) problem.parameters.push_back(f);
  problem.n_residuals = n_bins;
  const auto parameters = problem.parameters;
  problem.residuals = [&, parameters, P](std::span<const double> x, std::span<double> r) mutable {
    apply(P, parameters, x);
    profile_residuals(TemperatureLaw(P), rows, pieces, 1.0, r);
  };
  LeastSquaresOptions options;
  options.steps_within_bounds = true;
  const auto fit = least_squares(problem, options);
  apply(P, fit);
  return fit;
}

// (d) the sources again, now on what the law predicts: every vibrated run's wall friction through the heat
// equation, [mu_predicted - mu] / mu_s0, with the profiles' residuals kept at `profile_weight` so that Theta stays
// the DEM's temperature.
LeastSquaresResult fit_sources_on_friction(const std::vector<const DatasetRow*>& vibrated,
                                           const std::vector<const DatasetRow*>& profiled,
                                           const std::vector<GapPieces>& pieces, std::size_t n_bins,
                                           TemperatureLawParameters& P, double profile_weight) {
  LeastSquaresProblem problem;
  problem.parameters = stage_parameters(P, source_ranges);
  problem.parameters.push_back(stage_parameters(P, {{"heat.diffusion_length", 0, 0.2, 10.0}}).front());
  problem.n_residuals = vibrated.size() + n_bins;
  const auto parameters = problem.parameters;
  problem.residuals = [&, parameters, P](std::span<const double> x, std::span<double> r) mutable {
    apply(P, parameters, x);
    const TemperatureLaw law(P);
    for (std::size_t i = 0; i < vibrated.size(); ++i) {
      const auto& row = *vibrated[i];
      r[i] = (law.cell_friction(state_of(row), inertial_number(row), row.H_mean) - row.mu) / P.mu_s0;
    }
    profile_residuals(law, profiled, pieces, profile_weight, r.subspan(vibrated.size()));
  };
  LeastSquaresOptions options;
  options.max_evaluations = 1500;  // each evaluation predicts every vibrated run
  options.xtol_rel = 1e-6;
  options.steps_within_bounds = true;  // it starts from stage (c)'s values
  const auto fit = least_squares(problem, options);
  apply(P, fit);
  return fit;
}

// RMS of [mu predicted through the heat equation - mu] / mu_s0 over the runs.
double friction_rms(const TemperatureLawParameters& P, const std::vector<const DatasetRow*>& rows) {
  const TemperatureLaw law(P);
  double sum = 0.0;
  for (const auto* r : rows) {
    const double d = (law.cell_friction(state_of(*r), inertial_number(*r), r->H_mean) - r->mu) / P.mu_s0;
    sum += d * d;
  }
  return std::sqrt(sum / static_cast<double>(std::max<std::size_t>(rows.size(), 1)));
}

// The stage's estimates in the record; a parameter a later stage refits replaces the earlier stage's entry.
void add_estimates(rheology::CalibrationRecord& record, const LeastSquaresResult& fit) {
  for (const auto& e : fit.parameters) {
    std::erase_if(record.parameters, [&](const rheology::ParameterUncertainty& u) { return u.name == e.name; });
    rheology::ParameterUncertainty u;
    u.name = e.name;
    u.identifiable = e.identifiable;
    u.at_bound = e.at_bound;
    if (e.identifiable) {
      u.value = e.value;
      if (e.ci_lo && e.ci_hi) u.ci95 = rheology::Range{*e.ci_lo, *e.ci_hi};
    }
    record.parameters.push_back(std::move(u));
  }
}

rheology::Range span_of(const std::vector<const DatasetRow*>& rows, double DatasetRow::*field) {
  rheology::Range r{std::numeric_limits<double>::infinity(), 0.0};
  for (const auto* row : rows) {
    r.lo = std::min(r.lo, row->*field);
    r.hi = std::max(r.hi, row->*field);
  }
  if (r.lo > r.hi) r = {0.0, 0.0};
  return r;
}

}  // namespace

TemperatureLawParameters temperature_fit_start() {
  TemperatureLawParameters P;
  P.mu_s0 = 0.12;
  P.mu_s0_p_tilde_c = 0.05;
  P.mu_s0_exponent = 0.7;
  P.rate = {"power", 0.35, 0.5};
  P.Theta_scale = 3.0;
  P.I_c = 3e-3;
  P.weakening_exponent = 1.0;
  P.diffusion_length = 1.05;
  P.shear_temperature = 0.1;
  P.wall_c0 = 0.02;
  P.wall_en_slope = 3.0;
  P.wall_V2_exponent = 0.75;
  P.wall_A2p_exponent = 0.0;
  P.wall_f_tilde = 0.7;
  P.wall_f_exponent = 3.5;
  P.bulk_c = 0.2;
  P.bulk_f_tilde = 0.05;
  return P;
}

double friction_from_measured_profile(const DatasetRow& row, const TemperatureLaw& law) {
  if (!row.has_profile) return nan;
  const GapPieces g = gap_pieces(row);
  if (g.z.empty()) return nan;
  return law.cell_friction(inertial_number(row), row.H_mean, row.p_tilde, g.z, g.width, g.Theta);
}

CrossValidationPrediction temperature_law_prediction(const DatasetRow& r, const TemperatureLaw& law) {
  return run_prediction(r, law.cell_friction(state_of(r), inertial_number(r), r.H_mean), law.parameters().mu_s0);
}

TemperatureCalibration calibrate_temperature(const Dataset& dataset, const TemperatureFitOptions& options) {
  TemperatureCalibration c;
  c.n_rows = dataset.rows.size();
  std::vector<const DatasetRow*> unvibrated, profiled;
  std::vector<GapPieces> pieces;  // each profiled run's gap, read once for stages (b) - (d)
  for (const auto& r : dataset.rows) {
    if (is_unvibrated(r)) unvibrated.push_back(&r);
    if (!r.has_profile || !(r.H_mean > 0.0)) continue;
    GapPieces g = gap_pieces(r);
    if (g.z.empty()) continue;
    profiled.push_back(&r);
    c.n_bins += g.z.size();
    pieces.push_back(std::move(g));
  }
  c.n_unvibrated = unvibrated.size();
  c.n_profiles = profiled.size();
  if (unvibrated.size() < 5)
    throw std::runtime_error("the temperature law's mu_0(I, p_tilde) needs at least 5 unvibrated runs; the dataset has " +
                             std::to_string(unvibrated.size()));
  if (profiled.size() < 10)
    throw std::runtime_error("the temperature law needs runs with height profiles (at least 10); the dataset has " +
                             std::to_string(profiled.size()) + " (vibrheo sweep --rerun-without-profiles records them)");
  TemperatureLawParameters P = options.start;
  c.unvibrated = fit_unvibrated(unvibrated, P);
  c.weakening = fit_weakening(profiled, pieces, P);
  c.heat = fit_heat(profiled, pieces, c.n_bins, P);
  std::vector<const DatasetRow*> vibrated;
  for (const auto& r : dataset.rows)
    if (!is_unvibrated(r) && r.H_mean > 0.0) vibrated.push_back(&r);
  const double rms_c_friction = friction_rms(P, vibrated);
  c.sources = fit_sources_on_friction(vibrated, profiled, pieces, c.n_bins, P, options.profile_weight);
  P.label = "temperature law";
  P.source = "vibrheo fit --form temperature";
  // The envelope: the groups of the runs the law was fitted to.
  std::vector<const DatasetRow*> all;
  for (const auto& r : dataset.rows) all.push_back(&r);
  P.envelope.Gamma = span_of(all, &DatasetRow::Gamma);
  P.envelope.f_tilde = span_of(all, &DatasetRow::f_tilde);
  P.envelope.A_tilde = span_of(all, &DatasetRow::A_tilde);
  P.envelope.p_tilde = span_of(all, &DatasetRow::p_tilde);
  P.envelope.e_n = span_of(all, &DatasetRow::e_n);
  P.envelope.A2_over_p = span_of(all, &DatasetRow::A2_over_p);
  P.envelope.I = span_of(all, &DatasetRow::I);
  rheology::CalibrationRecord record;
  record.n_runs = static_cast<long long>(dataset.rows.size());
  record.method = "staged: (a) mu_0(I, p_tilde) from " + std::to_string(unvibrated.size()) +
                  " unvibrated runs; (b) the weakening from " + std::to_string(profiled.size()) +
                  " runs' measured Theta(z) (wall friction from the local rates); (c) the heat equation from their " +
                  std::to_string(c.n_bins) + " profile bins (ln T); (d) the wall's and bulk's sources and ell again on the " +
                  std::to_string(vibrated.size()) + " vibrated runs' wall friction through the heat equation, the profiles " +
                  "kept at weight " + rheology::format_short(options.profile_weight) +
                  "; linearised 95 % intervals (each parameter's last stage)";
  add_estimates(record, c.unvibrated);
  add_estimates(record, c.weakening);
  add_estimates(record, c.heat);
  add_estimates(record, c.sources);
  const double rms_b = std::sqrt(c.weakening.rss / static_cast<double>(std::max<std::size_t>(c.weakening.n, 1)));
  const double rms_c = std::sqrt(c.heat.rss * static_cast<double>(profiled.size()) /
                                 static_cast<double>(std::max<std::size_t>(c.n_bins, 1)));
  c.notes.push_back("stage (b): RMS |d(mu/mu_s0)| " + rheology::format_short(rms_b) +
                    " over the profiled runs with their measured Theta(z)");
  c.notes.push_back("stage (c): RMS of ln T " + rheology::format_short(rms_c) + " over " + std::to_string(c.n_bins) +
                    " bins (a factor " + rheology::format_short(std::exp(rms_c)) + ")");
  const double rms_d = friction_rms(P, vibrated);
  c.notes.push_back("stage (d): RMS |d(mu/mu_s0)| " + rheology::format_short(rms_d) + " over the " +
                    std::to_string(vibrated.size()) + " vibrated runs, predicted without their profiles (" +
                    rheology::format_short(rms_c_friction) + " with stage (c)'s sources)");
  record.notes = c.notes;
  P.calibration = std::move(record);
  P.validate();
  c.law = std::move(P);
  return c;
}

CrossValidation cross_validate_temperature(const Dataset& dataset, const TemperatureFitOptions& options,
                                           const std::function<void(std::size_t, std::size_t)>& progress,
                                           std::size_t threads) {
  auto refit_and_predict = [&options](const Dataset& train, const std::vector<const DatasetRow*>& left_out) {
    const TemperatureLaw law(calibrate_temperature(train, options).law);
    std::vector<CrossValidationPrediction> out;
    for (const auto* row : left_out) out.push_back(temperature_law_prediction(*row, law));
    return out;
  };
  return leave_groups_out(dataset, refit_and_predict, progress, threads);
}

}  // namespace vibrheo::calibration
