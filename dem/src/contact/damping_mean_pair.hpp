#pragma once
// Damping "mean_pair": F_d = -m_eff gamma_n v_n with one per-mass gamma_n fixed from e_n for the mean
// pair (two grains of diameter d_mean), as LAMMPS's gran/hooke. A pair of other masses then rebounds with
// a slightly different restitution (smaller grains: less damped per unit time), see docs/dem.md.
#include "vibrheo/dem/contact_model.hpp"
#include "vibrheo/dem/contact_parameters.hpp"

namespace vibrheo::dem::contact {

struct MeanPairDamping {
  static constexpr const char* name = "mean_pair";
  double gamma_n = 0.0;  ///< per-mass damping [1/time]

  /// Why a normal model cannot take this damping (empty when it can).
  template <class Normal>
  static constexpr const char* refuses() {
    return Normal::fixed_stiffness ? "" : "needs a fixed stiffness (normal \"linear\"); use \"per_pair\"";
  }
  /// The mean pair: two grains of diameter d_mean, m_eff = m_mean / 2.
  template <class Normal>
  static MeanPairDamping from(const ContactModelSpec& s, const Normal& normal) {
    return {gamma_n_from_restitution(s.e_n, normal.stiffness_parameter(), 0.5 * s.m_mean)};
  }

  double eta(double m_eff, double /*stiffness*/) const { return m_eff * gamma_n; }
  /// gamma_n of the mean pair (LAMMPS's gran/hooke parameter).
  double mean_pair_gamma_n() const { return gamma_n; }
  /// The per-mass damping of a pair of effective mass m_eff and stiffness k: the mean pair's, for all.
  double gamma(double /*e_n*/, double /*k*/, double /*m_eff*/) const { return gamma_n; }
};

}  // namespace vibrheo::dem::contact
