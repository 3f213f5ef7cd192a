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

/// A benchmark's `--name value` options and `--flag`s, parsed by CLI11 (unknown options, a missing value
/// and --help are handled there; the process exits with CLI11's message and code). Values are read with
/// their defaults where the benchmark uses them.
class Args {
public:
  Args(int argc, char** argv, const std::string& description, const std::vector<std::string>& options,
       const std::vector<std::string>& flags = {"json"});
  bool flag(const std::string& name) const;
  std::string text(const std::string& name, const std::string& fallback) const;
  /// Throws std::invalid_argument naming --name for a value that is not a number.
  double number(const std::string& name, double fallback) const;
  /// A comma-separated list of numbers.
  std::vector<double> numbers(const std::string& name, const std::vector<double>& fallback) const;

private:
  std::map<std::string, std::string> values_;
  std::map<std::string, bool> flags_;
};

/// The standard cell of the performance issue: about 2000 flow grains, L = 10 d, frictionless, linear,
/// p~ = 1e-3, e_n = 0.5, I = 1e-3; vibrated: Gamma = 10, A~ = 0.1.
dem::ShearCellConfig standard_cell(bool vibrated, std::size_t n_particles = 2000, double L = 10.0);

}  // namespace vibrheo::bench
