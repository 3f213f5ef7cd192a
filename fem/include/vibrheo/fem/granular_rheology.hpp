#pragma once
/// \file granular_rheology.hpp
/// The continuum law at a point of a finite-element flow: the vibration-weakened mu(I) of the rheology
/// library turned into an effective viscosity eta(|gamma_dot|, p) with its derivatives, for the Newton
/// Jacobians of the solvers.
///
///   tau = eta D-part,   eta = mu(I, Gamma, f_tilde, A_tilde, p_tilde, e_n) p / |gamma_dot|,
///   I = d |gamma_dot| / sqrt(p / rho_s),  Gamma = A (2 pi f)^2 rho_s d / p,  p_tilde = p / E,  A_tilde = A / d.
///
/// The local pressure enters I, Gamma and p_tilde, so d eta/d p carries all three (chain rule). The yield
/// singularity (eta -> infinity as gamma_dot -> 0) is regularised by one of:
///  - Bercovier-Engelman: |gamma_dot| -> sqrt(gamma_dot^2 + lambda^2) in eta and in I (smooth, and a creep
///    rate of order lambda below yield);
///  - a viscosity cap: eta -> eta eta_max / (eta + eta_max) (a smooth harmonic cap at eta_max);
///  - Barker-Gray (2017) partial regularisation: below the lower root I_1N of the well-posedness indicator
///    (rheology/well_posedness.hpp) mu(I) becomes sqrt(alpha / ln(A_minus / I)), which is well posed and
///    creeps instead of yielding; the Bercovier-Engelman lambda is applied on top (mu/|gamma_dot| still
///    diverges as |gamma_dot| -> 0, only more slowly). With shaking the branch follows the local weakened
///    mu_s, and d eta/d p carries its dependence on mu_s.
/// Where the scene has no shaking (A = 0 or f = 0, or outside the shaking window), the vibration terms are
/// not evaluated at all: mu = mu_0(I), the unvibrated rate law.
///
/// With the temperature law (rheology/temperature_law.hpp) mu = mu(I, Theta, p_tilde) takes the local granular
/// temperature Theta = rho_s T / p, a second field of the solver, and the class also gives that field's heat
/// equation its coefficients in SI: the diffusion length ell d, the bulk value Theta_b = c_s I + Theta_v (the shear's
/// own temperature and that of a bed shaken as a whole) and the value the vibrated boundary adds, Theta_w. The
/// Barker-Gray branch is the gated law's (its indicator is for a curve mu(I) without a temperature) and is refused.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "vibrheo/rheology/temperature_law.hpp"
#include "vibrheo/rheology/vibration_law.hpp"
#include "vibrheo/rheology/well_posedness.hpp"

namespace vibrheo::fem {

/// The grains and their packing, SI.
struct GrainMaterial {
  double d = 1e-3;        ///< grain diameter [m]
  double rho_s = 2500.0;  ///< grain density [kg/m^3]
  double phi = 0.6;       ///< solid fraction
  double E = 1e9;         ///< grain modulus [Pa] (enters p_tilde and f_tilde)
  double e_n = 0.5;       ///< restitution coefficient
  /// Throws rheology::InputError naming the key (prefix + "d", ...).
  void validate(const std::string& prefix = "material.") const;
};

/// Ground motion at the scene's source boundary, attenuated as exp(-distance / attenuation_length) (0: no
/// attenuation): either a sinusoid of amplitude A and frequency f, on between t_start and t_end, or a record
/// of the amplitude and dominant frequency over time (piecewise linear between its rows, no shaking outside
/// them; `shaking.file`, a CSV t_s,A_m,f_Hz).
struct GroundMotion {
  double A = 0.0;   ///< displacement amplitude [m]
  double f = 0.0;   ///< frequency [Hz]
  double t_start = 0.0;
  double t_end = std::numeric_limits<double>::infinity();
  double attenuation_length = 0.0;  ///< [m], 0 = none
  std::vector<double> record_t, record_A, record_f;  ///< the record (empty: the sinusoid)
  bool has_record() const { return !record_t.empty(); }
  bool present() const;
  /// Shaking at time t (a record: its amplitude and frequency there are both > 0).
  bool active(double t) const;
  /// Local amplitude at `distance` from the source, at time t (0 where the shaking is off).
  double amplitude_at(double t, double distance) const;
  /// Frequency at time t.
  double frequency_at(double t) const;
  /// The first and last times with shaking (the record's, or [t_start, t_end]).
  double first_on() const;
  double last_on() const;
  /// The times where the shaking switches on or off (t_start and t_end of the sinusoid, the record's first and
  /// last times with shaking), where the flow's equations jump in time: a time integrator restarts there.
  std::vector<double> switches() const;
  void validate(const std::string& prefix = "shaking.") const;
};

/// Reads a ground-motion record (CSV with the header t_s,A_m,f_Hz; t strictly increasing, A and f finite and
/// >= 0) into `motion`; throws InputError naming `key`, the file and the line of the first bad row.
void read_ground_motion_record(const std::string& path, const std::string& key, GroundMotion& motion);

enum class RegularisationKind { bercovier_engelman, viscosity_cap, barker_gray };

struct Regularisation {
  RegularisationKind kind = RegularisationKind::bercovier_engelman;
  double lambda = 1e-6;    ///< Bercovier-Engelman shear-rate scale [1/s]
  double eta_max = 1e9;    ///< viscosity cap [Pa s]
  double alpha = 1.9;      ///< Barker-Gray branch constant, in (0, 2)
  /// "bercovier_engelman", "viscosity_cap" or "barker_gray"; InputError otherwise.
  static RegularisationKind kind_from_name(const std::string& name, const std::string& key);
  std::string describe() const;
  /// Throws InputError naming prefix + "lambda" / "eta_max" / "alpha" for a value out of range.
  void validate(const std::string& prefix = "numerics.") const;
  /// The continuation of a steady solve toward this regularisation: lambda from `start_rate` (if larger)
  /// down tenfold per stage to its own value (the unregularised yield problem has no good start of its
  /// own); a viscosity cap is one stage.
  std::vector<Regularisation> continuation(double start_rate) const;
};

/// The shear rate a steady solve's continuation starts from: 1e-2 sqrt(p / rho_s) / d at pressure p.
double continuation_start_rate(const GrainMaterial& material, double pressure);

/// eta and its derivatives at one point, with what went into it.
struct Viscosity {
  double eta = 0.0;
  double d_eta_d_gamma_dot = 0.0;  ///< with respect to |gamma_dot|
  double d_eta_d_p = 0.0;
  double mu = 0.0, d_mu_d_gamma_dot = 0.0, d_mu_d_p = 0.0;
  double d_mu_d_Theta = 0.0, d_eta_d_Theta = 0.0;  ///< the temperature law's (0 for the gated law)
  double I = 0.0;
  double Gamma = 0.0, A_tilde = 0.0, f_tilde = 0.0, p_tilde = 0.0;
  double mu_s_ratio = 1.0;  ///< mu_s / mu_s0 (1 where no shaking); the temperature law: mu / mu_0(I, p_tilde)
  /// Barker et al.'s indicator C(I) of the local curve mu_s + r(I) at this I: ill posed where >= 0.
  double well_posedness = 0.0;
  bool regularised_branch = false;  ///< mu came from the Barker-Gray branch
  /// d tau / d gamma_dot for simple shear tau = eta gamma_dot: eta + |gamma_dot| d eta / d|gamma_dot|.
  double tangent = 0.0;
};

/// A coefficient of the temperature field's equation with its derivatives by |gamma_dot| and p.
struct TemperatureCoefficient {
  double value = 0.0, d_gamma_dot = 0.0, d_p = 0.0;
};

class GranularRheology {
public:
  GranularRheology(const rheology::VibrationLaw& law, GrainMaterial material, Regularisation regularisation);
  /// The temperature law (InputError naming numerics.regularisation for barker_gray).
  GranularRheology(const rheology::TemperatureLaw& law, GrainMaterial material, Regularisation regularisation);

