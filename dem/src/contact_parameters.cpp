#include "vibrheo/dem/contact_parameters.hpp"

#include <cmath>
#include <numbers>

namespace vibrheo::dem {

double damping_ratio(double e_n) {
  const double l = std::log(e_n);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

double gamma_n_from_restitution(double e_n, double k_n, double m_eff) {
  return 2.0 * damping_ratio(e_n) * std::sqrt(k_n / m_eff);
}

double collision_time_linear(double k_n, double m_eff, double e_n) {
  const double g = gamma_n_from_restitution(e_n, k_n, m_eff);
  return std::numbers::pi / std::sqrt(k_n / m_eff - 0.25 * g * g);
}

double restitution_linear(double k_n, double m_eff, double gamma_n) {
  const double omega_sq = k_n / m_eff - 0.25 * gamma_n * gamma_n;
  if (omega_sq <= 0.0) return 0.0;  // overdamped: no rebound
  return std::exp(-0.5 * gamma_n * std::numbers::pi / std::sqrt(omega_sq));
}

double collision_time_hertz(double Y_star, double R_star, double m_eff, double v_impact) {
  return 2.868 * std::pow(m_eff * m_eff / (R_star * Y_star * Y_star * v_impact), 0.2);
}

double stability_limit(double omega, double zeta) {
  return 2.0 / omega * (std::sqrt(1.0 + zeta * zeta) - zeta);
}

}  // namespace vibrheo::dem
