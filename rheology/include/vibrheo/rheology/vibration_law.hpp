#pragma once
/// \file vibration_law.hpp
/// The vibration-weakening law: the static friction of a sheared, vibrated
/// granular layer as a function of the paper's groups, with analytic derivatives.
/// docs/theory.md ("Law forms") derives each form; the form is one of the law file's keys.
///
///   mu_s(Gamma, f_tilde, A_tilde, p_tilde, e_n) = mu_s0(p_tilde) * w
///
/// The amplitude sigmoid, common to every form: S(z) = (1 - tanh z)/2, z = log10[A_tilde^2 / (A_tilde*)^2],
///   log10 (A_tilde*)^2 = log10 h(e_n) + x_ref + beta(e_n) (x - x_ref) + c(e_n) Q(x),   x = log10 p_tilde,
/// h = A_tilde^2/p_tilde at the half point at p_tilde_ref (x_ref = log10 p_tilde_ref). With the "constant" beta form
/// c = 0 and (A_tilde*)^2 = C p_tilde^beta, the paper's power law; with "log-linear" the local exponent
/// d log10 (A*)^2 / dx = beta + c (x - x_ref) varies linearly in log10 p_tilde inside beta_p_tilde_range and is
/// held at its end values outside (Q is the integral of that clamped line). log10 h, beta and c are monotone-cubic
/// (C^1) interpolants of the per-e_n anchors (log10 h extended linearly beyond them, beta and c held).
///
/// The gates (no weakening where the onset gate is closed, none for f_tilde >= f_tilde_off at e_n), the onset gate
/// in x = Gamma or V2 (below):
/// - "multiply" (the paper's, separable): w = 1 - G(x) F(f_tilde) [1 - S(z)], G and 1 - F quintic smooth
///   steps in log10 x (Gamma_on -> Gamma_full, or V2_on -> V2_full) and log10 f_tilde (f_tilde_full -> f_tilde_off).
/// - "shift": the gates move the sigmoid's centre instead, w = S(z - s_G(x) - s_f(f_tilde)), with
///   s(u) = 2 D u^2 / (1 - u) decades (D the shift at the gate's middle, u its position, 0 at the open end and 1
///   at the closed end, s infinite beyond): a stronger shaking (larger A_tilde^2) reaches closer to the closed end.
///
/// The onset gate's variable: "Gamma" (the paper's acceleration gate, Gamma_on -> Gamma_full), or "V2": the wall's
/// peak velocity squared over the pressure, V2 = rho (2 pi f A)^2 / p = Gamma A_tilde (V2_on -> V2_full). At one
/// Gamma a larger amplitude shakes harder; in the DEM the onsets of the three gate scans lie at V2 0.003 - 0.03
/// and the small-amplitude scans at Gamma 30 - 300 (V2 0.1 - 3) are still on the gate's way up.
///
/// The frequency gate's place: "fixed" (f_tilde_full, f_tilde_off for every e_n), or "by-e_n": both move by
/// k (e_n - 0.5) decades, F(f_tilde, e_n) = F0(f_tilde 10^(-k (e_n - 0.5))) (the DEM's cut-off lies higher for more
/// elastic grains: weakening survives to f_tilde ~ 1 - 2 at e_n 0.8 and fades from f_tilde ~ 0.2 on at e_n 0.2).
///
/// mu_s0(p_tilde): "constant", or "pressure": mu_s0 / [1 + (p_tilde/p_tilde_c)^m] (softer contacts at large
/// p_tilde, lower static friction).
///
/// The full law adds the rate part of an unvibrated mu(I) law (power or JFP):
///   mu(I, ...) = mu_s0(p_tilde) [1 - (1 - w) R(I)] + [mu_0(I) - mu_s0],
/// R = 1 ("independent": the rate part does not feel the vibration) or R = 1/[1 + (I/I_fade)^n] ("fade": the
/// weakening fades as I rises, the paper's Fig. 1(c)).
///
/// Every form is C^1 in every input, monotone (non-increasing) in A_tilde, and gives w = 1 as Gamma -> 0 and for
/// f_tilde >= f_tilde_off. The inputs are treated as independent variables: the derivatives are partial
/// derivatives in (I, Gamma, f_tilde, A_tilde, p_tilde, e_n).  A caller whose state moves along a physical path
/// (e.g. pressure changing at fixed A and f changes Gamma and p_tilde together) applies the chain rule.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/mu_of_i.hpp"

