#pragma once
/// \file temperature_law.hpp
/// The temperature law: a local rheology in granular temperature with a heat equation across the layer
/// (docs/theory.md, "The temperature law"; after Irmer, Brodsky and Clark, PRL 134, 048202, 2025, whose exact
/// forms are not at hand here: every function below is fitted to the project's DEM profiles). Units d = rho = p = 1
/// as in the run records: Theta = rho T / p, T = <|v - <v>(z)|^2>/3, lengths in d.
///
/// Local friction (C^1 in I > 0 and Theta >= 0; no weakening as Theta -> 0):
///   mu(I, Theta, p_tilde) = mu_0(I, p_tilde) W,   W = 1 / (1 + X^n),   X = Theta / [K (I + I_c)]
///   mu_0(I, p_tilde) = mu_s0(p_tilde) + rate part (the unvibrated law),  mu_s0(p_tilde) = mu_s0 / [1 + (p_tilde/p_c)^m]
/// Theta relative to K (I + I_c): the shear makes its own fluctuations (Theta_s ~ c_s I), which do not weaken;
/// I_c keeps the weakening finite as I -> 0. mu increases with I at fixed Theta, so I(mu, Theta) is unique.
///
/// Heat equation across a layer (steady; z from the vibrated wall):
///   ell^2 Theta'' = Theta - Theta_b,   Theta_b = c_s I + Theta_v       (diffusion over ell, relaxation to the bulk)
///   Theta(0) = Theta_b + Theta_w,   Theta'(H) = 0 at an unvibrated wall
/// with the temperature the vibrated wall adds, a function of the paper's groups, V2 = Gamma A_tilde = rho (A omega)^2 / p:
///   Theta_w = c_w(e_n) V2^a_V (A_tilde^2/p_tilde)^a_A / [1 + (f_tilde/f_w)^q],   ln c_w = ln c_w0 + k_w e_n
/// and the bed shaken as a whole at low frequency (its coherent heave counts in T): a volume term
///   Theta_v = c_v V2 / [1 + (f_tilde/f_v)^2]
/// The heat equation's coefficients are the DEM's: they are not kinetic theory's (docs/theory.md says why).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::rheology {

/// Every parameter of the temperature law (the law file's form "temperature", docs/law-file.md).
struct TemperatureLawParameters {
  std::string label;
  std::string source;
  // Unvibrated friction mu_0(I, p_tilde).
  double mu_s0 = 0.12;           ///< static friction as p_tilde -> 0
  double mu_s0_p_tilde_c = 1.0;  ///< mu_s0(p_tilde) = mu_s0 / [1 + (p_tilde/p_c)^m]
  double mu_s0_exponent = 1.0;   ///< m
  RatePart rate;                 ///< the rate part (power: b I^a; jfp)
  // Weakening by temperature.
  double Theta_scale = 3.0;      ///< K
  double I_c = 3e-3;             ///< I_c
  double weakening_exponent = 1.0;  ///< n
  // Heat equation.
  double diffusion_length = 1.0; ///< ell [d]
  double shear_temperature = 0.1;   ///< c_s: Theta_s = c_s I
  // The vibrated wall and the bed shaken as a whole.
  double wall_c0 = 0.05;         ///< c_w0
  double wall_en_slope = 3.0;    ///< k_w: ln c_w = ln c_w0 + k_w e_n
  double wall_V2_exponent = 0.75;   ///< a_V
  double wall_A2p_exponent = 0.0;   ///< a_A
  double wall_f_tilde = 0.7;     ///< f_w
  double wall_f_exponent = 3.0;  ///< q
  double bulk_c = 0.2;           ///< c_v
  double bulk_f_tilde = 0.05;    ///< f_v
  ValidityEnvelope envelope;
  double weakened_below = 0.5;   ///< verdict: weakened when mu/mu_0 < this
  std::optional<CalibrationRecord> calibration;

  /// Throws InputError naming the law-file key of the first bad parameter.
  void validate() const;
};

/// A value with its partial derivatives in (I, Theta, p_tilde).
struct LocalFriction {
  double value = 0.0;
  double d_I = 0.0, d_Theta = 0.0, d_p_tilde = 0.0;
};

/// A value with its partial derivatives in the paper's groups.
struct WallValue {
  double value = 0.0;
  double d_Gamma = 0.0, d_f_tilde = 0.0, d_A_tilde = 0.0, d_p_tilde = 0.0, d_e_n = 0.0;
};

