#include "vibrheo/rheology/vibration_law.hpp"

#include <cmath>
#include <initializer_list>
#include <limits>

#include "smooth_functions.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::rheology {

namespace {
const double ln10 = std::log(10.0);
constexpr double infinity = std::numeric_limits<double>::infinity();
}  // namespace

// ------------------------------------------------------------ parameters
VibrationLawParameters VibrationLawParameters::paper_figures() {
  VibrationLawParameters p;
  p.label = "paper figures";
  p.source =
      "Clark, Brodsky, Nasrin, Taylor, 'Frictional weakening of vibrated granular flows': mu_s0 = 0.12 "
      "(frictionless spheres); no weakening for Gamma < 0.1 and for f_tilde > 1; beta = 0.76, 0.92, 0.90 "
      "for e_n = 0.2, 0.5, 0.8; collapse at A_tilde^2/p_tilde ~ 1e2, 1e1, 1e0. Rate part and gate widths "
      "are not given by the paper (see docs/theory.md).";
  p.mu_s0 = 0.12;
  p.Gamma_on = 0.1;
  p.Gamma_full = 10.0;
  p.f_tilde_full = 0.3;
  p.f_tilde_off = 1.0;
  p.p_tilde_ref = 1e-3;
  p.anchors = {{0.2, 0.76, 1e2}, {0.5, 0.92, 1e1}, {0.8, 0.90, 1e0}};
  p.rate = RatePart{"power", 0.5, 0.5, 0.0, 1.0};
  p.envelope.Gamma = {1e-3, 1e4};
  p.envelope.f_tilde = {1e-3, 10.0};
  p.envelope.A_tilde = {1e-4, 0.3};
  p.envelope.p_tilde = {1e-5, 1e-2};
  p.envelope.e_n = {0.2, 0.8};
  p.envelope.A2_over_p = {1e-3, 1e4};
  p.envelope.I = {1e-5, 1e-2};
  p.weakened_below = 0.5;
  return p;
}

void VibrationLawParameters::validate() const {
  require_in_interval("mu_s0", mu_s0, 0.0, false, 2.0, true);
  require_positive("gates.Gamma_on", Gamma_on);
  require_in_interval("gates.Gamma_full", Gamma_full, Gamma_on, false, infinity, false);
  require_positive("gates.f_tilde_full", f_tilde_full);
  require_in_interval("gates.f_tilde_off", f_tilde_off, f_tilde_full, false, infinity, false);
  require_positive("amplitude.p_tilde_ref", p_tilde_ref);
  if (anchors.empty()) throw InputError("amplitude.by_en", "needs at least one entry {en, beta, A2_over_p_half}");
  for (std::size_t i = 0; i < anchors.size(); ++i) {
    const std::string key = "amplitude.by_en[" + std::to_string(i) + "]";
    require_restitution(key + ".en", anchors[i].e_n);
    require_in_interval(key + ".beta", anchors[i].beta, 0.0, false, 5.0, true);
    require_positive(key + ".A2_over_p_half", anchors[i].A2_over_p_half);
    if (i > 0 && !(anchors[i].e_n > anchors[i - 1].e_n))
      throw InputError(key + ".en", "got " + format_number(anchors[i].e_n) +
                                        "; allowed: strictly greater than the previous entry's en (" +
                                        format_number(anchors[i - 1].e_n) + ")");
  }
  if (rate.form != "power" && rate.form != "jfp")
    throw InputError("rate.form", "got '" + rate.form + "'; allowed: \"power\" or \"jfp\"");
  make_rate_law(rate, mu_s0);  // validates the rate parameters
  auto check_range = [](const std::string& key, const Range& r) {
    require_non_negative(key + "[0]", r.lo);
    require_in_interval(key + "[1]", r.hi, r.lo, true, infinity, true);
  };
  check_range("envelope.Gamma", envelope.Gamma);
  check_range("envelope.f_tilde", envelope.f_tilde);
  check_range("envelope.A_tilde", envelope.A_tilde);
  check_range("envelope.p_tilde", envelope.p_tilde);
  check_range("envelope.en", envelope.e_n);
  check_range("envelope.A2_over_p", envelope.A2_over_p);
  check_range("envelope.I", envelope.I);
  require_in_interval("weakened_below", weakened_below, 0.0, false, 1.0, false);
}