namespace vibrheo::rheology {

/// The law's values at one restitution coefficient.
struct RestitutionAnchor {
  double e_n = 0.0;              ///< restitution coefficient of this anchor, in (0, 1]
  double beta = 1.0;             ///< exponent of (A_tilde*)^2 = C p_tilde^beta (at p_tilde_ref)
  double A2_over_p_half = 1.0;   ///< A_tilde^2/p_tilde where mu_s = mu_s0/2, at p_tilde_ref
  double beta_slope = 0.0;       ///< d beta / d log10 p_tilde (the "log-linear" beta form; 0 otherwise)
};

/// The law's form: six independent choices (the file header above). Its name, e.g.
/// "gates=shift,beta=log-linear,mu_s0=pressure,rate=fade,f_gate=by-e_n,onset=V2", is how the law file and `vibrheo fit --form` give it.
struct LawForm {
  enum class Gates { multiply, shift };
  enum class Beta { constant, log_linear };
  enum class StaticFriction { constant, pressure };
  enum class RateCoupling { independent, fade };
  enum class FrequencyGate { fixed, by_e_n };
  enum class Onset { Gamma, V2 };
  Gates gates = Gates::multiply;
  Beta beta = Beta::constant;
  StaticFriction mu_s0 = StaticFriction::constant;
  RateCoupling rate = RateCoupling::independent;
  FrequencyGate f_gate = FrequencyGate::fixed;
  Onset onset = Onset::Gamma;

