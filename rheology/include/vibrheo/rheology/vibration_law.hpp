#pragma once
/// \file vibration_law.hpp
/// The vibration-weakening law: the static friction of a sheared, vibrated
/// granular layer as a function of the paper's groups, with analytic derivatives.
///
///   mu_s(Gamma, f_tilde, A_tilde, p_tilde, e_n) = mu_s0 * w,
///   w = 1 - G(Gamma) F(f_tilde) [1 - S(A_tilde, p_tilde, e_n)]
///
/// - G, the acceleration gate: 0 for Gamma <= Gamma_on (contacts are not broken:
///   no weakening), 1 for Gamma >= Gamma_full, a quintic smooth step in log10 Gamma
///   between (C^2, hence C^1 as the finite-element Newton solvers need).
/// - F, the frequency gate: 1 for f_tilde <= f_tilde_full, 0 for f_tilde >= f_tilde_off
///   (above the grains' elastic frequency vibration does not weaken), the same step in log10 f_tilde.
/// - S, the paper's amplitude sigmoid: S = (1 - tanh z)/2 with z = log10[A_tilde^2 / (A_tilde*)^2],
///   (A_tilde*)^2 = C(e_n) p_tilde^beta(e_n).  The law is parametrised by beta(e_n) and by
///   h(e_n) = A_tilde^2/p_tilde at the half point at the reference pressure p_tilde_ref,
///   so C = h p_ref^(1 - beta); log10 h and beta are monotone-cubic (C^1) interpolants of
///   the law file's per-e_n anchors, extended linearly outside them.
/// With Gamma >= Gamma_full and f_tilde <= f_tilde_full, mu_s reduces exactly to the paper's
///   mu_min = mu_s0/2 {1 - tanh[log10 (A_tilde/A_tilde*)^2]}.
///
/// The full law adds the rate part of an unvibrated mu(I) law (power or JFP) to the
/// weakened static part: mu(I, ...) = mu_s0 w + [mu_0(I) - mu_s0].
///
/// The inputs are treated as independent variables: the derivatives are partial
/// derivatives in (I, Gamma, f_tilde, A_tilde, p_tilde, e_n).  A caller whose state
/// moves along a physical path (e.g. pressure changing at fixed A and f changes Gamma
/// and p_tilde together) applies the chain rule.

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
  double beta = 1.0;             ///< exponent of (A_tilde*)^2 = C p_tilde^beta
  double A2_over_p_half = 1.0;   ///< A_tilde^2/p_tilde where mu_s = mu_s0/2, at p_tilde_ref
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
  double mu_s0 = 0.12;           ///< static friction without vibration
  double Gamma_on = 0.1;         ///< acceleration gate: no weakening at or below
  double Gamma_full = 10.0;      ///< acceleration gate: fully open at or above
  double f_tilde_full = 0.3;     ///< frequency gate: fully open at or below
  double f_tilde_off = 1.0;      ///< frequency gate: closed (no weakening) at or above
  double p_tilde_ref = 1e-3;     ///< reference pressure of the anchors' A2_over_p_half
  std::vector<RestitutionAnchor> anchors;  ///< strictly increasing in e_n
  RatePart rate;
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
  /// The full law mu(I, ...) = mu_s0 w + [mu_0(I) - mu_s0] and its derivatives.
  LawValue mu(double I, const VibrationState& s) const;
  /// The rate part mu_0(I) - mu_s0 of the full law.
  double rate_part(double I) const;

  /// The pieces, for reports and plots.
  double Gamma_gate(double Gamma) const;
  double f_tilde_gate(double f_tilde) const;
  double amplitude_sigmoid(double A_tilde, double p_tilde, double e_n) const;
  /// beta(e_n), interpolated.
  double beta(double e_n) const;
  /// (A_tilde*)^2 = C(e_n) p_tilde^beta(e_n).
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

/// Builds the rate part's mu(I) law with static friction mu_s0.
std::unique_ptr<MuOfILaw> make_rate_law(const RatePart& rate, double mu_s0);

}  // namespace vibrheo::rheology
