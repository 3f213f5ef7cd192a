// The engine's cost per step as a sum of per-item costs, measured on this machine (docs/performance.md):
//
//   t_force     = c_entry * (list entries) + c_contact * (contacts)     the contact passes
//   t_integrate = c_particle * (particles)                              kicks, drift, packing, walls
//   t_neighbor  = c_build * (list builds)                               amortised rebuilds
//
// For each case (the standard cell frictionless, and with Cundall-Strack friction mu_g 0.5) the engine runs a
// block of steps at several skins (in short rounds; each skin's median block counts): the contacts stay the same while the list entries grow with the skin, so a
// straight line of the force phase's time per step against the entries gives c_entry (its slope) and c_contact
// (its intercept over the contacts). Times come from the engine's phase timers; cycles from the clock rate
// measured here with a chain of dependent integer additions (one cycle each). The floor the model implies is the
// step of a perfect list (one entry per contact) at the same per-item costs; the report says how far the
// engine's step at its fastest skin is from it, and how well the line fits (its largest relative residual).
//
//   vibrheo_bench_cost_model [--json] [--steps 2000] [--skins 0.05,0.1,0.2,0.3] [--rounds 9] [--core 0]
//                            [--cache DIR]
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_common.hpp"

using namespace vibrheo;

namespace {

// Clock cycles per second: 8 dependent additions per loop pass, each one cycle of latency on every x86 core.
double measure_clock_hz() {
  double best = 0.0;
  for (int round = 0; round < 5; ++round) {
    std::uint64_t x = 0;
    constexpr std::uint64_t passes = 50'000'000;
    const double t0 = bench::now();
    for (std::uint64_t k = 0; k < passes; ++k)
      asm volatile(
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0"
          : "+r"(x));
    const double hz = 8.0 * static_cast<double>(passes) / (bench::now() - t0);
    best = std::max(best, hz);
  }
  return best;
}

struct Block {
  double skin = 0.0, entries = 0.0, contacts = 0.0, particles = 0.0, builds = 0.0;
  double force = 0.0, integrate = 0.0, neighbor = 0.0, step = 0.0;  // seconds per step
};

Block run_block(dem::Simulation& sim, double skin, std::int64_t steps) {
  sim.set_skin(skin);
  sim.run(300);
  const auto before = sim.phase_times();
  const auto builds0 = sim.neighbor_list().builds();
  double entries = 0.0, contacts = 0.0;
  const std::int64_t chunk = steps / 10;
  const double t0 = bench::now();
  for (int c = 0; c < 10; ++c) {  // the list's size and the contacts, sampled along the block
    sim.run(chunk);
    entries += static_cast<double>(sim.neighbor_list().size());
    contacts += static_cast<double>(sim.contact_stats().contacts);
  }
  const double wall = bench::now() - t0;
  const auto after = sim.phase_times();
  const double n = static_cast<double>(10 * chunk);
  Block b;
  b.skin = skin;
  b.entries = entries / 10.0;
  b.contacts = contacts / 10.0;
  b.particles = static_cast<double>(sim.particles().size());
  b.builds = static_cast<double>(sim.neighbor_list().builds() - builds0) / n;
  b.force = (after.force - before.force) / n;
  b.integrate = (after.integrate - before.integrate) / n;
  b.neighbor = (after.neighbor - before.neighbor) / n;
  b.step = wall / n;
  return b;
}

struct Model {
  std::string name;
  std::vector<Block> blocks;
  double c_entry = 0.0, c_contact = 0.0, c_particle = 0.0, c_build = 0.0;  // seconds per item
  double worst_residual = 0.0;  // of the force line, relative
  double floor_step = 0.0, best_step = 0.0, best_skin = 0.0;
};

// Least-squares line force = c_entry * entries + c_contact * contacts, with the contacts taken as their mean
// over the blocks (they do not depend on the skin).
Model fit(std::string name, std::vector<Block> blocks) {
  Model m;
  m.name = std::move(name);
  m.blocks = std::move(blocks);
  const double k = static_cast<double>(m.blocks.size());
  double se = 0.0, sf = 0.0, see = 0.0, sef = 0.0, contacts = 0.0, particles = 0.0, integrate = 0.0;
  double build_time = 0.0, builds = 0.0;
  for (const auto& b : m.blocks) {
    se += b.entries, sf += b.force, see += b.entries * b.entries, sef += b.entries * b.force;
    contacts += b.contacts / k, particles += b.particles / k, integrate += b.integrate / k;
    build_time += b.neighbor, builds += b.builds;
  }
  const double slope = (k * sef - se * sf) / (k * see - se * se);
  const double intercept = (sf - slope * se) / k;
  m.c_entry = slope;
  m.c_contact = intercept / contacts;
  m.c_particle = integrate / particles;
  m.c_build = builds > 0.0 ? build_time / builds : 0.0;
  m.best_step = 1e300;
  for (const auto& b : m.blocks) {
    const double predicted = slope * b.entries + intercept;
    m.worst_residual = std::max(m.worst_residual, std::abs(b.force - predicted) / b.force);
    if (b.step < m.best_step) m.best_step = b.step, m.best_skin = b.skin;
  }
  // A perfect list: one entry per contact, the same rebuild rate as the fastest skin's.
  const auto& best = *std::find_if(m.blocks.begin(), m.blocks.end(), [&](const Block& b) { return b.skin == m.best_skin; });
  m.floor_step = (m.c_entry + m.c_contact) * contacts + m.c_particle * particles + best.neighbor;
  return m;
}

}  // namespace

