#include "vibrheo/scenario/temperature_verdict.hpp"

#include <algorithm>
#include <cmath>

#include "vibrheo/fem/layer_1d.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/scenario/field_scenario.hpp"

namespace vibrheo::scenario {

double bulk_temperature_share(double lift_off) {
  if (!(lift_off > 0.0)) return 0.0;
  const double x4 = std::pow(lift_off, 4.0);
  return x4 / (1.0 + x4);
}

double lift_off_number(const FieldScene& scene, double z, double sigma_eff, double a_peak) {
  // The cell's phi Gamma H / d with H = z, phi = 1 - n and p = sigma': the inertia of the column above z, phi rho_s z
  // a_peak per unit area, against the stress that holds it down.
  return (1.0 - scene.porosity) * scene.rho_s * a_peak * z / sigma_eff;
}

namespace {

// The column: at each depth of the gated run's column, the temperature at rest s_v(Lambda) Theta_v in every shaking
// state, and the static friction's weakening it brings; the controlling state is the one that weakens most.
void evaluate_column(const FieldScene& scene, const FieldResult& r, const rheology::TemperatureLaw& law,
                     TemperatureVerdict& v) {
  for (const auto& gated : r.column) {
    TemperatureColumnRow row;
    row.z = gated.z;
    row.sigma_eff = gated.sigma_eff;
    for (std::size_t k = 0; k < r.motion.states.size(); ++k) {
      const auto& st = r.motion.states[k];
      if (!(st.A > 0.0 && st.f > 0.0)) continue;
      const double lift = lift_off_number(scene, row.z, row.sigma_eff, st.a_peak);
      const double share = bulk_temperature_share(lift);
      const auto g =
          rheology::VibrationState::from(rheology::DimensionlessGroups::from(inputs_at(scene, st, row.sigma_eff)));
      const double Theta = share * law.bulk_temperature(g).value;
      const double ratio = law.mu(0.0, Theta, g.p_tilde).value / law.unvibrated(0.0, g.p_tilde);
      if (k == 0 || ratio < row.mu_ratio || (ratio == row.mu_ratio && lift > row.lift_off)) {
        row.controlling_state = k;
        row.lift_off = lift;
        row.bulk_share = share;
        row.Theta = Theta;
        row.mu_ratio = ratio;
      }
    }
    row.weakened = row.mu_ratio < law.parameters().weakened_below;
    v.column.push_back(row);
  }
  std::vector<double> z;
  for (const auto& row : v.column) z.push_back(row.z);
  v.weakened = intervals_of(z, [&](std::size_t i) { return v.column[i].weakened; });
  // Where the laws differ.
  std::vector<double> only_gated, only_temperature;
  for (std::size_t i = 0; i < v.column.size() && i < r.column.size(); ++i) {
    if (r.column[i].vibrheo && !v.column[i].weakened) only_gated.push_back(v.column[i].z);
    if (!r.column[i].vibrheo && v.column[i].weakened) only_temperature.push_back(v.column[i].z);
  }
  auto span = [](const std::vector<double>& zs) {
    if (zs.size() == 1) return rheology::format_short(zs.front()) + " m (1 depth)";
    return rheology::format_short(zs.front()) + " - " + rheology::format_short(zs.back()) + " m (" +
           std::to_string(zs.size()) + " depths)";
  };
  if (!only_gated.empty()) v.disagreement += "only the gated law weakens at " + span(only_gated);
  if (!only_temperature.empty())
    v.disagreement += std::string(v.disagreement.empty() ? "" : "; ") + "only the temperature law weakens at " +
                      span(only_temperature);
}

// The FEM layer again, with the temperature law: its bulk share from the layer's base depth in its strongest state.
void run_fem(const FieldScene& scene, const FieldResult& r, const fem::Layer1DScene& L,
             const rheology::TemperatureLaw& law, TemperatureVerdict& v) {
  const double z_base = scene.kind == FieldKind::shallow_fault ? scene.gouge_depth : scene.slope_depth;
  const double sigma = effective_stress(scene, z_base);
  for (const auto& st : r.motion.states)
    v.fem_lift_off = std::max(v.fem_lift_off, lift_off_number(scene, z_base, sigma, st.a_peak));
  v.fem_bulk_share = bulk_temperature_share(v.fem_lift_off);
  auto scene_T = L;
  scene_T.bulk_temperature_share = v.fem_bulk_share;
  fem::Layer1D layer(scene_T, law);
  const auto res = layer.run();
  v.fem_ran = true;
  v.fem_converged = res.converged;
  v.fem_diagnosis = res.diagnosis;
  v.fem_active = res.active;
  v.solver_messages = res.solver_messages;
  v.friction_min = res.history.empty() ? 0.0 : res.history.front().effective_friction;
  for (const auto& h : res.history) {
    v.t.push_back(h.t);
    v.slip.push_back(h.slip);
    v.friction.push_back(h.effective_friction);
    v.friction_min = std::min(v.friction_min, h.effective_friction);
  }
  for (const auto& snap : res.snapshots) {
    const double T0 = snap.Theta.empty() ? 0.0 : snap.Theta.front();
    v.Theta_base.push_back(T0);
    v.Theta_base_max = std::max(v.Theta_base_max, T0);
  }
  if (!res.history.empty()) {
    v.final_slip = res.history.back().slip;
    v.final_bulk_displacement = res.history.back().bulk_displacement;
  }
}

}  // namespace

TemperatureVerdict evaluate_temperature_verdict(const FieldScene& scene, const FieldResult& r, const fem::Layer1DScene& L,
                                                rheology::TemperatureLawParameters P) {
  // A field sand's mu_s0 is the scene's (law.mu_s0), as for the gated law: the temperature law's static friction
  // scaled to it, its weakening and rate part kept.
  if (scene.law_mu_s0) P.mu_s0 = *scene.law_mu_s0;
  const rheology::TemperatureLaw law(P);
  TemperatureVerdict v;
  v.law_label = P.label;
  v.law_origin = rheology::temperature_law_origin(scene.temperature_law);
  v.weakened_below = P.weakened_below;
  evaluate_column(scene, r, law, v);
  run_fem(scene, r, L, law, v);
  return v;
}

}  // namespace vibrheo::scenario
