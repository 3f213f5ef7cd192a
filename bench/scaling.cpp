// Throughput of the DEM engine alone at one N: one run, and two concurrent runs (one per core); the time per
// phase and the peak resident memory per particle. bench/scaling runs it for each N (one process per N, so
// that the peak memory is that N's).
//
//   vibrheo_bench_scaling [--json] [--n 2000] [--steps-per-n 4e7] [--skin 0.1] [--concurrent] [--rounds 1]
//                         [--cache build/bench-cache]
//
// With --concurrent, each round times one run alone and then two at once; the reported ratio is the median
// over the rounds of (two at once) / (the alone run just before), so that slow drifts of the machine cancel.
//
// The cell is the standard one (frictionless, linear, p~ 1e-3, e_n 0.5, I 1e-3) with the box side scaled so
// that the height stays about 18 d (L = 10 d sqrt(N / 2000)), prepared once (cached) and sheared to steady
// flow. A block of steps (steps-per-n / N, at least 2000) is timed after a warm-up.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_common.hpp"

using namespace vibrheo;

namespace {

struct Timing {
  double rate = 0.0, wall = 0.0;
  dem::PhaseTimes phases;
  double pairs = 0.0, contacts = 0.0, particles = 0.0;
  std::int64_t steps = 0;
};

Timing time_cell(dem::ShearCell& cell, double skin, std::int64_t steps, std::atomic<int>* gate = nullptr) {
  auto& sim = cell.simulation();
  sim.set_skin(skin);
  sim.run(500);
  if (gate) {  // start together with the other run
    gate->fetch_add(1);
    while (gate->load() < 2) {
    }
  }
  const auto before = sim.phase_times();
  const double t0 = bench::now();
  sim.run(steps);
  Timing t;
  t.wall = bench::now() - t0;
  const auto after = sim.phase_times();
  t.phases.integrate = after.integrate - before.integrate;
  t.phases.neighbor = after.neighbor - before.neighbor;
  t.phases.force = after.force - before.force;
  t.particles = static_cast<double>(sim.particles().size());
  t.rate = t.particles * static_cast<double>(steps) / t.wall;
  t.pairs = static_cast<double>(sim.neighbor_list().size()) / t.particles;
  t.contacts = static_cast<double>(sim.contact_stats().contacts) / t.particles;
  t.steps = steps;
  return t;
}

}  // namespace

int main(int argc, char** argv) try {
  bench::Args args(argc, argv, "Cost per particle-step from 500 to 20000 grains, and concurrent runs (docs/performance.md)",
                   {"n", "steps-per-n", "skin", "rounds", "cache"}, {"json", "concurrent"});
  const int rounds = std::max(1, static_cast<int>(args.number("rounds", 1)));
  const bool json = args.flag("json");
  const double nd = args.number("n", 2000);
  const auto n = static_cast<std::size_t>(nd);
  const double skin = args.number("skin", 0.1);
  const auto steps = std::max<std::int64_t>(2000, static_cast<std::int64_t>(args.number("steps-per-n", 4e7) / nd));
  const std::string cache = args.text("cache", "build/bench-cache");
  const auto config = bench::standard_cell(false, n, 10.0 * std::sqrt(nd / 2000.0));
  bench::pin_to_core(0);
  auto cell = bench::sheared_cell(config, cache, 0.02, !json);
  Timing one = time_cell(*cell, skin, steps);
  const double rss = bench::peak_rss_bytes();
  double two_rate = 0.0;
  std::vector<double> ratios;
  if (args.flag("concurrent")) {
    for (int r = 0; r < rounds; ++r) {
      const Timing alone = r == 0 ? one : time_cell(*cell, skin, steps);
      // Two independent runs, one per core, each cell loaded (first touched) by its own thread.
      std::atomic<int> gate{0};
      Timing t[2];
      std::vector<std::thread> workers;
      for (int k = 0; k < 2; ++k)
        workers.emplace_back([&, k] {
          bench::pin_to_core(k);
          auto c = bench::sheared_cell(config, cache, 0.02, false);
          t[k] = time_cell(*c, skin, steps, &gate);
        });
      for (auto& w : workers) w.join();
      ratios.push_back((t[0].rate + t[1].rate) / alone.rate);
      two_rate = t[0].rate + t[1].rate;
    }
    std::sort(ratios.begin(), ratios.end());
  }
  cell.reset();
  const double two_speedup = ratios.empty() ? 0.0 : ratios[ratios.size() / 2];
  const double w = one.wall;
  if (json) {
    nlohmann::ordered_json j{{"benchmark", "scaling"},
                             {"cpu", bench::cpu_name()},
                             {"grains", n},
                             {"particles", one.particles},
                             {"skin", skin},
                             {"steps", static_cast<long long>(one.steps)},
                             {"particle_steps_per_s", one.rate},
                             {"us_per_step", 1e6 * w / static_cast<double>(one.steps)},
                             {"integrate_fraction", one.phases.integrate / w},
                             {"neighbor_fraction", one.phases.neighbor / w},
                             {"force_fraction", one.phases.force / w},
                             {"pairs_per_particle", one.pairs},
                             {"contacts_per_particle", one.contacts},
                             {"peak_rss_bytes", rss},
                             {"bytes_per_particle", rss / one.particles}};
    if (two_rate > 0.0) {
      j["two_runs_particle_steps_per_s"] = two_rate;
      j["two_runs_speedup"] = two_speedup;
      j["two_runs_speedup_rounds"] = ratios;
    }
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%8s %9s %12s %9s %8s %8s %8s %8s %9s %10s %12s\n", "grains", "particles", "p-steps/s", "us/step",
                "integ %", "list %", "force %", "pairs/p", "contact/p", "RSS B/p", "2 runs x");
    std::printf("%8zu %9.0f %12.4g %9.2f %8.1f %8.1f %8.1f %8.2f %9.2f %10.0f %12s\n", n, one.particles, one.rate,
                1e6 * w / static_cast<double>(one.steps), 100 * one.phases.integrate / w,
                100 * one.phases.neighbor / w, 100 * one.phases.force / w, one.pairs, one.contacts, rss / one.particles,
                two_rate > 0.0 ? std::to_string(two_speedup).substr(0, 5).c_str() : "-");
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 1;
}
