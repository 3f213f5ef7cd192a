#pragma once
// Normal model "hertz": F = (4/3) Y* sqrt(R* delta) delta, tangent stiffness S_n = 2 Y* sqrt(R* delta).
// Y* = E / (2 (1 - nu^2)) for two grains of the same material; the paper gives no nu, we take nu = 0
// unless configured, so Y* = E/2 (docs/dem.md).
#include <cmath>

#include "vibrheo/dem/contact_model.hpp"
#include "vibrheo/dem/contact_parameters.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::dem::contact {

struct HertzNormal {
  static constexpr const char* name = "hertz";
  /// The damping model when the user names none: the stiffness varies, so the damping is set per pair.
  static constexpr const char* default_damping = "per_pair";
  static constexpr bool needs_R_star = true;      ///< the force depends on the pair's radii
  static constexpr bool fixed_stiffness = false;  ///< the stiffness grows with the overlap
  /// LIGGGHTS / Tsuji form: eta = 2 sqrt(5/6) zeta sqrt(m_eff S_n).
  static constexpr double damping_shape = 0.91287092917527685576;  // sqrt(5/6)
  double Y_star = 0.0;

  static void check(const ContactModelSpec& s) {
    rheology::require_in_interval("contact.poisson", s.poisson, 0.0, true, 0.5, false);
  }
  static HertzNormal from(const ContactModelSpec& s) { return {s.E / (2.0 * (1.0 - s.poisson * s.poisson))}; }

  struct Result {
    double force;
    double stiffness;
  };
  Result operator()(double delta, double R_star) const {
    const double a = std::sqrt(R_star * delta);
    return {(4.0 / 3.0) * Y_star * a * delta, 2.0 * Y_star * a};
  }

  /// Y*, the parameter LAMMPS's pair style takes.
  double stiffness_parameter() const { return Y_star; }
  /// The stiffness the tangential spring is a fraction of: Y* d_mean.
  double stiffness_scale(double d_mean) const { return Y_star * d_mean; }
  /// The collision time depends on the impact speed; the stiffness at the largest overlap of that impact,
  /// delta_max = (15 m_eff v^2 / (16 Y* sqrt(R*)))^(2/5), sets the stability limit.
  TimeScales time_scales(double /*gamma*/, double m_eff, double R_star, double v_ref, double zeta) const {
    const double delta_max = std::pow(15.0 * m_eff * v_ref * v_ref / (16.0 * Y_star * std::sqrt(R_star)), 0.4);
    const double S = 2.0 * Y_star * std::sqrt(R_star * delta_max);
    return {collision_time_hertz(Y_star, R_star, m_eff, v_ref), stability_limit(std::sqrt(S / m_eff), zeta)};
  }
};

}  // namespace vibrheo::dem::contact
