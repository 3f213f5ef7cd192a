#pragma once
/// \file sweep_runner.hpp
/// Runs a sweep's shear cells: one cell per worker thread (each cell on one thread), resumable and
/// loss-free. In the output directory DIR:
///
///   DIR/sweep.json              the design and the status (done, failed, pending, cost), written atomically
///   DIR/runs/NAME.h5            a finished run's record (dem::write_run_record, atomic)
///   DIR/runs/NAME.checkpoint    an unfinished run's state (after preparation, then every checkpoint_every strain)
///   DIR/runs/NAME.failed.json   a run that failed twice: both attempts and their diagnoses (atomic)
///   DIR/runs/NAME.lock          held (flock) by the process running NAME, so two sweeps never run it twice
///
/// Running the same sweep again skips finished runs, resumes unfinished ones from their checkpoints and
/// leaves failed ones alone (unless retry_failed). Under mpirun each rank takes the runs whose index
/// modulo the number of ranks is its rank. docs/calibration.md describes the semantics.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vibrheo/calibration/sweep_design.hpp"

namespace vibrheo::calibration {

/// This process's share of a sweep started by mpirun (or alone: rank 0 of 1).
struct MpiShare {
  int rank = 0;
  int size = 1;
  std::string source;  ///< the environment variables it came from ("" when not under MPI)
};
/// Reads OMPI_COMM_WORLD_RANK/SIZE (Open MPI) or PMI_RANK/SIZE (MPICH, Intel MPI, Slurm's PMI) through
/// `lookup` (std::getenv by default); throws std::invalid_argument for malformed values.
MpiShare detect_mpi_share(const std::function<const char*(const char*)>& lookup = nullptr);
/// The CPUs this process may run on (its affinity mask), at least 1.
int available_cpus();

enum class RunState { done, failed, pending };
const char* to_string(RunState state);

/// What the run directory says of one run.
struct RunStatus {
  RunState state = RunState::pending;
  bool has_checkpoint = false;
  double mu = 0.0, mu_stderr = 0.0;   ///< done runs
  double core_seconds = 0.0;          ///< done runs: shear and preparation wall time (one thread each)
  double particle_steps = 0.0;        ///< done runs: shear steps x all particles
  std::string diagnosis;              ///< failed runs: the last attempt's message
  /// Done runs taken from a known dataset (no record in DIR): the dataset's file; "" otherwise.
  std::string known_from;
  /// Why a known dataset's row of the run's name does not stand for it ("" if none; known_runs.hpp).
  std::string known_mismatch;
};

struct SweepStatus {
  std::vector<RunStatus> runs;        ///< one per SweepDesign::runs entry
  std::size_t done = 0, failed = 0, pending = 0;
  std::size_t known = 0;              ///< of the done runs, those taken from known datasets
  double core_seconds = 0.0, particle_steps = 0.0;
};

/// Reads the status of every run of `design` from DIR/runs (records, failure records, checkpoints) and the
/// design's known datasets (SweepSettings::known): a run with a record is done by it; one without, that a
/// known row stands for, is done from that dataset; then failed, then pending. `out_dir` "" reads only the
/// known datasets. Throws rheology::InputError ("sweep.known") for a known file that is not a dataset.
SweepStatus scan_status(const SweepDesign& design, const std::string& out_dir);
/// Writes DIR/sweep.json atomically: the design (the sweep file's text, the settings, every run with its
/// groups and state) and the status summary.
void write_sweep_json(const SweepDesign& design, const SweepStatus& status, const std::string& out_dir);

/// A snapshot for the progress display.
struct SweepProgress {
  struct Running {
    std::string name;
    double strain = 0.0, strain_total = 0.0;
  };
  std::size_t total = 0;              ///< runs of this process's share
  std::size_t done = 0, failed = 0;   ///< of them, so far (earlier sessions included)
  std::vector<Running> running;
  double elapsed_s = 0.0;
  std::optional<double> eta_s;        ///< from the work done and the cost estimates
};

struct SweepOptions {
  std::string out_dir;
  int workers = 0;                    ///< 0: available_cpus()
  MpiShare share;
  bool retry_failed = false;          ///< run failed runs again (each again with one retry)
  /// false: the longest runs first (a pool that ends together); true: the sweep file's order (a sweep that
  /// spans several sessions then completes its first blocks, e.g. the unvibrated reference runs, first).
  bool design_order = false;
  /// Only these runs of the design (indices into SweepDesign::runs), e.g. a round of adaptive sampling
  /// (adaptive.hpp); unset: every run. The MPI share applies to them as to all runs.
  std::optional<std::vector<std::size_t>> runs;
  /// Called from a monitor thread every progress_interval_s seconds (and once at the end).
  std::function<void(const SweepProgress&)> progress;
  double progress_interval_s = 1.0;
  /// Messages worth a line on stderr: a run failed, a corrupt record or checkpoint set aside.
  std::function<void(const std::string&)> warn;
  /// What shears each run: "vibrheo" (the embedded engine) or "lammps" (the cell prepared here, sheared by
  /// `lammps_command` in RUNS/NAME.lammps/, its series read back into the same record; dem/lammps_engine.hpp).
  std::string engine = "vibrheo";
  std::string lammps_command = "lmp";  ///< the LAMMPS executable or launcher line ("mpirun -np 4 lmp")
  /// With engine "lammps": write the pending runs' decks and a job-array script into this folder instead of
  /// running LAMMPS; the sweep run again collects the finished runs. Empty: run LAMMPS here.
  std::string emit_jobs_dir;
};

struct SweepResult {
  SweepStatus status;                 ///< the whole sweep, as the directory says at the end
  std::size_t share_total = 0;        ///< runs of this process's share
  std::size_t ran = 0, resumed = 0, skipped = 0, failed_now = 0, busy = 0;
  std::size_t emitted = 0;            ///< LAMMPS decks written for a batch scheduler (--emit-jobs)
  /// True when every run of this process's share is done (none failed, none left to another process).
  bool share_complete = false;
};

/// Runs this process's share of `design` (or of options.runs) into options.out_dir (created if missing),
/// then rewrites DIR/sweep.json from the directory. A failed run does not stop the others. Throws
/// rheology::InputError for bad options (an index in options.runs outside the design included).
SweepResult run_sweep(const SweepDesign& design, const SweepOptions& options);

}  // namespace vibrheo::calibration
