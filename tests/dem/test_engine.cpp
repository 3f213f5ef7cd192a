// The engine: neighbour-list forces against a brute-force sum, conservation laws, determinism.
#include <sys/resource.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <thread>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "vibrheo/dem/contact_model.hpp"
#include "vibrheo/dem/contact_parameters.hpp"
#include "vibrheo/dem/simulation.hpp"

using namespace vibrheo::dem;

namespace {

constexpr double pi = std::numbers::pi;
double sphere_mass(double d) { return pi / 6.0 * d * d * d; }

ContactModelSpec linear(double e_n) {
  ContactModelSpec s;
  s.E = 1e3;
  s.e_n = e_n;
  s.m_mean = sphere_mass(1.0);
  return s;
}

// Random polydisperse grains in [0, L)^2 x [z0, z0 + H), overlapping (a dense random gas).
ParticleSystem random_grains(std::size_t n, double L, double z0, double H, std::uint64_t seed, double v_scale) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ParticleSystem p;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = 0.8 + 0.4 * u(rng);
    const auto k = p.add(L * u(rng), L * u(rng), z0 + H * u(rng), 0.5 * d, sphere_mass(d), -1);
    p.vx[k] = v_scale * (u(rng) - 0.5);
    p.vy[k] = v_scale * (u(rng) - 0.5);
    p.vz[k] = v_scale * (u(rng) - 0.5);
  }
  return p;
}

// The same, but placed without overlaps (random sequential addition).
ParticleSystem random_gas(std::size_t n, double L, double z0, double H, std::uint64_t seed, double v_scale) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const PeriodicBox box{L, L};
  ParticleSystem p;
  while (p.size() < n) {
    const double d = 0.8 + 0.4 * u(rng);
    const double x = L * u(rng), y = L * u(rng), z = z0 + 0.5 * d + (H - d) * u(rng);
    bool free = true;
    for (std::size_t j = 0; j < p.size() && free; ++j) {
      const double dx = box.wrap_dx(x - p.x[j]), dy = box.wrap_dy(y - p.y[j]), dz = z - p.z[j];
      free = dx * dx + dy * dy + dz * dz > std::pow(0.5 * d + p.radius[j], 2);
    }
    if (!free) continue;
    const auto k = p.add(x, y, z, 0.5 * d, sphere_mass(d), -1);
    p.vx[k] = v_scale * (u(rng) - 0.5);
    p.vy[k] = v_scale * (u(rng) - 0.5);
    p.vz[k] = v_scale * (u(rng) - 0.5);
  }
  return p;
}

// A fixed flat wall of grains on a square lattice at height z.
void add_wall(ParticleSystem& p, std::vector<RigidWall>& walls, double L, double z, double spacing) {
  RigidWall w;
  w.name = "wall" + std::to_string(walls.size());
  w.first = p.size();
  const int m = static_cast<int>(L / spacing);
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b) {
      p.add((a + 0.5) * L / m, (b + 0.5) * L / m, z, 0.5, sphere_mass(1.0), static_cast<std::int32_t>(walls.size()));
      w.ox.push_back((a + 0.5) * L / m);
      w.oy.push_back((b + 0.5) * L / m);
      w.oz.push_back(0.0);
    }
  w.count = p.size() - w.first;
  w.Z = z;
  w.Z0 = z;
  walls.push_back(w);
  w.X = 0.0;
}

// Linear spring-dashpot forces by brute force over all pairs and their periodic images.
void brute_force(const ParticleSystem& p, const PeriodicBox& box, double k_n, double gamma_n, std::vector<double>& f) {
  const std::size_t n = p.size();
  f.assign(3 * n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (p.body[i] >= 0 && p.body[j] >= 0) continue;
      for (int ix = -1; ix <= 1; ++ix)
        for (int iy = -1; iy <= 1; ++iy) {
          const double dx = p.x[i] - p.x[j] + ix * box.Lx, dy = p.y[i] - p.y[j] + iy * box.Ly, dz = p.z[i] - p.z[j];
          const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
          const double rs = p.radius[i] + p.radius[j];
          if (r >= rs) continue;
          const double nx = dx / r, ny = dy / r, nz = dz / r;
          const double m_eff = 1.0 / (p.contact_inv_mass[i] + p.contact_inv_mass[j]);
          const double vn = (p.vx[i] - p.vx[j]) * nx + (p.vy[i] - p.vy[j]) * ny + (p.vz[i] - p.vz[j]) * nz;
          const double fn = k_n * (rs - r) - m_eff * gamma_n * vn;
          f[3 * i] += fn * nx, f[3 * i + 1] += fn * ny, f[3 * i + 2] += fn * nz;
          f[3 * j] -= fn * nx, f[3 * j + 1] -= fn * ny, f[3 * j + 2] -= fn * nz;
        }
    }
}

