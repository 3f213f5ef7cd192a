#include "vibrheo/dem/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <sched.h>

#include "clock.hpp"
#include "contact_passes.hpp"
#include "worker_team.hpp"

namespace vibrheo::dem {

int auto_threads(std::size_t n_particles) {
  int cores = 1;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) cores = std::max(1, CPU_COUNT(&set));
  const auto wanted = static_cast<int>(std::min<std::size_t>(64, n_particles / particles_per_thread_auto));
  return std::clamp(wanted, 1, cores);
}


Simulation::Simulation(PeriodicBox box, ParticleSystem particles, std::vector<RigidWall> walls,
                       std::unique_ptr<ContactModel> model, SimulationOptions options)
    : box_(box),
      particles_(std::move(particles)),
      walls_(std::move(walls)),
      model_(std::move(model)),
      options_(options),
      list_(options.skin, model_->history_width()) {
  if (!(options_.dt > 0.0)) throw std::invalid_argument("time step must be > 0");
  if (options_.threads < 1) throw std::invalid_argument("threads must be >= 1");
  team_ = std::make_unique<WorkerTeam>(options_.threads);
  parts_.resize(static_cast<std::size_t>(options_.threads));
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

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

void Simulation::set_threads(int threads) {
  if (threads < 1) throw std::invalid_argument("threads must be >= 1");
  if (threads == options_.threads) return;
  team_ = std::make_unique<WorkerTeam>(threads);
  parts_.clear();
  parts_.resize(static_cast<std::size_t>(threads));
  share_.clear();
  team_steps_ = 0;
  steps_since_plan_ = 0;
  options_.threads = threads;
  plan_parts();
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
  inv_inertia_.resize(p.has_rotation() ? p.n_free : 0);
  for (std::size_t i = 0; i < inv_inertia_.size(); ++i) inv_inertia_[i] = 1.0 / p.inertia(i);
}

void Simulation::use_current_velocities() {
  pack(0, particles_.size());
  pack_spins(0, particles_.size());  // the walls' spin records are written here only: they never change
}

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

void Simulation::pack_spins(std::size_t first, std::size_t last) {
  const auto& p = particles_;
  if (!p.has_rotation()) return;
  spin4_.resize(4 * p.size());
  for (std::size_t i = first; i < last; ++i) {
    double* w = &spin4_[4 * i];
    w[0] = p.wx[i];
    w[1] = p.wy[i];
    w[2] = p.wz[i];
    w[3] = p.radius[i];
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

void Simulation::move_wall(std::size_t w, double t_new, double dt) {
  auto& wall = walls_[w];
  auto& p = particles_;
  wall.X += dt * wall.VX;
  wall.Y += dt * wall.VY;
  if (wall.free_z) {
    wall.VZ += 0.5 * dt * (wall.Fz + wall.external_fz) / wall.mass;
    wall.Z += dt * wall.VZ;
  } else if (wall.amplitude != 0.0) {
    const double phase = wall.omega * (t_new - wall.t0);
    wall.Z = wall.Z0 + wall.amplitude * std::sin(phase);
    wall.VZ = wall.amplitude * wall.omega * std::cos(phase);
  }
  for (std::size_t k = 0; k < wall.count; ++k) {
    const std::size_t i = wall.first + k;
    p.x[i] = wall.X + wall.ox[k];
    p.y[i] = wall.Y + wall.oy[k];
    p.z[i] = wall.Z + wall.oz[k];
    p.vx[i] = wall.VX;
    p.vy[i] = wall.VY;
    p.vz[i] = wall.VZ;
  }
  pack(wall.first, wall.first + wall.count);
}

void Simulation::add_wall_displacement(std::size_t w, DisplacementBox& box) const {
  const auto& wall = walls_[w];
  if (wall.count == 0 || !list_.valid()) return;
  const auto& p = particles_;
  const std::size_t i = wall.first;
  box.add(p.x[i] - list_.built_x()[i], p.y[i] - list_.built_y()[i], p.z[i] - list_.built_z()[i]);
}

bool Simulation::reorders_particles() const { return options_.cell_order; }

bool Simulation::sort_free_particles() {
  auto& p = particles_;
  const std::size_t nf = p.n_free;
  if (!reorders_particles() || nf < 2) return false;
  // z-major order: slabs in z are index ranges.
  double r_max = 0.0, z_min = INFINITY, z_max = -INFINITY;
  for (std::size_t i = 0; i < p.size(); ++i) r_max = std::max(r_max, p.radius[i]);
  for (std::size_t i = 0; i < nf; ++i) {
    z_min = std::min(z_min, p.z[i]);
    z_max = std::max(z_max, p.z[i]);
  }
  // Columns of the list's cells in x and y, sheets of a quarter cell in z: the slab boundaries between
  // threads are then a quarter cell sharp (the pairs of one thread reach about one cell into the next
  // slab, rather than up to two with whole-cell layers), and a particle's neighbours still lie within a
  // few thousand indices of it.
  const double cut = 2.0 * r_max + list_.skin();
  const int nx = std::max(1, static_cast<int>(box_.Lx / cut));
  const int ny = std::max(1, static_cast<int>(box_.Ly / cut));
  const int nz = std::max(1, static_cast<int>(4.0 * (z_max - z_min) / cut));
  const double hz = nz > 1 ? (z_max - z_min) / nz : 1.0;
  std::vector<std::uint32_t> key(nf), start(static_cast<std::size_t>(nx) * ny * nz + 1, 0);
  for (std::size_t i = 0; i < nf; ++i) {
    // Positions are folded into [0, L) before the build.
    const int cx = std::min(nx - 1, static_cast<int>(p.x[i] / box_.Lx * nx));
    const int cy = std::min(ny - 1, static_cast<int>(p.y[i] / box_.Ly * ny));
    const int cz = nz > 1 ? std::clamp(static_cast<int>((p.z[i] - z_min) / hz), 0, nz - 1) : 0;
    key[i] = static_cast<std::uint32_t>((cz * ny + cy) * nx + cx);
    ++start[key[i] + 1];
  }
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  // A stable counting sort: particles of one cell keep their relative order, so a settled packing
  // hardly moves between builds.
  order_.resize(nf);
  bool identity = true;
  for (std::size_t i = 0; i < nf; ++i) {
    const std::uint32_t k = start[key[i]]++;
    order_[k] = static_cast<std::uint32_t>(i);
    identity = identity && k == i;
  }
  if (identity) return false;
  p.permute_free(order_);
  // The records of the predicted velocities move with their particles (positions are repacked after the build).
  std::vector<double> v(4 * nf);
  for (std::size_t k = 0; k < nf; ++k)
    for (int c = 0; c < 4; ++c) v[4 * k + c] = vel4_[4 * std::size_t{order_[k]} + c];
  std::copy(v.begin(), v.end(), vel4_.begin());
  update_inverse_masses();
  pack_spins(0, nf);  // the spins as the drift packed them, now in the new order
  return true;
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
  const bool reordered = vel4_.size() == 4 * p.size() && sort_free_particles();
  list_.build(p, box_, reordered ? &order_ : nullptr);
  // Folding moved the particles: repack the positions (the velocity records stay as they are).
  pack_positions(0, p.size());
  plan_parts();
}

void Simulation::plan_parts() {
  rebalance_shares();
  cut_slabs();
  choose_write_mode();
  assign_wall_owners();
}

void Simulation::rebalance_shares() {
  const std::size_t T = parts_.size();
  // Load balance: each thread's share of the list entries follows its measured speed since the last
  // plan (busy time, waits excluded, per share), half-way from the old shares to the ideal ones. Equal
  // shares do not give equal times: the cores of these machines differ (and change speed from minute to
  // minute), and so do the slabs (walls, boundary layers). Thread 0 also rebuilds the list while the others
  // wait: it is charged the rebuilds' mean cost per step (since the team was formed) over the window, not
  // the rebuild that happened to fall in it, which would swing the shares after every build. The slabs are
  // re-cut at every list build and every plan_interval steps in between (step()): at a slow shear the list
  // lasts thousands of steps, too few plans to converge.
  if (share_.size() != T) share_.assign(T, 1.0 / static_cast<double>(T));
  const double window_steps = static_cast<double>(steps_since_plan_);
  steps_since_plan_ = 0;
  {
    std::vector<double> speed(T, 0.0);
    bool measured = true;
    const double list_per_step =
        team_steps_ > 0 ? parts_[0].times.neighbor / static_cast<double>(team_steps_) : 0.0;
    for (std::size_t t = 0; t < T; ++t) {
      const auto& tm = parts_[t].times;
      const double spent = tm.integrate + tm.force;
      const double busy = spent - parts_[t].busy_at_plan + (t == 0 ? list_per_step * window_steps : 0.0);
      measured = measured && busy > 0.0;
      speed[t] = busy > 0.0 ? share_[t] / busy : 0.0;
      parts_[t].busy_at_plan = spent;
    }
    if (measured && T > 1) {
      double sum = 0.0;
      for (double v : speed) sum += v;
      for (std::size_t t = 0; t < T; ++t)
        share_[t] = std::clamp(0.5 * share_[t] + 0.5 * speed[t] / sum, 0.1 / static_cast<double>(T), 1.0);
      double norm = 0.0;
      for (double v : share_) norm += v;
      for (double& v : share_) v /= norm;
    }
  }
}

void Simulation::cut_slabs() {
  const auto& p = particles_;
  const std::size_t nf = p.n_free, T = parts_.size();
  const auto& off = list_.offsets;
  const bool have_list = off.size() == p.size() + 1;
  const std::size_t total = have_list ? off[nf] : 0;
  // Rows split at those shares of the entries, on multiples of 8 so that every slab's drift runs in full
  // SIMD blocks as it does on one thread.
  std::vector<std::size_t> cut(T + 1, 0);
  cut[T] = nf;
  double below = 0.0;
  for (std::size_t t = 1; t < T; ++t) {
    below += share_[t - 1];
    std::size_t r = static_cast<std::size_t>(below * static_cast<double>(nf));
    if (total > 0)
      r = static_cast<std::size_t>(
          std::lower_bound(off.begin(), off.begin() + static_cast<std::ptrdiff_t>(nf),
                           static_cast<std::uint32_t>(below * static_cast<double>(total))) -
          off.begin());
    cut[t] = std::clamp<std::size_t>(r / 8 * 8, cut[t - 1], nf);
  }
  for (std::size_t t = 0; t < T; ++t) {
    auto& part = parts_[t];
    part.row_begin = cut[t];
    part.row_end = cut[t + 1];
    part.reach = part.row_end;
    part.touches_wall.assign(walls_.size(), 0);
    if (have_list)
      for (std::uint32_t k = off[part.row_begin]; k < off[part.row_end]; ++k) {
        const std::uint32_t j = NeighborList::index_of(list_.neighbors[k]);
        if (j < nf)
          part.reach = std::max<std::size_t>(part.reach, j + 1);
        else
          part.touches_wall[static_cast<std::size_t>(p.body[j])] = 1;
      }
  }
}

void Simulation::choose_write_mode() {
  const auto& p = particles_;
  const std::size_t nf = p.n_free, T = parts_.size();
  const auto& off = list_.offsets;
  const bool have_list = off.size() == p.size() + 1;
  // Direct mode: thread t's rows split into a boundary layer [row_begin, boundary_end), whose particles
  // the pairs of thread t - 1 also reach, and the interior beyond. Every thread writes the particles'
  // own force arrays from its interior rows (their pairs reach only particles above the layer), and a
  // small buffer from its boundary rows, which it adds to its slab after the barrier. No two threads write
  // one particle if every boundary (and what its rows reach) lies inside its own slab and every wall is
  // touched by one thread only: true for slabs a few cells thick in cell order. Otherwise the threads
  // t > 0 write whole-size buffers that are summed afterwards (buffer mode).
  direct_ = have_list && T > 1;
  for (std::size_t t = 0; t < T; ++t) {
    auto& part = parts_[t];
    part.boundary_end = t == 0 ? part.row_begin : std::clamp(parts_[t - 1].reach, part.row_begin, part.row_end);
    part.boundary_reach = part.boundary_end;
    if (have_list)
      for (std::uint32_t k = off[part.row_begin]; k < off[part.boundary_end]; ++k) {
        const std::uint32_t j = NeighborList::index_of(list_.neighbors[k]);
        if (j < nf)
          part.boundary_reach = std::max<std::size_t>(part.boundary_reach, j + 1);
        else
          direct_ = false;  // a boundary row touching a wall: the buffer covers free particles only
      }
    if (t > 0 && (parts_[t - 1].reach > part.row_end || part.boundary_reach > part.row_end)) direct_ = false;
  }
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    int touching = 0;
    for (std::size_t t = 0; t < T; ++t) touching += parts_[t].touches_wall[w];
    if (touching > 1) direct_ = false;
  }
  for (std::size_t t = 1; t < T; ++t) {
    auto& part = parts_[t];
    // Buffers indexed by particle (direct mode touches only the boundary layer of them).
    for (auto* v : {&part.fx, &part.fy, &part.fz}) v->resize(p.size());
    if (p.has_rotation())
      for (auto* v : {&part.tx, &part.ty, &part.tz}) v->resize(p.size());
  }
}

void Simulation::assign_wall_owners() {
  const std::size_t T = parts_.size();
  // A wall belongs to the first thread whose rows touch it (thread 0 if none does).
  wall_owner_.assign(walls_.size(), 0);
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (std::size_t t = 0; t < T; ++t)
      if (parts_[t].touches_wall[w]) {
        wall_owner_[w] = static_cast<int>(t);
        break;
      }
}

void Simulation::force_pass(int t, std::size_t row_begin, std::size_t row_end, bool own_arrays) {
  auto& p = particles_;
  auto& part = parts_[static_cast<std::size_t>(t)];
  const bool rot = p.has_rotation();
  ForcePass pass;
  pass.particles = &p;
  pass.pos4 = pos4_.data();
  pass.vel4 = vel4_.data();
  pass.spin4 = spin4_.data();
  pass.Lx = box_.Lx;
  pass.Ly = box_.Ly;
  pass.list = &list_;
  pass.dt = options_.dt;
  pass.row_begin = row_begin;
  pass.row_end = row_end;
  pass.fx = own_arrays ? p.fx.data() : part.fx.data();
  pass.fy = own_arrays ? p.fy.data() : part.fy.data();
  pass.fz = own_arrays ? p.fz.data() : part.fz.data();
  if (rot) {
    pass.tx = own_arrays ? p.tx.data() : part.tx.data();
    pass.ty = own_arrays ? p.ty.data() : part.ty.data();
    pass.tz = own_arrays ? p.tz.data() : part.tz.data();
  }
  pass.workspace = &part.workspace;
  model_->compute(pass, part.stats);
}

void Simulation::force_part(int t) {
  auto& p = particles_;
  const std::size_t ts = static_cast<std::size_t>(t);
  auto& part = parts_[ts];
  const bool rot = p.has_rotation();
  const bool own_arrays = t == 0 || direct_;
  double* fx = own_arrays ? p.fx.data() : part.fx.data();
  double* fy = own_arrays ? p.fy.data() : part.fy.data();
  double* fz = own_arrays ? p.fz.data() : part.fz.data();
  double* tx = rot ? (own_arrays ? p.tx.data() : part.tx.data()) : nullptr;
  double* ty = rot ? (own_arrays ? p.ty.data() : part.ty.data()) : nullptr;
  double* tz = rot ? (own_arrays ? p.tz.data() : part.tz.data()) : nullptr;
  auto zero = [&](std::size_t a, std::size_t b) {
    if (a >= b) return;
    std::fill(fx + a, fx + b, 0.0);
    std::fill(fy + a, fy + b, 0.0);
    std::fill(fz + a, fz + b, 0.0);
    if (rot) {
      std::fill(tx + a, tx + b, 0.0);
      std::fill(ty + a, ty + b, 0.0);
      std::fill(tz + a, tz + b, 0.0);
    }
  };
  // Zero what this thread writes first: in direct mode, from where the thread below stops reaching to where
  // this thread's pairs reach; in buffer mode, its whole reach in its buffer. And the walls it touches.
  if (direct_)
    zero(t == 0 ? 0 : parts_[ts - 1].reach, std::max(part.row_end, part.reach));
  else
    zero(part.row_begin, part.reach);
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (part.touches_wall[w]) zero(walls_[w].first, walls_[w].first + walls_[w].count);
  part.stats = ContactStats{};
  if (direct_) {
    force_pass(t, part.boundary_end, part.row_end, true);  // interior rows: straight into the force arrays
    if (part.boundary_end > part.row_begin) {
      // Boundary rows: into the buffer, over the particles they reach (inside this slab).
      for (auto* v : {&part.fx, &part.fy, &part.fz})
        std::fill(v->begin() + part.row_begin, v->begin() + part.boundary_reach, 0.0);
      if (rot)
        for (auto* v : {&part.tx, &part.ty, &part.tz})
          std::fill(v->begin() + part.row_begin, v->begin() + part.boundary_reach, 0.0);
      force_pass(t, part.row_begin, part.boundary_end, false);
    }
  } else {
    force_pass(t, part.row_begin, part.row_end, own_arrays);
  }
}

void Simulation::finish_forces_part(int t) {
  auto& p = particles_;
  const std::size_t T = parts_.size(), ts = static_cast<std::size_t>(t);
  const auto& mine = parts_[ts];
  // Own particles [a, b): thread 0's sums are in place where its pairs reached, zero beyond; then the
  // buffers of the threads below whose pairs reach into this slab (only a boundary layer, in cell order).
  const std::size_t a = mine.row_begin, b = mine.row_end;
  if (direct_) {
    // The boundary rows' buffer, now that the thread below is done with this slab.
    if (mine.boundary_end > a) add_buffer(mine, a, mine.boundary_reach);
  } else if (t > 0) {
    zero_forces(std::clamp(parts_[0].reach, a, b), b);
    for (std::size_t s = 1; s <= ts; ++s)
      add_buffer(parts_[s], std::max(a, parts_[s].row_begin), std::min(b, parts_[s].reach));
  }
  // Body forces on own free particles (the drag sees the same velocities as the dashpots).
  const auto& g = options_.gravity;
  const double c = options_.drag;
  if (g[0] != 0.0 || g[1] != 0.0 || g[2] != 0.0 || c != 0.0)
    for (std::size_t i = a; i < b; ++i) {
      p.fx[i] += p.mass[i] * (g[0] - c * vel4_[4 * i]);
      p.fy[i] += p.mass[i] * (g[1] - c * vel4_[4 * i + 1]);
      p.fz[i] += p.mass[i] * (g[2] - c * vel4_[4 * i + 2]);
    }
  // Own walls: gather the buffers of every thread that touched them, then the wall's total.
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    if (wall_owner_[w] != t) continue;
    auto& wall = walls_[w];
    const std::size_t w0 = wall.first, w1 = wall.first + wall.count;
    // Nobody wrote this wall's entries yet when the writer of the force arrays (thread 0 in buffer mode, the
    // owner in direct mode, the first toucher) did not touch it.
    if (!parts_[direct_ ? static_cast<std::size_t>(t) : 0].touches_wall[w]) zero_forces(w0, w1);
    for (std::size_t s = 1; s < T && !direct_; ++s)
      if (parts_[s].touches_wall[w]) add_buffer(parts_[s], w0, w1);
    double Fx = 0.0, Fy = 0.0, Fz = 0.0;
    for (std::size_t i = w0; i < w1; ++i) {
      Fx += p.fx[i];
      Fy += p.fy[i];
      Fz += p.fz[i];
    }
    wall.Fx = Fx;
    wall.Fy = Fy;
    wall.Fz = Fz;
  }
}

void Simulation::zero_forces(std::size_t first, std::size_t last) {
  auto& p = particles_;
  if (first >= last) return;
  for (auto* v : {&p.fx, &p.fy, &p.fz}) std::fill(v->begin() + first, v->begin() + last, 0.0);
  if (p.has_rotation())
    for (auto* v : {&p.tx, &p.ty, &p.tz}) std::fill(v->begin() + first, v->begin() + last, 0.0);
}

void Simulation::add_buffer(const ThreadPart& src, std::size_t first, std::size_t last) {
  auto& p = particles_;
  for (std::size_t i = first; i < last; ++i) {
    p.fx[i] += src.fx[i];
    p.fy[i] += src.fy[i];
    p.fz[i] += src.fz[i];
  }
  if (p.has_rotation())
    for (std::size_t i = first; i < last; ++i) {
      p.tx[i] += src.tx[i];
      p.ty[i] += src.ty[i];
      p.tz[i] += src.tz[i];
    }
}

void Simulation::merge_stats() {
  stats_ = ContactStats{};
  for (const auto& part : parts_) {
    stats_.contacts += part.stats.contacts;
    stats_.free_free_contacts += part.stats.free_free_contacts;
    if (part.stats.max_overlap > stats_.max_overlap) {
      stats_.max_overlap = part.stats.max_overlap;
      // Reported by identity, so that it names the same grain in every output.
      stats_.max_overlap_particle = particles_.id[part.stats.max_overlap_particle];
    }
  }
}

void Simulation::compute_forces() {
  team_->run([this](int t) {
    force_part(t);
    team_->barrier();
    finish_forces_part(t);
  });
  list_.finish_force_pass();
  merge_stats();
}

void Simulation::kick_rotation(double h, std::size_t first, std::size_t last) {
  auto& p = particles_;
  if (!p.has_rotation()) return;
  const double* inv_I = inv_inertia_.data();
  for (std::size_t i = first; i < last; ++i) {
    const double a = h * inv_I[i];
    p.wx[i] += a * p.tx[i];
    p.wy[i] += a * p.ty[i];
    p.wz[i] += a * p.tz[i];
  }
}

void Simulation::kick_part(int t, double h) {
  auto& p = particles_;
  const auto& part = parts_[static_cast<std::size_t>(t)];
  double* vx = p.vx.data();
  double* vy = p.vy.data();
  double* vz = p.vz.data();
  const double* fx = p.fx.data();
  const double* fy = p.fy.data();
  const double* fz = p.fz.data();
  const double* inv_m = inv_mass_.data();
  for (std::size_t i = part.row_begin; i < part.row_end; ++i) {
    const double a = h * inv_m[i];
    vx[i] += a * fx[i];
    vy[i] += a * fy[i];
    vz[i] += a * fz[i];
  }
  kick_rotation(h, part.row_begin, part.row_end);
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    auto& wall = walls_[w];
    if (wall_owner_[w] != t || !wall.free_z) continue;
    wall.VZ += h * (wall.Fz + wall.external_fz) / wall.mass;
    for (std::size_t i = wall.first; i < wall.first + wall.count; ++i) p.vz[i] = wall.VZ;
  }
}

