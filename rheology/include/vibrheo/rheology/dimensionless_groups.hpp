#pragma once
/// \file dimensionless_groups.hpp
/// The dimensionless groups of Clark et al., "Frictional weakening of vibrated
/// granular flows", each computed by one function that every module calls.
///
/// Inputs are SI: amplitude A [m], frequency f [Hz], grain diameter d [m],
/// grain density rho [kg/m^3], grain modulus E [Pa], confining pressure p [Pa],
/// shear rate gamma_dot [1/s].  docs/theory.md states each formula with its
/// source and the identity f_tilde^2 = Gamma p_tilde / A_tilde that ties them.

#include <optional>

namespace vibrheo::rheology {

/// Inertial number I = gamma_dot d sqrt(rho / p).
double inertial_number(double gamma_dot, double d, double rho, double p);
/// Shear rate for a given inertial number: gamma_dot = I / (d sqrt(rho / p)).
double shear_rate_from_inertial_number(double I, double d, double rho, double p);
/// Dimensionless pressure p_tilde = p / E.
double p_tilde(double p, double E);
/// Dimensionless amplitude A_tilde = A / d.
double A_tilde(double A, double d);
/// Peak vibration acceleration over the pressure acceleration p/(rho d):
/// Gamma = A (2 pi f)^2 rho d / p.
double Gamma(double A, double f, double rho, double d, double p);
/// Frequency that gives a target Gamma at amplitude A (inverse of Gamma()).
double frequency_from_Gamma(double Gamma, double A, double rho, double d, double p);
/// Vibration frequency over the grains' elastic frequency: f_tilde = 2 pi f d sqrt(rho / E).
double f_tilde(double f, double d, double rho, double E);
/// The same f_tilde from the other groups: f_tilde = sqrt(Gamma p_tilde / A_tilde)
/// (derived from the definitions; the paper prints sqrt(Gamma / (A_tilde p_tilde)),
/// which does not follow from them).  Requires A_tilde > 0.
double f_tilde_from_groups(double Gamma, double A_tilde, double p_tilde);
/// The inverse of f_tilde_from_groups: Gamma = f_tilde^2 A_tilde / p_tilde (the Gamma at which a
/// vibration of amplitude A_tilde has frequency ratio f_tilde).
double Gamma_from_groups(double f_tilde, double A_tilde, double p_tilde);
/// The amplitude criterion's control parameter A_tilde^2 / p_tilde.
double A2_over_p(double A_tilde, double p_tilde);
/// The inverse of A2_over_p: A_tilde = (A2_over_p p_tilde)^(1/2).
double A_tilde_from_A2_over_p(double A2_over_p, double p_tilde);
/// Melosh's acoustic-fluidisation ratio s/p = (A_tilde Gamma / p_tilde)^(1/2).
double melosh_ratio(double A_tilde, double Gamma, double p_tilde);

/// SI description of one vibrated granular state.
struct PhysicalInputs {
  double A = 0.0;        ///< vibration displacement amplitude [m], >= 0
  double f = 0.0;        ///< vibration frequency [Hz], >= 0
  double d = 0.0;        ///< mean grain diameter [m], > 0
  double rho = 0.0;      ///< grain material density [kg/m^3], > 0
  double E = 0.0;        ///< grain elastic modulus [Pa], > 0
  double p = 0.0;        ///< confining pressure [Pa], > 0
  double e_n = 0.0;      ///< normal restitution coefficient, in (0, 1]
  std::optional<double> gamma_dot;  ///< shear rate [1/s], >= 0 (or give I)
  std::optional<double> I;          ///< inertial number, >= 0 (or give gamma_dot)

  /// Throws InputError naming the first field outside its range
  /// (field names are those of the command line: A, f, d, rho, E, p, en, gamma-dot, I).
  void validate() const;
};

/// Every group of the paper for one state.
struct DimensionlessGroups {
  std::optional<double> I;  ///< inertial number, when a shear rate or I was given
  double p_tilde = 0.0;
  double A_tilde = 0.0;
  double Gamma = 0.0;
  double f_tilde = 0.0;
  double e_n = 0.0;
  double A2_over_p = 0.0;
  double melosh_ratio = 0.0;

  /// Validates `in`, then computes every group with the functions above.
  static DimensionlessGroups from(const PhysicalInputs& in);
};

}  // namespace vibrheo::rheology
