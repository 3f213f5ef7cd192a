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
  /// Threads inside the run (>= 1). The free particles are split into that many z-slabs of equal list
  /// work; each thread integrates its slab and computes the forces of its rows of the half list.
  int threads = 1;
  /// Reorder the free particles in cell order (z-major) at every list build: neighbours become neighbours
  /// in memory, and the threads' slabs share only a thin boundary layer. The list build carries the
  /// tangential springs of frictional pairs through the reorder.
  bool cell_order = true;
};

/// Wall time spent in each phase of step(), accumulated since construction (for profiles).
struct PhaseTimes {
  double integrate = 0.0;  ///< kicks, drift, predictor, walls
  double neighbor = 0.0;   ///< list rebuilds (folding, binning, building)
  double force = 0.0;      ///< contact and body forces, wall sums
  double wait = 0.0;       ///< waiting for the other threads at the step's barriers (threads > 1)
};

class WorkerTeam;

/// The thread count `--threads auto` chooses for a run of `n_particles` (walls included): one thread per
/// `particles_per_thread_auto` particles, at most one per core this process may run on (its CPU affinity,
/// so a run pinned to one core, as a sweep's workers are, stays on one thread). The threshold is the
/// crossover measured by bench/threads on the development machine (docs/performance.md).
int auto_threads(std::size_t n_particles);
inline constexpr std::size_t particles_per_thread_auto = 2000;

class Simulation {
public:
  /// Wall particles must already be in `particles` (body index = wall index) and listed in `walls`.
  Simulation(PeriodicBox box, ParticleSystem particles, std::vector<RigidWall> walls,
             std::unique_ptr<ContactModel> model, SimulationOptions options);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  /// One velocity-Verlet step.
  void step();
  /// n steps.
  void run(std::int64_t n);

  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }
  double dt() const { return options_.dt; }
  void set_dt(double dt) { options_.dt = dt; }
  void set_drag(double drag) { options_.drag = drag; }
  /// Changes the body force per unit mass on the free particles (from the next force evaluation).
  void set_gravity(const std::array<double, 3>& g) { options_.gravity = g; }
  const std::array<double, 3>& gravity() const { return options_.gravity; }
  /// Changes the Verlet skin (the list is rebuilt at the next step).
  void set_skin(double skin);
  /// Changes the number of threads (>= 1); the results agree with one thread to round-off.
  void set_threads(int threads);
  int threads() const { return options_.threads; }
  /// True when the free particles are kept in cell order (see SimulationOptions::cell_order).
  bool reorders_particles() const;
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

  /// Phase times of the whole step as thread 0 sees it (its waits included in the phases they end).
  const PhaseTimes& phase_times() const { return phase_times_; }
  /// Each thread's own work and waits (since the last set_threads), for profiles of the threads.
  std::vector<PhaseTimes> thread_phase_times() const;
  /// Translational + rotational kinetic energy of the free particles.
  double kinetic_energy() const;
  /// The translational part alone.
  double translational_kinetic_energy() const;
  /// Exact dynamic state (particles, walls, list, clock), for checkpoints. load() expects a
  /// Simulation built from the same configuration; `format` 1 is the layout before particle ids
  /// (identity order), 2 the current one.
  void save(std::ostream& out) const;
  void load(std::istream& in, int format = 2);
  /// Re-places wall particles from their walls' state (after changing a wall by hand)
  /// and recomputes forces so that the next step starts consistently.
  void refresh();