  /// eta at shear rate |gamma_dot| and pressure p (floored at pressure_floor()), shaken with local
  /// amplitude A and frequency f (A = 0: no shaking terms), at granular temperature Theta (the temperature
  /// law's; the gated law ignores it).
  Viscosity viscosity(double gamma_dot, double p, double A, double f, double Theta = 0.0) const;

  /// Whether the law is the temperature law (the solver then carries Theta as a field).
  bool has_temperature() const { return temperature_law_ != nullptr; }
  /// The temperature law's bulk value Theta_b = c_s I + s_v Theta_v at |gamma_dot|, p, A, f, with the shaking of the
  /// bed as a whole counted with the share s_v = `bulk_share` (1 in the law's own shear cell).
  TemperatureCoefficient bulk_temperature(double gamma_dot, double p, double A, double f, double bulk_share = 1.0) const;
  /// Its vibration part alone, Theta_v (0 without shaking).
  TemperatureCoefficient vibration_temperature(double p, double A, double f) const;
  /// What a vibrated boundary at pressure p shaken with A, f adds to Theta there: Theta_w (0 without shaking).
  TemperatureCoefficient wall_temperature(double p, double A, double f) const;
  /// The heat equation's diffusion length ell d [m].
  double diffusion_length() const;
  /// Pressures below this are taken as this (a free surface has p = 0 exactly, where I and Gamma diverge).
  double pressure_floor() const { return pressure_floor_; }
  void set_pressure_floor(double p) { pressure_floor_ = p; }

  const GrainMaterial& material() const { return material_; }
  const Regularisation& regularisation() const { return regularisation_; }
  void set_regularisation(const Regularisation& r);
  /// The gated law (std::logic_error for a temperature law) or the temperature law (for a gated one).
  const rheology::VibrationLaw& law() const;
  const rheology::TemperatureLaw& temperature_law() const;

private:
  const rheology::VibrationLaw* law_ = nullptr;
  const rheology::TemperatureLaw* temperature_law_ = nullptr;
  GrainMaterial material_;
  Regularisation regularisation_;
  std::optional<rheology::BarkerGrayBranch> unshaken_branch_;  ///< the branch at mu_s0 (Barker-Gray only)
  /// ln I_1N on a uniform grid of mu_s in [0, mu_s0] (NaN where the curve needs no branch): a weakened
  /// point's branch interpolates it instead of root-finding at every quadrature point.
  std::vector<double> branch_log_I1_;
  std::optional<rheology::BarkerGrayBranch> branch_for(double mu_s, bool shaken) const;
  /// The shear rate that enters I and the viscosity, and I with its derivatives.
  struct Rate {
    double g = 0.0, g_reg = 0.0, dg_reg = 1.0, pe = 0.0, I = 0.0, dI_dg = 0.0, dI_dp = 0.0;
    bool floored = false, be_rate = true;
  };
  Rate rate(double gamma_dot, double p) const;
  /// The paper's groups at pressure pe shaken with A, f.
  rheology::VibrationState groups(double pe, double A, double f) const;
  /// eta from mu and its derivatives (the regularisation's formula), into v.
  void eta_from_mu(const Rate& r, double mu, double dmu_dI, double dmu_dp_direct, double dmu_dTheta, Viscosity& v) const;
  double pressure_floor_ = 1e-9;
};

}  // namespace vibrheo::fem
