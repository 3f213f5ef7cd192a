#pragma once
// Normal model "hertz": F = (4/3) Y* sqrt(R* delta) delta, tangent stiffness S_n = 2 Y* sqrt(R* delta).
// Y* = E / (2 (1 - nu^2)) for two grains of the same material; the paper gives no nu, we take nu = 0
// unless configured, so Y* = E/2 (docs/dem.md).
#include <cmath>

namespace vibrheo::dem::contact {

struct HertzNormal {
  static constexpr const char* name = "hertz";
  /// LIGGGHTS / Tsuji form: eta = 2 sqrt(5/6) zeta sqrt(m_eff S_n).
  static constexpr bool needs_R_star = true;  ///< the force depends on the pair's radii
  static constexpr double damping_shape = 0.91287092917527685576;  // sqrt(5/6)
  double Y_star = 0.0;

  struct Result {
    double force;
    double stiffness;
  };
  Result operator()(double delta, double R_star) const {
    const double a = std::sqrt(R_star * delta);
    return {(4.0 / 3.0) * Y_star * a * delta, 2.0 * Y_star * a};
  }
};

}  // namespace vibrheo::dem::contact
