#include "vibrheo/dem/incline.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "binary_io.hpp"
#include "clock.hpp"
#include "packing.hpp"
#include "scene_common.hpp"
#include "vibrheo/dem/statistics.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/golden_section.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::dem {

namespace {

constexpr double pi = std::numbers::pi;
constexpr char checkpoint_magic[] = "VIBRHEO-INCLINE-CHECKPOINT-1";

// Height profiles: bins of one d up to three times the layer's height (a shaken bed dilates and throws
// grains; those above go in the last bin), snapshots summed in blocks of 4 samples.
HeightProfileAccumulator profile_accumulator(double height) {
  return HeightProfileAccumulator(static_cast<std::size_t>(std::ceil(3.0 * height)) + 1, 1.0, 4);
}

[[noreturn]] void bad(const std::string& field, const std::string& message) {
  throw std::invalid_argument(field + ": " + message);
}

// Linear interpolation of `y` over the bin centres `z` at z0 (clamped to the first and last centre).
double interpolate(const std::vector<double>& z, const std::vector<double>& y, double z0) {
  if (z.empty()) return 0.0;
  if (z0 <= z.front()) return y.front();
  for (std::size_t k = 1; k < z.size(); ++k)
    if (z0 <= z[k]) return y[k - 1] + (y[k] - y[k - 1]) * (z0 - z[k - 1]) / (z[k] - z[k - 1]);
  return y.back();
}

}  // namespace

void InclineConfig::validate() const {
  rheology::require_in_interval("theta", theta_deg, 0.0, true, 60.0, false);
  rheology::require_in_interval("height", height, 2.0, true, 1000.0, true);
  rheology::require_in_interval("E-tilde", E_tilde, 10.0, true, 1e9, true);
  scene::validate_vibration(A_tilde, "Gamma-g", Gamma_g, 1e4, f_tilde);
  rheology::require_in_interval("L", L, 4.0, true, 1e4, true);
  scene::require_memory("height", "height " + rheology::format_number(height) + " d on L " + rheology::format_number(L),
                        phi_ref * L * L * height / packing::sphere_mass(1.0));
  rheology::require_in_interval("time", time, 0.0, false, 1e7, true);
  rheology::require_in_interval("samples-per-time", samples_per_time, 0.1, true, 1e3, true);
  const double samples = time * samples_per_time;
  rheology::require_count_at_most("time", "got " + rheology::format_number(time) + " at samples-per-time " +
                                              rheology::format_number(samples_per_time),
                                  samples, 1e7, "time-series samples");
  if (samples < 2.0 * static_cast<double>(stats::min_samples))
    bad("time", "got " + rheology::format_number(time) + ": " + rheology::format_number(std::floor(samples)) +
                    " samples at samples-per-time " + rheology::format_number(samples_per_time) +
                    "; allowed: time x samples-per-time >= " + std::to_string(2 * stats::min_samples));
  scene::validate_grain_settings({contact, damping, e_n, mu_g, steps_per_collision, skin, polydispersity, diameter_cut,
                                  wall_spacing, max_overlap, initial_solid_fraction, preparation_drag,
                                  preparation_max_time});
}

Incline::Incline(InclineConfig config) : config_(std::move(config)) {
  config_.validate();
  build();
}

double Incline::theta() const { return config_.theta_deg * pi / 180.0; }

double Incline::base_surface() const { return sim_->walls()[0].Z + base_offset_; }

