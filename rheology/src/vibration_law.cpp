#include "vibrheo/rheology/vibration_law.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <iterator>
#include <limits>

#include "smooth_functions.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::rheology {

namespace {
const double ln10 = std::log(10.0);
constexpr double infinity = std::numeric_limits<double>::infinity();
}  // namespace

// ------------------------------------------------------------------ form
namespace {
struct FormChoice {
  const char* key;
  const char* first;   // the paper's choice
  const char* second;
};
constexpr FormChoice form_choices[] = {
    {"gates", "multiply", "shift"},
    {"beta", "constant", "log-linear"},
    {"mu_s0", "constant", "pressure"},
    {"rate", "independent", "fade"},
    {"f_gate", "fixed", "by-e_n"},
    {"onset", "Gamma", "V2"},
};
bool second_choice(const LawForm& f, std::size_t i) {
  switch (i) {
    case 0: return f.gates == LawForm::Gates::shift;
    case 1: return f.beta == LawForm::Beta::log_linear;
    case 2: return f.mu_s0 == LawForm::StaticFriction::pressure;
    case 3: return f.rate == LawForm::RateCoupling::fade;
    case 4: return f.f_gate == LawForm::FrequencyGate::by_e_n;
    default: return f.onset == LawForm::Onset::V2;
  }
}
void set_choice(LawForm& f, std::size_t i, bool second) {
  switch (i) {
    case 0: f.gates = second ? LawForm::Gates::shift : LawForm::Gates::multiply; break;
    case 1: f.beta = second ? LawForm::Beta::log_linear : LawForm::Beta::constant; break;
    case 2: f.mu_s0 = second ? LawForm::StaticFriction::pressure : LawForm::StaticFriction::constant; break;
    case 3: f.rate = second ? LawForm::RateCoupling::fade : LawForm::RateCoupling::independent; break;
    case 4: f.f_gate = second ? LawForm::FrequencyGate::by_e_n : LawForm::FrequencyGate::fixed; break;
    default: f.onset = second ? LawForm::Onset::V2 : LawForm::Onset::Gamma; break;
  }
}
std::string allowed_forms() {
  std::string a = "\"paper\", \"shifted\", \"shifted-curved\", \"full\", or key=value pairs separated by commas (";
  for (std::size_t i = 0; i < std::size(form_choices); ++i)
    a += std::string(i ? "; " : "") + form_choices[i].key + " = " + form_choices[i].first + " | " + form_choices[i].second;
  return a + ")";
}
}  // namespace

std::string LawForm::name() const {
  std::string n;
  for (std::size_t i = 0; i < std::size(form_choices); ++i)
    n += std::string(i ? "," : "") + form_choices[i].key + "=" +
         (second_choice(*this, i) ? form_choices[i].second : form_choices[i].first);
  return n;
}

LawForm LawForm::parse(const std::string& text, const std::string& field) {
  LawForm f;
  if (text == "paper") return f;
  if (text == "shifted" || text == "shifted-curved" || text == "full") {
    f.gates = Gates::shift;
    if (text != "shifted") f.beta = Beta::log_linear;
    if (text == "full") f.mu_s0 = StaticFriction::pressure, f.rate = RateCoupling::fade;
    return f;
  }
  if (text.empty()) throw InputError(field, "empty; allowed: " + allowed_forms());
  std::vector<bool> seen(std::size(form_choices), false);
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string pair = text.substr(start, comma - start);
    const std::size_t eq = pair.find('=');
    bool matched = false;
    for (std::size_t i = 0; i < std::size(form_choices) && eq != std::string::npos; ++i) {
      if (pair.substr(0, eq) != form_choices[i].key) continue;
      const std::string value = pair.substr(eq + 1);
      if (seen[i]) throw InputError(field, "'" + pair.substr(0, eq) + "' given twice in '" + text + "'");
      if (value != form_choices[i].first && value != form_choices[i].second)
        throw InputError(field, "got " + pair + "; allowed: " + form_choices[i].key + " = " + form_choices[i].first +
                                    " or " + form_choices[i].second);
      seen[i] = true;
      set_choice(f, i, value == form_choices[i].second);
      matched = true;
    }
    if (!matched) throw InputError(field, "got '" + text + "'; allowed: " + allowed_forms());
    start = comma + 1;
  }
  return f;
}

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