  /// The paper's form (every choice its first): the law file version 1's only form.
  static LawForm paper() { return {}; }
  /// "gates=...,beta=...,mu_s0=...,rate=...,f_gate=...,onset=..." (every key, in this order).
  std::string name() const;
  /// Reads a name: comma-separated key=value pairs (keys left out keep the paper's choice), or a shorthand:
  /// "paper", "shifted" (gates=shift), "shifted-curved" (and beta=log-linear), "full" (every second choice).
  /// Throws InputError naming `field` and the allowed values.
  static LawForm parse(const std::string& text, const std::string& field = "form");
  bool operator==(const LawForm&) const = default;
};

/// A closed interval of a group over which the law has data behind it.
struct Range {
  double lo = 0.0;
  double hi = 0.0;
  bool contains(double x) const { return x >= lo && x <= hi; }
};

/// The ranges of the groups that the law's parameters were drawn from.
struct ValidityEnvelope {
  Range Gamma, f_tilde, A_tilde, p_tilde, e_n, A2_over_p, I;
  /// Throws InputError naming "envelope.NAME[0]" or "[1]" unless every range is 0 <= low <= high.
  void validate() const;
};

/// The rate part: the unvibrated mu(I) law whose static value is mu_s0.
struct RatePart {
  std::string form = "power";  ///< "power" (mu_s0 + b I^a) or "jfp"
  double b = 0.0, a = 1.0;     ///< power law
  double mu_2 = 0.0, I_0 = 1.0;  ///< JFP law
};

/// One calibrated parameter's uncertainty (the law file's "calibration.parameters").  A parameter the
/// data could not determine has identifiable = false and no value or interval.
struct ParameterUncertainty {
  std::string name;              ///< the law-file key, e.g. "amplitude.by_en[0].beta"
  std::optional<double> value;   ///< the fitted value (absent when not identifiable)
  std::optional<Range> ci95;     ///< linearised 95 % interval (absent when not available)
  std::optional<Range> bootstrap95;  ///< bootstrap percentile interval, when one was made
  bool identifiable = true;
  bool at_bound = false;         ///< the fit ended on a bound of the parameter
};

/// Where a calibrated law comes from (the law file's optional "calibration" object).
/// The law's out-of-sample error (calibration/cross_validation.hpp): |mu/mu_s0 predicted - measured| of runs
/// left out of the fit, RMS and max, overall and per group ("e_n 0.2", "p_tilde 0.0001").
struct CrossValidationRecord {
  struct Group {
    std::string group;
    long long n = 0;
    double rms = 0.0, max = 0.0;
  };
  std::string method;            ///< how the folds were made
  long long folds = 0, folds_failed = 0;
  Group all;
  std::vector<Group> by_group;
};

struct CalibrationRecord {
  std::string dataset;           ///< the dataset file's name
  std::string dataset_hash;      ///< e.g. "rows-fnv1a64:0123456789abcdef"
  long long n_runs = 0;          ///< rows of the dataset used
  std::string method;            ///< how the values were fitted
  std::vector<ParameterUncertainty> parameters;
  std::vector<std::string> notes;
  std::optional<CrossValidationRecord> cross_validation;  ///< when the fit was cross-validated
};

/// Every parameter of the law, in one place: read from and written to the law file.
struct VibrationLawParameters {
  std::string label;             ///< e.g. "paper figures"
  std::string source;            ///< where the values come from
  LawForm form;                  ///< which form the parameters below belong to
  double mu_s0 = 0.12;           ///< static friction without vibration (its p_tilde -> 0 value with mu_s0=pressure)
  double mu_s0_p_tilde_c = 1.0;  ///< mu_s0=pressure: mu_s0 / [1 + (p_tilde/p_tilde_c)^m]
  double mu_s0_exponent = 1.0;   ///< mu_s0=pressure: m
  double Gamma_on = 0.1;         ///< acceleration gate (onset=Gamma): no weakening at or below
  double Gamma_full = 10.0;      ///< acceleration gate (onset=Gamma): fully open at or above
  double V2_on = 0.003;          ///< onset=V2: no weakening at or below V2 = Gamma A_tilde
  double V2_full = 1.0;          ///< onset=V2: the gate fully open at or above
  double f_tilde_full = 0.3;     ///< frequency gate: fully open at or below
  double f_tilde_off = 1.0;      ///< frequency gate: closed (no weakening) at or above
  double Gamma_shift = 1.0;      ///< gates=shift: decades the centre moves at the acceleration gate's middle
  double f_tilde_shift = 1.0;    ///< gates=shift: the same for the frequency gate
  double f_tilde_e_n_slope = 0.0;  ///< f_gate=by-e_n: k, the frequency gate moves by k (e_n - 0.5) decades
  double p_tilde_ref = 1e-3;     ///< reference pressure of the anchors' A2_over_p_half
  Range beta_p_tilde_range{1e-5, 1e-2};  ///< beta=log-linear: beta varies inside, is held outside
  std::vector<RestitutionAnchor> anchors;  ///< strictly increasing in e_n
  RatePart rate;
  double I_fade = 1.0;           ///< rate=fade: R(I) = 1/[1 + (I/I_fade)^n]
  double fade_exponent = 2.0;    ///< rate=fade: n (>= 1: C^1 at I = 0)
  ValidityEnvelope envelope;
  double weakened_below = 0.5;   ///< verdict: weakened when mu_s/mu_s0 < this
  std::optional<CalibrationRecord> calibration;  ///< present in calibrated law files

  /// The paper's values, labelled "paper figures" (docs/theory.md says where each number is read): the law
  /// before the project calibrated its own (law_file.hpp's default_law()), kept for comparison and as the
  /// starting point of a fit's gates.
  static VibrationLawParameters paper_figures();
  /// Throws InputError naming the law-file key of the first bad parameter.
  void validate() const;
};

/// The law's inputs, the paper's groups.
struct VibrationState {
  double Gamma = 0.0;
  double f_tilde = 0.0;
  double A_tilde = 0.0;
  double p_tilde = 0.0;
  double e_n = 0.0;
  static VibrationState from(const DimensionlessGroups& g);
};

/// A value with its partial derivatives with respect to every input.
struct LawValue {
  double value = 0.0;
  double d_I = 0.0, d_Gamma = 0.0, d_f_tilde = 0.0, d_A_tilde = 0.0, d_p_tilde = 0.0, d_e_n = 0.0;
};

class VibrationLaw {
public:
  /// Validates the parameters (InputError on failure).
  explicit VibrationLaw(VibrationLawParameters parameters);
  VibrationLaw(const VibrationLaw&);
  VibrationLaw& operator=(const VibrationLaw&);
  VibrationLaw(VibrationLaw&&) noexcept;
  VibrationLaw& operator=(VibrationLaw&&) noexcept;
  ~VibrationLaw();

