#pragma once
/// \file lammps_engine.hpp
/// LAMMPS as the engine of a shear-cell run. The cell is prepared by the embedded engine (the packing and its
/// compression under F_p: a few per cent of a run), written at the start of its shear as a LAMMPS data file and
/// input deck (lammps_export.hpp), sheared by `lmp`, and LAMMPS's series comes back as the cell's samples
/// (ShearCell::adopt_peer_shear): the summary and the run record are then made by the same code as an embedded
/// run's, and the record's provenance names the engine.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "vibrheo/dem/shear_cell.hpp"

namespace vibrheo::dem {

struct LammpsEngineOptions {
  /// The LAMMPS executable, or a launcher line ("mpirun -np 4 lmp"), run by the shell; the engine appends
  /// "-in in.shear -log log.lammps -screen none".
  std::string command = "lmp";
  std::string work_dir;  ///< where the data file, deck, log and series go (created; must not contain a ')
};

/// What LAMMPS's shear gave back.
struct LammpsShear {
  std::vector<ShearSample> samples;
  std::int64_t steps = 0;
  double wall_s = 0.0;
  std::string version;  ///< LAMMPS's banner line from its log ("LAMMPS (29 Sep 2021 - Update 2)")
};

/// A LAMMPS run that failed (its exit status and the ERROR line of its log) or wrote garbage.
class LammpsError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Reads a series the deck wrote (step F_tau F_normal H [F_tau_bottom kinetic_energy coordination] per line,
/// '#' comments); time = step dt, strain = gamma_dot time. Throws LammpsError naming the file and line for a
/// line that is not numbers or holds a non-finite value.
std::vector<ShearSample> read_lammps_series(const std::string& path, double gamma_dot, double dt);

/// Writes the cell's deck into options.work_dir (cell.data, in.shear; the series goes to series.txt) and
/// returns the command line that runs it there ("cd DIR && exec COMMAND -in in.shear ...").
std::string write_lammps_run(const ShearCell& cell, const LammpsEngineOptions& options);

/// Whether work_dir holds a finished LAMMPS run (its log closes with "Total wall time" and has no ERROR): a
/// deck written by write_lammps_run and run elsewhere (a batch job).
bool lammps_run_finished(const std::string& work_dir);

/// Reads a finished run in work_dir back for the cell whose deck it ran (the same prepared state): the
/// samples, steps and LAMMPS's own wall time. Throws LammpsError when the log is unfinished or the series is
/// missing, short or not finite.
LammpsShear collect_lammps_shear(const ShearCell& cell, const std::string& work_dir);

/// Shears the cell (prepared, at the start of its shear) through LAMMPS. Throws LammpsError with LAMMPS's
/// own message when it exits non-zero or logs an ERROR, and when its series is missing, short (fewer samples
/// than the deck asks for) or not finite: a failed run never becomes a number. LAMMPS runs as a child that is
/// sent SIGTERM when the calling thread dies: a sweep that is killed leaves no LAMMPS running.
LammpsShear run_lammps_shear(const ShearCell& cell, const LammpsEngineOptions& options);

}  // namespace vibrheo::dem
