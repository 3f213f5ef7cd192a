#pragma once
/// \file lammps_export.hpp
/// The same shear cell for LAMMPS (the reference peer): a data file with the
/// prepared particles and an input deck with the same contact law, walls, load,
/// time step and sampling (pair gran/hooke, fix freeze / fix rigid, fix addforce).

#include <string>

#include "vibrheo/dem/shear_cell.hpp"

namespace vibrheo::dem {

/// Writes `data_path` (atom_style sphere; types 1 flow, 2 bottom wall, 3 top wall) and `input_path`,
/// which runs the cell's shear for its configured strain and writes `series_path`: one line per
/// sample with step, F_tau, F_normal, H (the same averages as ShearSample). The cell must be at the
/// start of its shear (after start_shear()). Frictionless linear cells without vibration only.
void write_lammps_cell(const ShearCell& cell, const std::string& data_path, const std::string& input_path,
                       const std::string& series_path);

}  // namespace vibrheo::dem
