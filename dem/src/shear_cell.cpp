#include "vibrheo/dem/shear_cell.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "binary_io.hpp"
#include "clock.hpp"
#include "packing.hpp"
#include "scene_common.hpp"
#include "vibrheo/dem/contact_parameters.hpp"
#include "vibrheo/dem/statistics.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::dem {

namespace {

constexpr double pi = std::numbers::pi;

// Height profiles: bins of a quarter d over twice the prepared gap (grains above go in the last bin), fine
// enough to resolve the first grain layer at a vibrated wall, where a weakened bed slides; snapshots summed in
// blocks of 4 samples (~200 blocks over a strain of 2 at the default 400 samples per strain).
constexpr double profile_bin_width = 0.25;
HeightProfileAccumulator profile_accumulator(double H_prepared) {
  const auto n_bins = static_cast<std::size_t>(std::ceil(2.0 * H_prepared / profile_bin_width)) + 1;
  return HeightProfileAccumulator(n_bins, profile_bin_width, 4);
}
using packing::draw_diameter;
using packing::sphere_mass;

[[noreturn]] void bad(const std::string& field, const std::string& message) {
  throw std::invalid_argument(field + ": " + message);
}

}  // namespace

void ShearCellConfig::validate() const {
  rheology::require_in_interval("I", I, 0.0, false, 1.0, true);
  rheology::require_in_interval("p-tilde", p_tilde, 1e-8, true, 0.1, true);
  scene::validate_vibration(A_tilde, "Gamma", Gamma, 1e6, f_tilde);
  if (n_particles < 10 || n_particles > 100000000)
    bad("n-particles", "got " + std::to_string(n_particles) + "; allowed: [10, 1e8]");
  // Memory, before anything is allocated.
  scene::require_memory("n-particles", std::to_string(n_particles), static_cast<double>(n_particles));
  rheology::require_in_interval("L", L, 4.0, true, 1e4, true);
  rheology::require_in_interval("strain", strain, 0.0, false, 1e4, true);
  if (top_wall_mass) rheology::require_in_interval("top-wall-mass", *top_wall_mass, 0.0, false, 1e12, true);
  rheology::require_in_interval("samples-per-strain", samples_per_strain, 10.0, true, 1e6, true);
  // The summary needs this many samples (steady-state detection and the bootstrap): known before the run.
  const double samples = strain * samples_per_strain;
  rheology::require_count_at_most("strain", "got " + rheology::format_number(strain) + " at samples-per-strain " +
                                                rheology::format_number(samples_per_strain),
                                  samples, 1e7, "time-series samples");
  if (samples < 2.0 * static_cast<double>(stats::min_samples))
    bad("strain", "got " + rheology::format_number(strain) + ": " + rheology::format_number(std::floor(samples)) +
                      " samples at samples-per-strain " + rheology::format_number(samples_per_strain) +
                      "; allowed: strain x samples-per-strain >= " + std::to_string(2 * stats::min_samples));
  scene::validate_grain_settings({contact, damping, e_n, mu_g, steps_per_collision, skin, polydispersity, diameter_cut,
                                  wall_spacing, max_overlap, initial_solid_fraction, preparation_drag,
                                  preparation_max_time});
}

ShearCell::ShearCell(ShearCellConfig config) : config_(std::move(config)) {
  config_.validate();
  build();
}

std::size_t ShearCell::n_wall_particles() const {
  return sim_->particles().size() - sim_->particles().n_free;
}