void ValidityEnvelope::validate() const {
  auto check_range = [](const std::string& key, const Range& r) {
    require_non_negative(key + "[0]", r.lo);
    require_in_interval(key + "[1]", r.hi, r.lo, true, infinity, true);
  };
  check_range("envelope.Gamma", Gamma);
  check_range("envelope.f_tilde", f_tilde);
  check_range("envelope.A_tilde", A_tilde);
  check_range("envelope.p_tilde", p_tilde);
  check_range("envelope.en", e_n);
  check_range("envelope.A2_over_p", A2_over_p);
  check_range("envelope.I", I);
}

void VibrationLawParameters::validate() const {
  require_in_interval("mu_s0", mu_s0, 0.0, false, 2.0, true);
  if (form.mu_s0 == LawForm::StaticFriction::pressure) {
    require_positive("mu_s0_pressure.p_tilde_c", mu_s0_p_tilde_c);
    require_in_interval("mu_s0_pressure.exponent", mu_s0_exponent, 0.0, false, 10.0, true);
  }
  if (form.gates == LawForm::Gates::shift) {
    require_in_interval("gates.Gamma_shift", Gamma_shift, 0.0, false, 100.0, true);
    require_in_interval("gates.f_tilde_shift", f_tilde_shift, 0.0, false, 100.0, true);
  }
  if (form.f_gate == LawForm::FrequencyGate::by_e_n)
    require_in_interval("gates.f_tilde_e_n_slope", f_tilde_e_n_slope, -10.0, true, 10.0, true);
  else if (f_tilde_e_n_slope != 0.0)
    throw InputError("gates.f_tilde_e_n_slope", "got " + format_number(f_tilde_e_n_slope) +
                                                    "; allowed: 0 (only the f_gate=by-e_n form moves the frequency gate with e_n)");
  if (form.rate == LawForm::RateCoupling::fade) {
    require_positive("rate.I_fade", I_fade);
    require_in_interval("rate.fade_exponent", fade_exponent, 1.0, true, 20.0, true);
  }
  if (form.beta == LawForm::Beta::log_linear) {
    require_positive("amplitude.beta_p_tilde_range[0]", beta_p_tilde_range.lo);
    require_in_interval("amplitude.beta_p_tilde_range[1]", beta_p_tilde_range.hi, beta_p_tilde_range.lo, false,
                        infinity, false);
    if (!beta_p_tilde_range.contains(p_tilde_ref))
      throw InputError("amplitude.p_tilde_ref", "got " + format_number(p_tilde_ref) + "; allowed: inside "
                       "amplitude.beta_p_tilde_range [" + format_number(beta_p_tilde_range.lo) + ", " +
                       format_number(beta_p_tilde_range.hi) + "] (beta=log-linear)");
  }
  if (form.onset == LawForm::Onset::V2) {
    require_positive("gates.V2_on", V2_on);
    require_in_interval("gates.V2_full", V2_full, V2_on, false, infinity, false);
  } else {
    require_positive("gates.Gamma_on", Gamma_on);
    require_in_interval("gates.Gamma_full", Gamma_full, Gamma_on, false, infinity, false);
  }
  require_positive("gates.f_tilde_full", f_tilde_full);
  require_in_interval("gates.f_tilde_off", f_tilde_off, f_tilde_full, false, infinity, false);
  require_positive("amplitude.p_tilde_ref", p_tilde_ref);
  if (anchors.empty()) throw InputError("amplitude.by_en", "needs at least one entry {en, beta, A2_over_p_half}");
  for (std::size_t i = 0; i < anchors.size(); ++i) {
    const std::string key = "amplitude.by_en[" + std::to_string(i) + "]";
    require_restitution(key + ".en", anchors[i].e_n);
    require_in_interval(key + ".beta", anchors[i].beta, 0.0, false, 5.0, true);
    require_positive(key + ".A2_over_p_half", anchors[i].A2_over_p_half);
    if (form.beta == LawForm::Beta::log_linear)
      require_in_interval(key + ".beta_slope", anchors[i].beta_slope, -5.0, true, 5.0, true);
    else if (anchors[i].beta_slope != 0.0)
      throw InputError(key + ".beta_slope", "got " + format_number(anchors[i].beta_slope) +
                                                "; allowed: 0 (only the beta=log-linear form has a beta slope)");
    if (i > 0 && !(anchors[i].e_n > anchors[i - 1].e_n))
      throw InputError(key + ".en", "got " + format_number(anchors[i].e_n) +
                                        "; allowed: strictly greater than the previous entry's en (" +
                                        format_number(anchors[i - 1].e_n) + ")");
  }
  if (rate.form != "power" && rate.form != "jfp")
    throw InputError("rate.form", "got '" + rate.form + "'; allowed: \"power\" or \"jfp\"");
  make_rate_law(rate, mu_s0);  // validates the rate parameters
  envelope.validate();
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
  detail::MonotoneCubic beta;        // beta(e_n) at p_tilde_ref
  detail::MonotoneCubic beta_slope;  // c(e_n) = d beta / d log10 p_tilde
};

