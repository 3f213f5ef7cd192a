#include "vibrheo/calibration/known_runs.hpp"

#include <algorithm>
#include <cmath>

#include "vibrheo/dem/run_record.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::calibration {

namespace {

std::string num(double v) { return rheology::format_number(v); }

bool close(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }

}  // namespace

std::optional<std::string> known_row_mismatch(const RunSpec& run, const DatasetRow& row) {
  const auto& c = run.config;
  if (row.name != run.name) return "its name is " + row.name + ", the run's " + run.name;
  if (row.results_version != dem::results_version())
    return "it was measured by DEM results version " + std::to_string(row.results_version) + ", this engine is " +
           std::to_string(dem::results_version());
  const std::pair<const char*, std::pair<double, double>> exact[] = {
      {"I", {row.I_target, c.I}},
      {"p_tilde", {row.p_tilde, c.p_tilde}},
      {"e_n", {row.e_n, c.e_n}},
      {"A_tilde", {row.A_tilde, c.A_tilde}},
      {"mu_g", {row.mu_g, c.mu_g}},
      {"L", {row.L, c.L}},
      {"strain", {row.strain, c.strain}},
      {"steps_per_collision", {row.steps_per_collision, c.steps_per_collision}},
      {"n_particles", {static_cast<double>(row.n_particles), static_cast<double>(c.n_particles)}},
      {"seed", {static_cast<double>(row.seed), static_cast<double>(c.seed)}},
  };
  for (const auto& [key, values] : exact)
    if (values.first != values.second)
      return std::string("its ") + key + " is " + num(values.first) + ", the run's " + num(values.second);
  const std::string given = c.A_tilde <= 0.0 ? "none" : c.Gamma ? "Gamma" : "f_tilde";
  if (row.vibration_input != given)
    return "it was given " + row.vibration_input + ", the run " + given;
  if (given == "Gamma" && !close(row.Gamma, *c.Gamma))
    return "its Gamma is " + num(row.Gamma) + ", the run's " + num(*c.Gamma);
  if (given == "f_tilde" && !close(row.f_tilde, *c.f_tilde))
    return "its f_tilde is " + num(row.f_tilde) + ", the run's " + num(*c.f_tilde);
  return std::nullopt;
}

KnownRuns::KnownRuns(const std::vector<std::string>& datasets) {
  for (const auto& path : datasets) {
    datasets_.emplace_back(path, read_dataset_input("sweep.known", path));
    const std::size_t d = datasets_.size() - 1;
    const auto& rows = datasets_.back().second.rows;
    for (std::size_t k = 0; k < rows.size(); ++k) by_name_[rows[k].name].emplace_back(d, k);
  }
}

KnownRuns::Match KnownRuns::find(const RunSpec& run, bool need_profile) const {
  Match m;
  const auto it = by_name_.find(run.name);
  if (it == by_name_.end()) return m;
  const DatasetRow* without_profile = nullptr;
  std::string without_profile_in;
  for (const auto& [d, k] : it->second) {
    const auto& [path, dataset] = datasets_[d];
    const DatasetRow& row = dataset.rows[k];
    if (const auto why = known_row_mismatch(run, row)) {
      if (m.mismatch.empty()) m.mismatch = path + ": " + *why;
      continue;
    }
    if (row.has_profile) {
      m.row = &row;
      m.dataset = path;
      m.mismatch.clear();
      return m;
    }
    if (!without_profile) {
      without_profile = &row;
      without_profile_in = path;
    }
  }
  if (!without_profile) return m;
  if (need_profile) {
    m.mismatch = without_profile_in + ": it has no granular-temperature profile (--rerun-without-profiles)";
    return m;
  }
  m.row = without_profile;
  m.dataset = without_profile_in;
  m.mismatch.clear();
  return m;
}

}  // namespace vibrheo::calibration
