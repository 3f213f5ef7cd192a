#pragma once
// Damping "mean_pair": F_d = -m_eff gamma_n v_n with one per-mass gamma_n fixed from e_n for the mean
// pair (two grains of diameter d_mean), as LAMMPS's gran/hooke. A pair of other masses then rebounds with
// a slightly different restitution (smaller grains: less damped per unit time), see docs/dem.md.
namespace vibrheo::dem::contact {

struct MeanPairDamping {
  static constexpr const char* name = "mean_pair";
  double gamma_n = 0.0;  ///< per-mass damping [1/time]
  double eta(double m_eff, double /*stiffness*/) const { return m_eff * gamma_n; }
};

}  // namespace vibrheo::dem::contact