namespace {

// The sigmoid's centre in log10 p_tilde, beyond the power law: Q(x) = integral from x_ref to x of
// [clamp(t, x_lo, x_hi) - x_ref] dt, so that log10 (A*)^2 = ... + beta (x - x_ref) + c Q(x) has the local exponent
// beta + c [clamp(x) - x_ref], continuous in x (C^1 log10 (A*)^2), held beyond the range.
detail::ValueSlope pressure_curvature(double x, double x_ref, double x_lo, double x_hi) {
  const double xc = std::clamp(x, x_lo, x_hi);
  const double q = 0.5 * (xc - x_ref) * (xc - x_ref) + (xc - x_ref) * (x - xc);
  return {q, xc - x_ref};
}

// A gate's shift of the sigmoid's centre, in decades: s(u) = 2 D u^2/(1 - u), 0 for u <= 0 (open), closed for
// u >= 1 (an infinite shift: no weakening). s(1/2) = D; s'(0) = 0, so s is C^1 where the gate starts to close.
struct CentreShift {
  double value = 0.0;
  double slope = 0.0;  // ds/du
  bool closed = false;
};
CentreShift centre_shift(double u, double D) {
  if (!(u > 0.0)) return {};
  if (u >= 1.0) return {0.0, 0.0, true};
  const double v = 1.0 - u;
  return {2.0 * D * u * u / v, 2.0 * D * u * (2.0 - u) / (v * v), false};
}

// Beyond this z, S = (1 - tanh z)/2 is 1 to double precision (1 - S ~ e^(2z) < 1e-34) and its derivatives 0;
// a centre shift that large is a closed gate (and multiplying a vanishing dS/dz by a huge ds/du is avoided).
constexpr double z_saturated = -40.0;

}  // namespace