std::unique_ptr<MuOfILaw> make_rate_law(const RatePart& rate, double mu_s0) {
  if (rate.form == "power") {
    try {
      return std::make_unique<PowerLaw>(mu_s0, rate.b, rate.a);
    } catch (const InputError& e) {
      throw InputError("rate." + e.field(), std::string(e.what()).substr(e.field().size() + 2));
    }
  }
  if (rate.form == "jfp") {
    try {
      return std::make_unique<JopForterrePouliquenLaw>(mu_s0, rate.mu_2, rate.I_0);
    } catch (const InputError& e) {
      throw InputError("rate." + e.field(), std::string(e.what()).substr(e.field().size() + 2));
    }
  }
  throw InputError("rate.form", "got '" + rate.form + "'; allowed: \"power\" or \"jfp\"");
}

VibrationState VibrationState::from(const DimensionlessGroups& g) {
  return {g.Gamma, g.f_tilde, g.A_tilde, g.p_tilde, g.e_n};
}

// ------------------------------------------------------------------- law
struct VibrationLaw::Interpolants {
  detail::MonotoneCubic log10_half;  // log10 A2_over_p_half(e_n) at p_tilde_ref
  detail::MonotoneCubic beta;        // beta(e_n)
};


VibrationLaw::VibrationLaw(VibrationLawParameters parameters) : parameters_(std::move(parameters)) {
  parameters_.validate();
  rate_law_ = make_rate_law(parameters_.rate, parameters_.mu_s0);
  std::vector<double> en, log_half, beta;
  for (const auto& a : parameters_.anchors) {
    en.push_back(a.e_n);
    log_half.push_back(std::log10(a.A2_over_p_half));
    beta.push_back(a.beta);
  }
  // log10 h continues linearly beyond the anchors (the threshold keeps rising as e_n falls, the paper's
  // finding); beta is held at its end anchors: its dependence on e_n is not resolved (the paper: "beta near
  // 1 for all three values of e_n"), and a linear continuation of two fitted values leaves beta's range.
  interpolants_ = std::make_unique<Interpolants>(
      Interpolants{{en, log_half}, {en, beta, detail::MonotoneCubic::Outside::hold}});
}

VibrationLaw::VibrationLaw(const VibrationLaw& other)
    : parameters_(other.parameters_),
      rate_law_(other.rate_law_->with_mu_s(other.rate_law_->mu_s())),
      interpolants_(std::make_unique<Interpolants>(*other.interpolants_)) {}

VibrationLaw& VibrationLaw::operator=(const VibrationLaw& other) {
  if (this != &other) *this = VibrationLaw(other);
  return *this;
}

VibrationLaw::VibrationLaw(VibrationLaw&&) noexcept = default;
VibrationLaw& VibrationLaw::operator=(VibrationLaw&&) noexcept = default;
VibrationLaw::~VibrationLaw() = default;

double VibrationLaw::Gamma_gate(double Gamma) const {
  return detail::log_smooth_step(Gamma, parameters_.Gamma_on, parameters_.Gamma_full).value;
}

double VibrationLaw::f_tilde_gate(double f_tilde) const {
  return 1.0 - detail::log_smooth_step(f_tilde, parameters_.f_tilde_full, parameters_.f_tilde_off).value;
}

double VibrationLaw::beta(double e_n) const { return interpolants_->beta(e_n).value; }

// (A*)^2 = C p^beta with C = h p_ref^(1 - beta), i.e. log10 (A*)^2 = log10 h + log10 p_ref + beta (log10 p - log10 p_ref).
double VibrationLaw::A_tilde_star_squared(double p_tilde, double e_n) const {
  const double log_h = interpolants_->log10_half(e_n).value;
  const double b = beta(e_n);
  const double log_ref = std::log10(parameters_.p_tilde_ref);
  return std::pow(10.0, log_h + log_ref + b * (std::log10(p_tilde) - log_ref));
}

double VibrationLaw::A2_over_p_half(double p_tilde, double e_n) const {
  return A_tilde_star_squared(p_tilde, e_n) / p_tilde;
}

double VibrationLaw::amplitude_sigmoid(double A_tilde, double p_tilde, double e_n) const {
  if (A_tilde == 0.0) return 1.0;
  const double z = std::log10(A_tilde * A_tilde / A_tilde_star_squared(p_tilde, e_n));
  return 0.5 * (1.0 - std::tanh(z));
}

