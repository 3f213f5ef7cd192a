#pragma once
// Damping "per_pair": eta = 2 shape zeta sqrt(m_eff S), with S the contact's tangent stiffness, so that every
// pair rebounds with the target e_n whatever its masses (exact for the linear model; the standard
// Tsuji/LIGGGHTS approximation for Hertz, shape = sqrt(5/6)).
#include <cmath>

#include "vibrheo/dem/contact_model.hpp"
#include "vibrheo/dem/contact_parameters.hpp"

namespace vibrheo::dem::contact {

struct PerPairDamping {
  static constexpr const char* name = "per_pair";
  double two_shape_zeta = 0.0;  ///< 2 * shape * zeta(e_n)

  template <class Normal>
  static constexpr const char* refuses() {
    return "";
  }
  template <class Normal>
  static PerPairDamping from(const ContactModelSpec& s, const Normal& /*normal*/) {
    return {2.0 * Normal::damping_shape * damping_ratio(s.e_n)};
  }

  double eta(double m_eff, double stiffness) const { return two_shape_zeta * std::sqrt(m_eff * stiffness); }
  double mean_pair_gamma_n() const { return 0.0; }
  /// The per-mass damping that gives the pair (m_eff, stiffness k) restitution e_n.
  double gamma(double e_n, double k, double m_eff) const { return gamma_n_from_restitution(e_n, k, m_eff); }
};

}  // namespace vibrheo::dem::contact