  const VibrationLawParameters& parameters() const { return parameters_; }

  /// w = mu_s/mu_s0 and its partial derivatives (d_I = 0).
  LawValue weakening(const VibrationState& s) const;
  /// mu_s = mu_s0 w and its derivatives.
  LawValue mu_s(const VibrationState& s) const;
  /// The full law mu(I, ...) = mu_s0(p_tilde) [1 - (1 - w) R(I)] + [mu_0(I) - mu_s0] and its derivatives.
  LawValue mu(double I, const VibrationState& s) const;
  /// mu_s0(p_tilde), the unvibrated static friction (mu_s0 itself with mu_s0=constant).
  double static_friction(double p_tilde) const;
  /// R(I): the share of the weakening that survives at inertial number I (1 with rate=independent).
  double weakening_survival(double I) const;
  /// The rate part mu_0(I) - mu_s0 of the full law.
  double rate_part(double I) const;

  /// The pieces, for reports and plots.
  /// The onset gate G: of Gamma (onset=Gamma) or of V2 = Gamma A_tilde (onset=V2).
  double onset_gate(double Gamma, double A_tilde) const;
  /// G F: the two gates' product at a state (what multiplies 1 - S with gates=multiply).
  double gates_open(const VibrationState& s) const;
  /// The onset gate's closed end: Gamma_on (onset=Gamma) or V2_on (onset=V2).
  double onset_closed_at() const;
  /// The frequency gate F at e_n (f_gate=fixed: the same for every e_n).
  double f_tilde_gate(double f_tilde, double e_n) const;
  /// The frequency at and above which the frequency gate is closed at e_n (f_tilde_off with f_gate=fixed).
  double f_tilde_off_at(double e_n) const;
  double amplitude_sigmoid(double A_tilde, double p_tilde, double e_n) const;
  /// beta(e_n) at p_tilde_ref, interpolated.
  double beta(double e_n) const;
  /// The local exponent d log10 (A_tilde*)^2 / d log10 p_tilde at (p_tilde, e_n).
  double local_beta(double p_tilde, double e_n) const;
  /// (A_tilde*)^2 at (p_tilde, e_n): C(e_n) p_tilde^beta(e_n) with the constant beta form.
  double A_tilde_star_squared(double p_tilde, double e_n) const;
  /// A_tilde^2/p_tilde at the sigmoid's half point, (A_tilde*)^2 / p_tilde.
  double A2_over_p_half(double p_tilde, double e_n) const;
  /// The unvibrated mu(I) law (static value mu_s0).
  const MuOfILaw& rate_law() const { return *rate_law_; }

  /// True when mu_s/mu_s0 is below the law's verdict threshold.
  bool weakens(const VibrationState& s) const;
  /// The same verdict for an already evaluated mu_s/mu_s0.
  bool is_weakened(double mu_s_ratio) const { return mu_s_ratio < parameters_.weakened_below; }
  /// Human-readable notes, one per group outside the validity envelope.
  std::vector<std::string> outside_envelope(const VibrationState& s,
                                            std::optional<double> I = std::nullopt) const;

private:
  struct Interpolants;
  VibrationLawParameters parameters_;
  std::unique_ptr<MuOfILaw> rate_law_;
  std::unique_ptr<Interpolants> interpolants_;
};

/// The restitution coefficient at which the f_gate=by-e_n frequency gate sits at f_tilde_full, f_tilde_off.
inline constexpr double f_gate_e_n_ref = 0.5;

/// Builds the rate part's mu(I) law with static friction mu_s0.
std::unique_ptr<MuOfILaw> make_rate_law(const RatePart& rate, double mu_s0);

}  // namespace vibrheo::rheology