// Frictional forces and torques by brute force at a first contact pass (every spring starts at zero, so a
// touching pair's spring is xi = v_t dt): F_t = -k_t xi - eta_t v_t, capped at mu_g |F_n|; torque -r n x F_t.
struct FrictionParameters {
  double k_n, gamma_n, k_t, eta_ratio, mu_g, dt;
};
void brute_force_friction(const ParticleSystem& p, const PeriodicBox& box, const FrictionParameters& c,
                          std::vector<double>& f, std::vector<double>& torque) {
  const std::size_t n = p.size();
  f.assign(3 * n, 0.0);
  torque.assign(3 * n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (p.body[i] >= 0 && p.body[j] >= 0) continue;
      for (int ix = -1; ix <= 1; ++ix)
        for (int iy = -1; iy <= 1; ++iy) {
          const double d[3] = {p.x[i] - p.x[j] + ix * box.Lx, p.y[i] - p.y[j] + iy * box.Ly, p.z[i] - p.z[j]};
          const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
          const double ri = p.radius[i], rj = p.radius[j];
          if (r >= ri + rj) continue;
          const double nv[3] = {d[0] / r, d[1] / r, d[2] / r};
          const double m_eff = 1.0 / (p.contact_inv_mass[i] + p.contact_inv_mass[j]);
          const double dv[3] = {p.vx[i] - p.vx[j], p.vy[i] - p.vy[j], p.vz[i] - p.vz[j]};
          const double vn = dv[0] * nv[0] + dv[1] * nv[1] + dv[2] * nv[2];
          const double fn = c.k_n * (ri + rj - r) - m_eff * c.gamma_n * vn;
          const double s[3] = {ri * p.wx[i] + rj * p.wx[j], ri * p.wy[i] + rj * p.wy[j], ri * p.wz[i] + rj * p.wz[j]};
          const double sxn[3] = {s[1] * nv[2] - s[2] * nv[1], s[2] * nv[0] - s[0] * nv[2], s[0] * nv[1] - s[1] * nv[0]};
          double ft[3], len2 = 0.0;
          for (int a = 0; a < 3; ++a) {
            const double vt = dv[a] - vn * nv[a] - sxn[a];
            ft[a] = -c.k_t * vt * c.dt - c.eta_ratio * m_eff * c.gamma_n * vt;
            len2 += ft[a] * ft[a];
          }
          const double cap = c.mu_g * std::abs(fn);
          if (std::sqrt(len2) > cap)
            for (double& v : ft) v *= cap / std::sqrt(len2);
          const double nxf[3] = {nv[1] * ft[2] - nv[2] * ft[1], nv[2] * ft[0] - nv[0] * ft[2],
                                 nv[0] * ft[1] - nv[1] * ft[0]};
          for (int a = 0; a < 3; ++a) {
            f[3 * i + a] += fn * nv[a] + ft[a];
            f[3 * j + a] -= fn * nv[a] + ft[a];
            torque[3 * i + a] -= ri * nxf[a];
            torque[3 * j + a] -= rj * nxf[a];
          }
        }
    }
}

double potential_energy(const ParticleSystem& p, const PeriodicBox& box, double k_n) {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (p.body[i] >= 0 && p.body[j] >= 0) continue;
      const double dx = box.wrap_dx(p.x[i] - p.x[j]), dy = box.wrap_dy(p.y[i] - p.y[j]), dz = p.z[i] - p.z[j];
      const double delta = p.radius[i] + p.radius[j] - std::sqrt(dx * dx + dy * dy + dz * dz);
      if (delta > 0.0) e += 0.5 * k_n * delta * delta;
    }
  return e;
}

}  // namespace