void ShearCell::build() {
  const auto& c = config_;
  std::mt19937_64 rng(c.seed);
  const double d_max = 1.0 + c.diameter_cut * c.polydispersity;
  const double d_min = 1.0 - c.diameter_cut * c.polydispersity;
  const PeriodicBox box{c.L, c.L};

  // --- Walls: two square-lattice layers each, the outer one offset by half a cell so that it
  // covers the inner layer's holes; diameters from the flow's distribution. ---
  const auto bottom = packing::rough_wall(rng, c.L, c.wall_spacing, c.polydispersity, c.diameter_cut, -1.0);
  const auto top = packing::rough_wall(rng, c.L, c.wall_spacing, c.polydispersity, c.diameter_cut, +1.0);
  // Inner surfaces: mean of (centre +- radius) over the inner layer.
  bottom_surface_ = packing::inner_surface(bottom, -1.0);
  top_surface_ = packing::inner_surface(top, +1.0);

  // --- Flow particles: random sequential addition at the initial solid fraction. ---
  std::vector<double> diameters(c.n_particles);
  double volume = 0.0;
  for (auto& d : diameters) {
    d = draw_diameter(rng, c.polydispersity, c.diameter_cut);
    volume += pi / 6.0 * d * d * d;
  }
  // Largest first: big grains are the hardest to place.
  std::sort(diameters.begin(), diameters.end(), std::greater<>());
  const double z_lo = bottom_surface_ + 0.5 * d_max;  // clear of the bottom wall's bumps
  const double height = volume / (c.initial_solid_fraction * c.L * c.L);
  ParticleSystem p;
  try {
    packing::place_loose(rng, box, diameters, z_lo, height, d_max, p);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("shear cell: ") + e.what());
  }

  // --- Wall particles and bodies. ---
  std::vector<RigidWall> walls;
  const double z_top = z_lo + height + 0.5 * d_max - top_surface_;
  walls.push_back(scene::add_wall(p, bottom, "bottom", 0, 0.0));
  walls.push_back(scene::add_wall(p, top, "top", 1, z_top));
  auto& top_wall = walls[1];
  if (c.top_wall_mass) top_wall.mass = *c.top_wall_mass;
  top_wall.free_z = true;
  top_wall.external_fz = -F_p();

  // --- Contact model and time step from the stiffest and lightest pair. ---
  auto model = scene::grain_contact_model(c.contact, c.damping, E(), c.e_n, c.mu_g);
  // Vibration: the frequency from Gamma (or f_tilde), in units d = rho = p = 1.
  if (c.A_tilde > 0.0) {
    if (c.Gamma)
      f_ = rheology::frequency_from_Gamma(*c.Gamma, c.A_tilde, 1.0, 1.0, 1.0);
    else
      f_ = *c.f_tilde / (2.0 * pi * std::sqrt(1.0 / E()));  // f_tilde = 2 pi f d sqrt(rho / E)
  }
  const double omega = 2.0 * pi * f_;
  const double v_ref = std::max({1.0, c.A_tilde * omega, c.I * 2.0 * height});
  const auto step = scene::choose_time_step(*model, d_min, v_ref, c.steps_per_collision, f_, E());
  t_c_ = step.collision_time;
  dt_ = step.dt;
  // The bottom wall stays still during preparation; run() switches the vibration on.
  walls[0].amplitude = 0.0;
  walls[0].omega = omega;

  SimulationOptions opt;
  opt.dt = dt_;
  opt.skin = c.skin;
  opt.drag = c.preparation_drag;
  sim_ = std::make_unique<Simulation>(box, std::move(p), std::move(walls), std::move(model), opt);
}

double ShearCell::current_H() const {
  const auto& w = sim_->walls();
  return (w[1].Z + top_surface_) - (w[0].Z + bottom_surface_);
}

void ShearCell::check_health(const char* phase) const {
  const auto& sim = *sim_;
  const auto where = scene::where(sim, phase);
  // Energy the walls can give a grain: its mass times the square of the fastest wall speed, plus the
  // pressure scale p d^3 = 1. A hundred times that is a blow-up, not physics.
  const double wall_speed = std::max(v_, config_.A_tilde * 2.0 * pi * f_);
  scene::check_grains(sim, config_.max_overlap, 100.0 * (1.0 + sphere_mass(1.0) * wall_speed * wall_speed), where,
                      "grains too soft for the load or the shaking: lower p-tilde, or raise steps-per-collision "
                      "if the step is too coarse");
  const double H = current_H();
  if (!std::isfinite(H)) throw BlowUp(where + ": the wall gap H is not finite");
  if (H_prep_ > 0.0 && H > 4.0 * H_prep_) {
    const std::string what = where + ": the top wall left the packing (H = " + std::to_string(H) +
                             " d, prepared " + std::to_string(H_prep_) + " d)";
    if (config_.A_tilde <= 0.0 || f_ <= 0.0) throw BlowUp(what + " with no vibration to lift it");
    // The base, at its peak speed u = A 2 pi f, can launch the lid, which F_p / M_top decelerates: a single
    // throw rises u^2 M_top / (2 F_p) (about A_tilde Gamma / 2 grain diameters for a one-layer lid), and a
    // bed that bounces like a ball on a vibrating plate is thrown higher each time. Physics, not a fault.
    const double u_base = config_.A_tilde * 2.0 * pi * f_;
    const double lid_flight = u_base * u_base * sim.walls()[1].mass / (2.0 * F_p());
    throw Fluidised(what + ": the vibration fluidises the bed and throws the lid (one throw at the base's peak "
                    "speed rises " + std::to_string(lid_flight) + " d); no dense steady state, so no mu: "
                    "lower A_tilde or Gamma for the paper's dense regime");
  }
}

