#pragma once
// Damping "per_pair": eta = 2 shape zeta sqrt(m_eff S), with S the contact's tangent stiffness, so that every
// pair rebounds with the target e_n whatever its masses (exact for the linear model; the standard
// Tsuji/LIGGGHTS approximation for Hertz, shape = sqrt(5/6)).
#include <cmath>

namespace vibrheo::dem::contact {

struct PerPairDamping {
  static constexpr const char* name = "per_pair";
  double two_shape_zeta = 0.0;  ///< 2 * shape * zeta(e_n)
  double eta(double m_eff, double stiffness) const { return two_shape_zeta * std::sqrt(m_eff * stiffness); }
};

}  // namespace vibrheo::dem::contact
