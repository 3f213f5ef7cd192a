#pragma once
/// \file shear_cell.hpp
/// The paper's experiment: polydisperse spheres sheared between rough walls,
/// periodic in x and y, the top wall under a fixed normal force F_p = p L^2 and
/// moving at velocity v in x, the bottom wall vibrating as A sin(2 pi f t).
///
/// Units: d (mean diameter) = rho (grain density) = p (confining pressure) = 1,
/// so E = 1/p_tilde, time is in d sqrt(rho/p) and forces in p d^2.  The inputs are
/// the paper's groups; docs/dem.md documents the model, the preparation protocol
/// and the outputs.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vibrheo/dem/contact_model.hpp"
#include "vibrheo/dem/height_profiles.hpp"
#include "vibrheo/dem/simulation.hpp"

namespace vibrheo::dem {

struct ShearCellConfig {
  // The paper's groups.
  double I = 1e-3;            ///< target inertial number (v from it and the prepared height)
  double p_tilde = 1e-3;      ///< p/E
  double e_n = 0.5;           ///< normal restitution coefficient
  double A_tilde = 0.0;       ///< vibration amplitude A/d (0: no vibration)
  std::optional<double> Gamma;    ///< peak acceleration ratio (give Gamma or f_tilde with A_tilde > 0)
  std::optional<double> f_tilde;  ///< frequency ratio 2 pi f d sqrt(rho/E)
  double mu_g = 0.0;          ///< grain friction (0: frictionless, no tangential work)
  // The cell.
  std::size_t n_particles = 2000;  ///< flow particles
  double L = 10.0;                 ///< box side in d
  double strain = 2.0;             ///< shear strain to run (v t / H_prepared)
  std::uint64_t seed = 1;
  // Model and numerics.
  std::string contact = "linear";          ///< normal model: "linear" | "hertz"
  std::string damping = "";                ///< "" = "mean_pair" for linear, "per_pair" for hertz
  double steps_per_collision = 100.0;      ///< dt = t_c / steps_per_collision
  double skin = 0.3;                       ///< Verlet skin in d
  double polydispersity = 0.2;             ///< sd of the diameter / d
  double diameter_cut = 2.5;               ///< diameters truncated to d (1 +- cut * sd)
  double wall_spacing = 0.8;               ///< lattice spacing of the wall layers in d
  std::optional<double> top_wall_mass;     ///< default: the sum of its particles' masses
  double samples_per_strain = 400.0;       ///< time-series resolution
  double max_overlap = 0.25;               ///< blow-up threshold on delta / d
  // Preparation.
  double initial_solid_fraction = 0.3;     ///< loose random placement
  double preparation_drag = 0.3;           ///< viscous drag rate during compression [sqrt(p/rho)/d]
  double preparation_max_time = 2000.0;    ///< give up compressing after this time