void ShearCell::prepare() {
  auto& sim = *sim_;
  const double t0 = monotonic_seconds();
  sim.set_drag(config_.preparation_drag);
  const auto chunk = static_cast<std::int64_t>(std::ceil(1.0 / dt_));  // one time unit d sqrt(rho/p)
  const double n = static_cast<double>(config_.n_particles);
  double H_previous = current_H();
  // Compression: the top wall, loaded by F_p, pushes the loose grains down; drag removes the kinetic
  // energy. Done when the height has stopped changing and the grains are at rest. At rest means their
  // translation: the drag does not act on rotation, so a frictional rattler (no contact to stop it) may
  // spin on, which the packing does not feel.
  for (double t = 0.0;; t += 1.0) {
    sim.run(chunk);
    check_health("preparation");
    const double H = current_H();
    const double ke = sim.translational_kinetic_energy() / n;
    if (t > 5.0 && std::abs(H - H_previous) < 5e-4 * H && ke < 1e-5) break;
    if (t > config_.preparation_max_time)
      throw std::runtime_error("preparation: the packing did not settle within preparation-max-time = " +
                               std::to_string(config_.preparation_max_time) + " (H = " + std::to_string(H) +
                               ", translational kinetic energy per grain " + std::to_string(ke) +
                               "); the lid compresses the loose grains against the drag of every grain ahead of "
                               "it, a time growing as n-particles x height: for a tall cell lower "
                               "preparation-drag (0.03 settles a 160 d cell in a few hundred time units) or raise "
                               "preparation-max-time");
    H_previous = H;
  }
  // Relaxation without drag.
  sim.set_drag(0.0);
  sim.run(2 * chunk);
  check_health("relaxation");
  H_prep_ = current_H();
  v_ = config_.I * H_prep_;  // gamma_dot = I in units d = rho = p = 1
  prep_wall_s_ = monotonic_seconds() - t0;
  prepared_ = true;
}

void ShearCell::start_shear() {
  if (!prepared_) prepare();
  auto& sim = *sim_;
  auto& walls = sim.walls();
  auto& p = sim.particles();
  // Start the shear: the top wall at v, the grains on a linear profile (shortens the transient).
  walls[1].VX = v_;
  const double z0 = walls[0].Z + bottom_surface_;
  for (std::size_t i = 0; i < p.n_free; ++i) p.vx[i] = v_ * std::clamp((p.z[i] - z0) / H_prep_, 0.0, 1.0);
  // Vibration of the bottom wall: Z = Z0 + A sin(2 pi f (t - t_start)).
  walls[0].Z0 = walls[0].Z;
  walls[0].amplitude = config_.A_tilde;
  walls[0].t0 = sim.time();
  walls[0].VZ = config_.A_tilde * walls[0].omega;
  sim.refresh();
  profiles_ = profile_accumulator(H_prep_);
  shear_start_time_ = sim.time();
  shear_started_ = true;
}

std::int64_t ShearCell::shear_total_steps() const {
  return static_cast<std::int64_t>(std::ceil(config_.strain / (v_ / H_prep_) / dt_));
}

std::int64_t ShearCell::sample_interval() const {
  const double gamma_dot = v_ / H_prep_;
  return std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::llround(1.0 / gamma_dot / dt_ / config_.samples_per_strain)));
}

