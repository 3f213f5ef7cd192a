#pragma once
/// \file dataset.hpp
/// The calibration dataset: one row per shear-cell run, gathered from a sweep's run records into one
/// HDF5 file (docs/calibration.md):
///
///   /                 attributes format = "vibrheo-dataset-2", creator, code_version, source, n_rows, units
///   /table/COLUMN     one 1D dataset per column, n_rows long, with a `unit` attribute where there is one
///   /series/NAME/{strain, mu}   F_tau/F_p against strain, block-averaged to a few hundred points
///   /profiles/NAME/{z, grains, vx, T, T_inst, phi}   the steady height profiles, for runs that recorded them
///
/// Units d = rho = p = 1, as in the run records. Format 1 files (no origin, results_version, T_bulk,
/// T_inst_bulk, has_profile columns) still load: their rows are results version 1, origin "". A table without
/// the engine column (built before records named their engine) is read with engine "vibrheo".

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "vibrheo/dem/hdf5_file.hpp"

namespace vibrheo::calibration {

/// One run.
struct DatasetRow {
  std::string name;             ///< the run's name (its record file without .h5)
  std::string record;           ///< the record's file name
  std::string labels;           ///< the sweep's design blocks that asked for it, comma-separated ("" if unknown)
  std::string code_version;     ///< of the code that ran it
  std::string engine = "vibrheo";  ///< what sheared the cell: "vibrheo" or LAMMPS's banner (dem/lammps_engine.hpp)
  std::string vibration_input;  ///< "Gamma", "f_tilde" or "none": which group the run was given
  /// Where the row came from: "record DIR/runs/NAME.h5", or "known FILE (...)" for a row a sweep took
  /// from a committed dataset (sweep_design.hpp, SweepSettings::known).
  std::string origin;
  std::int64_t results_version = 1;  ///< dem::results_version() of the code that ran it
  // Inputs and groups.
  double I_target = 0.0, p_tilde = 0.0, e_n = 0.0, A_tilde = 0.0;
  double Gamma = 0.0, f_tilde = 0.0, A2_over_p = 0.0;  ///< 0 without vibration
  double mu_g = 0.0, L = 0.0, strain = 0.0, steps_per_collision = 0.0;
  std::int64_t n_particles = 0, seed = 0;
  // Results.
  double mu = 0.0, mu_stderr = 0.0;
  double I = 0.0;               ///< measured: v d sqrt(rho/p) / <H>
  double H_mean = 0.0, coordination = 0.0, F_normal_over_F_p = 0.0, steady_start_strain = 0.0;
  bool steady_state_reached = false;
  // Cost.
  std::int64_t steps = 0;       ///< shear steps
  std::int64_t particles_total = 0;   ///< flow and wall particles
  double particle_steps = 0.0;  ///< steps x particles_total
  double wall_s = 0.0, preparation_wall_s = 0.0;
  // Granular temperature (dem/height_profiles.hpp; Theta = T in these units): 0 where not recorded.
  double T_bulk = 0.0, T_inst_bulk = 0.0;
  bool has_profile = false;
  // The decimated time series (empty when the dataset was built without it).
  std::vector<double> series_strain, series_mu;
  // The steady height profiles (empty unless has_profile).
  std::vector<double> profile_z, profile_grains, profile_vx, profile_T, profile_T_inst, profile_phi;
};

struct Dataset {
  std::string source;           ///< the folder it was built from
  std::string code_version;     ///< of the code that built it
  std::vector<DatasetRow> rows; ///< sorted by name
};

struct SweepDesign;

struct DatasetOptions {
  std::size_t series_points = 200;  ///< points per decimated series (0: no series)
  /// The design whose labels and known runs (SweepSettings::known) to use instead of DIR/sweep.json's: every
  /// run of it without a record in DIR that a known dataset holds is merged in.
  const SweepDesign* design = nullptr;
  /// Called for each record refused (its file and why), and for other notes.
  std::function<void(const std::string&)> warn;
};

struct DatasetReport {
  std::size_t rows = 0;         ///< records read
  std::size_t refused = 0;      ///< corrupt or unreadable records skipped
  std::size_t known = 0;        ///< of the rows, those merged from known datasets
  std::map<std::string, std::size_t> engines;  ///< rows by the engine that sheared them
  std::string output;
};

/// Gathers DIR/runs/*.h5 (or DIR/*.h5 when DIR has no runs/ folder) into `out`, written atomically; labels
/// come from DIR/sweep.json when there is one (or from options.design). The runs DIR/sweep.json (or
/// options.design) takes from a known dataset, and that have no record in DIR, are merged in from it, their
/// origin saying so: "known FILE (ORIGIN)" with the row's own origin there (kept as it is when it already
/// names a known dataset, so that a dataset rebuilt from itself keeps its origins). A record that cannot be
/// read is reported through options.warn, naming the file, and skipped. Throws std::runtime_error when no
/// row could be gathered, or a known dataset is unreadable or lacks a run sweep.json names (nothing is
/// written then).
DatasetReport build_dataset(const std::string& dir, const std::string& out, const DatasetOptions& options = {});

/// One run record (DIR/runs/NAME.h5) as a dataset row, as build_dataset reads each file (labels empty).
/// Throws (naming the file) for a missing, corrupt or incomplete record. Not thread-safe (HDF5).
DatasetRow read_run_row(const std::string& record, std::size_t series_points = 0);

/// Writes a dataset (e.g. a synthetic one) in build_dataset's format, atomically; series are written when
/// any row has one.
void write_dataset(const std::string& path, const Dataset& dataset);

/// Reads a dataset written by build_dataset; throws dem::h5::Error or std::runtime_error (naming the
/// file and the column) for a file that is not one. A file in HDF5's original format (every dataset of format 1,
/// none of format 2) is refused unless `legacy` trusts it (dem::h5::LegacyFormat: its metadata carry no checksums);
/// `vibrheo dataset upgrade` reads one trusted and writes it again with write_dataset (format 2, same dataset_hash).
Dataset read_dataset(const std::string& path, dem::h5::LegacyFormat legacy = dem::h5::LegacyFormat::refused);

/// read_dataset of a file a user named as input `field` (e.g. "dataset", "sweep.known"): whatever makes it
/// unreadable becomes rheology::InputError(field, "cannot read 'PATH' as a vibrheo dataset: ...").
Dataset read_dataset_input(const std::string& field, const std::string& path,
                           dem::h5::LegacyFormat legacy = dem::h5::LegacyFormat::refused);

/// Refuses a dataset a fit cannot trust: rheology::InputError ("dataset") naming the first row (index and
/// name), its column, the value and what is allowed, for a non-finite or out-of-range input or result (mu finite;
/// mu_stderr >= 0; p_tilde > 0; e_n in (0, 1]; I_target > 0; I >= 0; A_tilde, Gamma, f_tilde, A2_over_p >= 0).
void check_rows(const Dataset& dataset);

/// A hash of a dataset's content: every table column but `origin`, `labels` and `engine` (where a row came from,
/// which design blocks asked for it and which engine sheared it do not change what it says), row by row, with the series and profiles ("rows-fnv1a64:0123456789abcdef"). A dataset rebuilt from the
/// same runs, from records or merged from a known dataset, hashes the same; the law file records it.
std::string dataset_hash(const Dataset& dataset);

}  // namespace vibrheo::calibration
