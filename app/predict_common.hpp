#pragma once
// What the `vibrheo predict` commands print alike: the vibration the law was given at each depth, and the
// steady solver's state.

#include <fmt/core.h>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "inputs.hpp"
#include "vibrheo/fem/layer_1d.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::app {

/// "none (A_tilde = 0)", "A(z) = A exp(-z / ELL d) above the base, f the base's", or the base's A and f at every
/// height followed by `uniform_note` (e.g. " (the calibration's assumption)").
inline std::string vibration_description(double A_tilde, double decay_length, const std::string& uniform_note) {
  if (!(A_tilde > 0.0)) return "none (A_tilde = 0)";
  if (decay_length > 0.0) return fmt::format("A(z) = A exp(-z / {:.3g} d) above the base, f the base's", decay_length);
  return "the base's A and f at every height" + uniform_note;
}

/// The law is calibrated for frictionless grains with linear contacts: a prediction of any other DEM scene is
/// refused by flag ("mu-g", "contact").
inline void require_calibrated_grains(const InputSet& inputs) {
  if (*inputs.number("mu-g") != 0.0)
    throw rheology::InputError("mu-g", "got " + rheology::format_short(*inputs.number("mu-g")) +
                                           "; allowed: 0 (the law is calibrated for frictionless grains)");
  if (*inputs.text("contact") != "linear")
    throw rheology::InputError("contact", "got '" + *inputs.text("contact") + "'; allowed: linear (the law's calibration)");
}

/// The scene's Gamma (at pressure p_tilde) from whichever of --f-tilde and --Gamma the user gave (the DEM
/// scene's validate() has checked that they agree with A_tilde); 0 without either.
inline double given_Gamma(const std::optional<double>& f_tilde, const std::optional<double>& Gamma, double A_tilde,
                          double p_tilde) {
  if (f_tilde) return rheology::Gamma_from_groups(*f_tilde, A_tilde, p_tilde);
  return Gamma ? *Gamma : 0.0;
}

/// The steady solve's convergence, Newton iterations, size and resolution estimate.
inline nlohmann::json solver_json(const fem::Layer1DResult& r) {
  return {{"converged", r.converged},
          {"newton_iterations", r.newton_iterations},
          {"n_dofs", r.n_dofs},
          {"resolution_estimate", r.resolution_estimate}};
}

}  // namespace vibrheo::app