void Incline::build() {
  const auto& c = config_;
  std::mt19937_64 rng(c.seed);
  const double d_max = 1.0 + c.diameter_cut * c.polydispersity;
  const double d_min = 1.0 - c.diameter_cut * c.polydispersity;
  const PeriodicBox box{c.L, c.L};

  // --- The base: the shear cell's rough wall (two lattice layers of glued grains), its inner layer's tops
  // at base_offset_ above its origin. ---
  const auto base = packing::rough_wall(rng, c.L, c.wall_spacing, c.polydispersity, c.diameter_cut, -1.0);
  base_offset_ = packing::inner_surface(base, -1.0);

  // --- The layer: grains drawn until their volume is phi_ref L^2 height, placed loosely above the base. ---
  const double target = InclineConfig::phi_ref * c.L * c.L * c.height;
  std::vector<double> diameters;
  double volume = 0.0;
  while (volume < target) {
    const double d = packing::draw_diameter(rng, c.polydispersity, c.diameter_cut);
    diameters.push_back(d);
    volume += packing::sphere_mass(d);  // rho = 1: mass = volume
  }
  std::sort(diameters.begin(), diameters.end(), std::greater<>());  // big grains are the hardest to place
  const double z_lo = base_offset_ + 0.5 * d_max;
  const double loose_height = volume / (c.initial_solid_fraction * c.L * c.L);
  ParticleSystem p;
  try {
    packing::place_loose(rng, box, diameters, z_lo, loose_height, d_max, p);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("incline: ") + e.what());
  }
  std::vector<RigidWall> walls;
  walls.push_back(scene::add_wall(p, base, "base", 0, 0.0));

  // --- Contact model, vibration, time step. ---
  auto model = scene::grain_contact_model(c.contact, c.damping, c.E_tilde, c.e_n, c.mu_g);
  if (c.A_tilde > 0.0) {
    // Gamma_g = A omega^2 / g is the paper's Gamma with the pressure scale rho g d (= 1 in these units).
    f_ = c.Gamma_g ? rheology::frequency_from_Gamma(*c.Gamma_g, c.A_tilde, 1.0, 1.0, 1.0)
                   : *c.f_tilde / (2.0 * pi * std::sqrt(1.0 / c.E_tilde));
  }
  const double omega = 2.0 * pi * f_;
  // Fastest approach: the base's peak speed, or a grain falling through the loose layer while it settles.
  const double v_ref = std::max({1.0, c.A_tilde * omega, std::sqrt(2.0 * loose_height)});
  const auto step = scene::choose_time_step(*model, d_min, v_ref, c.steps_per_collision, f_, c.E_tilde);
  t_c_ = step.collision_time;
  dt_ = step.dt;
  walls[0].amplitude = 0.0;  // still while the grains settle; start_flow() starts it
  walls[0].omega = omega;

  SimulationOptions opt;
  opt.dt = dt_;
  opt.skin = c.skin;
  opt.drag = c.preparation_drag;
  opt.gravity = {0.0, 0.0, -1.0};  // the grains settle under gravity normal to the base
  sim_ = std::make_unique<Simulation>(box, std::move(p), std::move(walls), std::move(model), opt);
}

void Incline::check_health(const char* phase) const {
  const auto& sim = *sim_;
  const auto where = scene::where(sim, phase);
  const auto& q = sim.particles();
  const double n = static_cast<double>(q.n_free);
  // Energy scale per grain: its weight times the layer's height, and the base's peak speed squared.
  const double u_base = config_.A_tilde * 2.0 * pi * f_;
  const double m = packing::sphere_mass(1.0);
  const double ke_scale = 1.0 + m * config_.height + m * u_base * u_base;
  // A layer steeper than any steady flow accelerates as a whole: its kinetic energy grows without bound but
  // is the mean motion's, which a numerical instability's is not.
  double M = 0.0, P = 0.0;
  for (std::size_t i = 0; i < q.n_free; ++i) {
    M += q.mass[i];
    P += q.mass[i] * q.vx[i];
  }
  const double ke = sim.kinetic_energy();
  const double ke_mean = 0.5 * P * P / M;
  if (ke / n > 100.0 * ke_scale && ke_mean > 0.5 * ke && sim.contact_stats().max_overlap <= config_.max_overlap)
    throw Accelerating(where + ": the layer keeps accelerating (mean downslope velocity " + std::to_string(P / M) +
                       " sqrt(g d)): no steady flow at theta = " + rheology::format_number(config_.theta_deg) +
                       " deg for these grains; lower --theta");
  scene::check_grains(sim, config_.max_overlap, 1e4 * ke_scale, where,
                      "grains too soft for their weight or the shaking: raise E-tilde, or raise "
                      "steps-per-collision if the step is too coarse");
  // A grain thrown far above the layer: the shaking fluidises it (and the neighbour grid would follow it).
  const double top = base_surface() + 10.0 * config_.height + 50.0;
  for (std::size_t i = 0; i < q.n_free; ++i)
    if (q.z[i] > top)
      throw Fluidised(where + ": grain " + std::to_string(q.id[i]) + " was thrown " +
                      std::to_string(q.z[i] - base_surface()) +
                      " d above the base: the shaking fluidises the layer; lower A-tilde or Gamma-g");
}