void Simulation::drift_part(int t, double t_new) {
  auto& p = particles_;
  auto& part = parts_[static_cast<std::size_t>(t)];
  const double dt = options_.dt;
  const std::size_t a = part.row_begin, n = part.row_end - part.row_begin;
  // Free particles, in one pass: half kick, drift, and the velocity the dashpots will see,
  // v(t + dt/2) + (dt/2) F(t)/m, a second-order estimate of v(t + dt). (The half-step velocity
  // itself would make the restitution coefficient an O(dt) error.) The pass also finds the largest
  // displacement since the list was built.
  kick_rotation(0.5 * dt, a, part.row_end);
  pack_spins(a, part.row_end);
  const bool have_reference = list_.valid();
  const double* x0 = have_reference ? list_.built_x().data() : p.x.data();
  const double* y0 = have_reference ? list_.built_y().data() : p.y.data();
  const double* z0 = have_reference ? list_.built_z().data() : p.z.data();
  simd::DriftArrays arrays{p.x.data() + a,     p.y.data() + a,      p.z.data() + a,      p.vx.data() + a,
                           p.vy.data() + a,    p.vz.data() + a,     p.fx.data() + a,     p.fy.data() + a,
                           p.fz.data() + a,    inv_mass_.data() + a, p.radius.data() + a, p.contact_inv_mass.data() + a,
                           x0 + a,             y0 + a,              z0 + a,              pos4_.data() + 4 * a,
                           vel4_.data() + 4 * a};
  DisplacementBox moved = simd::kick_drift_pack(arrays, n, dt);
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (wall_owner_[w] == t) {
      move_wall(w, t_new, dt);
      add_wall_displacement(w, moved);
    }
  part.moved = moved;
}

