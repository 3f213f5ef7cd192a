// Cross-check of the vibrheo DEM against LAMMPS on the same shear cell.
//
//   vibrheo_lammps_crosscheck OUT_DIR [n_particles L I p_tilde e_n strain seed mu_g contact]
//
// Prepares one cell with vibrheo, writes it (positions and velocities at the start of the shear) as a LAMMPS
// data file with an input deck that reproduces the contact law, walls, load, time step and sampling, then
// shears the same initial state with both codes at once (LAMMPS in a second process) and summarises both time
// series with the same rule (MSER-5 steady state, moving-block bootstrap). Prints both mu with their errors,
// their difference in combined standard errors, and the cost of each run, and writes OUT_DIR/crosscheck.json.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "vibrheo/dem/lammps_engine.hpp"
#include "vibrheo/dem/lammps_export.hpp"
#include "vibrheo/dem/run_record.hpp"
#include "vibrheo/dem/shear_cell.hpp"

using namespace vibrheo::dem;

namespace {
double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR [n_particles L I p_tilde e_n strain seed mu_g contact]\n", argv[0]);
    return 2;
  }
  std::filesystem::create_directories(argv[1]);
  const std::filesystem::path out = std::filesystem::absolute(argv[1]);  // LAMMPS runs inside it
  ShearCellConfig c;
  c.n_particles = argc > 2 ? std::stoul(argv[2]) : 2000;
  c.L = argc > 3 ? std::stod(argv[3]) : 10.0;
  c.I = argc > 4 ? std::stod(argv[4]) : 1e-3;
  c.p_tilde = argc > 5 ? std::stod(argv[5]) : 1e-3;
  c.e_n = argc > 6 ? std::stod(argv[6]) : 0.5;
  c.strain = argc > 7 ? std::stod(argv[7]) : 2.0;
  c.seed = argc > 8 ? std::stoull(argv[8]) : 1;
  c.mu_g = argc > 9 ? std::stod(argv[9]) : 0.0;  // > 0: Cundall-Strack (gran/hooke/history)
  if (argc > 10) c.contact = argv[10];             // "hertz": pair granular with Tsuji damping

  ShearCell cell(c);
  cell.prepare();
  cell.start_shear();
  const auto data = (out / "cell.data").string(), deck = (out / "in.shear").string(),
             series = (out / "lammps_series.txt").string();
  write_lammps_cell(cell, data, deck, series);
  std::printf("cell: %zu flow + %zu wall particles, L = %g, H = %.3f, v = %.5g, dt = %.4g, %lld steps\n",
              c.n_particles, cell.n_wall_particles(), c.L, cell.H_prepared(), cell.velocity(), cell.dt(),
              static_cast<long long>(cell.shear_total_steps()));
  std::fflush(stdout);

  double lammps_s = 0.0;
  int lammps_rc = 0;
  std::thread lammps([&] {
    const double t0 = now();
    const std::string cmd = "cd '" + out.string() + "' && lmp -in in.shear -log log.lammps -screen none";
    lammps_rc = std::system(cmd.c_str());
    lammps_s = now() - t0;
  });
  cell.run();
  lammps.join();
  const auto ours = cell.summarise();
  write_run_record((out / "vibrheo_run.h5").string(), cell, ours);
  const double gamma_dot = cell.velocity() / cell.H_prepared();
  std::vector<ShearSample> peer_samples;
  try {
    peer_samples = read_lammps_series(series, gamma_dot, cell.dt());
  } catch (const LammpsError& e) {
    std::fprintf(stderr, "%s\n", e.what());
  }
  if (lammps_rc != 0 || peer_samples.size() < 16) {
    std::fprintf(stderr, "LAMMPS failed (rc %d, %zu samples): see %s/log.lammps\n", lammps_rc, peer_samples.size(),
                 out.c_str());
    return 1;
  }
  const auto peer = summarise_samples(peer_samples, cell.F_p(), cell.velocity(), c.seed);
  const double combined = std::sqrt(ours.mu_stderr * ours.mu_stderr + peer.mu_stderr * peer.mu_stderr);
  const double n_particles = static_cast<double>(cell.simulation().particles().size());
  const double ours_rate = static_cast<double>(cell.shear_steps()) * n_particles / cell.shear_wall_seconds();
  const double peer_rate = static_cast<double>(cell.shear_total_steps()) * n_particles / lammps_s;
  std::printf("vibrheo: mu = %.4f +- %.4f  I = %.4g  <H> = %.3f  Fn/Fp = %.4f  steady from strain %.2f  %.0f s  "
              "%.3g particle-steps/s\n",
              ours.mu, ours.mu_stderr, ours.I, ours.H_mean, ours.F_normal_mean / cell.F_p(), ours.steady_start_strain,
              cell.shear_wall_seconds(), ours_rate);
  std::printf("LAMMPS:  mu = %.4f +- %.4f  I = %.4g  <H> = %.3f  Fn/Fp = %.4f  steady from strain %.2f  %.0f s  "
              "%.3g particle-steps/s (concurrent)\n",
              peer.mu, peer.mu_stderr, peer.I, peer.H_mean, peer.F_normal_mean / cell.F_p(), peer.steady_start_strain,
              lammps_s, peer_rate);
  std::printf("difference: %.4f = %.2f combined standard errors\n", ours.mu - peer.mu, (ours.mu - peer.mu) / combined);
  const nlohmann::ordered_json j{
      {"n_particles", c.n_particles},
      {"L", c.L},
      {"I_target", c.I},
      {"p_tilde", c.p_tilde},
      {"e_n", c.e_n},
      {"strain", c.strain},
      {"seed", c.seed},
      {"mu_g", c.mu_g},
      {"contact", c.contact},
      {"vibrheo", {{"mu", ours.mu}, {"mu_stderr", ours.mu_stderr}, {"I", ours.I}, {"H_mean", ours.H_mean},
                   {"wall_s", cell.shear_wall_seconds()}, {"particle_steps_per_s", ours_rate}}},
      {"lammps", {{"mu", peer.mu}, {"mu_stderr", peer.mu_stderr}, {"I", peer.I}, {"H_mean", peer.H_mean},
                  {"wall_s", lammps_s}, {"particle_steps_per_s", peer_rate}}},
      {"difference_in_combined_stderr", (ours.mu - peer.mu) / combined}};
  std::ofstream(out / "crosscheck.json") << j.dump(2) << '\n';
  return 0;
}
