#pragma once
// Normal model "linear": F = k_n delta, with k_n = E d_mean (the paper's choice).
namespace vibrheo::dem::contact {

struct LinearNormal {
  static constexpr const char* name = "linear";
  /// Prefactor of the damping coefficient: eta = 2 zeta sqrt(m_eff S) exactly reproduces e_n.
  static constexpr bool needs_R_star = false;  ///< the force depends on the pair's radii
  static constexpr double damping_shape = 1.0;
  double k_n = 0.0;

  struct Result {
    double force;      ///< elastic normal force
    double stiffness;  ///< dF/d delta
  };
  Result operator()(double delta, double /*R_star*/) const { return {k_n * delta, k_n}; }
};

}  // namespace vibrheo::dem::contact
