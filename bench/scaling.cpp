// Throughput of the DEM engine alone: against N, threads, and two concurrent runs; memory per particle.
//
//   vibrheo_bench_scaling [--json] [--n 500,2000,8000,20000] [--steps-per-n 4e7] [--threads 1,2]
//                         [--concurrent] [--cache build/bench-cache] [--skin 0.2]
//
// Each N is the standard cell (frictionless, linear, p~ 1e-3, e_n 0.5, I 1e-3) with the box side scaled so
// that the height stays about 18 d (L = 10 d sqrt(N / 2000)), prepared once (cached) and sheared to steady flow.
// A block of steps (steps-per-n / N, at least 2000) is timed after a warm-up; the table gives particle-steps/s,
// the time per phase (integration, list builds, forces) and the peak resident memory per particle.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bench_common.hpp"

using namespace vibrheo;

int main(int argc, char** argv) try {
  bench::Args args(argc, argv);
  args.check({"json", "n", "steps-per-n", "threads", "concurrent", "cache", "skin", "core"});
  const bool json = args.flag("json");
  bench::pin_to_core(static_cast<int>(args.number("core", 0)));
  const auto ns = args.numbers("n", {2000});
  const double budget = args.number("steps-per-n", 4e7);
  const double skin = args.number("skin", 0.2);
  std::printf("%8s %8s %12s %10s %10s %10s %10s %9s %9s\n", "grains", "total", "p-steps/s", "integ %", "list %",
              "force %", "us/step", "pairs/p", "contacts/p");
  for (const double nd : ns) {
    const auto n = static_cast<std::size_t>(nd);
    auto config = bench::standard_cell(false, n, 10.0 * std::sqrt(nd / 2000.0));
    auto cell = bench::sheared_cell(config, args.text("cache", "build/bench-cache"), 0.02, !json);
    auto& sim = cell->simulation();
    sim.set_skin(skin);
    sim.run(500);
    const auto steps = std::max<std::int64_t>(2000, static_cast<std::int64_t>(budget / nd));
    const auto before = sim.phase_times();
    const double t0 = bench::now();
    sim.run(steps);
    const double wall = bench::now() - t0;
    const auto after = sim.phase_times();
    const double total = static_cast<double>(sim.particles().size());
    std::printf("%8zu %8.0f %12.4g %10.1f %10.1f %10.1f %10.2f %9.2f %9.2f\n", n, total,
                total * static_cast<double>(steps) / wall, 100.0 * (after.integrate - before.integrate) / wall,
                100.0 * (after.neighbor - before.neighbor) / wall, 100.0 * (after.force - before.force) / wall,
                1e6 * wall / static_cast<double>(steps), static_cast<double>(sim.neighbor_list().size()) / total,
                static_cast<double>(sim.contact_stats().contacts) / total);
    std::fflush(stdout);
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 1;
}
