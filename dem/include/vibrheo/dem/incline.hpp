#pragma once
/// \file incline.hpp
/// A gravity-driven granular layer on a vibrated incline: the shear cell's grains and contact model, periodic
/// in x and y, over a rough base of glued grains (the shear cell's bottom wall), with a free surface. The
/// frame is the incline's: x downslope, z normal to the base, gravity g (sin theta, 0, -cos theta). The base
/// vibrates normal to itself as A sin(2 pi f t).
///
/// Units: d (mean diameter) = rho (grain density) = g = 1, so that time is in sqrt(d/g), velocities in
/// sqrt(g d), pressures in rho g d, and the grains' stiffness is E_tilde = E / (rho g d). The shaking is
/// given as Gamma_g = A (2 pi f)^2 / g or as the paper's f_tilde = 2 pi f d sqrt(rho/E). docs/dem.md,
/// "The incline", documents the preparation, the observables and their definitions.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vibrheo/dem/height_profiles.hpp"
#include "vibrheo/dem/profile_analysis.hpp"
#include "vibrheo/dem/shear_cell.hpp"
#include "vibrheo/dem/simulation.hpp"

namespace vibrheo::dem {

struct InclineConfig {
  double theta_deg = 20.0;    ///< tilt of the base [degrees]
  double height = 20.0;       ///< layer height [d]: grains of volume phi_ref L^2 height, phi_ref = 0.6
  double E_tilde = 1e4;       ///< E / (rho g d): the grains' stiffness in gravity units
  double e_n = 0.5;
  double A_tilde = 0.0;       ///< base amplitude A / d (0: a fixed base)
  std::optional<double> Gamma_g;  ///< A (2 pi f)^2 / g (give Gamma_g or f_tilde with A_tilde > 0)
  std::optional<double> f_tilde;  ///< 2 pi f d sqrt(rho / E)
  double mu_g = 0.0;          ///< grain friction (0: frictionless)
  double L = 10.0;            ///< box side [d]
  double time = 500.0;        ///< flow time after the tilt [sqrt(d/g)]
  std::uint64_t seed = 1;
  std::string contact = "linear";
  std::string damping = "";
  double steps_per_collision = 100.0;
  double skin = 0.3;
  double polydispersity = 0.2;
  double diameter_cut = 2.5;
  double wall_spacing = 0.8;
  double samples_per_time = 2.0;  ///< time-series samples per sqrt(d/g)
  double max_overlap = 0.25;
  double initial_solid_fraction = 0.3;
  double preparation_drag = 0.3;  ///< drag rate while the grains settle [sqrt(g/d)]
  double preparation_max_time = 2000.0;

  /// The solid fraction that turns `height` into a grain volume.
  static constexpr double phi_ref = 0.6;
  /// Throws std::invalid_argument naming the field (as the CLI spells it) and the allowed range.
  void validate() const;
};

/// One sample of the time series (instantaneous at the sample's step, except the base forces: averages).
struct InclineSample {
  std::int64_t step = 0;
  double time = 0.0;          ///< since the tilt
  double flux = 0.0;          ///< Q = sum V_i vx_i / L^2 [d sqrt(g d)]: the volume flux per unit width
  double kinetic_energy = 0.0;
  double z_mean = 0.0;        ///< the grains' mean height above the base's surface [d]
  double F_base_x = 0.0;      ///< contact force of the grains on the base, downslope (mean over the interval)
  double F_base_z = 0.0;      ///< the same, normal to the base, into it (+: the grains press on it)
};

struct InclineSummary {
  double flux = 0.0, flux_stderr = 0.0;   ///< steady Q and its moving-block bootstrap error
  double steady_start_time = 0.0;
  bool steady_state_reached = false;
  std::size_t samples_used = 0;
  double tau_int_samples = 0.0;
  /// <F_base_x> / <F_base_z>: tan theta in a steady flow (the layer's momentum balance).
  double base_friction = 0.0;
  double H_mean = 0.0;          ///< the free surface: where phi falls through half of phi_bulk [d]
  double phi_bulk = 0.0;        ///< the median solid fraction over the bins holding grains
  double surface_velocity = 0.0;  ///< <v_x> one d below the free surface [sqrt(g d)]
  double base_velocity = 0.0;   ///< <v_x> in the first bin above the base (slip)
  /// The grains move: surface_velocity above 0.01 sqrt(g d) (one d in 100 time units).
  bool flowing = false;
  HeightProfile profile;        ///< steady velocity, solid fraction and temperature profiles
};

/// Thrown when the layer keeps accelerating: the tilt is steeper than any steady flow of these grains.
class Accelerating : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class Incline;
struct InclineRunOptions {
  /// Called at every sample with (time done, time total, current flux).
  std::function<void(double, double, double)> progress;
  std::string checkpoint_path;       ///< empty: no checkpoints
  double checkpoint_every_time = 0.0;  ///< write a checkpoint each time this much flow time is done
};

class Incline {
public:
  explicit Incline(InclineConfig config);

