#pragma once
/// \file shear_cell_prediction.hpp
/// The FEM's prediction of a DEM shear cell (docs/validation.md, "Tall cells"): the cell of dem/shear_cell.hpp
/// (no gravity, a uniform confining pressure p, the top wall sliding at v = I sqrt(p/rho) H / d over a base at
/// rest, the base shaken at amplitude A and frequency f) solved as a steady 1D layer (layer_1d.hpp) with a law,
/// and reported in the DEM's units d = rho = p = 1, so that a DEM run and its prediction compare number for
/// number.
///
/// The vibration the law sees at height z above the base: the base's A and f at every height (decay length 0,
/// the calibration's assumption: its cells are ~20 d high), or A(z) = A exp(-z / decay_length) (a decay
/// measured in the DEM, dem/profile_analysis.hpp), Gamma and A_tilde^2/p_tilde falling with it.

#include <string>
#include <vector>

#include "vibrheo/fem/layer_1d.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::fem {

/// A shear cell in the paper's groups (units d = rho = p = 1).
struct ShearCellState {
  double I = 1e-3;         ///< the target inertial number, v d sqrt(rho/p) / H
  double p_tilde = 1e-3;   ///< p / E
  double e_n = 0.5;
  double A_tilde = 0.0;    ///< A / d at the base (0: unshaken)
  double Gamma = 0.0;      ///< A (2 pi f)^2 rho d / p at the base (with A_tilde > 0)
  double H = 20.0;         ///< gap [d]
  double decay_length = 0.0;  ///< [d]; 0 = the base's vibration at every height
  unsigned int cells = 0;  ///< FEM cells across the gap; 0 = by H and the decay length
  /// Throws rheology::InputError naming the flag (as `vibrheo predict shear-cell` spells it).
  void validate() const;
};

struct ShearCellPrediction {
  double mu = 0.0;           ///< tau / p: the wall friction the DEM would measure
  double v_top = 0.0;        ///< the top wall's velocity [sqrt(p/rho)]
  double lower_half_share = 0.0;  ///< u(H/2) / v_top (0.5 for uniform shear)
  /// At the FEM's quadrature points, from the base up.
  std::vector<double> z, u, I, mu_local, A_tilde, Gamma, f_tilde, A2_over_p, mu_s_ratio;
  Layer1DResult solver;      ///< the raw result (convergence, diagnosis, what was active)
};

/// The steady flow of `state` under `law`; throws std::runtime_error with the solver's diagnosis when the
/// steady solve fails.
ShearCellPrediction predict_shear_cell(const ShearCellState& state, const rheology::VibrationLaw& law);

}  // namespace vibrheo::fem
