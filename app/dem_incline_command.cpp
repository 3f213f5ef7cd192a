// `vibrheo dem run --scene incline`: a gravity-driven layer on a vibrated incline (dem/incline.hpp).

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "dem_scenes.hpp"
#include "vibrheo/dem/incline.hpp"
#include "vibrheo/dem/run_record.hpp"
#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::app {

using rheology::InputError;

std::unique_ptr<rheology::FileLock> lock_output(const std::optional<std::string>& out) {
  if (!out) return nullptr;
  auto lock = std::make_unique<rheology::FileLock>(*out + ".lock");
  if (!lock->held())
    throw InputError("out", lock->error().empty()
                                ? "'" + *out + "' is being written by another vibrheo process (" + *out +
                                      ".lock is held); allowed: another --out, or wait for that run"
                                : lock->error());
  return lock;
}

namespace {
constexpr const char* incline_only[] = {"theta", "height", "E-tilde", "Gamma-g", "time", "samples-per-time", nullptr};
}

const char* const* incline_only_inputs() { return incline_only; }

void add_incline_inputs(CLI::App& sub, InputSet& inputs) {
  inputs.add_number(sub, "theta", "deg", "Incline: tilt of the base, in [0, 60) degrees (required)");
  inputs.add_number(sub, "height", "d", "Incline: layer height (grains of volume 0.6 L^2 height; default 20)");
  inputs.add_number(sub, "E-tilde", "", "Incline: grain stiffness E / (rho g d) (default 1e4)");
  inputs.add_number(sub, "Gamma-g", "", "Incline: base acceleration A (2 pi f)^2 / g (with --A-tilde)");
  inputs.add_number(sub, "time", "sqrt(d/g)", "Incline: flow time after the tilt (default 500)");
  inputs.add_number(sub, "samples-per-time", "", "Incline: time-series samples per sqrt(d/g) (default 2)");
}

nlohmann::ordered_json decay_json(const dem::ExponentialDecay& d) {
  return {{"resolved", d.resolved}, {"significant", d.significant}, {"within_range", d.within_range},
          {"length", d.length},     {"far", d.far},                 {"excess", d.excess},
          {"rms", d.rms},           {"points", d.points},           {"note", d.note}};
}

nlohmann::ordered_json analysis_json(const dem::InclineProfileAnalysis& a) {
  const auto decay = decay_json;
  nlohmann::ordered_json j;
  if (a.shape)
    j["profile_shape"] = {{"exponent", a.shape->exponent},
                          {"u_slip", a.shape->u_slip},
                          {"amplitude", a.shape->amplitude},
                          {"rms_relative", a.shape->rms_relative},
                          {"rms_relative_bagnold", a.shape->rms_relative_bagnold},
                          {"rms_relative_linear", a.shape->rms_relative_linear},
                          {"bins", a.shape->bins},
                          {"z", a.shape->z},
                          {"u_fit", a.shape->u_fit},
                          {"u_bagnold", a.shape->u_bagnold}};
  else
    j["profile_shape"] = {{"note", a.shape_note}};
  j["T_decay"] = decay(a.T_decay);
  j["T_inst_decay"] = decay(a.T_inst_decay);
  j["decay_fit_from"] = a.fit_from;
  j["decay_fit_to"] = a.fit_to;
  return j;
}