  /// Loose placement, settling under gravity normal to the base with drag, relaxation without.
  void prepare();
  /// Tilts gravity and starts the base's vibration; run() calls it.
  void start_flow();
  /// Flows to the configured time (continuing a resumed run).
  void run(const InclineRunOptions& options = InclineRunOptions());
  void save_checkpoint(const std::string& path) const;
  /// Rebuilds an incline from a checkpoint written for `config` (its time may be larger, to extend a run);
  /// std::runtime_error naming the first field that differs, or for a corrupt file.
  static std::unique_ptr<Incline> resume(const std::string& path, const InclineConfig& config);
  /// Steady state by MSER-5 on Q, the flux with its error, the base friction, the profiles and the surface.
  InclineSummary summarise() const;

  const InclineConfig& config() const { return config_; }
  const std::vector<InclineSample>& samples() const { return samples_; }
  const Simulation& simulation() const { return *sim_; }
  Simulation& simulation() { return *sim_; }
  double dt() const { return dt_; }
  double frequency() const { return f_; }
  double theta() const;  ///< [rad]
  std::size_t n_particles() const { return sim_->particles().n_free; }
  std::size_t n_base_particles() const { return sim_->particles().size() - sim_->particles().n_free; }
  std::int64_t flow_steps() const { return flow_steps_; }
  std::int64_t flow_total_steps() const;
  std::int64_t sample_interval() const;
  double flow_wall_seconds() const { return flow_wall_s_; }
  double preparation_wall_seconds() const { return prep_wall_s_; }
  /// The base's inner surface (its grains' tops) at the current time.
  double base_surface() const;
  /// Human-readable lines: what physics was active and why.
  std::vector<std::string> active_physics() const;

private:
  void build();
  void check_health(const char* phase) const;
  InclineSample sample_now(double Fx_sum, double Fz_sum, std::int64_t n) const;

  InclineConfig config_;
  std::unique_ptr<Simulation> sim_;
  double dt_ = 0.0, t_c_ = 0.0, f_ = 0.0, base_offset_ = 0.0, flow_start_time_ = 0.0;
  double flow_wall_s_ = 0.0, prep_wall_s_ = 0.0;
  bool prepared_ = false, flow_started_ = false;
  std::int64_t flow_steps_ = 0;
  std::vector<InclineSample> samples_;
  HeightProfileAccumulator profiles_;
};

/// The steady velocity profile's shape: u(z) = u_0 + a [h^n - (h - z)^n] fitted by least squares over the
/// bins 1 <= z <= h - 1 (h the free surface), the exponent n by golden-section search in [0.5, 3]. A
/// Bagnold profile (GDR MiDi 2004; Silbert et al. 2001) has n = 3/2, a linear one n = 1.
struct ProfileShape {
  double exponent = 0.0;
  double u_slip = 0.0, amplitude = 0.0;
  double rms_relative = 0.0;          ///< rms residual / surface velocity, at the best exponent
  double rms_relative_bagnold = 0.0;  ///< the same with n fixed at 3/2
  double rms_relative_linear = 0.0;   ///< the same with n fixed at 1
  std::size_t bins = 0;
  /// The bins fitted (their heights) and the two fitted profiles there: at the best exponent and at 3/2.
  std::vector<double> z, u_fit, u_bagnold;
};
/// std::runtime_error when fewer than 4 bins lie between 1 and h - 1 or the surface does not move.
ProfileShape fit_profile_shape(const HeightProfile& profile, double h, double surface_velocity);

/// What a layer's steady profile says: how far the base's agitation reaches (T and T_inst fitted as
/// far + excess exp(-(z - z_min) / length) between `wall_layer` d above the base and `wall_layer` d below the
/// surface; profile_analysis.hpp) and, for a flowing layer, the velocity profile's shape.
struct InclineProfileAnalysis {
  ExponentialDecay T_decay, T_inst_decay;
  double fit_from = 0.0, fit_to = 0.0;
  std::optional<ProfileShape> shape;
  std::string shape_note;  ///< why there is no shape, when there is none
};
InclineProfileAnalysis analyse_incline_profile(const HeightProfile& profile, double H_mean, double surface_velocity,
                                               bool flowing, double wall_layer = 2.0);

}  // namespace vibrheo::dem