void Simulation::step() {
  const double dt = options_.dt, half = 0.5 * dt;
  const double t_new = time_ + dt;
  const bool list_valid = list_.valid();
  const double limit = list_.skin() * list_.skin();  // the displacement box's squared diagonal may reach skin^2
  std::exception_ptr rebuild_error;
  double t_drifted = 0.0, t_listed = 0.0, t_forced = 0.0;
  const double t_start = monotonic_seconds();
  // One team run per step, in three phases separated by barriers: (A) drift of each thread's slab and
  // walls; a list rebuild by thread 0 if two particles may have closed by a skin; (B) forces of each
  // thread's rows; (C) each thread sums the force buffers into its own particles and kicks them.
  team_->run([&](int t) {
    auto& times = parts_[static_cast<std::size_t>(t)].times;
    const double a0 = monotonic_seconds();
    drift_part(t, t_new);
    const double a1 = monotonic_seconds();
    team_->barrier();
    const double a2 = monotonic_seconds();
    // Rebuild when two particles (or a particle and a wall) may have closed by a skin: every thread reads
    // the same boxes, so all take the same decision.
    DisplacementBox moved;
    for (const auto& part : parts_) moved.add(part.moved);
    const bool rebuild = !list_valid || moved.diagonal2() >= limit;
    if (rebuild) {
      if (t == 0) try {
          rebuild_list();
        } catch (...) {
          rebuild_error = std::current_exception();
        }
      team_->barrier();
      if (rebuild_error) return;
    }
    const double a3 = monotonic_seconds();
    force_part(t);
    const double b1 = monotonic_seconds();
    team_->barrier();
    const double b2 = monotonic_seconds();
    finish_forces_part(t);
    kick_part(t, half);
    const double c1 = monotonic_seconds();
    times.integrate += (a1 - a0) + (c1 - b2);
    times.force += b1 - a3;
    times.wait += (a2 - a1) + (b2 - b1);
    (t == 0 ? times.neighbor : times.wait) += a3 - a2;
    if (t == 0) {
      t_drifted = a2;
      t_listed = a3;
      t_forced = b2;
    }
  });
  if (rebuild_error) std::rethrow_exception(rebuild_error);
  list_.finish_force_pass();
  merge_stats();
  time_ = t_new;
  ++steps_;
  // Re-cut the slabs to the measured speeds between list builds too (the list stays valid: only which
  // thread integrates and sums which rows changes).
  constexpr std::int64_t plan_interval = 64;
  ++team_steps_;
  if (parts_.size() > 1 && ++steps_since_plan_ >= plan_interval && list_.valid()) plan_parts();
  const double t_end = monotonic_seconds();
  phase_times_.integrate += (t_drifted - t_start) + (t_end - t_forced);
  phase_times_.neighbor += t_listed - t_drifted;
  phase_times_.force += t_forced - t_listed;
}

std::vector<PhaseTimes> Simulation::thread_phase_times() const {
  std::vector<PhaseTimes> out;
  for (const auto& part : parts_) out.push_back(part.times);
  return out;
}

void Simulation::run(std::int64_t n) {
  for (std::int64_t s = 0; s < n; ++s) step();
}

double Simulation::translational_kinetic_energy() const {
  const auto& p = particles_;
  double e = 0.0;
  for (std::size_t i = 0; i < p.n_free; ++i)
    e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
  return e;
}

double Simulation::kinetic_energy() const {
  const auto& p = particles_;
  double e = translational_kinetic_energy();
  if (p.has_rotation())
    for (std::size_t i = 0; i < p.n_free; ++i)
      e += 0.5 * p.inertia(i) * (p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i]);
  return e;
}

}  // namespace vibrheo::dem
