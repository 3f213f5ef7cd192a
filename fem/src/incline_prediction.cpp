#include "vibrheo/fem/incline_prediction.hpp"

#include "dem_scene_layer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::fem {

namespace {

using dem_scene::d_si;
using dem_scene::rho_si;
constexpr double g_si = 9.81;  // m/s^2

}  // namespace

void InclineState::validate() const {
  rheology::require_in_interval("theta", theta_deg, 0.0, false, 60.0, false);
  rheology::require_in_interval("height", height, 2.0, true, 1e5, true);
  rheology::require_in_interval("E-tilde", E_tilde, 10.0, true, 1e9, true);
  rheology::require_in_interval("en", e_n, 0.0, false, 1.0, true);
  rheology::require_in_interval("A-tilde", A_tilde, 0.0, true, 10.0, true);
  if (A_tilde > 0.0) rheology::require_in_interval("Gamma-g", Gamma_g, 0.0, false, 1e4, true);
  rheology::require_in_interval("phi", phi, 0.0, false, 0.75, true);
  rheology::require_non_negative("decay-length", decay_length, "d");
  if (cells > 100000) throw rheology::InputError("cells", "got " + std::to_string(cells) + "; allowed: 1 - 100000");
}

Layer1DScene incline_layer_scene(const InclineState& state) {
  state.validate();
  const double pressure_scale = rho_si * g_si * d_si;  // rho g d [Pa]
  const double h = state.thickness();
  // The infinite slope: gravity drives it, the top is free (sigma_top = 0).
  Layer1DScene scene;
  scene.thickness = h * d_si;
  scene.angle = state.theta_deg * std::numbers::pi / 180.0;
  scene.gravity = g_si;
  scene.sigma_top = 0.0;
  scene.drive = LayerDrive::gravity;
  scene.material.d = d_si;
  scene.material.rho_s = rho_si;
  scene.material.phi = state.phi;
  scene.material.E = state.E_tilde * pressure_scale;
  scene.material.e_n = state.e_n;
  // Gamma_g = A omega^2 / g is the paper's Gamma at the pressure rho g d.
  scene.shaking = dem_scene::base_shaking(state.A_tilde, state.Gamma_g, pressure_scale, state.decay_length);
  // Cells: two a grain diameter (at least 32), and four a decay length where the vibration decays.
  scene.cells = dem_scene::layer_cells(state.cells, h, state.decay_length, 2.0);
  scene.steady = true;
  return scene;
}

namespace {

// The steady solve of the incline's layer with either law, reported in the DEM's units.
template <class Law>
InclinePrediction solve_incline(const InclineState& state, const Law& law) {
  const Layer1DScene scene = incline_layer_scene(state);
  const double velocity_scale = std::sqrt(scene.gravity * scene.material.d);  // sqrt(g d) [m/s]
  const double pressure_scale = scene.material.rho_s * scene.gravity * scene.material.d;
  const double h = state.thickness();
  Layer1D solver(scene, law);
  InclinePrediction out;
  out.solver = solver.run();
  if (!out.solver.converged || out.solver.snapshots.empty())
    throw std::runtime_error("predict incline: the steady solve failed: " + out.solver.diagnosis);
  const LayerSnapshot& s = out.solver.snapshots.back();
  out.thickness = h;
  double flux = 0.0;
  for (std::size_t q = 0; q < s.z.size(); ++q) {
    flux += state.phi * s.u[q] * s.weight[q];
    out.z.push_back(s.z[q] / d_si);
    out.u.push_back(s.u[q] / velocity_scale);
    out.I.push_back(s.I[q]);
    out.p.push_back(s.p[q] / pressure_scale);
    out.p_tilde.push_back(s.p[q] / scene.material.E);
    out.mu_local.push_back(s.mu[q]);
    out.Gamma.push_back(s.Gamma[q]);
    out.f_tilde.push_back(s.f_tilde[q]);
    out.A2_over_p.push_back(s.A2_over_p[q]);
    out.A_tilde.push_back(scene.shaking.amplitude_at(0.0, s.z[q]) / d_si);  // what the law was given
    out.mu_s_ratio.push_back(s.mu_s_ratio[q]);
  }
  out.flux = flux / (d_si * velocity_scale);
  out.surface_velocity = solver.velocity(std::max(0.0, h - 1.0) * d_si) / velocity_scale;
  out.flowing = out.surface_velocity > 0.01;
  out.Theta = s.Theta;
  return out;
}

}  // namespace

InclinePrediction predict_incline(const InclineState& state, const rheology::VibrationLaw& law) {
  return solve_incline(state, law);
}

InclinePrediction predict_incline(const InclineState& state, const rheology::TemperatureLaw& law) {
  return solve_incline(state, law);
}

}  // namespace vibrheo::fem
