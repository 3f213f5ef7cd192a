#pragma once
// Normal model "linear": F = k_n delta, with k_n = E d_mean (the paper's choice).
#include <cmath>
#include <numbers>

#include "vibrheo/dem/contact_model.hpp"
#include "vibrheo/dem/contact_parameters.hpp"

namespace vibrheo::dem::contact {

struct LinearNormal {
  static constexpr const char* name = "linear";
  /// The damping model when the user names none: LAMMPS gran/hooke's.
  static constexpr const char* default_damping = "mean_pair";
  static constexpr bool needs_R_star = false;    ///< the force depends on the pair's radii
  static constexpr bool fixed_stiffness = true;  ///< one k_n for every pair and overlap
  /// Prefactor of the damping coefficient: eta = 2 zeta sqrt(m_eff S) exactly reproduces e_n.
  static constexpr double damping_shape = 1.0;
  double k_n = 0.0;

  static void check(const ContactModelSpec&) {}
  static LinearNormal from(const ContactModelSpec& s) { return {s.E * s.d_mean}; }

  struct Result {
    double force;      ///< elastic normal force
    double stiffness;  ///< dF/d delta
  };
  Result operator()(double delta, double /*R_star*/) const { return {k_n * delta, k_n}; }

  /// k_n, the parameter LAMMPS's pair style takes.
  double stiffness_parameter() const { return k_n; }
  /// The stiffness the tangential spring is a fraction of.
  double stiffness_scale(double /*d_mean*/) const { return k_n; }
  /// Collision time and stable step of the pair (m_eff), damped with per-mass gamma.
  TimeScales time_scales(double gamma, double m_eff, double /*R_star*/, double /*v_ref*/, double /*zeta*/) const {
    const double omega_sq = k_n / m_eff - 0.25 * gamma * gamma;
    const double zeta_pair = 0.5 * gamma / std::sqrt(k_n / m_eff);
    return {std::numbers::pi / std::sqrt(omega_sq), stability_limit(std::sqrt(k_n / m_eff), zeta_pair)};
  }
};

}  // namespace vibrheo::dem::contact
