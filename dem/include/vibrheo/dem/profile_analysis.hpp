#pragma once
/// \file profile_analysis.hpp
/// What a steady height profile says about where a cell shears and how far the shaking reaches
/// (docs/validation.md, "Tall cells"): the local shear rate and inertial number, the share of the velocity
/// jump taken by the lower half of the gap, and the decay of the granular temperature away from the vibrated
/// bottom wall. Units d = rho = p = 1, heights from the bottom wall's inner surface.

#include <cstddef>
#include <string>
#include <vector>

#include "vibrheo/dem/height_profiles.hpp"

namespace vibrheo::dem {

/// y(z) = far + excess exp(-(z - z_min) / length), fitted by least squares over the points with z in
/// [z_min, z_max]: for each trial length (log-spaced, then refined by golden section) far and excess are the
/// linear least-squares pair; the length with the smallest residual wins.
struct ExponentialDecay {
  /// An excess next to the wall above three times the residual scatter still one bin further out (the
  /// profile does fall away, over more than its first point).
  bool significant = false;
  /// Significant, and its length between one bin and half the range (a decay the profile resolves).
  bool resolved = false;
  /// Significant and shorter than half the range: resolved, or shorter than one bin (then `length` is an upper
  /// bound on the decay length). A decay a study may use as (a bound on) the length over which shaking reaches.
  bool within_range = false;
  double length = 0.0;     ///< [d]
  double far = 0.0;        ///< the level far from the wall
  double excess = 0.0;     ///< y(z_min) - far
  double rms = 0.0;        ///< root-mean-square residual
  std::size_t points = 0;
  std::string note;        ///< why not resolved, when not
};
ExponentialDecay fit_exponential_decay(const std::vector<double>& z, const std::vector<double>& y, double z_min,
                                       double z_max);

struct ProfileAnalysis {
  std::vector<double> gamma_dot;   ///< d<v_x>/dz per bin [sqrt(p/rho)/d]; also the local I (units d = rho = p = 1)
  double lower_half_share = 0.0;   ///< v_x(H/2) / v_top: 0.5 for uniform shear, -> 1 when the shear sits low
  ExponentialDecay T_decay;        ///< of T(z), between the wall layers
  ExponentialDecay T_inst_decay;   ///< of T_inst(z)
  double fit_from = 0.0, fit_to = 0.0;  ///< the heights fitted [d]
};

/// Analyses `profile` of a gap H (the run's mean) whose top wall moves at v_top; the `wall_layer` d next to each
/// wall (grains caged by the wall's roughness) are left out of the decay fits.
ProfileAnalysis analyse_profile(const HeightProfile& profile, double H, double v_top, double wall_layer = 2.0);

}  // namespace vibrheo::dem