int main(int argc, char** argv) try {
  const bench::Args args(argc, argv, "The engine's cost per list entry, contact and particle (docs/performance.md)",
                         {"steps", "skins", "rounds", "core", "cache"});
  const bool json = args.flag("json");
  const int core = static_cast<int>(args.number("core", 0));
  if (!bench::pin_to_core(core) && !json) std::fprintf(stderr, "note: could not pin to core %d\n", core);
  const auto steps = static_cast<std::int64_t>(args.number("steps", 2000));
  const auto skins = args.numbers("skins", {0.05, 0.1, 0.2, 0.3});
  const int rounds = static_cast<int>(args.number("rounds", 9));
  const std::string cache = args.text("cache", "build/bench-cache");
  const double t_start = bench::now();
  const double hz = measure_clock_hz();

  std::vector<Model> models;
  for (const double mu_g : {0.0, 0.5}) {
    auto config = bench::standard_cell(false);
    config.mu_g = mu_g;
    auto cell = bench::sheared_cell(config, cache, 0.02, !json);
    // Many short rounds over all skins, each skin's median block counting: the machine's speed drifts and
    // the other core's load slows blocks at random, and the drift would otherwise follow the order of the skins.
    std::vector<std::vector<Block>> runs(skins.size());
    for (int round = 0; round < rounds; ++round)
      for (std::size_t k = 0; k < skins.size(); ++k) runs[k].push_back(run_block(cell->simulation(), skins[k], steps));
    std::vector<Block> blocks;
    for (std::size_t k = 0; k < skins.size(); ++k) {
      auto& r = runs[k];
      std::sort(r.begin(), r.end(), [](const Block& a, const Block& b) { return a.force < b.force; });
      blocks.push_back(r[r.size() / 2]);
      const Block& b = blocks.back();
      if (!json)
        std::fprintf(stderr, "  mu_g %.1f skin %.2f: %.1f us/step, force %.1f us (%.1f - %.1f over %d rounds), "
                     "%.2f entries and %.2f contacts per particle\n", mu_g, skins[k], 1e6 * b.step, 1e6 * b.force,
                     1e6 * r.front().force, 1e6 * r.back().force, rounds, b.entries / b.particles,
                     b.contacts / b.particles);
    }
    models.push_back(fit(mu_g > 0.0 ? "frictional (mu_g 0.5, Cundall-Strack)" : "frictionless", blocks));
  }
  const double cost = bench::now() - t_start;

  if (json) {
    nlohmann::ordered_json j{{"benchmark", "cost-model"}, {"cpu", bench::cpu_name()}, {"clock_ghz", hz / 1e9},
                             {"cost_s", cost}};
    for (const auto& m : models) {
      nlohmann::ordered_json blocks = nlohmann::ordered_json::array();
      for (const auto& b : m.blocks)
        blocks.push_back({{"skin", b.skin}, {"entries", b.entries}, {"contacts", b.contacts},
                          {"particles", b.particles}, {"builds_per_step", b.builds}, {"force_s", b.force},
                          {"integrate_s", b.integrate}, {"neighbor_s", b.neighbor}, {"step_s", b.step}});
      j["cases"].push_back({{"case", m.name},
                            {"ns_per_entry", 1e9 * m.c_entry},
                            {"ns_per_contact", 1e9 * m.c_contact},
                            {"ns_per_particle", 1e9 * m.c_particle},
                            {"us_per_build", 1e6 * m.c_build},
                            {"cycles_per_entry", hz * m.c_entry},
                            {"cycles_per_contact", hz * m.c_contact},
                            {"cycles_per_particle", hz * m.c_particle},
                            {"force_fit_worst_residual", m.worst_residual},
                            {"best_skin", m.best_skin},
                            {"best_step_us", 1e6 * m.best_step},
                            {"floor_step_us", 1e6 * m.floor_step},
                            {"best_over_floor", m.best_step / m.floor_step},
                            {"blocks", blocks}});
    }
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("cost model of the engine (%s, %.2f GHz measured), one core (%d), standard cell, plain shear\n",
              bench::cpu_name().c_str(), hz / 1e9, core);
  std::printf("%-40s %9s %9s %9s %9s %9s %11s %11s %9s %9s\n", "case", "cyc/entry", "cyc/cont", "cyc/part",
              "us/build", "fit err", "best us/st", "floor us/st", "best/fl", "at skin");
  for (const auto& m : models) {
    const std::string build = m.c_build > 0.0 ? std::to_string(static_cast<int>(std::lround(1e6 * m.c_build))) : "-";
    std::printf("%-40s %9.1f %9.1f %9.1f %9s %8.1f%% %11.1f %11.1f %9.2f %9.2f\n", m.name.c_str(), hz * m.c_entry,
                hz * m.c_contact, hz * m.c_particle, build.c_str(), 100.0 * m.worst_residual, 1e6 * m.best_step,
                1e6 * m.floor_step, m.best_step / m.floor_step, m.best_skin);
  }
  std::printf("(us/build: the blocks' rebuilds, amortised; '-' when the median blocks had none)\n");
  std::printf("cost: %.0f s of wall time; accuracy: the force line's largest residual (fit err) over %zu skins\n", cost,
              skins.size());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 1;
}
