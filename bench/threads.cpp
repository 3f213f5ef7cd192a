// Threads inside one run: throughput with 1 and 2 threads on the standard cell at one N, interleaved
// (1, 2, 1, 2, ... blocks of steps on the same cell) so that machine noise cancels in the ratio, and the
// error the threads cost: the largest force difference between 1 and 2 threads on the same state.
// bench/threads runs it for each N and reports the crossover below which one thread is faster.
//
//   vibrheo_bench_threads [--json] [--n 2000] [--steps-per-n 2e7] [--rounds 3] [--skin 0.1]
//                         [--cache build/bench-cache]
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_common.hpp"

using namespace vibrheo;

namespace {

double rate_of(dem::Simulation& sim, std::int64_t steps) {
  sim.run(50);  // wake the team, warm the caches
  const double t0 = bench::now();
  sim.run(steps);
  return static_cast<double>(sim.particles().size()) * static_cast<double>(steps) / (bench::now() - t0);
}

// The CPUs this process may use, in order.
std::vector<int> allowed_cpus() {
  cpu_set_t mask;
  CPU_ZERO(&mask);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof mask, &mask) == 0)
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &mask)) cpus.push_back(c);
  return cpus;
}

// Pins the calling thread to `cpus` (all of them: unpinned within the process's mask).
void pin_caller(const std::vector<int>& cpus) {
  cpu_set_t mask;
  CPU_ZERO(&mask);
  for (int c : cpus) CPU_SET(c, &mask);
  pthread_setaffinity_np(pthread_self(), sizeof mask, &mask);
}

// Forces by particle id after a fresh force evaluation with the given threads.
std::vector<double> forces_by_id(dem::Simulation& sim, int threads) {
  sim.set_threads(threads);
  sim.refresh();
  const auto& p = sim.particles();
  std::vector<double> f(3 * p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    f[3 * p.id[i]] = p.fx[i];
    f[3 * p.id[i] + 1] = p.fy[i];
    f[3 * p.id[i] + 2] = p.fz[i];
  }
  return f;
}

}  // namespace

int main(int argc, char** argv) try {
  bench::Args args(argc, argv, "Threads inside one run against one thread, per N (docs/performance.md)",
                   {"n", "steps-per-n", "rounds", "skin", "cache"});
  const bool json = args.flag("json");
  const double nd = args.number("n", 2000);
  const auto n = static_cast<std::size_t>(nd);
  const double skin = args.number("skin", 0.1);
  const int rounds = static_cast<int>(args.number("rounds", 3));
  const auto steps = std::max<std::int64_t>(500, static_cast<std::int64_t>(args.number("steps-per-n", 2e7) / nd));
  const std::string cache = args.text("cache", "build/bench-cache");
  const auto config = bench::standard_cell(false, n, 10.0 * std::sqrt(nd / 2000.0));
  // Two copies of one state: one runs on 1 thread, the other on 2 (each keeps its team and load balance).
  auto cell = bench::sheared_cell(config, cache, 0.02, !json, 2);
  auto cell2 = bench::sheared_cell(config, cache, 0.02, false, 2);
  auto& sim = cell->simulation();
  auto& sim2 = cell2->simulation();
  sim.set_skin(skin);
  sim2.set_skin(skin);
  // Error: 1 against 2 threads on one state (round-off only: the summation order of a few forces differs).
  const auto f1 = forces_by_id(sim, 1), f2 = forces_by_id(sim2, 2);
  double f_scale = 0.0, f_diff = 0.0;
  for (std::size_t k = 0; k < f1.size(); ++k) {
    f_scale = std::max(f_scale, std::abs(f1[k]));
    f_diff = std::max(f_diff, std::abs(f1[k] - f2[k]));
  }
  // The cores of these machines do not run at one speed: each changes by up to ~30 % from minute to
  // minute, independently (host contention), and a single thread left to the scheduler migrates between
  // them. So the one-thread rounds run pinned to each core in turn, interleaved with the two-thread
  // rounds (on both cores): the speed-up is quoted against the mean of the cores' one-thread rates (what
  // a run placed on either core gets) and against the faster core (the conservative figure).
  const auto cpus = allowed_cpus();
  std::vector<std::vector<double>> r1(std::max<std::size_t>(1, cpus.size()));
  std::vector<double> r2;
  for (int r = 0; r < rounds; ++r) {
    for (std::size_t c = 0; c < r1.size(); ++c) {
      if (!cpus.empty()) pin_caller({cpus[c]});
      r1[c].push_back(rate_of(sim, steps));
    }
    pin_caller(cpus);
    r2.push_back(rate_of(sim2, steps));
  }
  // Ratio of medians of the interleaved rounds.
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::vector<double> per_core;
  for (const auto& v : r1) per_core.push_back(median(v));
  double one = 0.0;
  for (double v : per_core) one += v / static_cast<double>(per_core.size());
  const double fastest = *std::max_element(per_core.begin(), per_core.end());
  const double two = median(r2);
  const double particles = static_cast<double>(sim.particles().size());
  // Where the time of the 2-thread rounds went, per thread and step (warm-ups included).
  const auto times = sim2.thread_phase_times();
  const double per_step = 1e6 / static_cast<double>(rounds * (steps + 50));
  std::string cores;
  for (std::size_t c = 0; c < per_core.size(); ++c) {
    char b[64];
    std::snprintf(b, sizeof b, "%s%.4g", c ? ", " : "", per_core[c]);
    cores += b;
  }
  if (json) {
    nlohmann::ordered_json profile = nlohmann::ordered_json::array();
    for (std::size_t t = 0; t < times.size(); ++t)
      profile.push_back({{"thread", t},
                         {"integrate_us", per_step * times[t].integrate},
                         {"neighbor_us", per_step * times[t].neighbor},
                         {"force_us", per_step * times[t].force},
                         {"wait_us", per_step * times[t].wait}});
    const nlohmann::ordered_json j{{"benchmark", "threads"},
                                   {"cpu", bench::cpu_name()},
                                   {"grains", n},
                                   {"particles", particles},
                                   {"skin", skin},
                                   {"steps_per_round", static_cast<long long>(steps)},
                                   {"rounds", rounds},
                                   {"one_thread_particle_steps_per_s", one},
                                   {"one_thread_per_core", per_core},
                                   {"two_threads_particle_steps_per_s", two},
                                   {"speedup", two / one},
                                   {"speedup_vs_fastest_core", two / fastest},
                                   {"max_force_difference", f_diff},
                                   {"max_force", f_scale},
                                   {"per_step_profile", profile}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%8s %9s %14s %14s %8s %9s %14s\n", "grains", "particles", "1 thread p-s/s", "2 threads p-s/s", "speedup",
                "vs fast", "max |dF|/Fmax");
    std::printf("%8zu %9.0f %14.4g %14.4g %8.3f %9.3f %14.2e\n", n, particles, one, two, two / one, two / fastest,
                f_diff / f_scale);
    std::printf("  one thread per core (pinned, median of %d rounds): %s particle-steps/s\n", rounds, cores.c_str());
    for (std::size_t t = 0; t < times.size(); ++t)
      std::printf("  thread %zu, us per step: integrate %.2f  list %.2f  force %.2f  wait %.2f\n", t,
                  per_step * times[t].integrate, per_step * times[t].neighbor, per_step * times[t].force,
                  per_step * times[t].wait);
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 1;
}