VibrationLaw::VibrationLaw(VibrationLawParameters parameters) : parameters_(std::move(parameters)) {
  parameters_.validate();
  rate_law_ = make_rate_law(parameters_.rate, parameters_.mu_s0);
  std::vector<double> en, log_half, beta, slope;
  for (const auto& a : parameters_.anchors) {
    en.push_back(a.e_n);
    log_half.push_back(std::log10(a.A2_over_p_half));
    beta.push_back(a.beta);
    slope.push_back(a.beta_slope);
  }
  // log10 h continues linearly beyond the anchors (the threshold keeps rising as e_n falls, the paper's
  // finding); beta and its slope are held at their end anchors: a linear continuation of two fitted values leaves
  // their range.
  using Outside = detail::MonotoneCubic::Outside;
  interpolants_ = std::make_unique<Interpolants>(
      Interpolants{{en, log_half}, {en, beta, Outside::hold}, {en, slope, Outside::hold}});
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

namespace {
// The onset gate's variable x (Gamma, or V2 = Gamma A_tilde), its partial derivatives and the gate's ends.
struct OnsetInput {
  double x = 0.0, dx_dGamma = 1.0, dx_dA = 0.0, on = 0.0, full = 0.0;
};
OnsetInput onset_input(const VibrationLawParameters& P, double Gamma, double A_tilde) {
  if (P.form.onset == LawForm::Onset::V2) return {Gamma * A_tilde, A_tilde, Gamma, P.V2_on, P.V2_full};
  return {Gamma, 1.0, 0.0, P.Gamma_on, P.Gamma_full};
}
}  // namespace

double VibrationLaw::onset_closed_at() const {
  return parameters_.form.onset == LawForm::Onset::V2 ? parameters_.V2_on : parameters_.Gamma_on;
}

double VibrationLaw::onset_gate(double Gamma, double A_tilde) const {
  const auto in = onset_input(parameters_, Gamma, A_tilde);
  return detail::log_smooth_step(in.x, in.on, in.full).value;
}

double VibrationLaw::gates_open(const VibrationState& s) const {
  return onset_gate(s.Gamma, s.A_tilde) * f_tilde_gate(s.f_tilde, s.e_n);
}

namespace {
// The frequency the gate sees: f_tilde 10^(-k (e_n - e_ref)) with f_gate=by-e_n (the gate moved by k (e_n - e_ref)
// decades), f_tilde itself otherwise; with d log f_seen / d e_n = -k ln 10.
struct SeenFrequency {
  double f = 0.0;
  double d_log_f_d_e_n = 0.0;
};
SeenFrequency seen_frequency(const VibrationLawParameters& P, double f_tilde, double e_n) {
  if (P.form.f_gate == LawForm::FrequencyGate::fixed) return {f_tilde, 0.0};
  const double k = P.f_tilde_e_n_slope;
  return {f_tilde * std::pow(10.0, -k * (e_n - f_gate_e_n_ref)), -k * ln10};
}
}  // namespace

double VibrationLaw::f_tilde_off_at(double e_n) const {
  // f_seen = f_tilde_off where f_tilde = f_tilde_off f_tilde / f_seen.
  return parameters_.f_tilde_off / seen_frequency(parameters_, 1.0, e_n).f;
}

double VibrationLaw::f_tilde_gate(double f_tilde, double e_n) const {
  const double f = seen_frequency(parameters_, f_tilde, e_n).f;
  return 1.0 - detail::log_smooth_step(f, parameters_.f_tilde_full, parameters_.f_tilde_off).value;
}

double VibrationLaw::beta(double e_n) const { return interpolants_->beta(e_n).value; }

namespace {
// log10 (A*)^2 and its partial derivatives in log10 p_tilde (the local beta) and e_n.
struct CentreValue {
  double value = 0.0, d_log_p = 0.0, d_e_n = 0.0;
};
}  // namespace

// log10 (A*)^2 = log10 h(e) + x_ref + beta(e) (x - x_ref) + c(e) Q(x), x = log10 p_tilde (the header).
static CentreValue sigmoid_centre(const VibrationLawParameters& P, const detail::MonotoneCubic& log10_half,
                                  const detail::MonotoneCubic& beta, const detail::MonotoneCubic& slope,
                                  double p_tilde, double e_n) {
  const auto h = log10_half(e_n);
  const auto b = beta(e_n);
  const double x = std::log10(p_tilde), x_ref = std::log10(P.p_tilde_ref);
  CentreValue c{h.value + x_ref + b.value * (x - x_ref), b.value, h.slope + b.slope * (x - x_ref)};
  if (P.form.beta == LawForm::Beta::log_linear) {
    const auto q = pressure_curvature(x, x_ref, std::log10(P.beta_p_tilde_range.lo), std::log10(P.beta_p_tilde_range.hi));
    const auto k = slope(e_n);
    c.value += k.value * q.value;
    c.d_log_p += k.value * q.slope;
    c.d_e_n += k.slope * q.value;
  }
  return c;
}

double VibrationLaw::local_beta(double p_tilde, double e_n) const {
  return sigmoid_centre(parameters_, interpolants_->log10_half, interpolants_->beta, interpolants_->beta_slope, p_tilde,
                        e_n)
      .d_log_p;
}

double VibrationLaw::A_tilde_star_squared(double p_tilde, double e_n) const {
  return std::pow(10.0, sigmoid_centre(parameters_, interpolants_->log10_half, interpolants_->beta,
                                       interpolants_->beta_slope, p_tilde, e_n)
                            .value);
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
  LawValue w;
  w.value = 1.0;
  if (!(s.A_tilde > 0.0)) return w;  // no amplitude: no weakening, every derivative zero

  // The amplitude sigmoid's argument z0 = 2 log10 A - log10 (A*)^2(p, e) and its derivatives.
  const auto c = sigmoid_centre(P, interpolants_->log10_half, interpolants_->beta, interpolants_->beta_slope, s.p_tilde,
                                s.e_n);
  const double z0 = 2.0 * std::log10(s.A_tilde) - c.value;
  const double dz_dA = 2.0 / (s.A_tilde * ln10), dz_dp = -c.d_log_p / (s.p_tilde * ln10), dz_de = -c.d_e_n;

  // The frequency gate sees f_seen = f_tilde 10^(-k (e_n - e_ref)) (f_gate=by-e_n) or f_tilde: with
  // df_seen/df_tilde = f_seen/f_tilde and df_seen/de_n = f_seen (-k ln 10), a gate's slope in f_seen gives both.
  const auto seen = seen_frequency(P, s.f_tilde, s.e_n);
  const double f_ratio = s.f_tilde > 0.0 ? seen.f / s.f_tilde : 1.0;
  // The onset gate's variable x: Gamma, or V2 = Gamma A_tilde (which adds dx/dA = Gamma to the A_tilde derivative).
  const auto onset = onset_input(P, s.Gamma, s.A_tilde);
  if (P.form.gates == LawForm::Gates::multiply) {
    // w = 1 - G F (1 - S), S = (1 - tanh z0)/2, G = G(x), F = F0(f_seen).
    const auto G = detail::log_smooth_step(onset.x, onset.on, onset.full);
    const auto step_f = detail::log_smooth_step(seen.f, P.f_tilde_full, P.f_tilde_off);
    const double F = 1.0 - step_f.value, dF_df_seen = -step_f.slope;
    const double dF = dF_df_seen * f_ratio, dF_de = dF_df_seen * seen.f * seen.d_log_f_d_e_n;
    const double th = std::tanh(z0);
    const double S = 0.5 * (1.0 - th), dS_dz = -0.5 * (1.0 - th * th);
    const double open = G.value * F;
    w.value = 1.0 - open * (1.0 - S);
    w.d_Gamma = -G.slope * onset.dx_dGamma * F * (1.0 - S);
    w.d_f_tilde = -G.value * dF * (1.0 - S);
    w.d_A_tilde = open * dS_dz * dz_dA - G.slope * onset.dx_dA * F * (1.0 - S);
    w.d_p_tilde = open * dS_dz * dz_dp;
    w.d_e_n = open * dS_dz * dz_de - G.value * dF_de * (1.0 - S);
  } else {
    // w = S(z), z = z0 - s_G(u_G) - s_f(u_f): u_G = 0 at the onset gate's full end, 1 at its closed end; u_f = 0 at
    // f_tilde_full, 1 at f_tilde_off.
    if (!(onset.x > 0.0) || !(s.f_tilde > 0.0)) return w;
    const double span_G = std::log10(onset.full / onset.on), span_f = std::log10(P.f_tilde_off / P.f_tilde_full);
    const double u_G = std::log10(onset.full / onset.x) / span_G, u_f = std::log10(seen.f / P.f_tilde_full) / span_f;
    const auto sG = centre_shift(u_G, P.Gamma_shift), sf = centre_shift(u_f, P.f_tilde_shift);
    if (sG.closed || sf.closed) return w;
    const double z = z0 - sG.value - sf.value;
    if (z < z_saturated) return w;
    const double th = std::tanh(z);
    const double dS_dz = -0.5 * (1.0 - th * th);
    w.value = 0.5 * (1.0 - th);
    // du_G/dx = -1/(x ln10 span_G), du_f/df = 1/(f ln10 span_f), du_f/de_n = d ln f_seen/de_n / (ln10 span_f).
    const double dz_dx = sG.slope / (onset.x * ln10 * span_G);
    w.d_Gamma = dS_dz * dz_dx * onset.dx_dGamma;
    w.d_f_tilde = -dS_dz * sf.slope / (s.f_tilde * ln10 * span_f);
    w.d_A_tilde = dS_dz * (dz_dA + dz_dx * onset.dx_dA);
    w.d_p_tilde = dS_dz * dz_dp;
    w.d_e_n = dS_dz * (dz_de - sf.slope * seen.d_log_f_d_e_n / (ln10 * span_f));
  }
  // Closed gates give exact zeros; "+ 0.0" turns a -0.0 into +0.0 for the reports.
  for (double* d : {&w.d_Gamma, &w.d_f_tilde, &w.d_A_tilde, &w.d_p_tilde, &w.d_e_n}) *d += 0.0;
  return w;
}

namespace {
// mu_s0(p) = mu_s0 / [1 + (p/p_c)^m] and d/dp (mu_s0=pressure); mu_s0 and 0 otherwise.
detail::ValueSlope static_friction_of(const VibrationLawParameters& P, double p_tilde) {
  if (P.form.mu_s0 == LawForm::StaticFriction::constant || !(p_tilde > 0.0)) return {P.mu_s0, 0.0};
  const double r = std::pow(p_tilde / P.mu_s0_p_tilde_c, P.mu_s0_exponent), d = 1.0 + r;
  return {P.mu_s0 / d, -P.mu_s0 * P.mu_s0_exponent * r / (p_tilde * d * d)};
}
// R(I) = 1/[1 + (I/I_fade)^n] and dR/dI (rate=fade); 1 and 0 otherwise.
detail::ValueSlope survival_of(const VibrationLawParameters& P, double I) {
  if (P.form.rate == LawForm::RateCoupling::independent || !(I > 0.0)) return {1.0, 0.0};
  const double r = std::pow(I / P.I_fade, P.fade_exponent), d = 1.0 + r;
  return {1.0 / d, -P.fade_exponent * r / (I * d * d)};
}
}  // namespace

double VibrationLaw::static_friction(double p_tilde) const { return static_friction_of(parameters_, p_tilde).value; }
double VibrationLaw::weakening_survival(double I) const { return survival_of(parameters_, I).value; }

LawValue VibrationLaw::mu_s(const VibrationState& s) const {
  const LawValue w = weakening(s);
  const auto m = static_friction_of(parameters_, s.p_tilde);
  return {m.value * w.value, 0.0, m.value * w.d_Gamma, m.value * w.d_f_tilde, m.value * w.d_A_tilde,
          m.value * w.d_p_tilde + m.slope * w.value, m.value * w.d_e_n};
}

// mu = mu_s0(p) w_I + [mu_0(I) - mu_s0], w_I = 1 - (1 - w) R(I).
LawValue VibrationLaw::mu(double I, const VibrationState& s) const {
  const LawValue w = weakening(s);
  const auto m = static_friction_of(parameters_, s.p_tilde);
  const auto R = survival_of(parameters_, I);
  const double w_I = 1.0 - (1.0 - w.value) * R.value;
  const double k = m.value * R.value;  // d mu / d w
  LawValue result{m.value * w_I + rate_part(I), 0.0, k * w.d_Gamma, k * w.d_f_tilde, k * w.d_A_tilde,
                  k * w.d_p_tilde + m.slope * w_I, k * w.d_e_n};
  result.d_I = rate_law_->dmu_dI(I) - m.value * (1.0 - w.value) * R.slope;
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
