#pragma once
// Shared pieces of the benchmarks: clocks, core pinning, memory, a cache of prepared cells, arguments.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vibrheo/dem/shear_cell.hpp"

namespace vibrheo::bench {

/// Seconds on a monotonic clock.
double now();
/// Pins the calling thread to one core; false if the system refused.
bool pin_to_core(int core);
/// Peak resident set size of this process in bytes (VmHWM).
double peak_rss_bytes();
/// Name of the CPU (from /proc/cpuinfo).
std::string cpu_name();

/// A cell in steady shear: prepared (and cached under `cache_dir` as a checkpoint keyed by its configuration,
/// so that a second benchmark run skips the minute-long preparation), sheared for `warm_strain`.
/// `threads` only speeds up the preparation (the cached state does not depend on it beyond round-off).
std::unique_ptr<dem::ShearCell> sheared_cell(const dem::ShearCellConfig& config, const std::string& cache_dir,
                                             double warm_strain, bool verbose, int threads = 1);

/// `--name value` and `--flag` arguments.
class Args {
public:
  Args(int argc, char** argv);
  bool flag(const std::string& name) const;
  std::string text(const std::string& name, const std::string& fallback) const;
  double number(const std::string& name, double fallback) const;
  std::vector<double> numbers(const std::string& name, const std::vector<double>& fallback) const;
  /// Throws std::invalid_argument for an argument not in `known`.
  void check(const std::vector<std::string>& known) const;

private:
  std::map<std::string, std::string> values_;
};

/// The standard cell of the performance issue: about 2000 flow grains, L = 10 d, frictionless, linear,
/// p~ = 1e-3, e_n = 0.5, I = 1e-3; vibrated: Gamma = 10, A~ = 0.1.
dem::ShearCellConfig standard_cell(bool vibrated, std::size_t n_particles = 2000, double L = 10.0);

}  // namespace vibrheo::bench