void Incline::prepare() {
  auto& sim = *sim_;
  const double t0 = monotonic_seconds();
  sim.set_drag(config_.preparation_drag);
  const auto chunk = static_cast<std::int64_t>(std::ceil(1.0 / dt_));  // one time unit sqrt(d/g)
  const auto& q = sim.particles();
  const double n = static_cast<double>(q.n_free);
  auto mean_height = [&] {
    double z = 0.0;
    for (std::size_t i = 0; i < q.n_free; ++i) z += q.z[i];
    return z / n - base_surface();
  };
  double z_previous = mean_height();
  // Settling: the grains fall onto the base under gravity normal to it; drag removes their kinetic energy.
  // Done when the layer's mean height has stopped changing and the grains are at rest.
  for (double t = 0.0;; t += 1.0) {
    sim.run(chunk);
    check_health("preparation");
    const double z = mean_height();
    const double ke = sim.kinetic_energy() / n;
    if (t > 5.0 && std::abs(z - z_previous) < 5e-4 * z && ke < 1e-5) break;
    if (t > config_.preparation_max_time)
      throw std::runtime_error("preparation: the layer did not settle within preparation-max-time = " +
                               std::to_string(config_.preparation_max_time) + " (mean height " + std::to_string(z) +
                               ", kinetic energy per grain " + std::to_string(ke) +
                               "); raise preparation-max-time or preparation-drag");
    z_previous = z;
  }
  sim.set_drag(0.0);
  sim.run(2 * chunk);  // relaxation without drag
  check_health("relaxation");
  prep_wall_s_ = monotonic_seconds() - t0;
  prepared_ = true;
}

void Incline::start_flow() {
  if (!prepared_) prepare();
  auto& sim = *sim_;
  auto& base = sim.walls()[0];
  // The tilt: gravity in the incline's frame.
  sim.set_gravity({std::sin(theta()), 0.0, -std::cos(theta())});
  // The base's vibration, normal to itself: Z = Z0 + A sin(2 pi f (t - t_start)).
  base.Z0 = base.Z;
  base.amplitude = config_.A_tilde;
  base.t0 = sim.time();
  base.VZ = config_.A_tilde * base.omega;
  sim.refresh();
  profiles_ = profile_accumulator(config_.height);
  flow_start_time_ = sim.time();
  flow_started_ = true;
}

std::int64_t Incline::flow_total_steps() const {
  return static_cast<std::int64_t>(std::ceil(config_.time / dt_));
}

std::int64_t Incline::sample_interval() const {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(1.0 / config_.samples_per_time / dt_)));
}

InclineSample Incline::sample_now(double Fx_sum, double Fz_sum, std::int64_t n) const {
  const auto& sim = *sim_;
  const auto& q = sim.particles();
  InclineSample s;
  s.step = sim.steps();
  s.time = sim.time() - flow_start_time_;
  double flux = 0.0, z = 0.0;
  for (std::size_t i = 0; i < q.n_free; ++i) {
    flux += q.mass[i] * q.vx[i];  // rho = 1: the grain's volume times its velocity
    z += q.z[i];
  }
  s.flux = flux / (config_.L * config_.L);
  s.z_mean = z / static_cast<double>(q.n_free) - base_surface();
  s.kinetic_energy = sim.kinetic_energy();
  s.F_base_x = Fx_sum / static_cast<double>(n);
  s.F_base_z = -Fz_sum / static_cast<double>(n);  // the grains push the base down: -F_z is their load
  return s;
}

