#include "vibrheo/dem/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "binary_io.hpp"
#include "clock.hpp"
#include "contact_passes.hpp"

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

void Simulation::set_skin(double skin) {
  list_.set_skin(skin);
  options_.skin = skin;
}

void Simulation::set_time(double t, std::int64_t steps) {
  time_ = t;
  steps_ = steps;
}

void Simulation::refresh() {
  update_inverse_masses();
  place_walls();
  rebuild_list();
  use_current_velocities();
  compute_forces();
}

void Simulation::update_inverse_masses() {
  const auto& p = particles_;
  inv_mass_.resize(p.n_free);
  for (std::size_t i = 0; i < p.n_free; ++i) inv_mass_[i] = 1.0 / p.mass[i];
}

void Simulation::use_current_velocities() { pack(0, particles_.size()); }

void Simulation::pack_positions(std::size_t first, std::size_t last) {
  const auto& p = particles_;
  pos4_.resize(4 * p.size());
  for (std::size_t i = first; i < last; ++i) {
    double* q = &pos4_[4 * i];
    q[0] = p.x[i];
    q[1] = p.y[i];
    q[2] = p.z[i];
    q[3] = p.radius[i];
  }
}

void Simulation::pack(std::size_t first, std::size_t last) {
  const auto& p = particles_;
  pack_positions(first, last);
  vel4_.resize(4 * p.size());
  for (std::size_t i = first; i < last; ++i) {
    double* v = &vel4_[4 * i];
    v[0] = p.vx[i];
    v[1] = p.vy[i];
    v[2] = p.vz[i];
    v[3] = p.contact_inv_mass[i];
  }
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

void Simulation::rebuild_list() {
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
  // Folding moved the particles: repack the positions (the velocity records stay as they are).
  pack_positions(0, p.size());
}

void Simulation::maybe_rebuild(double free_disp2) {
  const double limit = 0.25 * list_.skin() * list_.skin();  // (skin/2)^2
  bool rebuild = !list_.valid() || free_disp2 > limit;
  // A wall's particles all move with its origin: test one of them.
  const auto& p = particles_;
  for (std::size_t w = 0; w < walls_.size() && !rebuild; ++w) {
    if (walls_[w].count == 0) continue;
    const std::size_t i = walls_[w].first;
    const double dx = p.x[i] - list_.built_x()[i], dy = p.y[i] - list_.built_y()[i],
                 dz = p.z[i] - list_.built_z()[i];
    rebuild = dx * dx + dy * dy + dz * dz > limit;
  }
  if (rebuild) rebuild_list();
}

void Simulation::compute_forces() {
  auto& p = particles_;
  std::fill(p.fx.begin(), p.fx.end(), 0.0);
  std::fill(p.fy.begin(), p.fy.end(), 0.0);
  std::fill(p.fz.begin(), p.fz.end(), 0.0);
  if (p.has_rotation()) {
    std::fill(p.tx.begin(), p.tx.end(), 0.0);
    std::fill(p.ty.begin(), p.ty.end(), 0.0);
    std::fill(p.tz.begin(), p.tz.end(), 0.0);
  }
  ForcePass pass;
  pass.particles = &p;
  pass.pos4 = pos4_.data();
  pass.vel4 = vel4_.data();
  pass.Lx = box_.Lx;
  pass.Ly = box_.Ly;
  pass.list = &list_;
  pass.dt = options_.dt;
  pass.row_begin = 0;
  pass.row_end = p.size();
  pass.fx = p.fx.data();
  pass.fy = p.fy.data();
  pass.fz = p.fz.data();
  if (p.has_rotation()) {
    pass.tx = p.tx.data();
    pass.ty = p.ty.data();
    pass.tz = p.tz.data();
  }
  pass.workspace = &workspace_;
  stats_ = ContactStats{};
  model_->compute(pass, stats_);
  // Body forces on free particles (the drag sees the same velocities as the dashpots).
  const auto& g = options_.gravity;
  const double c = options_.drag;
  if (g[0] != 0.0 || g[1] != 0.0 || g[2] != 0.0 || c != 0.0)
    for (std::size_t i = 0; i < p.n_free; ++i) {
      p.fx[i] += p.mass[i] * (g[0] - c * vel4_[4 * i]);
      p.fy[i] += p.mass[i] * (g[1] - c * vel4_[4 * i + 1]);
      p.fz[i] += p.mass[i] * (g[2] - c * vel4_[4 * i + 2]);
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

void Simulation::kick_rotation(double h) {
  auto& p = particles_;
  if (!p.has_rotation()) return;
  for (std::size_t i = 0; i < p.n_free; ++i) {
    const double a = h / p.inertia(i);
    p.wx[i] += a * p.tx[i];
    p.wy[i] += a * p.ty[i];
    p.wz[i] += a * p.tz[i];
  }
}

void Simulation::kick(double h) {
  auto& p = particles_;
  const std::size_t nf = p.n_free;
  double* vx = p.vx.data();
  double* vy = p.vy.data();
  double* vz = p.vz.data();
  const double* fx = p.fx.data();
  const double* fy = p.fy.data();
  const double* fz = p.fz.data();
  const double* inv_m = inv_mass_.data();
  for (std::size_t i = 0; i < nf; ++i) {
    const double a = h * inv_m[i];
    vx[i] += a * fx[i];
    vy[i] += a * fy[i];
    vz[i] += a * fz[i];
  }
  kick_rotation(h);
}

void Simulation::step() {
  auto& p = particles_;
  const double dt = options_.dt, half = 0.5 * dt;
  const std::size_t nf = p.n_free;
  const double t_start = monotonic_seconds();
  // Free particles, in one pass: half kick, drift, and the velocity the dashpots will see,
  // v(t + dt/2) + (dt/2) F(t)/m, a second-order estimate of v(t + dt). (The half-step velocity
  // itself would make the restitution coefficient an O(dt) error.) The pass also finds the largest
  // displacement since the list was built.
  kick_rotation(half);
  double free_disp2 = 0.0;
  {
    const bool have_reference = list_.valid();
    simd::DriftArrays a{p.x.data(),
                        p.y.data(),
                        p.z.data(),
                        p.vx.data(),
                        p.vy.data(),
                        p.vz.data(),
                        p.fx.data(),
                        p.fy.data(),
                        p.fz.data(),
                        inv_mass_.data(),
                        p.radius.data(),
                        p.contact_inv_mass.data(),
                        have_reference ? list_.built_x().data() : p.x.data(),
                        have_reference ? list_.built_y().data() : p.y.data(),
                        have_reference ? list_.built_z().data() : p.z.data(),
                        pos4_.data(),
                        vel4_.data()};
    free_disp2 = simd::kick_drift_pack(a, nf, dt);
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
  for (const auto& wall : walls_) pack(wall.first, wall.first + wall.count);
  time_ = t_new;
  ++steps_;
  const double t_drifted = monotonic_seconds();
  maybe_rebuild(free_disp2);
  const double t_listed = monotonic_seconds();
  compute_forces();
  const double t_forced = monotonic_seconds();
  // Second half kick.
  kick(half);
  for (auto& wall : walls_)
    if (wall.free_z) {
      wall.VZ += half * (wall.Fz + wall.external_fz) / wall.mass;
      for (std::size_t i = wall.first; i < wall.first + wall.count; ++i) p.vz[i] = wall.VZ;
    }
  const double t_end = monotonic_seconds();
  phase_times_.integrate += (t_drifted - t_start) + (t_end - t_forced);
  phase_times_.neighbor += t_listed - t_drifted;
  phase_times_.force += t_forced - t_listed;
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
  list_.set_images(box_);
  update_inverse_masses();
  // The records: positions as loaded; velocities are re-derived at the next step (free particles in the
  // drift, walls from their state), so the loaded velocities serve until then.
  pack(0, p.size());
}

}  // namespace vibrheo::dem
