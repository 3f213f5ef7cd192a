#pragma once
/// \file layer_1d.hpp
/// A laterally uniform granular layer, resolved in depth: a fault-gouge layer (angle 0) or an infinite
/// slope (angle theta > 0), driven by a top velocity, a top shear stress or gravity alone, shaken from its
/// base. One class in the deal.II tutorial layout (setup_system, assemble, solve, output_results, run).
///
/// z runs from the base (z = 0) to the top (z = h). With overburden p(z) = sigma_top + phi rho_s g cos(theta)
/// (h - z) and the downslope velocity u(z, t):
///
///   phi rho_s du/dt = d tau/dz + phi rho_s [g sin(theta) + a_b(t)],   tau = eta(|du/dz|, p) du/dz,
///   u(0) = 0;  at z = h: tau = 0 (gravity), tau = tau_top (stress) or u = U (velocity).
///
/// With the temperature law (rheology/temperature_law.hpp) the layer carries a second field, the granular
/// temperature Theta = rho_s T / p, with mu = mu(I, Theta, p_tilde) and (ell the law's diffusion length)
///
///   ell^2 d^2 Theta/dz^2 = Theta - Theta_b(I, A(z), f),   Theta(0) = Theta_b + Theta_w(p(0), A(0), f),   dTheta/dz(h) = 0,
///
/// quasi-steady in a transient run (docs/theory.md, "The temperature field in the FEM").
///
/// u is the velocity relative to the base; a_b(t) (optional, transient runs only) is the inertial forcing of a
/// base that accelerates: the slope-parallel ground acceleration taken positive where it drives the layer
/// downslope (the sign convention of Newmark's sliding block, so that both see the same record).

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vibrheo/fem/granular_rheology.hpp"

