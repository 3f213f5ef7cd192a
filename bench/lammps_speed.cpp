// Speed of the vibrheo DEM against LAMMPS on the standard shear cell, measured interleaved on one core.
//
//   vibrheo_bench_lammps_speed [--json] [--n 2000] [--L 10] [--steps 20000] [--rounds 5] [--core 0]
//                              [--skins 0.2,0.3,0.4] [--lammps-skins 0.2,0.3,0.4,0.5] [--case plain|vibrated|both]
//                              [--mu-g 0.5] [--contact hertz]
//                              [--cache build/bench-cache] [--work build/bench-work]
//
// For each case (steady shear without vibration, and with Gamma = 10, A~ = 0.1) one cell is prepared (cached),
// sheared to steady flow and written as a LAMMPS data file with a deck for Debian's lmp (pair gran/hooke, the
// same dt, walls and load). Each code first runs a short block at every skin of its list and keeps its fastest;
// then R rounds alternate K steps of ours with K steps of LAMMPS on the same core, so that slow drifts of the
// machine cancel in each round's ratio. LAMMPS's own "Loop time" is used (its start-up excluded); ours is the
// wall time of Simulation::run. Throughput is particle-steps per second with every particle counted (flow and
// wall), the same number for both codes. The table reports medians over rounds and the spread of the ratio.
// --mu-g gives the grains Cundall-Strack friction (LAMMPS: gran/hooke/history with the same k_t and gamma_t);
// --contact hertz Hertz contacts with per-pair damping (LAMMPS: pair granular with Tsuji damping).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_common.hpp"
#include "vibrheo/dem/lammps_export.hpp"

namespace fs = std::filesystem;
using namespace vibrheo;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Runs lmp on the deck; returns its loop time in seconds (negative on failure).
double run_lammps(const fs::path& dir, const std::string& deck, int core) {
  const std::string cmd = "cd '" + dir.string() + "' && OMP_NUM_THREADS=1 taskset -c " + std::to_string(core) +
                          " lmp -in " + deck + " -log " + deck + ".log -screen none > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) return -1.0;
  std::ifstream log(dir / (deck + ".log"));
  std::string line;
  while (std::getline(log, line))
    if (line.rfind("Loop time of ", 0) == 0) return std::stod(line.substr(13));
  return -1.0;
}

struct CaseResult {
  std::string name;
  std::size_t particles = 0;
  double dt = 0.0, skin_ours = 0.0, skin_lammps = 0.0;
  double ours_rate = 0.0, lammps_rate = 0.0, ratio = 0.0, ratio_min = 0.0, ratio_max = 0.0;
  double contacts_per_particle = 0.0, list_builds_per_1000_steps = 0.0;
  std::vector<double> ratios;
};

CaseResult run_case(bool vibrated, const bench::Args& args, const fs::path& work, int core, bool verbose) {
  auto config = bench::standard_cell(vibrated, static_cast<std::size_t>(args.number("n", 2000)),
                                     args.number("L", 10.0));
  config.mu_g = args.number("mu-g", 0.0);
  config.contact = args.text("contact", "linear");
  auto cell = bench::sheared_cell(config, args.text("cache", "build/bench-cache"), 0.02, verbose);
  auto& sim = cell->simulation();
  const auto K = static_cast<std::int64_t>(args.number("steps", 20000));
  const int rounds = static_cast<int>(args.number("rounds", 5));
  const double n = static_cast<double>(sim.particles().size());
  CaseResult r;
  r.name = std::string(vibrated ? "vibrated (Gamma 10, A~ 0.1)" : "plain shear") +
           (config.mu_g > 0.0 ? ", mu_g " + std::to_string(config.mu_g).substr(0, 4) : "") +
           (config.contact != "linear" ? ", " + config.contact : "");
  r.particles = sim.particles().size();
  r.dt = sim.dt();
  const fs::path dir = work / (std::string(vibrated ? "vibrated" : "plain") + (config.mu_g > 0.0 ? "-frictional" : "") +
                                (config.contact != "linear" ? "-" + config.contact : ""));
  fs::create_directories(dir);

  auto time_ours = [&](std::int64_t steps) {
    const double t0 = bench::now();
    sim.run(steps);
    return n * static_cast<double>(steps) / (bench::now() - t0);
  };
  auto deck_for = [&](double skin, std::int64_t steps) {
    std::ostringstream name;
    name << "in.skin" << skin << ".steps" << steps;
    dem::LammpsDeckOptions o;
    o.skin = skin;
    o.steps = steps;
    o.write_series = false;
    dem::write_lammps_cell(*cell, (dir / "cell.data").string(), (dir / name.str()).string(), "", o);
    return name.str();
  };
  auto time_lammps = [&](const std::string& deck, std::int64_t steps) {
    const double s = run_lammps(dir, deck, core);
    if (s <= 0.0) throw std::runtime_error("lmp failed: see " + (dir / (deck + ".log")).string());
    return n * static_cast<double>(steps) / s;
  };

  // Each code at its fastest skin: a short block per skin.
  const std::int64_t scan = std::max<std::int64_t>(1000, K / 4);
  double best = 0.0;
  for (const double s : args.numbers("skins", {0.2, 0.3, 0.4})) {
    sim.set_skin(s);
    sim.run(200);
    const double rate = time_ours(scan);
    if (verbose) std::fprintf(stderr, "  vibrheo skin %.2f: %.3g particle-steps/s\n", s, rate);
    if (rate > best) best = rate, r.skin_ours = s;
  }
  sim.set_skin(r.skin_ours);
  // The LAMMPS decks start from the state after the scan (both codes then run the same steady flow).
  best = 0.0;
  std::string deck;
  for (const double s : args.numbers("lammps-skins", {0.2, 0.3, 0.4, 0.5})) {
    const double rate = time_lammps(deck_for(s, scan), scan);
    if (verbose) std::fprintf(stderr, "  LAMMPS  skin %.2f: %.3g particle-steps/s\n", s, rate);
    if (rate > best) best = rate, r.skin_lammps = s;
  }
  deck = deck_for(r.skin_lammps, K);

  std::vector<double> ours, peer;
  const auto builds0 = sim.neighbor_list().builds();
  double contacts = 0.0;
  for (int k = 0; k < rounds; ++k) {
    ours.push_back(time_ours(K));
    contacts += static_cast<double>(sim.contact_stats().contacts);
    peer.push_back(time_lammps(deck, K));
    r.ratios.push_back(ours.back() / peer.back());
    if (verbose)
      std::fprintf(stderr, "  round %d: vibrheo %.3g, LAMMPS %.3g, ratio %.2f\n", k + 1, ours.back(), peer.back(),
                   r.ratios.back());
  }
  r.ours_rate = median(ours);
  r.lammps_rate = median(peer);
  r.ratio = median(r.ratios);
  r.ratio_min = *std::min_element(r.ratios.begin(), r.ratios.end());
  r.ratio_max = *std::max_element(r.ratios.begin(), r.ratios.end());
  r.contacts_per_particle = contacts / rounds / static_cast<double>(cell->config().n_particles);
  r.list_builds_per_1000_steps =
      1000.0 * static_cast<double>(sim.neighbor_list().builds() - builds0) / static_cast<double>(rounds * K);
  return r;
}

}  // namespace