TEST_CASE("neighbour-list forces equal a brute-force sum over periodic images", "[engine][neighbors]") {
  const double L = 6.0;
  ParticleSystem p = random_grains(300, L, 1.0, 5.0, 11, 0.2);
  std::vector<RigidWall> walls;
  add_wall(p, walls, L, 0.6, 0.8);
  const PeriodicBox box{L, L};
  auto spec = linear(0.5);
  auto model = make_contact_model(spec);
  const double gamma_n = model->mean_pair_gamma_n();
  SimulationOptions opt;
  opt.dt = 1e-3;
  opt.skin = 0.3;
  Simulation sim(box, std::move(p), std::move(walls), std::move(model), opt);
  std::vector<double> f;
  for (int round = 0; round < 3; ++round) {
    // Before the step the kernel saw the current velocities (the predictor acts inside step()).
    brute_force(sim.particles(), box, 1e3, gamma_n, f);
    const auto& q = sim.particles();
    std::size_t touching = 0;
    for (std::size_t i = 0; i < q.size(); ++i) {
      const double scale = 1.0 + std::abs(f[3 * i]) + std::abs(f[3 * i + 1]) + std::abs(f[3 * i + 2]);
      CHECK(std::abs(q.fx[i] - f[3 * i]) < 1e-12 * scale);
      CHECK(std::abs(q.fy[i] - f[3 * i + 1]) < 1e-12 * scale);
      CHECK(std::abs(q.fz[i] - f[3 * i + 2]) < 1e-12 * scale);
      touching += (f[3 * i] != 0.0);
    }
    CHECK(touching > 100);  // a dense gas: many contacts, across the periodic boundaries too
    // Move on without rebuilding (small steps inside the skin), then compare again.
    sim.run(20);
    sim.refresh();  // forces at the current velocities, with the list as the engine keeps it
  }
}

TEST_CASE("e_n = 1: energy is conserved in a dense gas between fixed walls", "[engine][conservation]") {
  // About 30 % solid fraction. Energy = kinetic + elastic; the walls are fixed (they do no work).
  // Velocity Verlet makes an O((omega dt)^2) energy error at each contact onset and release, of random sign:
  // at the production step t_c/100 this gas random-walks by ~5e-5 over 1e5 steps (measured, docs/dem.md);
  // at t_c/400 the drift over 1e5 steps is below 1e-5 (measured ~2e-6), which this test asserts.
  const double L = 6.0;
  for (std::uint64_t seed : {5u, 6u}) {
    ParticleSystem p = random_gas(100, L, 1.0, 5.0, seed, 1.0);
    std::vector<RigidWall> walls;
    add_wall(p, walls, L, 0.5, 0.7);
    add_wall(p, walls, L, 6.5, 0.7);
    const PeriodicBox box{L, L};
    auto model = make_contact_model(linear(1.0));
    SimulationOptions opt;
    opt.dt = model->time_scales(sphere_mass(0.8) / 2, 0.2, 1.0).collision_time / 400;
    Simulation sim(box, std::move(p), std::move(walls), std::move(model), opt);
    auto energy = [&] { return sim.kinetic_energy() + potential_energy(sim.particles(), box, 1e3); };
    // Means over the first and the last 10^4 steps (sampled every 10), 8e4 steps apart.
    auto window_mean = [&] {
      double e = 0.0;
      for (int s = 0; s < 1000; ++s) {
        sim.run(10);
        e += energy();
      }
      return e / 1000;
    };
    const double e0 = window_mean();
    sim.run(80000);
    const double e1 = window_mean();
    INFO("seed " << seed << ": E0 = " << e0 << " E1 = " << e1 << ", relative drift " << std::abs(e1 - e0) / e0);
    CHECK(std::abs(e1 - e0) / e0 < 1e-5);
    CHECK(sim.kinetic_energy() > 0.9 * e0);  // still a gas: the test measured something
  }
}

TEST_CASE("without walls, momentum is conserved to round-off", "[engine][conservation]") {
  const double L = 5.0;
  const PeriodicBox box{L, L};
  ParticleSystem p = random_grains(250, L, 0.0, 5.0, 3, 0.5);
  auto momentum = [](const ParticleSystem& q) {
    std::array<double, 3> m{0, 0, 0};
    for (std::size_t i = 0; i < q.size(); ++i) {
      m[0] += q.mass[i] * q.vx[i];
      m[1] += q.mass[i] * q.vy[i];
      m[2] += q.mass[i] * q.vz[i];
    }
    return m;
  };
  const auto m0 = momentum(p);
  SimulationOptions opt;
  opt.dt = 2e-4;
  Simulation sim(box, std::move(p), {}, make_contact_model(linear(0.5)), opt);
  sim.run(5000);
  const auto m1 = momentum(sim.particles());
  double scale = 0.0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) scale += sim.particles().mass[i] * 0.5;
  for (int a = 0; a < 3; ++a) CHECK(std::abs(m1[a] - m0[a]) < 1e-12 * scale);
  CHECK(sim.neighbor_list().builds() > 1);  // the test crossed rebuilds
}

