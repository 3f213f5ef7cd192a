#pragma once
// Tangential model "cundall_strack": a linear spring-slider with history (Cundall and Strack 1979), as LAMMPS's
// gran/hooke/history. The spring xi (3 doubles per pair) is kept in the tangent plane, grows with the tangential
// relative velocity at the contact point, F_t = -k_t xi - eta_t v_t, and is capped at the Coulomb limit
// |F_t| <= mu_g |F_n|, where the spring is reset to the slipping force.
#include <cmath>
#include <stdexcept>

#include "vibrheo/dem/contact_model.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::dem::contact {

struct CundallStrack {
  static constexpr const char* name = "cundall_strack";
  static constexpr bool active = true;
  static constexpr int history_width = 3;  ///< the spring xi of every pair
  double k_t = 0.0;               ///< tangential stiffness
  double eta_ratio = 0.5;         ///< eta_t = eta_ratio * eta_n
  double mu_g = 0.0;              ///< grain-grain friction coefficient

  static void check(const ContactModelSpec& s) {
    if (s.mu_g == 0.0)
      throw std::invalid_argument(
          "contact.tangential: \"cundall_strack\" with mu_g = 0 is frictionless; use \"none\" (no tangential work)");
    rheology::require_positive("contact.kt_over_kn", s.kt_over_kn);
    rheology::require_non_negative("contact.eta_t_over_eta_n", s.eta_t_over_eta_n);
  }
  /// k_t = kt_over_kn times the normal model's stiffness scale (k_n, or Y* d_mean for Hertz).
  template <class Normal>
  static CundallStrack from(const ContactModelSpec& s, const Normal& normal) {
    return {s.kt_over_kn * normal.stiffness_scale(s.d_mean), s.eta_t_over_eta_n, s.mu_g};
  }

  /// Updates the spring `xi` of a contact with unit normal n (from j to i), tangential relative velocity vt
  /// at the contact point, normal force magnitude fn_abs and normal damping eta_n; returns F_t on i in ft.
  void force(double* xi, const double n[3], const double vt[3], double fn_abs, double eta_n, double dt,
             double ft[3]) const {
    // Rotate the old spring into the current tangent plane, keeping its length.
    const double xn = xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2];
    const double old_len2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
    for (int a = 0; a < 3; ++a) xi[a] -= xn * n[a];
    const double new_len2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
    if (new_len2 > 0.0) {
      const double scale = std::sqrt(old_len2 / new_len2);
      for (int a = 0; a < 3; ++a) xi[a] *= scale;
    }
    for (int a = 0; a < 3; ++a) xi[a] += vt[a] * dt;
    const double eta_t = eta_ratio * eta_n;
    for (int a = 0; a < 3; ++a) ft[a] = -k_t * xi[a] - eta_t * vt[a];
    const double ft_len = std::sqrt(ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2]);
    const double limit = mu_g * fn_abs;
    if (ft_len > limit) {
      // Sliding: cap the force, and set the spring to the value that gives it.
      const double s = ft_len > 0.0 ? limit / ft_len : 0.0;
      for (int a = 0; a < 3; ++a) {
        ft[a] *= s;
        xi[a] = k_t > 0.0 ? -(ft[a] + eta_t * vt[a]) / k_t : 0.0;
      }
    }
  }
};

}  // namespace vibrheo::dem::contact
