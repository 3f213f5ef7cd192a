#pragma once
/// \file run_record.hpp
/// The record of one shear-cell run, in HDF5 following the H5MD 1.1 layout:
///
///   /h5md                       version [1, 1], author, creator (vibrheo and its version)
///   /parameters                 every input (attributes), the derived groups, the numerics
///   /observables/NAME/{step,time,value}  F_tau, F_normal, H, kinetic_energy, coordination,
///                               strain, F_tau_bottom; `unit` attributes in units d = rho = p = 1
///   /summary                    mu, mu_stderr, I, H_mean, steps, wall_s, particle_steps_per_s, ...
///   /profiles                   the steady height profiles (z, grains, vx, T, T_inst, phi; attributes T_bulk,
///                               T_inst_bulk, bin_width) and the raw blocks they sum (height_profiles.hpp)
///   /provenance                 code version, results version, seed, engine, what physics was active
///
/// Written atomically: a temporary file next to the target, renamed over it when complete.

#include <optional>
#include <string>
#include <vector>

#include "vibrheo/dem/shear_cell.hpp"

namespace vibrheo::dem {

/// The code version recorded in every output ("0.1.0 (git abc1234)").
std::string code_version();

/// The version of what a run measures: raised whenever a change makes a run of the same inputs measure
/// something else (the contact law, the integrator, the protocol, the summary rule), and only then, so that a
/// result is reused (a sweep's `known` runs) exactly when the engine of today would measure the same.
/// Changes that reorder floating-point sums (neighbour lists, threads, vectorisation) do not raise it.
/// Version 1: every record made before the version was recorded (they carry none) and since.
int results_version();

/// The numbers a sweep or a dataset needs back from a record.
struct RunRecordSummary {
  ShearCellConfig config;
  ShearCellSummary summary;
  std::int64_t steps = 0;
  double wall_s = 0.0;
  double particle_steps_per_s = 0.0;
  double Gamma = 0.0, f_tilde = 0.0, A2_over_p = 0.0;
  std::string code_version;
  int results_version = 1;                 ///< 1 for records that predate the attribute
  std::string engine = "vibrheo";          ///< what sheared the cell ("vibrheo" for records that predate it)
  std::optional<HeightProfile> profile;    ///< absent in records that predate the profiles
  /// The raw blocks the profile sums (for its sampling error: HeightProfileAccumulator::steady_parts).
  std::optional<HeightProfileAccumulator> profile_blocks;
};

/// Writes the record of a finished run.
void write_run_record(const std::string& path, const ShearCell& cell, const ShearCellSummary& summary);
/// Reads a record's inputs and summary; throws h5::Error (naming the file) for a missing or corrupt record.
RunRecordSummary read_run_record(const std::string& path);

}  // namespace vibrheo::dem