TEST_CASE("same inputs give bit-identical trajectories", "[engine][determinism]") {
  auto trajectory = [] {
    const PeriodicBox box{5.0, 5.0};
    SimulationOptions opt;
    opt.dt = 2e-4;
    Simulation sim(box, random_grains(200, 5.0, 0.0, 5.0, 9, 0.5), {}, make_contact_model(linear(0.3)), opt);
    sim.run(2000);
    return sim.particles().x;
  };
  CHECK(trajectory() == trajectory());
}

TEST_CASE("frictional forces and torques equal a brute-force sum at the first contact pass", "[engine][friction]") {
  // Random spins and velocities, so that every term of the contact-point velocity counts; a third of the
  // pairs slide (the spring's force v_t dt k_t + eta_t v_t beyond mu_g |F_n|), the rest stick.
  const double L = 6.0;
  ParticleSystem p = random_grains(300, L, 1.0, 5.0, 13, 0.4);
  std::vector<RigidWall> walls;
  add_wall(p, walls, L, 0.6, 0.8);
  p.enable_rotation();
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 0; i < p.n_free; ++i) p.wx[i] = u(rng), p.wy[i] = u(rng), p.wz[i] = u(rng);
  auto spec = linear(0.5);
  spec.tangential = "cundall_strack";
  spec.mu_g = 0.4;
  for (const auto& set : simd_instruction_sets()) {
    INFO("instruction set " << set);
    use_simd_instruction_set(set);
    auto model = make_contact_model(spec);
    const FrictionParameters c{1e3, model->mean_pair_gamma_n(), spec.kt_over_kn * 1e3, spec.eta_t_over_eta_n,
                               spec.mu_g, 1e-3};
    SimulationOptions opt;
    opt.dt = c.dt;
    opt.skin = 0.3;
    const PeriodicBox box{L, L};
    Simulation sim(box, p, walls, std::move(model), opt);
    std::vector<double> f, torque;
    brute_force_friction(sim.particles(), box, c, f, torque);
    const auto& q = sim.particles();
    double worst_f = 0.0, worst_t = 0.0, torque_scale = 0.0;
    for (std::size_t i = 0; i < q.n_free; ++i) {
      const double scale = 1.0 + std::abs(f[3 * i]) + std::abs(f[3 * i + 1]) + std::abs(f[3 * i + 2]);
      worst_f = std::max({worst_f, std::abs(q.fx[i] - f[3 * i]) / scale, std::abs(q.fy[i] - f[3 * i + 1]) / scale,
                          std::abs(q.fz[i] - f[3 * i + 2]) / scale});
      worst_t = std::max({worst_t, std::abs(q.tx[i] - torque[3 * i]) / scale,
                          std::abs(q.ty[i] - torque[3 * i + 1]) / scale, std::abs(q.tz[i] - torque[3 * i + 2]) / scale});
      torque_scale = std::max(torque_scale, std::abs(torque[3 * i + 2]));
    }
    CHECK(worst_f < 1e-12);
    CHECK(worst_t < 1e-12);
    CHECK(torque_scale > 0.1);  // the torques are not all zero: the test measured something
  }
  use_simd_instruction_set("");
}