void ShearCell::run(const ShearRunOptions& options) {
  if (!shear_started_) start_shear();
  auto& sim = *sim_;
  auto& walls = sim.walls();
  auto& p = sim.particles();
  const double gamma_dot = v_ / H_prep_;
  const auto total_steps = shear_total_steps();
  const auto interval = sample_interval();
  samples_.reserve(static_cast<std::size_t>(total_steps / interval + 1));
  double t_wall0 = monotonic_seconds();
  const double n_free = static_cast<double>(p.n_free);
  std::int64_t done = shear_steps_;
  double last_checkpoint_strain = done > 0 ? samples_.back().strain : 0.0;
  while (done < total_steps) {
    const std::int64_t n = std::min(interval, total_steps - done);
    double F_tau = 0.0, F_n = 0.0, H = 0.0, Z = 0.0, F_bottom = 0.0;
    for (std::int64_t s = 0; s < n; ++s) {
      sim.step();
      F_tau -= walls[1].Fx;  // the grains push back against the wall's motion
      F_bottom += walls[0].Fx;
      F_n += walls[1].Fz;
      H += current_H();
      const auto& st = sim.contact_stats();
      Z += static_cast<double>(st.contacts + st.free_free_contacts) / n_free;
    }
    done += n;
    const double inv = 1.0 / static_cast<double>(n);
    ShearSample sample;
    sample.step = sim.steps();
    sample.time = sim.time() - shear_start_time_;
    sample.strain = gamma_dot * sample.time;
    sample.F_tau = F_tau * inv;
    sample.F_tau_bottom = F_bottom * inv;
    sample.F_normal = F_n * inv;
    sample.H = H * inv;
    sample.coordination = Z * inv;
    sample.kinetic_energy = sim.kinetic_energy();
    samples_.push_back(sample);
    profiles_.add_snapshot(samples_.size() - 1, p, walls[0].Z + bottom_surface_);
    check_health("shear");
    shear_steps_ = done;
    if (options.progress) options.progress(sample.strain, config_.strain, sample.F_tau / F_p());
    if (options.on_sample) options.on_sample(*this, sample);
    if (!options.checkpoint_path.empty() && options.checkpoint_every_strain > 0.0 &&
        sample.strain - last_checkpoint_strain >= options.checkpoint_every_strain && done < total_steps) {
      shear_wall_s_ += monotonic_seconds() - t_wall0;
      t_wall0 = monotonic_seconds();
      save_checkpoint(options.checkpoint_path);
      last_checkpoint_strain = sample.strain;
    }
  }
  shear_wall_s_ += monotonic_seconds() - t_wall0;
}

ShearCellSummary summarise_samples(const std::vector<ShearSample>& samples, double F_p, double v,
                                   std::uint64_t seed) {
  if (samples.size() < 2 * stats::min_samples)
    throw std::runtime_error("summary: only " + std::to_string(samples.size()) +
                             " samples; run a longer strain or raise samples-per-strain");
  std::vector<double> F(samples.size());
  for (std::size_t k = 0; k < F.size(); ++k) F[k] = samples[k].F_tau;
  // Steady state: MSER-5 on F_tau (docs/dem.md); mu and its error from the rest.
  const auto steady = stats::detect_steady_state(F);
  const std::span<const double> tail(F.data() + steady.start, F.size() - steady.start);
  const auto estimate = stats::block_bootstrap_mean(tail, seed);
  ShearCellSummary s;
  s.mu = estimate.mean / F_p;
  s.mu_stderr = estimate.standard_error / F_p;
  s.tau_int_samples = estimate.tau_int;
  s.samples_used = tail.size();
  s.steady_state_reached = steady.reached;
  s.steady_start_strain = samples[steady.start].strain;
  double H = 0.0, Fn = 0.0, Z = 0.0;
  for (std::size_t k = steady.start; k < samples.size(); ++k) {
    H += samples[k].H;
    Fn += samples[k].F_normal;
    Z += samples[k].coordination;
  }
  const double inv = 1.0 / static_cast<double>(tail.size());
  s.H_mean = H * inv;
  s.F_normal_mean = Fn * inv;
  s.coordination_mean = Z * inv;
  s.I = v / s.H_mean;  // I = gamma_dot d sqrt(rho/p) with gamma_dot = v / <H>
  return s;
}

ShearCellSummary ShearCell::summarise() const { return summarise_samples(samples_, F_p(), v_, config_.seed); }