/// The temperature across a steady layer of height H between a vibrated wall (z = 0) and an unvibrated one.
struct TemperatureProfile {
  double H = 0.0, ell = 1.0;
  double Theta_b = 0.0;          ///< the bulk value c_s I + Theta_v
  double Theta_w = 0.0;          ///< what the vibrated wall adds at z = 0
  /// Theta(z) = Theta_b + Theta_w cosh((H - z)/ell) / cosh(H/ell).
  double at(double z) const;
  /// The mean of Theta over [z0, z1] (a profile bin), exact.
  double mean(double z0, double z1) const;
};

class TemperatureLaw {
public:
  /// Validates the parameters (InputError on failure).
  explicit TemperatureLaw(TemperatureLawParameters parameters);
  const TemperatureLawParameters& parameters() const { return parameters_; }

  /// mu_s0(p_tilde).
  double static_friction(double p_tilde) const;
  /// mu_0(I, p_tilde), the unvibrated friction.
  double unvibrated(double I, double p_tilde) const;
  /// mu(I, Theta, p_tilde) and its partial derivatives.
  LocalFriction mu(double I, double Theta, double p_tilde) const;
  /// The I >= 0 at which mu(I, Theta, p_tilde) = mu (0 at or below the yield mu(0, Theta, p_tilde); +infinity
  /// when the rate part cannot reach mu).
  double I_of_mu(double mu, double Theta, double p_tilde) const;

  /// Theta_s = c_s I, the shear's own temperature.
  double shear_temperature(double I) const { return parameters_.shear_temperature * I; }
  /// Theta_w(groups) with its derivatives (0 without vibration).
  WallValue wall_temperature(const VibrationState& s) const;
  /// Theta_v(groups) with its derivatives (0 without vibration).
  WallValue bulk_temperature(const VibrationState& s) const;
  /// The steady profile across a layer of height H sheared at mean inertial number I_mean.
  TemperatureProfile profile(const VibrationState& s, double I_mean, double H) const;

  /// The wall friction of a shear cell of height H whose walls move apart at v = I_mean H (units d = rho = p = 1),
  /// across which the stress is uniform: the mu at which the local rates, I(mu, Theta(z)), add up to v. Theta(z) is
  /// `profile`'s; `z` and `width` (the same length) give the points and the widths of the layer's pieces.
  double cell_friction(double I_mean, double H, double p_tilde, const std::vector<double>& z,
                       const std::vector<double>& width, const std::vector<double>& Theta) const;
  /// cell_friction on the law's own profile, on a grid of ~H/0.05 pieces.
  double cell_friction(const VibrationState& s, double I_mean, double H) const;

private:
  struct StaticPart {
    double mu_s = 0.0, d_p_tilde = 0.0;  // mu_s0(p_tilde) and its derivative
  };
  StaticPart static_part(double p_tilde) const;
  LocalFriction mu_with(double I, double Theta, const StaticPart& s) const;
  // I(mu) at one Theta, starting from `hint` (a previous rate; <= 0: none).
  double invert(double target, double Theta, const StaticPart& s, double hint) const;

  TemperatureLawParameters parameters_;
  std::unique_ptr<MuOfILaw> rate_law_;  // static friction 0: the rate part alone
  bool power_rate_ = true;
};

/// The law file's text for a temperature law (format "vibrheo-law", version 3, form "temperature").
std::string to_temperature_law_json(const TemperatureLawParameters& parameters);
/// Parses and validates a temperature law file's text; `origin` prefixes error messages.
TemperatureLawParameters parse_temperature_law_json(const std::string& text, const std::string& origin = "law file");
TemperatureLawParameters read_temperature_law_file(const std::string& path);
/// A temperature law as a scene names it: "" or "builtin:temperature" is the reference calibration built into the
/// library (data/reference-temperature-law.json), otherwise a file's path; InputError naming "law" for another
/// built-in name.
TemperatureLawParameters load_temperature_law(const std::string& spec);
/// Where load_temperature_law(spec) takes its law from, for reports.
std::string temperature_law_origin(const std::string& spec);
/// Written atomically.
void write_temperature_law_file(const std::string& path, const TemperatureLawParameters& parameters);
/// Sets or reads the parameter named by its law-file key ("mu_s0", "mu_s0_pressure.p_tilde_c", "rate.b",
/// "weakening.Theta_scale", "heat.diffusion_length", "wall.c0", "bulk.f_tilde", ...: docs/law-file.md); InputError
/// naming the key when there is none. Setting does not validate.
void set_temperature_law_parameter(TemperatureLawParameters& parameters, const std::string& key, double value);
double temperature_law_parameter(const TemperatureLawParameters& parameters, const std::string& key);
/// "temperature" or "gated": which kind of law a law file's text holds (its "form"); InputError for text that is
/// not a law file.
std::string law_file_kind(const std::string& text, const std::string& origin = "law file");

}  // namespace vibrheo::rheology
