#pragma once
/// \file lammps_export.hpp
/// The same shear cell for LAMMPS (the reference peer): a data file with the
/// prepared particles and an input deck with the same contact law, walls, load,
/// time step and sampling (pair gran/hooke, fix freeze / fix rigid, fix addforce).

#include <cstdint>
#include <optional>
#include <string>

#include "vibrheo/dem/shear_cell.hpp"

namespace vibrheo::dem {

/// What the deck runs, beyond the cell itself.
struct LammpsDeckOptions {
  std::optional<double> skin;          ///< neighbour skin (default: the cell's)
  std::optional<std::int64_t> steps;   ///< steps to run (default: the cell's configured strain)
  bool write_series = true;            ///< the sampled time series (off for a pure speed run)
  /// The data file as the deck's read_data names it (default: data_path as given), e.g. a name relative to the
  /// folder LAMMPS runs in, so that the folder can be moved to another machine.
  std::optional<std::string> data_path_in_deck;
};

/// Throws std::invalid_argument naming the field when LAMMPS's granular pair styles cannot reproduce the
/// cell's contact law. The export covers linear contacts with the mean pair's damping (gran/hooke, or
/// gran/hooke/history with Cundall-Strack friction) and linear or Hertz contacts with per-pair damping (pair
/// granular with Tsuji damping; tangential linear_history with friction), k_t and gamma_t in the engine's ratios.
void check_lammps_exportable(const ShearCellConfig& config);

/// The restitution coefficient to give pair granular's Tsuji damping, eta = alpha(e) sqrt(m_eff knfac) with
/// alpha(e) Tsuji's polynomial, so that its alpha is `alpha` (the root of alpha(e) = alpha on [0, 1], where alpha(e)
/// decreases); std::invalid_argument when alpha is outside (alpha(1), alpha(0)).
double tsuji_restitution(double alpha);
/// The alpha of the engine's per-pair damping for the cell's contacts: 2 zeta(e_n) linear, sqrt(5) zeta(e_n) Hertz.
double per_pair_alpha(const ShearCellConfig& config);

/// Writes `data_path` (atom_style sphere; types 1 flow, 2 bottom wall, 3 top wall) with the cell's
/// current state and `input_path`, which runs the cell's shear and writes `series_path`: one line per
/// sample with step, F_tau, F_normal, H, F_tau_bottom, kinetic energy and coordination (the averages of
/// ShearSample over each sample interval). For a cross-check the cell is at the start of its shear (after
/// start_shear()). A vibrated bottom wall moves with the same phase (zero at the data file's time).
void write_lammps_cell(const ShearCell& cell, const std::string& data_path, const std::string& input_path,
                       const std::string& series_path, const LammpsDeckOptions& options = {});

}  // namespace vibrheo::dem