HeightProfile ShearCell::height_profile(const ShearCellSummary& summary) const {
  // The steady start as a sample index: the first sample at or after the summary's steady strain.
  std::size_t first = 0;
  while (first < samples_.size() && samples_[first].strain < summary.steady_start_strain) ++first;
  return profiles_.steady(first, config_.L);
}

void ShearCell::adopt_peer_shear(std::vector<ShearSample> samples, std::int64_t steps, double wall_s,
                                 std::string engine) {
  if (!shear_started_ || shear_steps_ != 0)
    throw std::logic_error("adopt_peer_shear: the cell must be at the start of its shear (start_shear(), no run)");
  samples_ = std::move(samples);
  shear_steps_ = steps;
  shear_wall_s_ = wall_s;
  engine_ = std::move(engine);
}

std::vector<std::string> ShearCell::active_physics() const {
  std::vector<std::string> lines;
  if (engine_ != "vibrheo")
    lines.push_back("engine: " + engine_ + " sheared the cell that vibrheo prepared (no height profiles)");
  lines.push_back("contact: " + sim_->model().description());
  lines.push_back(config_.mu_g > 0.0 ? "friction: on (mu_g = " + std::to_string(config_.mu_g) +
                                           "): Cundall-Strack springs and grain rotation integrated"
                                     : "friction: off (mu_g = 0): no tangential or rotational work");
  if (config_.A_tilde > 0.0 && f_ > 0.0) {
    const double Gamma = rheology::Gamma(config_.A_tilde, f_, 1.0, 1.0, 1.0);
    lines.push_back("vibration: on (A_tilde = " + std::to_string(config_.A_tilde) + ", f = " + std::to_string(f_) +
                    ", Gamma = " + std::to_string(Gamma) +
                    ", f_tilde = " + std::to_string(rheology::f_tilde(f_, 1.0, 1.0, E())) + ")");
  } else {
    lines.push_back("vibration: off (A_tilde = 0): the bottom wall is fixed");
  }
  lines.push_back("time step: dt = t_c / " + std::to_string(config_.steps_per_collision) + " = " +
                  std::to_string(dt_) + " (t_c of the lightest pair, d = " +
                  std::to_string(1.0 - config_.diameter_cut * config_.polydispersity) + ")");
  if (engine_ != "vibrheo") return lines;  // the peer's own threads and ranks are its business
  const int threads = sim_->threads();
  lines.push_back("threads: " + std::to_string(threads) +
                  (threads == 1 ? " (the free particles in one slab)"
                                : " (the free particles in " + std::to_string(threads) +
                                      " z-slabs of equal list work, one per thread)") +
                  (sim_->reorders_particles() ? "; particles kept in cell order" : "; particles in creation order"));
  return lines;
}

namespace {

// Format 4 ends with an FNV-1a checksum of everything after the magic (a flipped bit is refused, not resumed);
// format 3 adds the height profiles, format 2 the particle ids (the engine reorders particles). Formats 1 - 3
// still load (without a checksum; the profiles of 1 and 2 start at the resume).
constexpr char checkpoint_magic[] = "VIBRHEO-SHEAR-CHECKPOINT-4";
constexpr char checkpoint_magic_v3[] = "VIBRHEO-SHEAR-CHECKPOINT-3";
constexpr char checkpoint_magic_v2[] = "VIBRHEO-SHEAR-CHECKPOINT-2";
constexpr char checkpoint_magic_v1[] = "VIBRHEO-SHEAR-CHECKPOINT-1";

// The configuration as (name, text) pairs, in a fixed order: written to the checkpoint and compared on resume.
scene::ConfigFields config_fields(const ShearCellConfig& c) {
  const auto num = [](double v) { return scene::field_text(v); };
  const auto opt = [](const std::optional<double>& v) { return scene::field_text(v); };
  return {{"I", num(c.I)},
          {"p-tilde", num(c.p_tilde)},
          {"en", num(c.e_n)},
          {"A-tilde", num(c.A_tilde)},
          {"Gamma", opt(c.Gamma)},
          {"f-tilde", opt(c.f_tilde)},
          {"mu-g", num(c.mu_g)},
          {"n-particles", std::to_string(c.n_particles)},
          {"L", num(c.L)},
          {"seed", std::to_string(c.seed)},
          {"contact", c.contact},
          {"damping", c.damping},
          {"steps-per-collision", num(c.steps_per_collision)},
          {"skin", num(c.skin)},
          {"polydispersity", num(c.polydispersity)},
          {"diameter-cut", num(c.diameter_cut)},
          {"wall-spacing", num(c.wall_spacing)},
          {"top-wall-mass", opt(c.top_wall_mass)},
          {"samples-per-strain", num(c.samples_per_strain)},
          {"max-overlap", num(c.max_overlap)},
          {"initial-solid-fraction", num(c.initial_solid_fraction)},
          {"preparation-drag", num(c.preparation_drag)},
          {"preparation-max-time", num(c.preparation_max_time)}};
}

}  // namespace

