#pragma once
/// \file sweep_design.hpp
/// A sweep of shear-cell runs: the sweep file (TOML), its expansion into runs, each run's stable name,
/// and the cost estimate. docs/calibration.md documents the file format key by key.
///
/// The file holds fixed settings ([sweep], [cell]) and design blocks: [[grid]] (the cartesian product of
/// its axes) and [[list]] (explicit points: the k-th run takes the k-th value of every list). Axes are
/// I, p_tilde, e_n, A_tilde or A2_over_p (= A_tilde^2/p_tilde), Gamma and/or f_tilde, and seed. In a
/// grid, a Gamma axis and an f_tilde axis together make one scan per (e_n, p_tilde, A_tilde, I, seed):
/// the Gamma points, then the f_tilde points (the paper's protocol: a Gamma scan made by varying f).

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vibrheo/dem/shear_cell.hpp"

namespace vibrheo::calibration {

/// One run: its complete shear-cell configuration, its name, and the groups of the design.
struct RunSpec {
  std::string name;              ///< stable: readable groups and a hash of every input (run_name())
  dem::ShearCellConfig config;   ///< threads are not part of it: a sweep runs each cell on one thread
  std::vector<std::string> labels;  ///< the labels of the design blocks that asked for this run
  double A2_over_p = 0.0;        ///< A_tilde^2 / p_tilde
  double Gamma = 0.0;            ///< given, or from f_tilde (0 without vibration)
  double f_tilde = 0.0;          ///< given, or from Gamma (0 without vibration)
};

/// The runs of one Gamma scan: one grid point of (e_n, p_tilde, A_tilde, I, seed) with vibration.
struct Scan {
  std::size_t block = 0;            ///< index into SweepDesign::blocks
  double e_n = 0.0, p_tilde = 0.0, A_tilde = 0.0, I = 0.0;
  std::uint64_t seed = 0;
  std::vector<std::size_t> runs;    ///< indices into SweepDesign::runs, in scan order
};

/// What a design block said, for the report and sweep.json.
struct DesignBlock {
  std::string kind;                 ///< "grid" or "list"
  std::string label;
  std::size_t line = 0;             ///< where it starts in the sweep file
  std::optional<std::array<double, 2>> Gamma_window;  ///< the window in which mu_min is read
  std::optional<double> f_tilde_max;                   ///< points above it are left out
  std::size_t points = 0;           ///< points it produced (before merging duplicates)
};

/// A point a block produced but the design leaves out (with the reason).
struct LeftOutPoint {
  std::string block_label;
  std::string description;          ///< its groups
  std::string reason;
};

/// Settings of the sweep itself.
struct SweepSettings {
  std::string name;                      ///< a label for sweep.json
  double checkpoint_every = 0.1;         ///< strain between checkpoints of each run
  /// One core's speed for the cost estimate [particle-steps/s]: the 1000 - 2000-grain rate of
  /// docs/performance.md (224 s for 1.1e10 particle-steps at 1000 grains, t_c/25).
  double particle_steps_per_s = 4.9e7;
  /// Committed datasets whose runs count as done (known_runs.hpp): `known = "FILE"` or `["FILE", ...]`,
  /// relative to the sweep file's folder; held here resolved.
  std::vector<std::string> known;
  /// Known rows without a granular-temperature profile do not count as done: the sweep measures those runs
  /// again (`vibrheo sweep --rerun-without-profiles`; not a sweep-file key, so that `dataset build` with the same
  /// file still merges them).
  bool rerun_without_profiles = false;
};

struct SweepDesign {
  std::string origin;               ///< the file it came from
  std::string source_text;          ///< the file's text, recorded in sweep.json
  SweepSettings settings;
  dem::ShearCellConfig cell;        ///< the fixed settings every run starts from
  std::vector<DesignBlock> blocks;
  std::vector<RunSpec> runs;        ///< expanded, duplicates merged (first one kept), in file order
  std::vector<Scan> scans;
  std::vector<LeftOutPoint> left_out;
  std::size_t duplicates = 0;       ///< points merged into an earlier identical run
};

/// Parses and expands a sweep file's text; `origin` names it in messages. Throws rheology::InputError
/// naming the key (table.key) and its line for unknown keys, wrong types and values out of range.
SweepDesign parse_sweep(const std::string& text, const std::string& origin);
/// Reads and parses a sweep file.
SweepDesign read_sweep_file(const std::string& path);

/// The stable name of a run: readable groups and a 48-bit FNV-1a hash of every field of `config`,
/// e.g. "en0.5_p0.001_I0.001_A0.1_G100_s1_3fa9c1d20b7e".
std::string run_name(const dem::ShearCellConfig& config);
/// The run's groups in words ("e_n 0.5, p_tilde 0.001, I 0.001, A_tilde 0.1 (A2_over_p 10), Gamma 100, ...").
std::string describe(const RunSpec& run);
/// Every field of `config` as "key=value" lines at full precision (what run_name hashes).
std::string canonical_text(const dem::ShearCellConfig& config);

/// The predicted cost of one run (shear phase only; preparation adds a few percent at I <= 1e-2).
struct RunCost {
  std::int64_t steps = 0;           ///< strain / (I dt)
  std::size_t particles = 0;        ///< flow and wall particles
  double particle_steps = 0.0;
  double core_seconds = 0.0;        ///< particle_steps / SweepSettings::particle_steps_per_s
};
/// Builds the run's cell (which checks every input, the time step included) and predicts its cost.
RunCost estimate_cost(const RunSpec& run, double particle_steps_per_s);

/// The predicted cost of every run of a design, and the total.
struct DesignCost {
  std::vector<RunCost> runs;        ///< one per SweepDesign::runs entry
  double particle_steps = 0.0, core_seconds = 0.0;
};
DesignCost estimate_cost(const SweepDesign& design);

/// Where a Gamma scan stands against f_tilde = 1 (the grains' elastic frequency): f_tilde^2 = Gamma
/// p_tilde / A_tilde, so f_tilde < 1 needs Gamma < A_tilde / p_tilde.
struct ScanCoverage {
  double Gamma_at_f_tilde_1 = 0.0;  ///< A_tilde / p_tilde
  std::size_t in_window = 0;        ///< points inside the block's Gamma_window (all points without one)
  bool below_1_in_window = false;   ///< some point inside the window has f_tilde < 1
  bool crosses_1 = false;           ///< the scan has points on both sides of f_tilde = 1
};
ScanCoverage scan_coverage(const SweepDesign& design, const Scan& scan);

}  // namespace vibrheo::calibration