void Incline::run(const InclineRunOptions& options) {
  if (!flow_started_) start_flow();
  auto& sim = *sim_;
  const auto& base = sim.walls()[0];
  const auto total = flow_total_steps();
  const auto interval = sample_interval();
  samples_.reserve(static_cast<std::size_t>(total / interval + 1));
  double t_wall0 = monotonic_seconds();
  std::int64_t done = flow_steps_;
  double last_checkpoint = samples_.empty() ? 0.0 : samples_.back().time;
  while (done < total) {
    const std::int64_t n = std::min(interval, total - done);
    double Fx = 0.0, Fz = 0.0;
    for (std::int64_t s = 0; s < n; ++s) {
      sim.step();
      Fx += base.Fx;
      Fz += base.Fz;
    }
    done += n;
    samples_.push_back(sample_now(Fx, Fz, n));
    profiles_.add_snapshot(samples_.size() - 1, sim.particles(), base_surface());
    check_health("flow");
    flow_steps_ = done;
    const auto& sample = samples_.back();
    if (options.progress) options.progress(sample.time, config_.time, sample.flux);
    if (!options.checkpoint_path.empty() && options.checkpoint_every_time > 0.0 &&
        sample.time - last_checkpoint >= options.checkpoint_every_time && done < total) {
      flow_wall_s_ += monotonic_seconds() - t_wall0;
      t_wall0 = monotonic_seconds();
      save_checkpoint(options.checkpoint_path);
      last_checkpoint = sample.time;
    }
  }
  flow_wall_s_ += monotonic_seconds() - t_wall0;
}

InclineSummary Incline::summarise() const {
  if (samples_.size() < 2 * stats::min_samples)
    throw std::runtime_error("summary: only " + std::to_string(samples_.size()) +
                             " samples; run a longer time or raise samples-per-time");
  std::vector<double> Q(samples_.size());
  for (std::size_t k = 0; k < Q.size(); ++k) Q[k] = samples_[k].flux;
  // Steady state: MSER-5 on the flux (docs/dem.md); its mean and error from the rest.
  const auto steady = stats::detect_steady_state(Q);
  const std::span<const double> tail(Q.data() + steady.start, Q.size() - steady.start);
  const auto estimate = stats::block_bootstrap_mean(tail, config_.seed);
  InclineSummary s;
  s.flux = estimate.mean;
  s.flux_stderr = estimate.standard_error;
  s.tau_int_samples = estimate.tau_int;
  s.samples_used = tail.size();
  s.steady_state_reached = steady.reached;
  s.steady_start_time = samples_[steady.start].time;
  double Fx = 0.0, Fz = 0.0;
  for (std::size_t k = steady.start; k < samples_.size(); ++k) {
    Fx += samples_[k].F_base_x;
    Fz += samples_[k].F_base_z;
  }
  s.base_friction = Fz > 0.0 ? Fx / Fz : 0.0;
  s.profile = profiles_.steady(steady.start, config_.L);
  const auto& pr = s.profile;
  // The bulk solid fraction: the median over the bins that hold grains (phi > 0.05).
  std::vector<double> filled;
  for (const double phi : pr.phi)
    if (phi > 0.05) filled.push_back(phi);
  if (!filled.empty()) {
    std::nth_element(filled.begin(), filled.begin() + static_cast<std::ptrdiff_t>(filled.size() / 2), filled.end());
    s.phi_bulk = filled[filled.size() / 2];
    // The free surface: from the top down, the first bin at or above half the bulk solid fraction, and the
    // crossing between it and the bin above.
    const double half = 0.5 * s.phi_bulk;
    for (std::size_t k = pr.phi.size(); k-- > 0;) {
      if (pr.phi[k] < half) continue;
      const double above = k + 1 < pr.phi.size() ? pr.phi[k + 1] : 0.0;
      s.H_mean = pr.z[k] + pr.bin_width * (pr.phi[k] - half) / std::max(pr.phi[k] - above, 1e-12);
      break;
    }
    s.surface_velocity = interpolate(pr.z, pr.vx, s.H_mean - 1.0);
    s.base_velocity = pr.vx.front();
  }
  s.flowing = s.surface_velocity > 0.01;
  return s;
}