namespace vibrheo::fem {

enum class LayerDrive { gravity, top_stress, top_velocity };

struct Layer1DScene {
  // geometry and loading (SI)
  double thickness = 0.1;  ///< h [m]
  double angle = 0.0;      ///< theta [rad]
  double sigma_top = 0.0;  ///< normal stress on the top [Pa]
  double gravity = 9.81;   ///< [m/s^2]
  LayerDrive drive = LayerDrive::gravity;
  double top_value = 0.0;  ///< tau_top [Pa] or U [m/s]
  GrainMaterial material;
  GroundMotion shaking;    ///< source at the base (z = 0), distance = z
  /// The temperature law only: the share of its bulk term Theta_v (the bed shaken as a whole) the layer takes, in
  /// [0, 1]; 1 is the law's own shear cell, a field scene sets it from whether its column loses its support
  /// (docs/theory.md, "The temperature law in a field column").
  double bulk_temperature_share = 1.0;
  /// Source terms for a manufactured solution (programmatic only, no scene-file key; empty: none): a body force
  /// per volume [N/m^3] added to the momentum balance, a term added to the temperature's bulk value Theta_b, and one
  /// added to its base value.
  std::function<double(double)> extra_body_force, extra_heat_source;
  double extra_base_temperature = 0.0;
  /// The base's inertial forcing a_b(t) [m/s^2] at times base_acceleration_t [s] (strictly increasing),
  /// linear between samples, 0 outside; empty = none. Transient runs only.
  std::vector<double> base_acceleration_t, base_acceleration;
  // numerics
  unsigned int degree = 2;
  unsigned int cells = 32;
  double grading = 1.0;    ///< cells graded toward the top as z = h (1 - (1 - s)^grading); 1 = uniform
  bool steady = true;      ///< steady Newton solve; otherwise time integration (IDA) to t_end
  double t_end = 1.0;
  double output_every = 0.1;  ///< [s] between profile outputs (transient)
  /// The most profile outputs a transient run keeps (t_end / output_every), checked before the run.
  static constexpr double max_outputs = 1e5;
  double initial_step = 0.0;  ///< [s], 0 = t_end / 1000
  Regularisation regularisation;
  double newton_tolerance = 1e-10;  ///< relative residual
  unsigned int max_newton_iterations = 50;
  /// Steady: solve once more with twice the cells; the change estimates the error (over 10 % the run fails
  /// as "mesh far too coarse", over 1 % it warns). The coarser solution is the one returned.
  bool resolution_check = true;
  /// Throws rheology::InputError naming the scene key.
  void validate() const;
  /// p(z).
  double pressure(double z) const;
  /// a_b(t): the record interpolated linearly, 0 outside it or without one.
  double base_acceleration_at(double t) const;
};

/// One output time of the transient (or the steady state).
struct LayerSnapshot {
  double t = 0.0;
  std::vector<double> z, u, gamma_dot, tau, p, mu, I, Gamma, A2_over_p, f_tilde, mu_s_ratio;
  std::vector<double> well_posedness;  ///< Barker et al.'s C(I) (ill posed where >= 0)
  std::vector<double> Theta;           ///< the granular temperature (the temperature law; empty otherwise)
  std::vector<double> weight;          ///< quadrature weight of each point [m]
};

struct LayerHistoryRow {
  double t = 0.0;
  double slip_rate = 0.0;       ///< u(h) [m/s] (the velocity of the top relative to the base)
  double slip = 0.0;            ///< integral of the slip rate [m]
  /// The bulk's velocity relative to the base [m/s]: the mass-weighted median of u over the layer, which a
  /// plug riding on a basal shear band carries, and which neither a thin sheared skin at the surface nor the
  /// band itself moves. It is the FEM's analogue of Newmark's sliding block (the top, slip_rate, is not where
  /// a shaken slope's surface skin weakens and flows over the layer).
  double bulk_velocity = 0.0;
  double bulk_displacement = 0.0;  ///< integral of bulk_velocity [m]
  double effective_friction = 0.0;  ///< tau / sigma at the base
  double band_width = 0.0;      ///< thickness where gamma_dot > 10 % of its maximum [m]
  bool shaking = false;
};

struct Layer1DResult {
  bool converged = false;
  std::string diagnosis;             ///< why not, when not
  unsigned int newton_iterations = 0;  ///< steady: total over the continuation; transient: IDA's nonlinear iterations
  unsigned int time_steps = 0;
  unsigned int restarts = 0;         ///< transient: IDA restarts at the shaking's switches
  double wall_s = 0.0;
  std::vector<LayerSnapshot> snapshots;
  std::vector<LayerHistoryRow> history;
  std::vector<std::string> active;   ///< what was switched on and why
  /// SUNDIALS' warnings during the transient, one line each ("IDASLS WARNING idaLsPerf: at t = ...: poor
  /// iterative algorithm performance ..."): caught from stderr so that they reach the caller's report.
  std::vector<std::string> solver_messages;
  std::size_t n_dofs = 0;
  double resolution_estimate = 0.0;  ///< steady: ||u_h - u_(h/2)|| / ||u_(h/2)|| (0 without the check)
  /// Largest (over output times) fraction of the layer that flows (I > 1e-6) where C(I) >= 0.
  double ill_posed_flowing_fraction = 0.0;
};

class Layer1D {
public:
  Layer1D(const Layer1DScene& scene, const rheology::VibrationLaw& law);
  /// The layer with the temperature law: Theta is a second field (numerics.regularisation barker_gray refused).
  Layer1D(const Layer1DScene& scene, const rheology::TemperatureLaw& law);
  ~Layer1D();
  /// Solves the scene (steady or transient).
  Layer1DResult run();
  /// The velocity at depth coordinate z of the last solution (finite-element interpolation).
  double velocity(double z) const;
  /// The temperature at z of the last solution (std::logic_error for a gated law's layer).
  double temperature(double z) const;
  /// Relative L2 error of the last solution against u_exact(z) (Gauss quadrature of degree + 3 points).
  template <typename F>
  double relative_l2_error(F&& u_exact) const;
  /// Quadrature points and weights of the error integral (for relative_l2_error).
  void error_quadrature(std::vector<double>& z, std::vector<double>& w) const;
  /// Values of the last solution at those points.
  std::vector<double> values_at(const std::vector<double>& z) const;
  /// The temperature at those points.
  std::vector<double> temperature_values_at(const std::vector<double>& z) const;
  /// Writes DIR/solution-NNNN.vtu for each output time of the last run and DIR/solution.pvd indexing them
  /// (ParaView), atomically; returns the paths.
  std::vector<std::string> write_vtu_series(const std::string& dir) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

template <typename F>
double Layer1D::relative_l2_error(F&& u_exact) const {
  std::vector<double> z, w;
  error_quadrature(z, w);
  const auto uh = values_at(z);
  double e2 = 0.0, n2 = 0.0;
  for (std::size_t q = 0; q < z.size(); ++q) {
    const double ue = u_exact(z[q]);
    e2 += w[q] * (uh[q] - ue) * (uh[q] - ue);
    n2 += w[q] * ue * ue;
  }
  return n2 > 0.0 ? std::sqrt(e2 / n2) : std::sqrt(e2);
}

/// The steady Bagnold velocity of a layer of thickness h on an incline theta with a free surface
/// (sigma_top = 0, gravity drive): u(z) = (2/3)(I_theta/d) sqrt(phi g cos theta) [h^(3/2) - (h - z)^(3/2)],
/// with mu_0(I_theta) = tan theta for the unvibrated law; 0 when tan theta <= mu_s.
double bagnold_velocity(const Layer1DScene& scene, const rheology::VibrationLaw& law, double z);

/// Steady plane shear with gravity (angle 0, a top stress tau over a base at rest, unshaken): tau is uniform,
/// p(z) = sigma_top + phi rho_s g (h - z), the layer flows where tau / p > mu_s and is a plug below;
/// u(z) = int_0^z gamma_dot, gamma_dot = I(tau / p) sqrt(p / rho_s) / d, by composite Gauss quadrature (a 1D
/// reference for any rate law; for the JFP law it matches the closed form of docs/fem.md).
double plane_shear_velocity(const Layer1DScene& scene, const rheology::VibrationLaw& law, double z);

}  // namespace vibrheo::fem
