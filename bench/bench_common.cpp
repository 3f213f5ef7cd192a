#include "bench_common.hpp"

#include <CLI/CLI.hpp>

#include <pthread.h>
#include <sched.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace vibrheo::bench {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

bool pin_to_core(int core) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(core, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

double peak_rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return 1024.0 * std::stod(line.substr(6));
  return 0.0;
}

std::string cpu_name() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

std::unique_ptr<dem::ShearCell> sheared_cell(const dem::ShearCellConfig& config, const std::string& cache_dir,
                                             double warm_strain, bool verbose, int threads) {
  std::ostringstream key;
  key << "cell-n" << config.n_particles << "-L" << config.L << "-I" << config.I << "-p" << config.p_tilde << "-en"
      << config.e_n << "-A" << config.A_tilde << "-G" << config.Gamma.value_or(0.0) << "-f"
      << config.f_tilde.value_or(0.0) << "-spc" << config.steps_per_collision << "-skin" << config.skin << "-seed"
      << config.seed << (config.mu_g > 0.0 ? "-mug" + std::to_string(config.mu_g) : std::string())
      << (config.contact != "linear" ? "-" + config.contact : std::string()) << "-warm"
      << warm_strain << ".ckpt";
  std::filesystem::create_directories(cache_dir);
  const std::string path = (std::filesystem::path(cache_dir) / key.str()).string();
  if (std::filesystem::exists(path)) {
    try {
      return dem::ShearCell::resume(path, config);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "cache %s unusable (%s): preparing again\n", path.c_str(), e.what());
    }
  }
  const double t0 = now();
  auto cell = std::make_unique<dem::ShearCell>(config);
  cell->simulation().set_threads(threads);
  cell->prepare();
  cell->start_shear();
  auto& sim = cell->simulation();
  const double gamma_dot = cell->velocity() / cell->H_prepared();
  sim.run(static_cast<std::int64_t>(warm_strain / gamma_dot / cell->dt()));
  cell->save_checkpoint(path);
  cell->simulation().set_threads(1);
  if (verbose)
    std::fprintf(stderr, "prepared %zu grains in %.0f s (cached in %s)\n", config.n_particles, now() - t0,
                 path.c_str());
  return cell;
}

Args::Args(int argc, char** argv, const std::string& description, const std::vector<std::string>& options,
           const std::vector<std::string>& flags) {
  CLI::App app(description);
  for (const auto& name : options) app.add_option("--" + name, values_[name]);
  for (const auto& name : flags) app.add_flag("--" + name, flags_[name]);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    std::exit(app.exit(e));
  }
  // Options not given keep an empty value: drop them, so that the defaults apply.
  for (auto it = values_.begin(); it != values_.end();) it = it->second.empty() ? values_.erase(it) : std::next(it);
}

bool Args::flag(const std::string& name) const {
  const auto it = flags_.find(name);
  return it != flags_.end() && it->second;
}

std::string Args::text(const std::string& name, const std::string& fallback) const {
  const auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

double Args::number(const std::string& name, double fallback) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(it->second, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != it->second.size())
    throw std::invalid_argument("--" + name + ": not a number: '" + it->second + "'");
  return v;
}

std::vector<double> Args::numbers(const std::string& name, const std::vector<double>& fallback) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  std::vector<double> out;
  std::stringstream ss(it->second);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(std::stod(item));
  if (out.empty()) throw std::invalid_argument("--" + name + ": empty list");
  return out;
}

dem::ShearCellConfig standard_cell(bool vibrated, std::size_t n_particles, double L) {
  dem::ShearCellConfig c;
  c.n_particles = n_particles;
  c.L = L;
  c.I = 1e-3;
  c.p_tilde = 1e-3;
  c.e_n = 0.5;
  c.seed = 1;
  if (vibrated) {
    c.A_tilde = 0.1;
    c.Gamma = 10.0;
  }
  return c;
}

}  // namespace vibrheo::bench