namespace {

dem::InclineConfig incline_config(const InputSet& in) {
  dem::InclineConfig c;
  const auto theta = in.number("theta");
  if (!theta) throw InputError("theta", "missing; allowed: the tilt in [0, 60) degrees, with --scene incline");
  c.theta_deg = *theta;
  if (const auto v = in.number("height")) c.height = *v;
  if (const auto v = in.number("E-tilde")) c.E_tilde = *v;
  if (const auto v = in.number("time")) c.time = *v;
  if (const auto v = in.number("samples-per-time")) c.samples_per_time = *v;
  c.e_n = *in.number("en");
  c.A_tilde = *in.number("A-tilde");
  c.Gamma_g = in.number("Gamma-g");
  c.f_tilde = in.number("f-tilde");
  c.mu_g = *in.number("mu-g");
  c.contact = *in.text("contact");
  if (const auto damping = in.text("damping")) c.damping = *damping;
  c.L = *in.number("L");
  c.seed = integer_input(in, "seed", 0, 9e15);
  c.steps_per_collision = *in.number("steps-per-collision");
  c.skin = *in.number("skin");
  c.preparation_drag = *in.number("preparation-drag");
  c.preparation_max_time = *in.number("preparation-max-time");
  c.validate();  // std::invalid_argument naming the field: bad input (exit 2)
  return c;
}

nlohmann::ordered_json summary_json(const dem::Incline& run, const dem::InclineSummary& s,
                                    const std::optional<std::string>& out) {
  const auto& c = run.config();
  nlohmann::ordered_json j;
  j["scene"] = "incline";
  j["flux"] = s.flux;
  j["flux_stderr"] = s.flux_stderr;
  j["surface_velocity"] = s.surface_velocity;
  j["base_velocity"] = s.base_velocity;
  j["H_mean"] = s.H_mean;
  j["phi_bulk"] = s.phi_bulk;
  j["flowing"] = s.flowing;
  j["base_friction"] = s.base_friction;
  j["tan_theta"] = std::tan(run.theta());
  j["steady_start_time"] = s.steady_start_time;
  j["steady_state_reached"] = s.steady_state_reached;
  j["samples_used"] = s.samples_used;
  const auto& p = s.profile;
  j["T_bulk"] = p.T_bulk;
  const auto analysis = dem::analyse_incline_profile(p, s.H_mean, s.surface_velocity, s.flowing);
  j.update(analysis_json(analysis));
  j["profile"] = {{"z", p.z}, {"vx", p.vx}, {"phi", p.phi}, {"T", p.T}, {"T_inst", p.T_inst},
                  {"grains", p.grains}, {"bin_width", p.bin_width}, {"snapshots", p.snapshots}};
  j["units"] = "d = rho = g = 1: lengths in d, velocities in sqrt(g d), flux in d sqrt(g d), time in sqrt(d/g)";
  j["inputs"] = {{"theta", c.theta_deg}, {"height", c.height}, {"E_tilde", c.E_tilde}, {"en", c.e_n},
                 {"A_tilde", c.A_tilde}, {"Gamma_g", c.Gamma_g ? nlohmann::ordered_json(*c.Gamma_g) : nullptr},
                 {"f_tilde", c.f_tilde ? nlohmann::ordered_json(*c.f_tilde) : nullptr}, {"mu_g", c.mu_g},
                 {"contact", c.contact}, {"L", c.L}, {"time", c.time}, {"seed", c.seed},
                 {"steps_per_collision", c.steps_per_collision}, {"frequency", run.frequency()}};
  j["n_particles"] = run.n_particles();
  j["n_base_particles"] = run.n_base_particles();
  j["steps"] = run.flow_steps();
  j["wall_s"] = run.flow_wall_seconds();
  j["preparation_wall_s"] = run.preparation_wall_seconds();
  const double all = static_cast<double>(run.n_particles() + run.n_base_particles());
  j["particle_steps_per_s"] = static_cast<double>(run.flow_steps()) * all / std::max(run.flow_wall_seconds(), 1e-9);
  j["dt"] = run.dt();
  j["active"] = run.active_physics();
  j["record"] = out ? nlohmann::ordered_json(*out) : nlohmann::ordered_json(nullptr);
  j["code_version"] = dem::code_version();
  return j;
}

}  // namespace

