// Simulation::save / load: the exact dynamic state (particles, walls, neighbour list with its history, clock)
// in the checkpoint's binary layout (binary_io.hpp), for runs that resume bit for bit.
#include <stdexcept>

#include "binary_io.hpp"
#include "vibrheo/dem/simulation.hpp"

namespace vibrheo::dem {

void Simulation::save(std::ostream& out) const {
  const auto& p = particles_;
  binary::put(out, time_);
  binary::put(out, steps_);
  binary::put(out, options_.dt);
  binary::put(out, options_.drag);
  for (const auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.fx, &p.fy, &p.fz, &p.wx, &p.wy, &p.wz, &p.tx,
                        &p.ty, &p.tz, &p.radius, &p.mass, &p.contact_inv_mass})
    binary::put(out, *v);
  binary::put(out, p.body);
  binary::put(out, p.id);
  binary::put<std::uint64_t>(out, p.n_free);
  binary::put<std::uint64_t>(out, walls_.size());
  for (const auto& w : walls_) {
    for (double v : {w.X, w.Y, w.Z, w.VX, w.VY, w.VZ, w.mass, w.external_fz, w.Z0, w.amplitude, w.omega, w.t0, w.Fx,
                     w.Fy, w.Fz})
      binary::put(out, v);
    binary::put(out, static_cast<std::uint8_t>(w.free_z));
  }
  binary::put(out, stats_);
  list_.save(out);
}

void Simulation::load(std::istream& in, int format) {
  auto& p = particles_;
  binary::get(in, time_);
  binary::get(in, steps_);
  binary::get(in, options_.dt);
  binary::get(in, options_.drag);
  for (auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.fx, &p.fy, &p.fz, &p.wx, &p.wy, &p.wz, &p.tx, &p.ty,
                  &p.tz, &p.radius, &p.mass, &p.contact_inv_mass})
    binary::get(in, *v);
  binary::get(in, p.body);
  if (format >= 2) {
    binary::get(in, p.id);
  } else {
    // Written before particles were reordered: the index is the identity.
    p.id.resize(p.body.size());
    for (std::size_t i = 0; i < p.id.size(); ++i) p.id[i] = static_cast<std::uint32_t>(i);
  }
  std::uint64_t n_free = 0, n_walls = 0;
  binary::get(in, n_free);
  p.n_free = n_free;
  binary::get(in, n_walls);
  if (n_walls != walls_.size()) throw std::runtime_error("checkpoint: wall count differs from the configuration");
  for (auto& w : walls_) {
    for (double* v : {&w.X, &w.Y, &w.Z, &w.VX, &w.VY, &w.VZ, &w.mass, &w.external_fz, &w.Z0, &w.amplitude, &w.omega,
                      &w.t0, &w.Fx, &w.Fy, &w.Fz})
      binary::get(in, *v);
    std::uint8_t free_z = 0;
    binary::get(in, free_z);
    w.free_z = free_z != 0;
  }
  binary::get(in, stats_);
  list_.load(in);
  if (p.x.size() != p.body.size() || p.id.size() != p.body.size() || p.n_free > p.size())
    throw std::runtime_error("checkpoint: inconsistent particle arrays (corrupt file)");
  list_.set_images(box_);
  update_inverse_masses();
  plan_parts();
  // The records: positions as loaded; velocities are re-derived at the next step (free particles in the
  // drift, walls from their state), so the loaded velocities serve until then; the spins likewise.
  use_current_velocities();
}

}  // namespace vibrheo::dem
