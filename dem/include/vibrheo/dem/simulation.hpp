#pragma once
/// \file simulation.hpp
/// The DEM engine: free spheres and rigid walls in a box periodic in x and y,
/// a contact model, a Verlet list, velocity-Verlet time integration.
///
/// A rigid wall is a group of particles that moves as one body: horizontally at a
/// prescribed velocity, and vertically either prescribed (Z = Z0 + A sin(omega t))
/// or integrated under the contact force plus an external force (a load).

#include <array>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "vibrheo/dem/contact_model.hpp"
#include "vibrheo/dem/neighbor_list.hpp"
#include "vibrheo/dem/particles.hpp"

namespace vibrheo::dem {

struct RigidWall {
  std::string name;
  std::size_t first = 0, count = 0;        ///< its particles: [first, first + count)
  std::vector<double> ox, oy, oz;          ///< particle offsets from the wall's origin
  double X = 0.0, Y = 0.0, Z = 0.0;        ///< origin
  double VX = 0.0, VY = 0.0, VZ = 0.0;     ///< velocity (VX, VY prescribed)
  double mass = 0.0;                       ///< body mass (integrated z motion)
  bool free_z = false;                     ///< integrate Z; otherwise prescribed
  double external_fz = 0.0;                ///< applied force in z (free_z), e.g. -F_p
  double Z0 = 0.0, amplitude = 0.0, omega = 0.0, t0 = 0.0;  ///< prescribed Z = Z0 + amplitude sin(omega (t - t0))
  double Fx = 0.0, Fy = 0.0, Fz = 0.0;     ///< contact force on the wall after the last step
};

struct SimulationOptions {
  double dt = 0.0;
  double skin = 0.3;
  std::array<double, 3> gravity{0.0, 0.0, 0.0};
  double drag = 0.0;  ///< viscous drag rate on free particles, F = -drag m v (preparation only)
};

/// Wall time spent in each phase of step(), accumulated since construction (for profiles).
struct PhaseTimes {
  double integrate = 0.0;  ///< kicks, drift, predictor, walls
  double neighbor = 0.0;   ///< list rebuilds (folding, binning, building)
  double force = 0.0;      ///< contact and body forces, wall sums
};

class Simulation {
public:
  /// Wall particles must already be in `particles` (body index = wall index) and listed in `walls`.
  Simulation(PeriodicBox box, ParticleSystem particles, std::vector<RigidWall> walls,
             std::unique_ptr<ContactModel> model, SimulationOptions options);

  /// One velocity-Verlet step.
  void step();
  /// n steps.
  void run(std::int64_t n);

  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }
  double dt() const { return options_.dt; }
  void set_dt(double dt) { options_.dt = dt; }
  void set_drag(double drag) { options_.drag = drag; }
  /// Changes the Verlet skin (the list is rebuilt at the next step).
  void set_skin(double skin);
  void set_time(double t, std::int64_t steps);

  const PeriodicBox& box() const { return box_; }
  ParticleSystem& particles() { return particles_; }
  const ParticleSystem& particles() const { return particles_; }
  std::vector<RigidWall>& walls() { return walls_; }
  const std::vector<RigidWall>& walls() const { return walls_; }
  const ContactModel& model() const { return *model_; }
  const ContactStats& contact_stats() const { return stats_; }
  NeighborList& neighbor_list() { return list_; }
  const NeighborList& neighbor_list() const { return list_; }

  const PhaseTimes& phase_times() const { return phase_times_; }
  /// Translational + rotational kinetic energy of the free particles.
  double kinetic_energy() const;
  /// Exact dynamic state (particles, walls, list, clock), for checkpoints. load() expects a
  /// Simulation built from the same configuration.
  void save(std::ostream& out) const;
  void load(std::istream& in);
  /// Re-places wall particles from their walls' state (after changing a wall by hand)
  /// and recomputes forces so that the next step starts consistently.
  void refresh();

private:
  void place_walls();
  /// v += h F/m for the free particles, and w += h T/I when rotation is on.
  void kick(double h);
  /// w += h T/I for the free particles (nothing without rotation).
  void kick_rotation(double h);
  /// 1/m of the free particles, from their masses.
  void update_inverse_masses();
  /// Contact and body forces from the positions and the velocities in pos4_ and vel4_.
  void compute_forces();
  /// Rebuilds the list if some particle (or wall) moved more than skin/2 since the last build;
  /// `free_disp2` is the largest squared displacement of a free particle, found during the drift.
  void maybe_rebuild(double free_disp2);
  void rebuild_list();
  /// Packs all particles with their current velocities (forces at the current state, outside a step).
  void use_current_velocities();

  PeriodicBox box_;
  ParticleSystem particles_;
  std::vector<RigidWall> walls_;
  std::unique_ptr<ContactModel> model_;
  SimulationOptions options_;
  NeighborList list_;
  ContactStats stats_;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  /// Packed records for the force kernel: (x, y, z, radius) and (vx, vy, vz, contact 1/m), where the
  /// velocity is the one the dashpots see: v(t + dt/2) + (dt/2) F(t)/m for free particles, the wall's for walls.
  std::vector<double> pos4_, vel4_;
  /// Writes the records of particles [first, last) from the arrays (velocities as they are).
  void pack(std::size_t first, std::size_t last);
  /// Writes only their position records.
  void pack_positions(std::size_t first, std::size_t last);
  std::vector<double> inv_mass_;                 ///< 1/m of the free particles
  ContactWorkspace workspace_;
  PhaseTimes phase_times_;
};

}  // namespace vibrheo::dem