private:
  /// What one thread of the team owns: the free particles (and rows of the half list) [row_begin,
  /// row_end), and the buffers its force pass writes. Thread 0 writes the particles' force arrays, thread
  /// t > 0 its own buffers; the pairs of rows [row_begin, row_end) reach free particles below `reach`
  /// (>= row_end) and the walls flagged in `touches_wall`, so only those ranges are zeroed and summed.
  struct ThreadPart {
    std::size_t row_begin = 0, row_end = 0, reach = 0;
    std::size_t boundary_end = 0, boundary_reach = 0;  ///< direct mode: boundary rows [row_begin, boundary_end)
    std::vector<char> touches_wall;
    DisplacementBox moved;  ///< displacements since the list build (its free particles and walls) this step
    PhaseTimes times;    ///< this thread's work and waits
    double busy_at_plan = 0.0;  ///< times.integrate + times.force at the last plan (load balance)
    ContactStats stats;
    ContactWorkspace workspace;
    std::vector<double> fx, fy, fz, tx, ty, tz;  ///< force and torque buffers (t > 0)
  };

  void place_walls();
  /// Moves wall w to time t_new (prescribed or integrated), places and packs its particles.
  void move_wall(std::size_t w, double t_new, double dt);
  /// Adds wall w's displacement since the list was built (its particles move as one) to `box`.
  void add_wall_displacement(std::size_t w, DisplacementBox& box) const;
  /// 1/m of the free particles, from their masses.
  void update_inverse_masses();
  /// Thread t's half of the drift: half kick, drift, predictor and records of its free particles, and
  /// its walls' motion; sets parts_[t].moved.
  void drift_part(int t, double t_new);
  /// Thread t's forces: zeroes what its rows touch, then adds their contact forces (in direct mode, of
  /// its interior rows only).
  void force_part(int t);
  /// Adds the contact forces of rows [row_begin, row_end) to the particles' arrays or to thread t's buffers.
  void force_pass(int t, std::size_t row_begin, std::size_t row_end, bool own_arrays);
  /// After every force pass: thread t sums the buffers into its own particles and walls, adds body
  /// forces, and finishes its walls' force sums.
  void finish_forces_part(int t);
  /// v += h F/m (and w += h T/I) for thread t's free particles; its free-z walls' velocities.
  void kick_part(int t, double h);
  /// w += h T/I for free particles [first, last) (nothing without rotation).
  void kick_rotation(double h, std::size_t first, std::size_t last);
  /// The owner of wall w (the thread that moves it and sums its force).
  int wall_owner(std::size_t w) const { return wall_owner_[w]; }
  /// Contact and body forces from the positions and the velocities in pos4_ and vel4_ (all threads).
  void compute_forces();
  void merge_stats();
  /// Zeroes the particles' forces (and torques) of [first, last).
  void zero_forces(std::size_t first, std::size_t last);
  /// Adds thread buffer `src` to the particles' forces (and torques) over [first, last).
  void add_buffer(const ThreadPart& src, std::size_t first, std::size_t last);
  void rebuild_list();
  /// Reorders the free particles in cell order (before a build).
  /// Reorders the free particles; true when the order changed (order_ then maps new indices to old).
  bool sort_free_particles();
  /// Splits the rows among the threads (after every build or load): the four stages below.
  void plan_parts();
  /// Each thread's share of the list entries, from its measured speed since the last plan.
  void rebalance_shares();
  /// The threads' row ranges at those shares, what each range's pairs reach and which walls they touch.
  void cut_slabs();
  /// Direct mode (threads write the force arrays, boundary layers into buffers) when no two threads can write
  /// one particle, else buffer mode; sizes the buffers.
  void choose_write_mode();
  /// Each wall to the first thread whose rows touch it.
  void assign_wall_owners();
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
  std::vector<double> pos4_, vel4_, spin4_;
  /// Writes the records of particles [first, last) from the arrays (velocities as they are).
  void pack(std::size_t first, std::size_t last);
  /// Writes only their position records.
  void pack_positions(std::size_t first, std::size_t last);
  /// Writes only their spin records (wx, wy, wz, radius), when the grains rotate.
  void pack_spins(std::size_t first, std::size_t last);
  std::vector<double> inv_mass_;                 ///< 1/m of the free particles
  std::vector<double> inv_inertia_;              ///< their 1/I (rotation only)
  std::unique_ptr<WorkerTeam> team_;
  std::vector<ThreadPart> parts_;
  std::vector<int> wall_owner_;
  std::vector<double> share_;                     ///< each thread's share of the list entries (load balance)
  std::int64_t steps_since_plan_ = 0;             ///< steps since the slabs were last re-cut (load balance)
  std::int64_t team_steps_ = 0;                   ///< steps since the team was formed (mean list cost per step)
  bool direct_ = false;                           ///< threads write the force arrays directly (see plan_parts)
  std::vector<std::uint32_t> order_;              ///< scratch of sort_free_particles
  PhaseTimes phase_times_;
};

}  // namespace vibrheo::dem
