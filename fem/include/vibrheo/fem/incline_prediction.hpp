#pragma once
/// \file incline_prediction.hpp
/// The FEM's prediction of a DEM incline (dem/incline.hpp; docs/validation.md, "The vibrated incline"): a
/// layer of grains on a base tilted by theta, free surface, the base shaken normal to itself, solved as the
/// steady infinite slope of layer_1d.hpp (gravity drive, p(z) = phi rho g cos(theta) (h - z)) with a law,
/// and reported in the DEM's units d = rho = g = 1, so that a DEM run and its prediction compare number for
/// number.
///
/// The layer holds the DEM's grains: the DEM's `height` is the grain volume over 0.6 L^2, so the FEM's
/// thickness at its solid fraction phi is h = 0.6 height / phi. The vibration the law sees at height z above
/// the base: the base's A and f at every height (decay length 0), or A(z) = A exp(-z / decay_length); Gamma
/// = A (2 pi f)^2 rho d / p(z) and A_tilde^2 / p_tilde grow toward the free surface as p falls.

#include <vector>

#include "vibrheo/fem/layer_1d.hpp"
#include "vibrheo/rheology/temperature_law.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::fem {

/// An incline in the DEM scene's inputs (units d = rho = g = 1).
struct InclineState {
  double theta_deg = 20.0;   ///< tilt [degrees]
  double height = 20.0;      ///< the DEM's layer height [d] (grain volume / (0.6 L^2))
  double E_tilde = 1e4;      ///< E / (rho g d)
  double e_n = 0.5;
  double A_tilde = 0.0;      ///< A / d at the base (0: unshaken)
  double Gamma_g = 0.0;      ///< A (2 pi f)^2 / g (with A_tilde > 0)
  double phi = 0.6;          ///< the continuum's solid fraction
  double decay_length = 0.0; ///< [d]; 0 = the base's vibration at every height
  unsigned int cells = 0;    ///< FEM cells across the layer; 0 = by h and the decay length
  /// h = 0.6 height / phi.
  double thickness() const { return 0.6 * height / phi; }
  /// Throws rheology::InputError naming the flag (as `vibrheo predict incline` spells it).
  void validate() const;
};

struct InclinePrediction {
  double flux = 0.0;              ///< Q = int phi u dz [d sqrt(g d)]
  double surface_velocity = 0.0;  ///< u one d below the surface, as the DEM measures it [sqrt(g d)]
  double thickness = 0.0;         ///< h [d]
  bool flowing = false;           ///< surface_velocity > 0.01 (the DEM's rule)
  /// At the FEM's quadrature points, from the base up: velocity, inertial number, pressure, and what the
  /// law was given and returned.
  std::vector<double> z, u, I, p, p_tilde, mu_local, A_tilde, Gamma, f_tilde, A2_over_p, mu_s_ratio;
  std::vector<double> Theta;      ///< the temperature law's granular temperature (empty for the gated law)
  Layer1DResult solver;
};

/// The SI layer the prediction solves (any scale gives the same dimensionless flow): d = 1 mm, rho = 2500
/// kg/m^3, g = 9.81 m/s^2, E = E_tilde rho g d, steady, gravity-driven, free top.
Layer1DScene incline_layer_scene(const InclineState& state);

/// The steady flow of `state` under `law`; std::runtime_error with the solver's diagnosis when it fails.
InclinePrediction predict_incline(const InclineState& state, const rheology::VibrationLaw& law);
/// The same with the temperature law: Theta a second field, heated by the shaken base and the bed's shaking.
InclinePrediction predict_incline(const InclineState& state, const rheology::TemperatureLaw& law);

}  // namespace vibrheo::fem
