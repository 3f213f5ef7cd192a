#include "vibrheo/dem/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "binary_io.hpp"

namespace vibrheo::dem {

Simulation::Simulation(PeriodicBox box, ParticleSystem particles, std::vector<RigidWall> walls,
                       std::unique_ptr<ContactModel> model, SimulationOptions options)
    : box_(box),
      particles_(std::move(particles)),
      walls_(std::move(walls)),
      model_(std::move(model)),
      options_(options),
      list_(options.skin, model_->history_width()) {
  if (!(options_.dt > 0.0)) throw std::invalid_argument("time step must be > 0");
  if (model_->needs_rotation() && !particles_.has_rotation()) particles_.enable_rotation();
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const auto& wall = walls_[w];
    if (wall.ox.size() != wall.count || wall.first + wall.count > particles_.size())
      throw std::invalid_argument("wall " + wall.name + ": particle range and offsets disagree");
    for (std::size_t k = 0; k < wall.count; ++k) {
      const std::size_t i = wall.first + k;
      if (particles_.body[i] != static_cast<std::int32_t>(w))
        throw std::invalid_argument("wall " + wall.name + ": particle body index mismatch");
      // Contact mass of a wall particle: the wall's mass if it moves freely, infinite if prescribed.
      particles_.contact_inv_mass[i] = wall.free_z && wall.mass > 0.0 ? 1.0 / wall.mass : 0.0;
    }
  }
  refresh();
}

void Simulation::set_time(double t, std::int64_t steps) {
  time_ = t;
  steps_ = steps;
}

void Simulation::refresh() {
  place_walls();
  list_.build(particles_, box_);
  compute_forces();
}

void Simulation::place_walls() {
  auto& p = particles_;
  for (const auto& wall : walls_)
    for (std::size_t k = 0; k < wall.count; ++k) {
      const std::size_t i = wall.first + k;
      p.x[i] = wall.X + wall.ox[k];
      p.y[i] = wall.Y + wall.oy[k];
      p.z[i] = wall.Z + wall.oz[k];
      p.vx[i] = wall.VX;
      p.vy[i] = wall.VY;
      p.vz[i] = wall.VZ;
    }
}

void Simulation::maybe_rebuild() {
  if (!list_.needs_rebuild(particles_)) return;
  // Fold positions into the box before binning; walls fold their origin.
  auto& p = particles_;
  for (std::size_t i = 0; i < p.n_free; ++i) {
    p.x[i] = box_.fold_x(p.x[i]);
    p.y[i] = box_.fold_y(p.y[i]);
  }
  for (auto& wall : walls_) {
    wall.X = box_.fold_x(wall.X);
    wall.Y = box_.fold_y(wall.Y);
  }
  place_walls();
  list_.build(p, box_);
}

void Simulation::compute_forces() {
  auto& p = particles_;
  model_->compute(p, list_, box_, options_.dt, stats_);
  // Body forces on free particles.
  const auto& g = options_.gravity;
  const double c = options_.drag;
  if (g[0] != 0.0 || g[1] != 0.0 || g[2] != 0.0 || c != 0.0)
    for (std::size_t i = 0; i < p.n_free; ++i) {
      p.fx[i] += p.mass[i] * (g[0] - c * p.vx[i]);
      p.fy[i] += p.mass[i] * (g[1] - c * p.vy[i]);
      p.fz[i] += p.mass[i] * (g[2] - c * p.vz[i]);
    }
  for (auto& wall : walls_) {
    double Fx = 0.0, Fy = 0.0, Fz = 0.0;
    for (std::size_t i = wall.first; i < wall.first + wall.count; ++i) {
      Fx += p.fx[i];
      Fy += p.fy[i];
      Fz += p.fz[i];
    }
    wall.Fx = Fx;
    wall.Fy = Fy;
    wall.Fz = Fz;
  }
}