std::vector<std::string> Incline::active_physics() const {
  std::vector<std::string> lines;
  lines.push_back("scene: incline, theta = " + rheology::format_number(config_.theta_deg) +
                  " deg (gravity (sin theta, 0, -cos theta) in the base's frame), free surface, rough base of " +
                  std::to_string(n_base_particles()) + " glued grains");
  lines.push_back("contact: " + sim_->model().description());
  lines.push_back(config_.mu_g > 0.0 ? "friction: on (mu_g = " + rheology::format_number(config_.mu_g) +
                                           "): Cundall-Strack springs and grain rotation integrated"
                                     : "friction: off (mu_g = 0): no tangential or rotational work");
  if (config_.A_tilde > 0.0 && f_ > 0.0) {
    const double omega = 2.0 * pi * f_;
    lines.push_back("vibration: on, normal to the base (A_tilde = " + rheology::format_number(config_.A_tilde) +
                    ", f = " + rheology::format_number(f_) + " sqrt(g/d), Gamma_g = " +
                    rheology::format_number(config_.A_tilde * omega * omega) + ", f_tilde = " +
                    rheology::format_number(rheology::f_tilde(f_, 1.0, 1.0, config_.E_tilde)) + ")");
  } else {
    lines.push_back("vibration: off (A_tilde = 0): the base is fixed");
  }
  lines.push_back("time step: dt = t_c / " + rheology::format_number(config_.steps_per_collision) + " = " +
                  rheology::format_number(dt_) + " sqrt(d/g) (t_c of the lightest pair, d = " +
                  rheology::format_number(1.0 - config_.diameter_cut * config_.polydispersity) + ")");
  lines.push_back("threads: " + std::to_string(sim_->threads()));
  return lines;
}

namespace {

scene::ConfigFields config_fields(const InclineConfig& c) {
  const auto num = [](double v) { return scene::field_text(v); };
  const auto opt = [](const std::optional<double>& v) { return scene::field_text(v); };
  return {{"theta", num(c.theta_deg)},
          {"height", num(c.height)},
          {"E-tilde", num(c.E_tilde)},
          {"en", num(c.e_n)},
          {"A-tilde", num(c.A_tilde)},
          {"Gamma-g", opt(c.Gamma_g)},
          {"f-tilde", opt(c.f_tilde)},
          {"mu-g", num(c.mu_g)},
          {"L", num(c.L)},
          {"seed", std::to_string(c.seed)},
          {"contact", c.contact},
          {"damping", c.damping},
          {"steps-per-collision", num(c.steps_per_collision)},
          {"skin", num(c.skin)},
          {"polydispersity", num(c.polydispersity)},
          {"diameter-cut", num(c.diameter_cut)},
          {"wall-spacing", num(c.wall_spacing)},
          {"samples-per-time", num(c.samples_per_time)},
          {"max-overlap", num(c.max_overlap)},
          {"initial-solid-fraction", num(c.initial_solid_fraction)},
          {"preparation-drag", num(c.preparation_drag)},
          {"preparation-max-time", num(c.preparation_max_time)}};
}

}  // namespace

void Incline::save_checkpoint(const std::string& path) const {
  std::ostringstream out(std::ios::binary);
  scene::put_fields(out, config_fields(config_));
  for (double v : {dt_, t_c_, f_, base_offset_, flow_start_time_, flow_wall_s_, prep_wall_s_}) binary::put(out, v);
  binary::put(out, flow_steps_);
  binary::put(out, static_cast<std::uint8_t>(prepared_));
  binary::put(out, static_cast<std::uint8_t>(flow_started_));
  binary::put(out, samples_);
  profiles_.save(out);
  sim_->save(out);
  scene::write_checkpoint_file(path, checkpoint_magic, out.str());
}

std::unique_ptr<Incline> Incline::resume(const std::string& path, const InclineConfig& config) {
  const std::string body =
      scene::checkpoint_body(scene::read_checkpoint_bytes(path), path, checkpoint_magic, "incline");
  std::istringstream in(body, std::ios::binary);
  try {
    scene::check_fields(in, config_fields(config));
    auto run = std::make_unique<Incline>(config);
    for (double* v : {&run->dt_, &run->t_c_, &run->f_, &run->base_offset_, &run->flow_start_time_,
                      &run->flow_wall_s_, &run->prep_wall_s_})
      binary::get(in, *v);
    binary::get(in, run->flow_steps_);
    std::uint8_t prepared = 0, started = 0;
    binary::get(in, prepared);
    binary::get(in, started);
    run->prepared_ = prepared != 0;
    run->flow_started_ = started != 0;
    binary::get(in, run->samples_);
    run->profiles_.load(in);
    run->sim_->load(in);
    if (in.peek() != std::char_traits<char>::eof()) throw std::runtime_error("trailing bytes after the state (corrupt)");
    // Gravity is the scene's, not the engine's state: tilted once the flow has started.
    if (run->flow_started_) run->sim_->set_gravity({std::sin(run->theta()), 0.0, -std::cos(run->theta())});
    if (!run->samples_.empty() && run->samples_.back().time > config.time + 1e-9)
      throw std::runtime_error("it has reached time " + std::to_string(run->samples_.back().time) +
                               ", beyond this run's time " + rheology::format_number(config.time) +
                               "; allowed: a time at or above the checkpoint's");
    return run;
  } catch (const std::exception& e) {
    throw std::runtime_error("resume: checkpoint " + path + ": " + e.what());
  }
}