  /// Throws std::invalid_argument naming the field (as the CLI spells it) and the allowed range.
  void validate() const;
};

/// One sample of the time series (averages over the sample interval).
struct ShearSample {
  std::int64_t step = 0;
  double time = 0.0;
  double strain = 0.0;
  double F_tau = 0.0;        ///< horizontal contact force resisting the top wall (+ = resisting)
  double F_normal = 0.0;     ///< upward contact force on the top wall
  double H = 0.0;            ///< gap between the walls' inner surfaces
  double kinetic_energy = 0.0;
  double coordination = 0.0; ///< contacts per flow particle
  double F_tau_bottom = 0.0; ///< horizontal contact force on the bottom wall (in the flow direction)
};

struct ShearCellSummary {
  double mu = 0.0, mu_stderr = 0.0;
  double I = 0.0;             ///< measured: v d sqrt(rho/p) / <H>
  double H_mean = 0.0;
  double F_normal_mean = 0.0; ///< should equal F_p
  double coordination_mean = 0.0;
  double steady_start_strain = 0.0;
  bool steady_state_reached = false;
  double tau_int_samples = 0.0;
  std::size_t samples_used = 0;
};

/// Steady state by MSER-5 on F_tau, mu = <F_tau>/F_p with a moving-block bootstrap error,
/// I = v / <H> (units d = rho = p = 1): the one summary rule, for our runs and for a peer's series.
ShearCellSummary summarise_samples(const std::vector<ShearSample>& samples, double F_p, double v,
                                   std::uint64_t seed);

/// Thrown when a run blows up: step, particle and what grew.
class BlowUp : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Thrown when the vibration throws the top wall off the packing (the bed more than quadruples its prepared
/// height while no energy or overlap guard tripped): a fluidised, bouncing bed. That is physics, not a
/// numerical fault (a retry repeats it), but it is outside the dense regime whose mu the paper's protocol
/// measures ("very little dilation"), so the run gives no mu.
class Fluidised : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Options of ShearCell::run(): progress reports and checkpoints.
class ShearCell;
struct ShearRunOptions {
  /// Called at every sample with (strain done, strain total, current mu).
  std::function<void(double, double, double)> progress;
  /// Called after every sample with the cell in its current state (e.g. to write snapshots).
  std::function<void(const ShearCell&, const ShearSample&)> on_sample;
  std::string checkpoint_path;           ///< empty: no checkpoints
  double checkpoint_every_strain = 0.0;  ///< write a checkpoint each time this much strain is done
};

class ShearCell {
public:
  explicit ShearCell(ShearCellConfig config);

  /// Loose placement, compression by the top wall under F_p, relaxation.
  void prepare();
  /// Sets the shear going (top wall velocity, linear initial profile, vibration on); run() calls it.
  void start_shear();
  /// Shears to the configured strain (continuing from where a resumed cell stopped).
  void run(const ShearRunOptions& options = ShearRunOptions());
  /// Writes the complete state atomically (temporary file, then rename).
  void save_checkpoint(const std::string& path) const;
  /// Rebuilds a cell from a checkpoint written for `config` (its strain may be larger, to extend a run);
  /// throws std::runtime_error naming the first field that differs, or for a corrupt file.
  static std::unique_ptr<ShearCell> resume(const std::string& path, const ShearCellConfig& config);
  /// Takes a peer engine's shear of this cell (LAMMPS: lammps_engine.hpp) as its own: its samples, step count
  /// and wall time replace the cell's, so that summarise() and the run record treat it as the cell's finished
  /// run; `engine` names it in active_physics() and the record's provenance. The cell must have started its
  /// shear and not run any of it (std::logic_error otherwise).
  void adopt_peer_shear(std::vector<ShearSample> samples, std::int64_t steps, double wall_s, std::string engine);
  /// The engine that sheared the cell: "vibrheo" or the peer's name.
  const std::string& engine() const { return engine_; }
  /// Steady state, mu with its bootstrap error, I from <H>.
  ShearCellSummary summarise() const;
  /// The steady height profiles (velocity, solid fraction, granular temperature) from the snapshots at and
  /// after the summary's steady start (height_profiles.hpp); empty before any shear sample.
  HeightProfile height_profile(const ShearCellSummary& summary) const;
  /// The raw profile blocks (what a record keeps).
  const HeightProfileAccumulator& profile_blocks() const { return profiles_; }

  const ShearCellConfig& config() const { return config_; }
  const std::vector<ShearSample>& samples() const { return samples_; }
  const Simulation& simulation() const { return *sim_; }
  Simulation& simulation() { return *sim_; }

  // Derived numbers, in units d = rho = p = 1.
  double E() const { return 1.0 / config_.p_tilde; }
  double F_p() const { return config_.L * config_.L; }
  double dt() const { return dt_; }
  double collision_time() const { return t_c_; }
  double velocity() const { return v_; }          ///< top wall velocity (after prepare)
  double H_prepared() const { return H_prep_; }
  double frequency() const { return f_; }
  double amplitude() const { return config_.A_tilde; }
  std::size_t n_wall_particles() const;
  double current_H() const;
  std::int64_t shear_steps() const { return shear_steps_; }
  /// Steps that the configured strain takes, and steps per time-series sample.
  std::int64_t shear_total_steps() const;
  std::int64_t sample_interval() const;
  /// Offsets of the walls' inner surfaces from their origins (H = top + offset - bottom - offset).
  double bottom_surface_offset() const { return bottom_surface_; }
  double top_surface_offset() const { return top_surface_; }
  double shear_wall_seconds() const { return shear_wall_s_; }
  double preparation_wall_seconds() const { return prep_wall_s_; }
  /// Human-readable lines: what physics was active and why.
  std::vector<std::string> active_physics() const;

private:
  void build();
  void check_health(const char* phase) const;

  ShearCellConfig config_;
  std::unique_ptr<Simulation> sim_;
  double dt_ = 0.0, t_c_ = 0.0, v_ = 0.0, H_prep_ = 0.0, f_ = 0.0;
  double bottom_surface_ = 0.0, top_surface_ = 0.0;  // offsets of the inner surfaces from the wall origins
  double shear_start_time_ = 0.0;
  bool shear_started_ = false;
  bool prepared_ = false;
  std::int64_t shear_steps_ = 0;
  double shear_wall_s_ = 0.0, prep_wall_s_ = 0.0;
  std::vector<ShearSample> samples_;
  HeightProfileAccumulator profiles_;
  std::string engine_ = "vibrheo";
};

}  // namespace vibrheo::dem