TEST_CASE("every SIMD instruction set this CPU runs gives the brute-force forces and the same trajectory",
          "[engine][simd]") {
  // The binary carries AVX-512, AVX2, SSE4 and portable versions of the kernels and picks one at run
  // time; each must agree with the brute-force sum, and short trajectories must agree to round-off.
  const auto sets = simd_instruction_sets();
  REQUIRE(!sets.empty());
  CHECK(sets.front() == simd_instruction_set());
  const double L = 6.0;
  std::vector<std::vector<double>> final_x;
  for (const auto& set : sets) {
    use_simd_instruction_set(set);
    CHECK(simd_instruction_set() == set);
    ParticleSystem p = random_grains(300, L, 1.0, 5.0, 11, 0.2);
    std::vector<RigidWall> walls;
    add_wall(p, walls, L, 0.6, 0.8);
    auto model = make_contact_model(linear(0.5));
    const double gamma_n = model->mean_pair_gamma_n();
    SimulationOptions opt;
    opt.dt = 1e-3;
    opt.skin = 0.3;
    Simulation sim(PeriodicBox{L, L}, std::move(p), std::move(walls), std::move(model), opt);
    std::vector<double> f;
    brute_force(sim.particles(), PeriodicBox{L, L}, 1e3, gamma_n, f);
    const auto& q = sim.particles();
    double worst = 0.0;
    for (std::size_t i = 0; i < q.size(); ++i) {
      const double scale = 1.0 + std::abs(f[3 * i]) + std::abs(f[3 * i + 1]) + std::abs(f[3 * i + 2]);
      worst = std::max({worst, std::abs(q.fx[i] - f[3 * i]) / scale, std::abs(q.fy[i] - f[3 * i + 1]) / scale,
                        std::abs(q.fz[i] - f[3 * i + 2]) / scale});
    }
    INFO("instruction set " << set);
    CHECK(worst < 1e-12);
    sim.run(200);
    final_x.push_back(sim.particles().x);
  }
  use_simd_instruction_set("");
  for (std::size_t s = 1; s < final_x.size(); ++s)
    for (std::size_t i = 0; i < final_x[0].size(); ++i) REQUIRE(std::abs(final_x[s][i] - final_x[0][i]) < 1e-9);
}

namespace {

// A slab of grains between a fixed bottom wall and a vibrating top wall, as a Simulation with the given
// threads, particle reordering and friction.
Simulation vibrated_slab(int threads, bool cell_order, double mu_g, double skin = 0.2) {
  const double L = 14.0;
  ParticleSystem p = random_gas(1500, L, 1.0, 16.0, 5, 0.5);
  std::vector<RigidWall> walls;
  add_wall(p, walls, L, 0.6, 0.9);
  add_wall(p, walls, L, 17.4, 0.9);
  walls[1].amplitude = 0.3;
  walls[1].omega = 2.0;
  walls[1].VX = 0.5;
  auto spec = linear(0.5);
  if (mu_g > 0.0) {
    spec.tangential = "cundall_strack";
    spec.mu_g = mu_g;
  }
  SimulationOptions opt;
  opt.dt = 2e-3;
  opt.skin = skin;
  opt.gravity = {0.0, 0.0, -1.0};
  opt.threads = threads;
  opt.cell_order = cell_order;
  return Simulation(PeriodicBox{L, L}, std::move(p), std::move(walls), make_contact_model(spec), opt);
}

// Values of a per-particle array, indexed by particle id.
std::vector<double> by_id(const ParticleSystem& p, const std::vector<double>& v) {
  std::vector<double> out(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) out[p.id[i]] = v[i];
  return out;
}

}  // namespace

TEST_CASE("threads and cell-order reordering give one thread's forces and trajectory to round-off",
          "[engine][threads]") {
  for (const double mu_g : {0.0, 0.5}) {
    INFO("mu_g = " << mu_g);
    // Reference: one thread, particles in their original order.
    Simulation ref = vibrated_slab(1, false, mu_g);
    const auto ref_fz0 = by_id(ref.particles(), ref.particles().fz);
    ref.run(400);
    REQUIRE(ref.neighbor_list().builds() > 2);  // the run crosses several rebuilds (and reorderings)
    const auto ref_x = by_id(ref.particles(), ref.particles().x);
    const auto ref_vz = by_id(ref.particles(), ref.particles().vz);
    for (const int threads : {1, 2, 3}) {
      INFO("threads = " << threads);
      Simulation sim = vibrated_slab(threads, true, mu_g);
      CHECK(sim.reorders_particles());  // frictional grains too: their springs follow the reorder
      const auto fz0 = by_id(sim.particles(), sim.particles().fz);
      double worst_f = 0.0;
      for (std::size_t i = 0; i < fz0.size(); ++i)
        worst_f = std::max(worst_f, std::abs(fz0[i] - ref_fz0[i]) / (1.0 + std::abs(ref_fz0[i])));
      CHECK(worst_f < 1e-12);
      sim.run(400);
      if (sim.reorders_particles()) {
        // The run reordered the grains: some index no longer is its id.
        bool moved = false;
        for (std::size_t i = 0; i < sim.particles().n_free && !moved; ++i) moved = sim.particles().id[i] != i;
        CHECK(moved);
      }
      const auto x = by_id(sim.particles(), sim.particles().x);
      const auto vz = by_id(sim.particles(), sim.particles().vz);
      double worst_x = 0.0, worst_v = 0.0;
      const PeriodicBox box{14.0, 14.0};
      for (std::size_t i = 0; i < x.size(); ++i) {
        worst_x = std::max(worst_x, std::abs(box.wrap_dx(x[i] - ref_x[i])));
        worst_v = std::max(worst_v, std::abs(vz[i] - ref_vz[i]));
      }
      CHECK(worst_x < 1e-9);
      CHECK(worst_v < 1e-8);
      for (std::size_t w = 0; w < 2; ++w) {
        CHECK(sim.walls()[w].Fz == Approx(ref.walls()[w].Fz).epsilon(1e-8));
        CHECK(sim.walls()[w].Fx == Approx(ref.walls()[w].Fx).margin(1e-8 * std::abs(ref.walls()[w].Fz)));
      }
      CHECK(sim.kinetic_energy() == Approx(ref.kinetic_energy()).epsilon(1e-9));
      CHECK(sim.contact_stats().contacts == ref.contact_stats().contacts);
    }
  }
}