void Simulation::kick(double h, bool with_rotation) {
  auto& p = particles_;
  for (std::size_t i = 0; i < p.n_free; ++i) {
    const double a = h / p.mass[i];
    p.vx[i] += a * p.fx[i];
    p.vy[i] += a * p.fy[i];
    p.vz[i] += a * p.fz[i];
  }
  if (with_rotation && p.has_rotation())
    for (std::size_t i = 0; i < p.n_free; ++i) {
      const double a = h / p.inertia(i);
      p.wx[i] += a * p.tx[i];
      p.wy[i] += a * p.ty[i];
      p.wz[i] += a * p.tz[i];
    }
}

void Simulation::step() {
  auto& p = particles_;
  const double dt = options_.dt, half = 0.5 * dt;
  // First half kick and drift of the free particles.
  kick(half, true);
  for (std::size_t i = 0; i < p.n_free; ++i) {
    p.x[i] += dt * p.vx[i];
    p.y[i] += dt * p.vy[i];
    p.z[i] += dt * p.vz[i];
  }
  // Walls.
  const double t_new = time_ + dt;
  for (auto& wall : walls_) {
    wall.X += dt * wall.VX;
    wall.Y += dt * wall.VY;
    if (wall.free_z) {
      wall.VZ += half * (wall.Fz + wall.external_fz) / wall.mass;
      wall.Z += dt * wall.VZ;
    } else if (wall.amplitude != 0.0) {
      const double phase = wall.omega * (t_new - wall.t0);
      wall.Z = wall.Z0 + wall.amplitude * std::sin(phase);
      wall.VZ = wall.amplitude * wall.omega * std::cos(phase);
    }
  }
  place_walls();
  time_ = t_new;
  ++steps_;
  maybe_rebuild();
  // Velocity-dependent forces (damping, tangential dashpot) are evaluated with a
  // second-order estimate of v(t + dt), v(t + dt/2) + (dt/2) F(t)/m, rather than with
  // the half-step velocity: the latter makes the restitution coefficient an O(dt) error.
  const std::size_t nf = p.n_free;
  saved_vx_.assign(p.vx.begin(), p.vx.begin() + nf);
  saved_vy_.assign(p.vy.begin(), p.vy.begin() + nf);
  saved_vz_.assign(p.vz.begin(), p.vz.begin() + nf);
  kick(half, false);
  compute_forces();
  std::copy(saved_vx_.begin(), saved_vx_.end(), p.vx.begin());
  std::copy(saved_vy_.begin(), saved_vy_.end(), p.vy.begin());
  std::copy(saved_vz_.begin(), saved_vz_.end(), p.vz.begin());
  // Second half kick.
  kick(half, true);
  for (auto& wall : walls_)
    if (wall.free_z) {
      wall.VZ += half * (wall.Fz + wall.external_fz) / wall.mass;
      for (std::size_t i = wall.first; i < wall.first + wall.count; ++i) p.vz[i] = wall.VZ;
    }
}

void Simulation::run(std::int64_t n) {
  for (std::int64_t s = 0; s < n; ++s) step();
}

double Simulation::kinetic_energy() const {
  const auto& p = particles_;
  double e = 0.0;
  for (std::size_t i = 0; i < p.n_free; ++i)
    e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
  if (p.has_rotation())
    for (std::size_t i = 0; i < p.n_free; ++i)
      e += 0.5 * p.inertia(i) * (p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i]);
  return e;
}

}  // namespace vibrheo::dem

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

void Simulation::load(std::istream& in) {
  auto& p = particles_;
  binary::get(in, time_);
  binary::get(in, steps_);
  binary::get(in, options_.dt);
  binary::get(in, options_.drag);
  for (auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.fx, &p.fy, &p.fz, &p.wx, &p.wy, &p.wz, &p.tx, &p.ty,
                  &p.tz, &p.radius, &p.mass, &p.contact_inv_mass})
    binary::get(in, *v);
  binary::get(in, p.body);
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
  if (p.x.size() != p.body.size() || p.n_free > p.size())
    throw std::runtime_error("checkpoint: inconsistent particle arrays (corrupt file)");
}

}  // namespace vibrheo::dem