void ShearCell::save_checkpoint(const std::string& path) const {
  std::ostringstream out(std::ios::binary);
  scene::put_fields(out, config_fields(config_));
  for (double v : {dt_, t_c_, v_, H_prep_, f_, bottom_surface_, top_surface_, shear_start_time_, shear_wall_s_,
                   prep_wall_s_})
    binary::put(out, v);
  binary::put(out, shear_steps_);
  binary::put(out, static_cast<std::uint8_t>(prepared_));
  binary::put(out, static_cast<std::uint8_t>(shear_started_));
  binary::put(out, samples_);
  profiles_.save(out);
  sim_->save(out);
  scene::write_checkpoint_file(path, checkpoint_magic, out.str());
}

std::unique_ptr<ShearCell> ShearCell::resume(const std::string& path, const ShearCellConfig& config) {
  const std::string bytes = scene::read_checkpoint_bytes(path);
  const std::string m(bytes.c_str(), std::min(bytes.size(), std::strlen(checkpoint_magic)));
  const int format = m == checkpoint_magic      ? 4
                     : m == checkpoint_magic_v3 ? 3
                     : m == checkpoint_magic_v2 ? 2
                     : m == checkpoint_magic_v1 ? 1
                                                : 0;
  if (format == 0 || bytes.size() < sizeof checkpoint_magic)
    throw std::runtime_error("resume: " + path + " is not a vibrheo shear-cell checkpoint (or is corrupt)");
  // Format 4 is checked (magic, checksum) by the shared reader; 1 - 3 follow their magic directly.
  const std::string body = format >= 4 ? scene::checkpoint_body(bytes, path, checkpoint_magic, "shear-cell")
                                       : bytes.substr(sizeof checkpoint_magic);
  std::istringstream in(body, std::ios::binary);
  try {
    scene::check_fields(in, config_fields(config));
    auto cell = std::make_unique<ShearCell>(config);
    for (double* v : {&cell->dt_, &cell->t_c_, &cell->v_, &cell->H_prep_, &cell->f_, &cell->bottom_surface_,
                      &cell->top_surface_, &cell->shear_start_time_, &cell->shear_wall_s_, &cell->prep_wall_s_})
      binary::get(in, *v);
    binary::get(in, cell->shear_steps_);
    std::uint8_t prepared = 0, started = 0;
    binary::get(in, prepared);
    binary::get(in, started);
    cell->prepared_ = prepared != 0;
    cell->shear_started_ = started != 0;
    binary::get(in, cell->samples_);
    if (format >= 3) {
      cell->profiles_.load(in);
    } else if (cell->shear_started_) {
      cell->profiles_ = profile_accumulator(cell->H_prep_);
    }
    cell->sim_->load(in, std::min(format, 2));
    if (format >= 4 && in.peek() != std::char_traits<char>::eof())
      throw std::runtime_error("trailing bytes after the state (corrupt)");
    // A shorter strain than the checkpoint has done would give a record whose parameters contradict its series.
    if (!cell->samples_.empty() && cell->samples_.back().strain > config.strain + 1e-12)
      throw std::runtime_error("it has reached strain " + std::to_string(cell->samples_.back().strain) +
                               ", beyond this run's strain " + rheology::format_number(config.strain) +
                               "; allowed: a strain at or above the checkpoint's");
    return cell;
  } catch (const std::exception& e) {
    throw std::runtime_error("resume: checkpoint " + path + ": " + e.what());
  }
}

}  // namespace vibrheo::dem