ProfileShape fit_profile_shape(const HeightProfile& profile, double h, double surface_velocity) {
  std::vector<double> z, u;
  for (std::size_t k = 0; k < profile.z.size(); ++k)
    if (profile.z[k] >= 1.0 && profile.z[k] <= h - 1.0) {
      z.push_back(profile.z[k]);
      u.push_back(profile.vx[k]);
    }
  if (z.size() < 4)
    throw std::runtime_error("profile shape: only " + std::to_string(z.size()) +
                             " bins between 1 d and h - 1 d; a layer of at least 6 d is needed");
  if (!(std::abs(surface_velocity) > 0.0)) throw std::runtime_error("profile shape: the surface does not move");
  ProfileShape shape;
  shape.bins = z.size();
  // For a given n, u = u_0 + a g(z), g = h^n - (h - z)^n, is linear in (u_0, a): the normal equations.
  auto fit = [&](double n, double& u0, double& a) {
    double S = 0.0, Sg = 0.0, Sgg = 0.0, Su = 0.0, Sgu = 0.0;
    for (std::size_t k = 0; k < z.size(); ++k) {
      const double g = std::pow(h, n) - std::pow(std::max(h - z[k], 0.0), n);
      S += 1.0;
      Sg += g;
      Sgg += g * g;
      Su += u[k];
      Sgu += g * u[k];
    }
    const double det = S * Sgg - Sg * Sg;
    a = det != 0.0 ? (S * Sgu - Sg * Su) / det : 0.0;
    u0 = (Su - a * Sg) / S;
    double r2 = 0.0;
    for (std::size_t k = 0; k < z.size(); ++k) {
      const double g = std::pow(h, n) - std::pow(std::max(h - z[k], 0.0), n);
      r2 += (u[k] - u0 - a * g) * (u[k] - u0 - a * g);
    }
    return std::sqrt(r2 / static_cast<double>(z.size())) / std::abs(surface_velocity);
  };
  auto profile_at = [&](double n, double u0, double a) {
    std::vector<double> v;
    for (double zk : z) v.push_back(u0 + a * (std::pow(h, n) - std::pow(std::max(h - zk, 0.0), n)));
    return v;
  };
  double u0 = 0.0, a = 0.0;
  shape.rms_relative_bagnold = fit(1.5, u0, a);
  shape.u_bagnold = profile_at(1.5, u0, a);
  shape.rms_relative_linear = fit(1.0, u0, a);
  // The exponent by golden section; the residual is unimodal in n for the profiles met here.
  shape.exponent = rheology::golden_section_minimum([&](double n) { return fit(n, u0, a); }, 0.5, 3.0, 1e-4);
  shape.rms_relative = fit(shape.exponent, shape.u_slip, shape.amplitude);
  shape.z = z;
  shape.u_fit = profile_at(shape.exponent, shape.u_slip, shape.amplitude);
  return shape;
}

InclineProfileAnalysis analyse_incline_profile(const HeightProfile& profile, double H_mean, double surface_velocity,
                                               bool flowing, double wall_layer) {
  InclineProfileAnalysis a;
  a.fit_from = wall_layer;
  a.fit_to = H_mean - wall_layer;
  a.T_decay = fit_exponential_decay(profile.z, profile.T, a.fit_from, a.fit_to);
  a.T_inst_decay = fit_exponential_decay(profile.z, profile.T_inst, a.fit_from, a.fit_to);
  if (!flowing) {
    a.shape_note = "the layer is at rest";
    return a;
  }
  try {
    a.shape = fit_profile_shape(profile, H_mean, surface_velocity);
  } catch (const std::runtime_error& e) {
    a.shape_note = e.what();
  }
  return a;
}

}  // namespace vibrheo::dem
