#include "vibrheo/rheology/dimensionless_groups.hpp"

#include <cmath>
#include <numbers>

#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::rheology {

namespace {
constexpr double two_pi = 2.0 * std::numbers::pi;
}

double inertial_number(double gamma_dot, double d, double rho, double p) {
  return gamma_dot * d * std::sqrt(rho / p);
}

double shear_rate_from_inertial_number(double I, double d, double rho, double p) {
  return I / (d * std::sqrt(rho / p));
}

double p_tilde(double p, double E) { return p / E; }

double A_tilde(double A, double d) { return A / d; }

double Gamma(double A, double f, double rho, double d, double p) {
  const double omega = two_pi * f;
  return A * omega * omega * rho * d / p;
}

double frequency_from_Gamma(double Gamma, double A, double rho, double d, double p) {
  return std::sqrt(Gamma * p / (A * rho * d)) / two_pi;
}

double f_tilde(double f, double d, double rho, double E) { return two_pi * f * d * std::sqrt(rho / E); }

double f_tilde_from_groups(double Gamma, double A_tilde, double p_tilde) {
  return std::sqrt(Gamma * p_tilde / A_tilde);
}

double Gamma_from_groups(double f_tilde, double A_tilde, double p_tilde) {
  return f_tilde * f_tilde * A_tilde / p_tilde;
}

double A2_over_p(double A_tilde, double p_tilde) { return A_tilde * A_tilde / p_tilde; }

double A_tilde_from_A2_over_p(double A2_over_p, double p_tilde) { return std::sqrt(A2_over_p * p_tilde); }

double melosh_ratio(double A_tilde, double Gamma, double p_tilde) {
  return std::sqrt(A_tilde * Gamma / p_tilde);
}

void PhysicalInputs::validate() const {
  require_non_negative("A", A, "m");
  require_non_negative("f", f, "Hz");
  require_positive("d", d, "m");
  require_positive("rho", rho, "kg/m^3");
  require_positive("E", E, "Pa");
  require_positive("p", p, "Pa");
  require_restitution("en", e_n);
  if (gamma_dot && I)
    throw InputError("gamma-dot", "given with I; allowed: a shear rate (gamma-dot) or an inertial number (I), not both");
  if (gamma_dot) require_non_negative("gamma-dot", *gamma_dot, "1/s");
  if (I) require_non_negative("I", *I);
}

DimensionlessGroups DimensionlessGroups::from(const PhysicalInputs& in) {
  in.validate();
  DimensionlessGroups g;
  if (in.gamma_dot) g.I = inertial_number(*in.gamma_dot, in.d, in.rho, in.p);
  if (in.I) g.I = *in.I;
  g.p_tilde = rheology::p_tilde(in.p, in.E);
  g.A_tilde = rheology::A_tilde(in.A, in.d);
  g.Gamma = rheology::Gamma(in.A, in.f, in.rho, in.d, in.p);
  g.f_tilde = rheology::f_tilde(in.f, in.d, in.rho, in.E);
  g.e_n = in.e_n;
  g.A2_over_p = rheology::A2_over_p(g.A_tilde, g.p_tilde);
  g.melosh_ratio = rheology::melosh_ratio(g.A_tilde, g.Gamma, g.p_tilde);
  return g;
}

}  // namespace vibrheo::rheology