int run_incline(const InputSet& inputs, bool resume, bool json) {
  const auto c = incline_config(inputs);
  const int threads = thread_count(inputs, "threads");
  const auto out = inputs.text("out");
  const auto every = inputs.number("checkpoint-every");
  if (every && !out) throw InputError("checkpoint-every", "needs --out (the checkpoint is written next to it)");
  if (every) rheology::require_positive("checkpoint-every", *every);
  if (resume && !out) throw InputError("resume", "needs --out (the checkpoint is OUT.checkpoint)");
  const std::string checkpoint = out ? *out + ".checkpoint" : "";
  const auto lock = lock_output(out);
  const bool terminal = ::isatty(2) != 0;
  std::unique_ptr<dem::Incline> run;
  if (resume) {
    if (!std::filesystem::exists(checkpoint)) throw InputError("resume", "no checkpoint at " + checkpoint + " to resume from");
    try {
      run = dem::Incline::resume(checkpoint, c);
    } catch (const std::runtime_error& e) {
      const std::string why = e.what();
      throw InputError("resume", why.rfind("resume: ", 0) == 0 ? why.substr(8) : why);
    }
  } else {
    run = std::make_unique<dem::Incline>(c);
  }
  auto& sim = run->simulation();
  sim.set_threads(threads > 0 ? threads : dem::auto_threads(sim.particles().size()));
  if (!resume) {
    if (terminal) fmt::print(stderr, "settling {} grains on the base...\n", run->n_particles());
    run->prepare();
    if (every) run->save_checkpoint(checkpoint);
  }
  dem::InclineRunOptions options;
  if (every) {
    options.checkpoint_path = checkpoint;
    options.checkpoint_every_time = *every;
  }
  const auto t0 = std::chrono::steady_clock::now();
  double last_print = -1.0;
  const double time_at_start = run->samples().empty() ? 0.0 : run->samples().back().time;
  if (terminal)
    options.progress = [&](double t, double total, double flux) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (elapsed - last_print < 1.0 && t < total) return;
      last_print = elapsed;
      const double rate = (t - time_at_start) / std::max(elapsed, 1e-9);
      fmt::print(stderr, "\rtime {:.1f} / {:.1f}   flux {:.4g}   ETA {}      ", t, total, flux,
                 duration_text((total - t) / rate));
    };
  run->run(options);
  if (terminal) fmt::print(stderr, "\n");
  const auto s = run->summarise();
  auto j = summary_json(*run, s, out);
  if (out) {
    // The record: the summary and the time series, written atomically.
    auto record = j;
    nlohmann::ordered_json series;
    for (const char* key : {"time", "flux", "z_mean", "F_base_x", "F_base_z", "kinetic_energy"})
      series[key] = nlohmann::ordered_json::array();
    for (const auto& x : run->samples()) {
      series["time"].push_back(x.time);
      series["flux"].push_back(x.flux);
      series["z_mean"].push_back(x.z_mean);
      series["F_base_x"].push_back(x.F_base_x);
      series["F_base_z"].push_back(x.F_base_z);
      series["kinetic_energy"].push_back(x.kinetic_energy);
    }
    record["series"] = std::move(series);
    rheology::write_file_atomically(*out, record.dump(1) + "\n");
    std::error_code ec;
    std::filesystem::remove(checkpoint, ec);
  }
  if (json) {
    fmt::print("{}\n", j.dump(2));
    return 0;
  }
  fmt::print("vibrheo dem run --scene incline: {} grains on {} base grains, L = {:g} d, theta = {:g} deg\n",
             run->n_particles(), run->n_base_particles(), c.L, c.theta_deg);
  fmt::print("  flux Q = {:.5g} +- {:.2g} d sqrt(g d)   surface velocity {:.4g}   H = {:.2f} d   phi = {:.3f}\n",
             s.flux, s.flux_stderr, s.surface_velocity, s.H_mean, s.phi_bulk);
  fmt::print("  {}; base friction {:.4f} (tan theta {:.4f}); steady from t = {:.1f}{}\n",
             s.flowing ? "flowing" : "at rest (surface below 0.01 sqrt(g d))", s.base_friction, std::tan(run->theta()),
             s.steady_start_time, s.steady_state_reached ? "" : " (NOT reached: run longer)");
  if (j.contains("profile_shape") && j["profile_shape"].contains("exponent"))
    fmt::print("  velocity profile u0 + a [h^n - (h - z)^n]: n = {:.2f} (Bagnold 1.5), rms {:.3f} of the surface "
               "velocity\n",
               j["profile_shape"]["exponent"].get<double>(), j["profile_shape"]["rms_relative"].get<double>());
  fmt::print("  {} steps in {:.1f} s; preparation {:.1f} s\n", run->flow_steps(), run->flow_wall_seconds(),
             run->preparation_wall_seconds());
  for (const auto& line : run->active_physics()) fmt::print("  {}\n", line);
  if (out) fmt::print("  record: {}\n", *out);
  return 0;
}

}  // namespace vibrheo::app
