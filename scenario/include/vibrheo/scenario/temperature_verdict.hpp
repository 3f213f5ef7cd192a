#pragma once
/// \file temperature_verdict.hpp
/// The temperature law's verdict on a field scenario, beside the gated law's, when the scene asks for it ([law]
/// temperature = "builtin:temperature" or a temperature law file): the column's granular temperature and the weakening
/// it brings at every depth, and the scene's FEM layer (the gouge or the slope) run again with the temperature law.
///
/// A field column is shaken as a whole: no wall vibrates against it, so the law's wall source Theta_w has no place in
/// the column, and its bulk term Theta_v (the cell's bed heaving as a whole, fitted in cells 18 d high) counts only
/// where the column loses its support as that bed does: where Lambda = (1 - n) Gamma z / d, the lift-off number of
/// the cell (phi Gamma H / d, onset ~ 0.8 - 1 in the project's DEM, data/lift-off/), exceeds ~ 1. For a column held by
/// its overburden Lambda = a sigma_v / (g sigma'), the ground's acceleration against gravity (a/g when dry). Its share
/// s_v = Lambda^4 / (1 + Lambda^4) (docs/theory.md, "The temperature law in a field column", says what rests on what).

#include <string>
#include <vector>

#include "vibrheo/rheology/scenario.hpp"
#include "vibrheo/rheology/temperature_law.hpp"

namespace vibrheo::fem {
struct Layer1DScene;
}

namespace vibrheo::scenario {

struct FieldScene;
struct FieldResult;

/// s_v(Lambda) = Lambda^4 / (1 + Lambda^4): the share of the law's bulk term a column takes at lift-off number Lambda.
double bulk_temperature_share(double lift_off);

/// The lift-off number of a column at depth z [m] under effective stress sigma' shaken at peak acceleration a_peak:
/// Lambda = (1 - n) rho_s a_peak z / sigma' (= (1 - n) Gamma z / d).
double lift_off_number(const FieldScene& scene, double z, double sigma_eff, double a_peak);

/// One depth of the column under the temperature law.
struct TemperatureColumnRow {
  double z = 0.0, sigma_eff = 0.0;
  std::size_t controlling_state = 0;  ///< the state with the lowest mu / mu_0
  double lift_off = 0.0;              ///< Lambda at that state
  double bulk_share = 0.0;            ///< s_v(Lambda)
  double Theta = 0.0;                 ///< s_v Theta_v: the column's temperature at rest
  double mu_ratio = 1.0;              ///< mu(0, Theta, p_tilde) / mu_0(0, p_tilde): the static friction's weakening
  bool weakened = false;              ///< mu_ratio below the law's weakened_below
};

struct TemperatureVerdict {
  std::string law_label, law_origin;
  double weakened_below = 0.5;
  std::vector<TemperatureColumnRow> column;
  rheology::DepthIntervals weakened;
  /// Depths where the two laws' verdicts differ, in words ("" where they agree everywhere).
  std::string disagreement;
  // The FEM layer with the temperature law (the same load, the same shaking).
  bool fem_ran = false, fem_converged = false;
  std::string fem_diagnosis;
  double fem_bulk_share = 0.0, fem_lift_off = 0.0;  ///< at the layer's base, in its strongest state
  std::vector<double> t, slip, friction, Theta_base;
  double final_slip = 0.0, final_bulk_displacement = 0.0, friction_min = 0.0, Theta_base_max = 0.0;
  std::vector<std::string> fem_active, solver_messages;
};

/// The verdict: the column from the gated run's depths and motion (r.column, r.motion), the FEM layer `L` (the scene's,
/// as fem_layer_scene built it) with the temperature law, whose mu_s0 the scene's law.mu_s0 replaces when it gives one.
TemperatureVerdict evaluate_temperature_verdict(const FieldScene& scene, const FieldResult& r, const fem::Layer1DScene& L,
                                                rheology::TemperatureLawParameters law);

}  // namespace vibrheo::scenario