int main(int argc, char** argv) try {
  bench::Args args(argc, argv, "vibrheo against LAMMPS on the same shear cell, interleaved (docs/performance.md)",
                   {"n", "L", "steps", "rounds", "core", "skins", "lammps-skins", "case", "cache", "work", "mu-g", "contact"});
  if (std::system("command -v lmp > /dev/null 2>&1") != 0) {
    std::fprintf(stderr,
                 "LAMMPS (lmp) not found. This benchmark compares against Debian's LAMMPS: install it with\n"
                 "  apt-get install lammps\n"
                 "(as root), then run this again.\n");
    return 2;
  }
  const bool json = args.flag("json");
  const int core = static_cast<int>(args.number("core", 0));
  if (!bench::pin_to_core(core)) std::fprintf(stderr, "warning: could not pin to core %d\n", core);
  const fs::path work = fs::absolute(args.text("work", "build/bench-work/lammps-speed"));
  const std::string which = args.text("case", "both");
  if (which != "both" && which != "plain" && which != "vibrated")
    throw std::invalid_argument("--case: got '" + which + "'; allowed: plain, vibrated, both");
  const double t0 = bench::now();
  std::vector<CaseResult> results;
  if (which != "vibrated") results.push_back(run_case(false, args, work, core, !json));
  if (which != "plain") results.push_back(run_case(true, args, work, core, !json));
  const double cost = bench::now() - t0;
  // The headline numbers: the worse of the cases.
  const auto worst = *std::min_element(results.begin(), results.end(),
                                       [](const CaseResult& a, const CaseResult& b) { return a.ratio < b.ratio; });
  if (json) {
    nlohmann::ordered_json cases = nlohmann::ordered_json::array();
    for (const auto& r : results)
      cases.push_back({{"case", r.name},
                       {"particles", r.particles},
                       {"dt", r.dt},
                       {"skin_vibrheo", r.skin_ours},
                       {"skin_lammps", r.skin_lammps},
                       {"vibrheo_particle_steps_per_s", r.ours_rate},
                       {"lammps_particle_steps_per_s", r.lammps_rate},
                       {"ratio", r.ratio},
                       {"ratio_min", r.ratio_min},
                       {"ratio_max", r.ratio_max},
                       {"contacts_per_grain", r.contacts_per_particle},
                       {"list_builds_per_1000_steps", r.list_builds_per_1000_steps}});
    const nlohmann::ordered_json j{{"benchmark", "lammps_speed"},
                                   {"mu_g", args.number("mu-g", 0.0)},
                                   {"contact", args.text("contact", "linear")},
                                   {"cpu", bench::cpu_name()},
                                   {"core", core},
                                   {"wall_s", cost},
                                   {"vibrheo_particle_steps_per_s", worst.ours_rate},
                                   {"lammps_particle_steps_per_s", worst.lammps_rate},
                                   {"ratio", worst.ratio},
                                   {"cases", cases}};
    std::printf("%s\n", j.dump(1).c_str());
  } else {
    std::printf("vibrheo vs LAMMPS (%s), one core (%d), interleaved rounds; particle-steps/s, medians\n",
                bench::cpu_name().c_str(), core);
    std::printf("%-28s %9s %8s %11s %11s %11s %7s %15s %9s\n", "case", "particles", "dt", "skin ours/L", "vibrheo",
                "LAMMPS", "ratio", "ratio min-max", "contacts");
    for (const auto& r : results)
      std::printf("%-28s %9zu %8.3g   %.2f/%.2f %11.4g %11.4g %7.2f %7.2f-%-7.2f %9.2f\n", r.name.c_str(),
                  r.particles, r.dt, r.skin_ours, r.skin_lammps, r.ours_rate, r.lammps_rate, r.ratio, r.ratio_min,
                  r.ratio_max, r.contacts_per_particle);
    std::printf("cost: %.0f s of wall time; accuracy: both codes run the same cell, contact law and dt (their mu agree "
                "within the error bars: docs/validation.md)\n",
                cost);
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 1;
}
