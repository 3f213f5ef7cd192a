#pragma once
/// \file contact_parameters.hpp
/// The formulas that tie contact parameters to the restitution coefficient and
/// the collision time: one function each, called by every contact model, the
/// time-step choice and the tests.
///
/// Linear spring-dashpot (Schaefer, Dippel, Wolf 1996): F_n = k_n delta - m_eff gamma_n v_n,
/// m_eff = m_i m_j / (m_i + m_j).  For restitution e, the damping ratio is
/// zeta = -ln e / sqrt(pi^2 + ln^2 e), the per-mass damping gamma_n = 2 zeta sqrt(k_n / m_eff)
/// (LAMMPS gran/hooke's convention) and the contact lasts t_c = pi / sqrt(k_n/m_eff - gamma_n^2/4).

namespace vibrheo::dem {

/// zeta = -ln e / sqrt(pi^2 + ln^2 e), in [0, 1): 0 for e = 1.
double damping_ratio(double e_n);
/// Per-mass normal damping gamma_n = 2 zeta sqrt(k_n / m_eff) [1/time], so that the
/// pair with this m_eff rebounds with restitution e_n.
double gamma_n_from_restitution(double e_n, double k_n, double m_eff);
/// Duration of a linear spring-dashpot contact: pi / sqrt(k_n/m_eff - gamma_n^2/4).
double collision_time_linear(double k_n, double m_eff, double e_n);
/// Restitution of a linear contact with per-mass damping gamma_n: exp(-gamma_n t_c / 2).
double restitution_linear(double k_n, double m_eff, double gamma_n);
/// Duration of an undamped Hertz contact, F = (4/3) Y* sqrt(R*) delta^(3/2), at impact speed v:
/// t_c = 2.868 (m_eff^2 / (R* Y*^2 v))^(1/5) (Landau and Lifshitz).
double collision_time_hertz(double Y_star, double R_star, double m_eff, double v_impact);
/// Largest stable time step of velocity Verlet for a damped oscillator of angular
/// frequency omega and damping ratio zeta: (2 / omega) (sqrt(1 + zeta^2) - zeta).
double stability_limit(double omega, double zeta);

}  // namespace vibrheo::dem
