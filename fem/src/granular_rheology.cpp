#include "vibrheo/fem/granular_rheology.hpp"

#include <algorithm>
#include <cmath>

#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::fem {

using rheology::InputError;

void GrainMaterial::validate(const std::string& prefix) const {
  rheology::require_positive(prefix + "d", d, "m");
  rheology::require_positive(prefix + "rho_s", rho_s, "kg/m^3");
  rheology::require_in_interval(prefix + "phi", phi, 0.0, false, 0.75, true);
  rheology::require_positive(prefix + "E", E, "Pa");
  rheology::require_restitution(prefix + "e_n", e_n);
}

double GroundMotion::amplitude(double distance) const {
  if (attenuation_length <= 0.0) return A;
  return A * std::exp(-std::max(0.0, distance) / attenuation_length);
}

void GroundMotion::validate(const std::string& prefix) const {
  rheology::require_non_negative(prefix + "A", A, "m");
  rheology::require_non_negative(prefix + "f", f, "Hz");
  rheology::require_non_negative(prefix + "attenuation_length", attenuation_length, "m");
  if (!(t_end > t_start)) throw InputError(prefix + "end", "must be after " + prefix + "start");
}

RegularisationKind Regularisation::kind_from_name(const std::string& name, const std::string& key) {
  if (name == "bercovier_engelman") return RegularisationKind::bercovier_engelman;
  if (name == "viscosity_cap") return RegularisationKind::viscosity_cap;
  throw InputError(key, "got '" + name + "'; allowed: bercovier_engelman, viscosity_cap");
}

std::string Regularisation::describe() const {
  if (kind == RegularisationKind::bercovier_engelman)
    return "Bercovier-Engelman, lambda = " + rheology::format_short(lambda) + " 1/s";
  return "viscosity cap, eta_max = " + rheology::format_short(eta_max) + " Pa s";
}

GranularRheology::GranularRheology(const rheology::VibrationLaw& law, GrainMaterial material,
                                   Regularisation regularisation)
    : law_(law), material_(material), regularisation_(regularisation) {
  material_.validate();
}

Viscosity GranularRheology::viscosity(double gamma_dot, double p, double A, double f) const {
  const auto& m = material_;
  Viscosity v;
  const double g = std::abs(gamma_dot);
  const double pe = std::max(p, pressure_floor_);
  const bool floored = p < pressure_floor_;
  // The shear rate that enters I and the viscosity's denominator, and its derivative by |gamma_dot|.
  double g_reg = g, dg_reg = 1.0;
  if (regularisation_.kind == RegularisationKind::bercovier_engelman) {
    const double lam = regularisation_.lambda;
    g_reg = std::sqrt(g * g + lam * lam);
    dg_reg = g / g_reg;
  }
  // I = d g_reg sqrt(rho_s / p): dI/dg = d sqrt(rho_s / p) dg_reg/dg, dI/dp = -I / (2 p).
  const double I = rheology::inertial_number(g_reg, m.d, m.rho_s, pe);
  const double dI_dg = m.d * std::sqrt(m.rho_s / pe) * dg_reg;
  const double dI_dp = floored ? 0.0 : -0.5 * I / pe;
  double mu = 0.0, dmu_dI = 0.0, dmu_dp_direct = 0.0;
  if (A > 0.0 && f > 0.0) {
    rheology::VibrationState s;
    s.Gamma = rheology::Gamma(A, f, m.rho_s, m.d, pe);
    s.f_tilde = rheology::f_tilde(f, m.d, m.rho_s, m.E);
    s.A_tilde = rheology::A_tilde(A, m.d);
    s.p_tilde = rheology::p_tilde(pe, m.E);
    s.e_n = m.e_n;
    const auto value = law_.mu(I, s);
    mu = value.value;
    dmu_dI = value.d_I;
    // Gamma = A (2 pi f)^2 rho d / p and p_tilde = p / E both move with p.
    if (!floored) dmu_dp_direct = value.d_Gamma * (-s.Gamma / pe) + value.d_p_tilde / m.E;
    v.Gamma = s.Gamma;
    v.A_tilde = s.A_tilde;
    v.f_tilde = s.f_tilde;
    v.p_tilde = s.p_tilde;
    v.mu_s_ratio = law_.weakening(s).value;
  } else {
    const auto& rate = law_.rate_law();
    mu = rate.mu(I);
    dmu_dI = rate.dmu_dI(I);
    v.p_tilde = rheology::p_tilde(pe, m.E);
  }
  // At I = 0 exactly (a cap without flow) a power law's slope is infinite; it is not needed there.
  const double slope = std::isfinite(dmu_dI) ? dmu_dI : 0.0;
  v.I = I;
  v.mu = mu;
  v.d_mu_d_gamma_dot = slope * dI_dg;
  v.d_mu_d_p = slope * dI_dp + dmu_dp_direct;
  if (regularisation_.kind == RegularisationKind::bercovier_engelman) {
    // eta = mu p / g_reg.
    v.eta = mu * pe / g_reg;
    v.d_eta_d_gamma_dot = v.d_mu_d_gamma_dot * pe / g_reg - v.eta / g_reg * dg_reg;
    v.d_eta_d_p = (v.d_mu_d_p * pe + (floored ? 0.0 : mu)) / g_reg;
  } else {
    // eta = (mu p / g) eta_max / (mu p / g + eta_max) = q c / (q + c g) with q = mu p, c = eta_max: finite at
    // g = 0 (eta = c). g dmu/dg = I dmu/dI stays finite where dmu/dI does not.
    const double c = regularisation_.eta_max, q = mu * pe, s = q + c * g;
    v.eta = q * c / s;
    const double g_dmu_dg = std::isfinite(dmu_dI) ? I * dmu_dI : 0.0;
    v.d_eta_d_gamma_dot = c * c * pe * (g_dmu_dg - mu) / (s * s);
    v.d_eta_d_p = c * c * g * (v.d_mu_d_p * pe + (floored ? 0.0 : mu)) / (s * s);
  }
  v.tangent = v.eta + g * v.d_eta_d_gamma_dot;
  return v;
}

}  // namespace vibrheo::fem
