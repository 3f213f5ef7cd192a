#pragma once
/// \file particles.hpp
/// Spheres in a box periodic in x and y, stored as structure of arrays.
///
/// Free (flow) particles come first, [0, n_free); the particles of rigid bodies
/// (walls) follow, each body a contiguous range.  A wall particle carries its
/// body's velocity and, for contacts, its body's inverse mass (0 for a body whose
/// motion is prescribed), as LAMMPS does for frozen and rigid particles.

#include <cmath>
#include <cstdint>
#include <vector>

namespace vibrheo::dem {

/// Periodic in x and y with side lengths Lx, Ly; z is bounded by walls.
struct PeriodicBox {
  double Lx = 1.0, Ly = 1.0;
  /// Minimum-image displacement components.
  double wrap_dx(double dx) const { return dx - Lx * std::nearbyint(dx / Lx); }
  double wrap_dy(double dy) const { return dy - Ly * std::nearbyint(dy / Ly); }
  /// Maps a coordinate into [0, L).
  double fold_x(double x) const;
  double fold_y(double y) const;
};

struct ParticleSystem {
  // positions, velocities, forces
  std::vector<double> x, y, z, vx, vy, vz, fx, fy, fz;
  // angular velocities and torques: sized only when rotation is on (friction)
  std::vector<double> wx, wy, wz, tx, ty, tz;
  std::vector<double> radius, mass;
  /// 1/m for free particles; 1/M_body (0 if prescribed) for wall particles: used for m_eff.
  std::vector<double> contact_inv_mass;
  /// -1 for a free particle, otherwise the index of its rigid body.
  std::vector<std::int32_t> body;
  /// Identity of each particle: its index when it was added. The engine reorders the free particles
  /// (in cell order, at list builds); outputs that follow particles use the id, not the index.
  std::vector<std::uint32_t> id;
  std::size_t n_free = 0;

  std::size_t size() const { return x.size(); }
  /// Appends a particle (velocity 0); returns its index.
  std::size_t add(double px, double py, double pz, double r, double m, std::int32_t body_index);
  /// Reorders the free particles: the particle at index k becomes order[k] of before (a permutation
  /// of [0, n_free)). Wall particles keep their places.
  void permute_free(const std::vector<std::uint32_t>& order);
  /// Allocates angular velocity and torque arrays (zero).
  void enable_rotation();
  bool has_rotation() const { return !wx.empty(); }
  /// Moment of inertia of particle i, (2/5) m r^2.
  double inertia(std::size_t i) const { return 0.4 * mass[i] * radius[i] * radius[i]; }
};

}  // namespace vibrheo::dem