TEST_CASE("a frictional run resumed from a checkpoint ends bit for bit where an uninterrupted one does",
          "[engine][friction][checkpoint]") {
  // The springs of pairs that stopped touching are forgotten lazily (NeighborList::claim_history) and a
  // checkpoint writes them zeroed: the resumed run can only match if forgetting late equals forgetting at once.
  // A wide skin keeps the list (and the stale springs in it) over many steps between rebuilds.
  Simulation straight = vibrated_slab(1, false, 0.5, 0.8);
  straight.run(300);
  const auto& list = straight.neighbor_list();
  REQUIRE(list.settled_history() != list.history);  // some springs are stale at the checkpoint
  std::stringstream checkpoint;
  straight.save(checkpoint);
  const auto builds = list.builds();
  straight.run(400);
  REQUIRE(straight.neighbor_list().builds() > builds);  // the continuation crosses a rebuild
  Simulation resumed = vibrated_slab(1, false, 0.5, 0.8);
  resumed.load(checkpoint);
  resumed.run(400);
  CHECK(resumed.particles().x == straight.particles().x);
  CHECK(resumed.particles().vz == straight.particles().vz);
  CHECK(resumed.particles().wy == straight.particles().wy);
  CHECK(resumed.neighbor_list().settled_history() == straight.neighbor_list().settled_history());
}

TEST_CASE("an idle two-thread team sleeps instead of burning a core, and wakes for the next step",
          "[engine][threads]") {
  const auto cpu_seconds = [] {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  };
  Simulation ref = vibrated_slab(1, true, 0.0);
  Simulation sim = vibrated_slab(2, true, 0.0);
  REQUIRE(sim.threads() == 2);
  ref.run(50);
  sim.run(50);
  // 300 ms idle: a worker that kept spinning or yielding would use ~0.3 s of CPU; one asleep uses ~1 ms.
  const double c0 = cpu_seconds();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double idle_cpu = cpu_seconds() - c0;
  CHECK(idle_cpu < 0.1);
  // Woken by the next step, the team gives one thread's trajectory (to round-off).
  ref.run(50);
  sim.run(50);
  const auto za = by_id(ref.particles(), ref.particles().z), zb = by_id(sim.particles(), sim.particles().z);
  double worst = 0.0;
  for (std::size_t i = 0; i < za.size(); ++i) worst = std::max(worst, std::abs(za[i] - zb[i]));
  CHECK(worst < 1e-9);
}

TEST_CASE("set_threads changes the team of a running simulation without changing its physics", "[engine][threads]") {
  Simulation a = vibrated_slab(1, true, 0.0);
  Simulation b = vibrated_slab(1, true, 0.0);
  a.run(100);
  b.run(100);
  b.set_threads(2);
  CHECK(b.threads() == 2);
  a.run(100);
  b.run(100);
  const auto xa = by_id(a.particles(), a.particles().z), xb = by_id(b.particles(), b.particles().z);
  double worst = 0.0;
  for (std::size_t i = 0; i < xa.size(); ++i) worst = std::max(worst, std::abs(xa[i] - xb[i]));
  CHECK(worst < 1e-10);
  CHECK_THROWS_AS(b.set_threads(0), std::invalid_argument);
}
