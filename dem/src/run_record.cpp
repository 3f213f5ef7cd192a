#include "vibrheo/dem/run_record.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <span>
#include <utility>

#include "vibrheo/dem/hdf5_file.hpp"
#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"

namespace vibrheo::dem {

int results_version() { return 1; }

namespace {

constexpr const char* force_unit = "p d^2";
constexpr const char* time_unit = "d sqrt(rho/p)";

void write_parameters(h5::Group& g, const ShearCell& cell) {
  const auto& c = cell.config();
  g.set_attribute("units", std::string("d = rho = p = 1 (mean diameter, grain density, confining pressure)"));
  g.set_attribute("I", c.I);
  g.set_attribute("p_tilde", c.p_tilde);
  g.set_attribute("e_n", c.e_n);
  g.set_attribute("A_tilde", c.A_tilde);
  if (c.Gamma) g.set_attribute("Gamma_input", *c.Gamma);
  if (c.f_tilde) g.set_attribute("f_tilde_input", *c.f_tilde);
  g.set_attribute("mu_g", c.mu_g);
  g.set_attribute("n_particles", static_cast<std::int64_t>(c.n_particles));
  g.set_attribute("L", c.L);
  g.set_attribute("strain", c.strain);
  g.set_attribute("seed", static_cast<std::int64_t>(c.seed));
  g.set_attribute("contact", c.contact);
  g.set_attribute("damping", c.damping);
  g.set_attribute("steps_per_collision", c.steps_per_collision);
  g.set_attribute("skin", c.skin);
  g.set_attribute("polydispersity", c.polydispersity);
  g.set_attribute("diameter_cut", c.diameter_cut);
  g.set_attribute("wall_spacing", c.wall_spacing);
  if (c.top_wall_mass) g.set_attribute("top_wall_mass_input", *c.top_wall_mass);
  g.set_attribute("samples_per_strain", c.samples_per_strain);
  g.set_attribute("max_overlap", c.max_overlap);
  g.set_attribute("initial_solid_fraction", c.initial_solid_fraction);
  g.set_attribute("preparation_drag", c.preparation_drag);
  g.set_attribute("preparation_max_time", c.preparation_max_time);
  // Derived.
  const double f = cell.frequency();
  const double Gamma = f > 0.0 ? rheology::Gamma(c.A_tilde, f, 1.0, 1.0, 1.0) : 0.0;
  const double f_tilde = rheology::f_tilde(f, 1.0, 1.0, cell.E());
  g.set_attribute("Gamma", Gamma);
  g.set_attribute("f_tilde", f_tilde);
  g.set_attribute("A2_over_p", rheology::A2_over_p(c.A_tilde, c.p_tilde));
  g.set_attribute("melosh_ratio", rheology::melosh_ratio(c.A_tilde, Gamma, c.p_tilde));
  g.set_attribute("E", cell.E());
  g.set_attribute("F_p", cell.F_p());
  g.set_attribute("frequency", f);
  g.set_attribute("dt", cell.dt());
  g.set_attribute("collision_time", cell.collision_time());
  g.set_attribute("top_wall_velocity", cell.velocity());
  g.set_attribute("H_prepared", cell.H_prepared());
  g.set_attribute("n_wall_particles", static_cast<std::int64_t>(cell.n_wall_particles()));
  g.set_attribute("top_wall_mass", cell.simulation().walls()[1].mass);
}

void write_profiles(h5::Group& root, const ShearCell& cell, const ShearCellSummary& s) {
  const auto& blocks = cell.profile_blocks();
  if (blocks.empty()) return;
  const HeightProfile prof = cell.height_profile(s);
  auto g = root.create_group("profiles");
  g.set_attribute("description", std::string("steady height profiles from the bottom wall's inner surface; T about "
                                             "the time-averaged local mean, T_inst about each snapshot's bin mean"));
  g.set_attribute("bin_width", prof.bin_width);
  g.set_attribute("snapshots", static_cast<std::int64_t>(prof.snapshots));
  g.set_attribute("T_bulk", prof.T_bulk);
  g.set_attribute("T_inst_bulk", prof.T_inst_bulk);
  g.write("z", std::span<const double>(prof.z));
  g.write("grains", std::span<const double>(prof.grains));
  g.write("vx", std::span<const double>(prof.vx));
  g.write("T", std::span<const double>(prof.T));
  g.write("T_inst", std::span<const double>(prof.T_inst));
  g.write("phi", std::span<const double>(prof.phi));
  auto raw = g.create_group("blocks");
  raw.set_attribute("fields", std::string("N, sum vx, sum vy, sum vz, sum |v|^2, sum |v - v_bin|^2, grain volume"));
  raw.set_attribute("samples_per_block", static_cast<std::int64_t>(blocks.samples_per_block()));
  raw.set_attribute("n_bins", static_cast<std::int64_t>(blocks.n_bins()));
  raw.write_matrix("sums", blocks.blocks().data(), blocks.block_first_sample().size(),
                   blocks.n_bins() * HeightProfileAccumulator::n_fields);
  raw.write("first_sample", std::span<const std::int64_t>(blocks.block_first_sample()));
  raw.write("snapshots", std::span<const std::int64_t>(blocks.block_snapshots()));
}

}  // namespace

void write_run_record(const std::string& path, const ShearCell& cell, const ShearCellSummary& s) {
  rheology::remove_stale_temporaries(path);  // a killed run's NAME.h5.tmp.PID
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  try {
    {
      auto file = h5::File::create(tmp);
      h5::write_h5md_header(file, "vibrheo user", "vibrheo", code_version());
      auto root = file.root();
      auto params = root.create_group("parameters");
      write_parameters(params, cell);

      auto obs = root.create_group("observables");
      const auto& samples = cell.samples();
      const std::size_t n = samples.size();
      std::vector<std::int64_t> step(n);
      std::vector<double> time(n);
      for (std::size_t k = 0; k < n; ++k) {
        step[k] = samples[k].step;
        time[k] = samples[k].time;
      }
      auto series = [&](const char* name, double ShearSample::*member, const char* unit) {
        std::vector<double> v(n);
        for (std::size_t k = 0; k < n; ++k) v[k] = samples[k].*member;
        h5::write_observable(obs, name, step, time, v, unit, time_unit);
      };
      series("F_tau", &ShearSample::F_tau, force_unit);
      series("F_normal", &ShearSample::F_normal, force_unit);
      series("F_tau_bottom", &ShearSample::F_tau_bottom, force_unit);
      series("H", &ShearSample::H, "d");
      series("kinetic_energy", &ShearSample::kinetic_energy, "p d^3");
      series("coordination", &ShearSample::coordination, "");
      series("strain", &ShearSample::strain, "");

      auto sum = root.create_group("summary");
      const double n_all = static_cast<double>(cell.simulation().particles().size());
      sum.set_attribute("mu", s.mu);
      sum.set_attribute("mu_stderr", s.mu_stderr);
      sum.set_attribute("I", s.I);
      sum.set_attribute("H_mean", s.H_mean);
      sum.set_attribute("F_normal_mean", s.F_normal_mean);
      sum.set_attribute("coordination_mean", s.coordination_mean);
      sum.set_attribute("steady_start_strain", s.steady_start_strain);
      sum.set_attribute("steady_state_reached", static_cast<std::int64_t>(s.steady_state_reached));
      sum.set_attribute("tau_int_samples", s.tau_int_samples);
      sum.set_attribute("samples_used", static_cast<std::int64_t>(s.samples_used));
      sum.set_attribute("steps", cell.shear_steps());
      sum.set_attribute("wall_s", cell.shear_wall_seconds());
      sum.set_attribute("preparation_wall_s", cell.preparation_wall_seconds());
      sum.set_attribute("particle_steps_per_s",
                        cell.shear_wall_seconds() > 0.0
                            ? static_cast<double>(cell.shear_steps()) * n_all / cell.shear_wall_seconds()
                            : 0.0);
      sum.set_attribute("n_particles_total", static_cast<std::int64_t>(n_all));

      write_profiles(root, cell, s);

      auto prov = root.create_group("provenance");
      prov.set_attribute("code_version", code_version());
      prov.set_attribute("results_version", static_cast<std::int64_t>(results_version()));
      prov.set_attribute("seed", static_cast<std::int64_t>(cell.config().seed));
      prov.set_attribute("engine", cell.engine());
      std::string active;
      for (const auto& line : cell.active_physics()) active += line + "\n";
      prov.set_attribute("active_physics", active);
      file.close();
    }
    std::filesystem::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

RunRecordSummary read_run_record(const std::string& path) {
  const auto file = h5::File::open_read(path);
  const auto root = file.root();
  const auto params = root.open_group("parameters");
  const auto sum = root.open_group("summary");
  RunRecordSummary r;
  auto& c = r.config;
  c.I = params.attribute_double("I");
  c.p_tilde = params.attribute_double("p_tilde");
  c.e_n = params.attribute_double("e_n");
  c.A_tilde = params.attribute_double("A_tilde");
  if (params.has_attribute("Gamma_input")) c.Gamma = params.attribute_double("Gamma_input");
  if (params.has_attribute("f_tilde_input")) c.f_tilde = params.attribute_double("f_tilde_input");
  c.mu_g = params.attribute_double("mu_g");
  c.n_particles = static_cast<std::size_t>(params.attribute_int("n_particles"));
  c.L = params.attribute_double("L");
  c.strain = params.attribute_double("strain");
  c.seed = static_cast<std::uint64_t>(params.attribute_int("seed"));
  c.contact = params.attribute_string("contact");
  c.damping = params.attribute_string("damping");
  r.Gamma = params.attribute_double("Gamma");
  r.f_tilde = params.attribute_double("f_tilde");
  r.A2_over_p = params.attribute_double("A2_over_p");
  auto& s = r.summary;
  s.mu = sum.attribute_double("mu");
  s.mu_stderr = sum.attribute_double("mu_stderr");
  s.I = sum.attribute_double("I");
  s.H_mean = sum.attribute_double("H_mean");
  s.F_normal_mean = sum.attribute_double("F_normal_mean");
  s.coordination_mean = sum.attribute_double("coordination_mean");
  s.steady_start_strain = sum.attribute_double("steady_start_strain");
  s.steady_state_reached = sum.attribute_int("steady_state_reached") != 0;
  s.tau_int_samples = sum.attribute_double("tau_int_samples");
  s.samples_used = static_cast<std::size_t>(sum.attribute_int("samples_used"));
  r.steps = sum.attribute_int("steps");
  r.wall_s = sum.attribute_double("wall_s");
  r.particle_steps_per_s = sum.attribute_double("particle_steps_per_s");
  const auto prov = root.open_group("provenance");
  r.code_version = prov.attribute_string("code_version");
  if (prov.has_attribute("results_version")) r.results_version = static_cast<int>(prov.attribute_int("results_version"));
  if (prov.has_attribute("engine")) r.engine = prov.attribute_string("engine");
  if (root.has("profiles")) {
    const auto g = root.open_group("profiles");
    HeightProfile prof;
    prof.bin_width = g.attribute_double("bin_width");
    prof.snapshots = static_cast<std::size_t>(g.attribute_int("snapshots"));
    prof.T_bulk = g.attribute_double("T_bulk");
    prof.T_inst_bulk = g.attribute_double("T_inst_bulk");
    prof.z = g.read_doubles("z");
    prof.grains = g.read_doubles("grains");
    prof.vx = g.read_doubles("vx");
    prof.T = g.read_doubles("T");
    prof.T_inst = g.read_doubles("T_inst");
    prof.phi = g.read_doubles("phi");
    for (const auto* v : {&prof.grains, &prof.vx, &prof.T, &prof.T_inst, &prof.phi})
      if (v->size() != prof.z.size()) throw h5::Error(path + ": /profiles: the profiles differ in length (corrupt record)");
    r.profile = std::move(prof);
    if (g.has("blocks")) {
      const auto raw = g.open_group("blocks");
      const std::int64_t n_bins = raw.attribute_int("n_bins"), per_block = raw.attribute_int("samples_per_block");
      if (n_bins < 1 || n_bins > 10000000 || per_block < 1)
        throw h5::Error(path + ": /profiles/blocks: n_bins or samples_per_block out of range (corrupt record)");
      auto sums = raw.read_doubles("sums");
      auto first = raw.read_ints("first_sample");
      auto snapshots = raw.read_ints("snapshots");
      try {
        r.profile_blocks = HeightProfileAccumulator::from_blocks(
            static_cast<std::size_t>(n_bins), r.profile->bin_width, static_cast<std::size_t>(per_block),
            std::move(sums), std::move(first), std::move(snapshots));
      } catch (const std::runtime_error& e) {  // inconsistent sizes or order: the record is corrupt
        throw h5::Error(path + ": /profiles/blocks: " + e.what());
      }
    }
  }
  if (!std::isfinite(s.mu) || !std::isfinite(s.mu_stderr))
    throw h5::Error(path + ": /summary: mu is not finite (corrupt record)");
  return r;
}

}  // namespace vibrheo::dem