LawValue VibrationLaw::weakening(const VibrationState& s) const {
  const auto& P = parameters_;
  const auto G = detail::log_smooth_step(s.Gamma, P.Gamma_on, P.Gamma_full);
  const auto step_f = detail::log_smooth_step(s.f_tilde, P.f_tilde_full, P.f_tilde_off);
  const double F = 1.0 - step_f.value, dF = -step_f.slope;

  // Amplitude sigmoid S = (1 - tanh z)/2,
  // z = 2 log10 A - log10 h(e) - log10 p_ref - beta(e) (log10 p - log10 p_ref).
  double S = 1.0, dS_dA = 0.0, dS_dp = 0.0, dS_de = 0.0;
  if (s.A_tilde > 0.0) {
    const auto log_h = interpolants_->log10_half(s.e_n);
    const auto b = interpolants_->beta(s.e_n);
    const double log_ref = std::log10(P.p_tilde_ref);
    const double log_p_rel = std::log10(s.p_tilde) - log_ref;
    const double z = 2.0 * std::log10(s.A_tilde) - log_h.value - log_ref - b.value * log_p_rel;
    const double th = std::tanh(z);
    S = 0.5 * (1.0 - th);
    const double dS_dz = -0.5 * (1.0 - th * th);
    dS_dA = dS_dz * 2.0 / (s.A_tilde * ln10);
    dS_dp = dS_dz * (-b.value / (s.p_tilde * ln10));
    dS_de = dS_dz * (-log_h.slope - b.slope * log_p_rel);
  }

  // w = 1 - G F (1 - S).
  LawValue w;
  const double open = G.value * F;
  w.value = 1.0 - open * (1.0 - S);
  w.d_Gamma = -G.slope * F * (1.0 - S);
  w.d_f_tilde = -G.value * dF * (1.0 - S);
  w.d_A_tilde = open * dS_dA;
  w.d_p_tilde = open * dS_dp;
  w.d_e_n = open * dS_de;
  // Closed gates give exact zeros; "+ 0.0" turns a -0.0 into +0.0 for the reports.
  for (double* d : {&w.d_Gamma, &w.d_f_tilde, &w.d_A_tilde, &w.d_p_tilde, &w.d_e_n}) *d += 0.0;
  return w;
}

LawValue VibrationLaw::mu_s(const VibrationState& s) const {
  LawValue w = weakening(s);
  const double m = parameters_.mu_s0;
  return {m * w.value, 0.0, m * w.d_Gamma, m * w.d_f_tilde, m * w.d_A_tilde, m * w.d_p_tilde, m * w.d_e_n};
}

LawValue VibrationLaw::mu(double I, const VibrationState& s) const {
  LawValue result = mu_s(s);
  result.value += rate_part(I);
  result.d_I = rate_law_->dmu_dI(I);
  return result;
}

double VibrationLaw::rate_part(double I) const { return rate_law_->mu(I) - parameters_.mu_s0; }

bool VibrationLaw::weakens(const VibrationState& s) const { return is_weakened(weakening(s).value); }

std::vector<std::string> VibrationLaw::outside_envelope(const VibrationState& s, std::optional<double> I) const {
  std::vector<std::string> notes;
  const auto& env = parameters_.envelope;
  auto check = [&notes](const char* name, double x, const Range& r) {
    if (!r.contains(x))
      notes.push_back(std::string(name) + " = " + format_short(x) + " is outside [" + format_short(r.lo) + ", " +
                      format_short(r.hi) + "]");
  };
  // Without vibration (A = 0 or f = 0) the vibration groups are not used: do not flag them.
  if (s.Gamma > 0.0 && s.A_tilde > 0.0) {
    check("Gamma", s.Gamma, env.Gamma);
    check("f_tilde", s.f_tilde, env.f_tilde);
    check("A_tilde", s.A_tilde, env.A_tilde);
    check("A_tilde^2/p_tilde", A2_over_p(s.A_tilde, s.p_tilde), env.A2_over_p);
  }
  check("p_tilde", s.p_tilde, env.p_tilde);
  check("e_n", s.e_n, env.e_n);
  if (I) check("I", *I, env.I);
  return notes;
}

}  // namespace vibrheo::rheology
