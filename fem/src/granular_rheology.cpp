#include "vibrheo/fem/granular_rheology.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/numeric_csv.hpp"

namespace vibrheo::fem {

using rheology::InputError;

void GrainMaterial::validate(const std::string& prefix) const {
  rheology::require_positive(prefix + "d", d, "m");
  rheology::require_positive(prefix + "rho_s", rho_s, "kg/m^3");
  rheology::require_in_interval(prefix + "phi", phi, 0.0, false, 0.75, true);
  rheology::require_positive(prefix + "E", E, "Pa");
  rheology::require_restitution(prefix + "e_n", e_n);
}

namespace {
// Piecewise-linear interpolation of a record column at t (0 outside the record).
double interpolate(const std::vector<double>& t, const std::vector<double>& y, double at) {
  if (t.empty() || at < t.front() || at > t.back()) return 0.0;
  const auto it = std::upper_bound(t.begin(), t.end(), at);
  if (it == t.end()) return y.back();
  const auto k = static_cast<std::size_t>(it - t.begin());
  if (k == 0) return y.front();
  const double w = (at - t[k - 1]) / (t[k] - t[k - 1]);
  return y[k - 1] + w * (y[k] - y[k - 1]);
}
}  // namespace

bool GroundMotion::present() const {
  if (has_record()) {
    for (std::size_t k = 0; k < record_t.size(); ++k)
      if (record_A[k] > 0.0 && record_f[k] > 0.0) return true;
    return false;
  }
  return A > 0.0 && f > 0.0;
}

bool GroundMotion::active(double t) const {
  if (has_record()) return interpolate(record_t, record_A, t) > 0.0 && interpolate(record_t, record_f, t) > 0.0;
  return present() && t >= t_start && t < t_end;
}

double GroundMotion::amplitude_at(double t, double distance) const {
  if (!active(t)) return 0.0;
  const double a = has_record() ? interpolate(record_t, record_A, t) : A;
  if (attenuation_length <= 0.0) return a;
  return a * std::exp(-std::max(0.0, distance) / attenuation_length);
}

double GroundMotion::frequency_at(double t) const { return has_record() ? interpolate(record_t, record_f, t) : f; }

double GroundMotion::first_on() const {
  if (!has_record()) return t_start;
  for (std::size_t k = 0; k < record_t.size(); ++k)
    if (record_A[k] > 0.0 && record_f[k] > 0.0) return k > 0 ? record_t[k - 1] : record_t[k];
  return record_t.back();
}

double GroundMotion::last_on() const {
  if (!has_record()) return t_end;
  for (std::size_t k = record_t.size(); k-- > 0;)
    if (record_A[k] > 0.0 && record_f[k] > 0.0) return k + 1 < record_t.size() ? record_t[k + 1] : record_t[k];
  return record_t.front();
}

std::vector<double> GroundMotion::switches() const {
  if (!present()) return {};
  std::vector<double> t;
  for (double s : {first_on(), last_on()})
    if (std::isfinite(s) && s > 0.0 && (t.empty() || s > t.back())) t.push_back(s);
  return t;
}

void GroundMotion::validate(const std::string& prefix) const {
  rheology::require_non_negative(prefix + "A", A, "m");
  rheology::require_non_negative(prefix + "f", f, "Hz");
  rheology::require_non_negative(prefix + "attenuation_length", attenuation_length, "m");
  if (!(t_end > t_start)) throw InputError(prefix + "end", "must be after " + prefix + "start");
  if (has_record() && (record_A.size() != record_t.size() || record_f.size() != record_t.size()))
    throw InputError(prefix + "file", "the record's columns differ in length");
}

void read_ground_motion_record(const std::string& path, const std::string& key, GroundMotion& motion) {
  rheology::NumericCsvOptions options;
  options.what = "ground-motion record (CSV)";
  options.expected_header = "t_s,A_m,f_Hz";
  options.check_header = [&key](const rheology::NumericCsv& csv) {
    if (csv.header != std::vector<std::string>{"t_s", "A_m", "f_Hz"})
      throw InputError(key, csv.path + ":" + std::to_string(csv.header_line) + ": expected the header t_s,A_m,f_Hz, got '" +
                                csv.header_text + "'");
  };
  const auto csv = rheology::read_numeric_csv(key, path, options);
  motion.record_t.clear();
  motion.record_A.clear();
  motion.record_f.clear();
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const auto& v = csv.rows[r];
    if (!motion.record_t.empty() && !(v[0] > motion.record_t.back()))
      throw InputError(key, csv.where(r) + ": time " + rheology::format_short(v[0]) + " s is not after the previous row's " +
                                rheology::format_short(motion.record_t.back()) + " s (times must increase)");
    if (v[1] < 0.0 || v[2] < 0.0) throw InputError(key, csv.where(r) + ": the amplitude and the frequency must be >= 0");
    motion.record_t.push_back(v[0]);
    motion.record_A.push_back(v[1]);
    motion.record_f.push_back(v[2]);
  }
  if (motion.record_t.size() < 2) throw InputError(key, path + ": a record needs at least two rows");
}

RegularisationKind Regularisation::kind_from_name(const std::string& name, const std::string& key) {
  if (name == "bercovier_engelman") return RegularisationKind::bercovier_engelman;
  if (name == "viscosity_cap") return RegularisationKind::viscosity_cap;
  if (name == "barker_gray") return RegularisationKind::barker_gray;
  throw InputError(key, "got '" + name + "'; allowed: bercovier_engelman, viscosity_cap, barker_gray");
}

std::string Regularisation::describe() const {
  if (kind == RegularisationKind::bercovier_engelman)
    return "Bercovier-Engelman, lambda = " + rheology::format_short(lambda) + " 1/s";
  if (kind == RegularisationKind::barker_gray)
    return "Barker-Gray partial regularisation (alpha = " + rheology::format_short(alpha) +
           ") with Bercovier-Engelman lambda = " + rheology::format_short(lambda) + " 1/s";
  return "viscosity cap, eta_max = " + rheology::format_short(eta_max) + " Pa s";
}

void Regularisation::validate(const std::string& prefix) const {
  if (kind != RegularisationKind::viscosity_cap) rheology::require_positive(prefix + "lambda", lambda, "1/s");
  if (kind == RegularisationKind::viscosity_cap) rheology::require_positive(prefix + "eta_max", eta_max, "Pa s");
  if (kind == RegularisationKind::barker_gray) rheology::require_in_interval(prefix + "alpha", alpha, 0.0, false, 2.0, false);
}

std::vector<Regularisation> Regularisation::continuation(double start_rate) const {
  std::vector<Regularisation> stages;
  if (kind != RegularisationKind::viscosity_cap)
    for (double l = std::max(lambda, start_rate); l > lambda * 1.0001; l /= 10.0) {
      stages.push_back(*this);
      stages.back().lambda = l;
    }
  stages.push_back(*this);
  return stages;
}

double continuation_start_rate(const GrainMaterial& material, double pressure) {
  return 1e-2 * std::sqrt(pressure / material.rho_s) / material.d;
}

GranularRheology::GranularRheology(const rheology::VibrationLaw& law, GrainMaterial material,
                                   Regularisation regularisation)
    : law_(&law), material_(material) {
  material_.validate();
  set_regularisation(regularisation);
}

GranularRheology::GranularRheology(const rheology::TemperatureLaw& law, GrainMaterial material,
                                   Regularisation regularisation)
    : temperature_law_(&law), material_(material) {
  material_.validate();
  set_regularisation(regularisation);
}

const rheology::VibrationLaw& GranularRheology::law() const {
  if (!law_) throw std::logic_error("GranularRheology::law(): the law is the temperature law");
  return *law_;
}

const rheology::TemperatureLaw& GranularRheology::temperature_law() const {
  if (!temperature_law_) throw std::logic_error("GranularRheology::temperature_law(): the law is a gated law");
  return *temperature_law_;
}

void GranularRheology::set_regularisation(const Regularisation& r) {
  r.validate();
  if (temperature_law_ && r.kind == RegularisationKind::barker_gray)
    throw InputError("numerics.regularisation",
                     "got 'barker_gray', which is the gated law's (its branch is built on a curve mu(I) without a "
                     "temperature); allowed with the temperature law: bercovier_engelman, viscosity_cap");
  regularisation_ = r;
  unshaken_branch_.reset();
  branch_log_I1_.clear();
  if (r.kind != RegularisationKind::barker_gray) return;
  const double mu_s0 = law_->parameters().mu_s0;
  unshaken_branch_ = rheology::barker_gray_branch(mu_s0, law_->rate_law(), r.alpha);
  const int n = 512;
  for (int k = 0; k <= n; ++k) {
    const auto b = rheology::barker_gray_branch(mu_s0 * k / n, law_->rate_law(), r.alpha);
    branch_log_I1_.push_back(b ? std::log(b->I_1N) : std::nan(""));
  }
}

std::optional<rheology::BarkerGrayBranch> GranularRheology::branch_for(double mu_s, bool shaken) const {
  if (!shaken || branch_log_I1_.size() < 2) return unshaken_branch_;
  const double mu_s0 = law_->parameters().mu_s0;
  const auto n = branch_log_I1_.size() - 1;
  const double x = std::clamp(mu_s / mu_s0, 0.0, 1.0) * static_cast<double>(n);
  const auto k = std::min<std::size_t>(static_cast<std::size_t>(x), n - 1);
  const double a = branch_log_I1_[k], b = branch_log_I1_[k + 1];
  if (std::isnan(a) || std::isnan(b)) return rheology::barker_gray_branch(mu_s, law_->rate_law(), regularisation_.alpha);
  const double t = (mu_s / mu_s0) * static_cast<double>(n) - static_cast<double>(k);
  // Continuous at the (interpolated) join whatever its accuracy: mu_1N is the law's own value there.
  const double I_1N = std::exp(a + t * (b - a));
  return rheology::BarkerGrayBranch::joined_at(I_1N, mu_s + law_->rate_law().mu(I_1N) - law_->rate_law().mu_s(),
                                               regularisation_.alpha);
}

GranularRheology::Rate GranularRheology::rate(double gamma_dot, double p) const {
  const auto& m = material_;
  Rate r;
  r.g = std::abs(gamma_dot);
  r.pe = std::max(p, pressure_floor_);
  r.floored = p < pressure_floor_;
  // The shear rate that enters I and the viscosity's denominator, and its derivative by |gamma_dot|.
  r.g_reg = r.g;
  r.be_rate = regularisation_.kind != RegularisationKind::viscosity_cap;
  if (r.be_rate) {
    const double lam = regularisation_.lambda;
    r.g_reg = std::sqrt(r.g * r.g + lam * lam);
    r.dg_reg = r.g / r.g_reg;
  }
  // I = d g_reg sqrt(rho_s / p): dI/dg = d sqrt(rho_s / p) dg_reg/dg, dI/dp = -I / (2 p).
  r.I = rheology::inertial_number(r.g_reg, m.d, m.rho_s, r.pe);
  r.dI_dg = m.d * std::sqrt(m.rho_s / r.pe) * r.dg_reg;
  r.dI_dp = r.floored ? 0.0 : -0.5 * r.I / r.pe;
  return r;
}

rheology::VibrationState GranularRheology::groups(double pe, double A, double f) const {
  const auto& m = material_;
  rheology::VibrationState s;
  s.p_tilde = rheology::p_tilde(pe, m.E);
  s.e_n = m.e_n;
  if (A > 0.0 && f > 0.0) {
    s.Gamma = rheology::Gamma(A, f, m.rho_s, m.d, pe);
    s.f_tilde = rheology::f_tilde(f, m.d, m.rho_s, m.E);
    s.A_tilde = rheology::A_tilde(A, m.d);
  }
  return s;
}

Viscosity GranularRheology::viscosity(double gamma_dot, double p, double A, double f, double Theta) const {
  const auto& m = material_;
  Viscosity v;
  const Rate r = rate(gamma_dot, p);
  const double I = r.I, pe = r.pe;
  const bool floored = r.floored;
  const bool shaken = A > 0.0 && f > 0.0;
  const rheology::VibrationState s = groups(pe, A, f);
  v.p_tilde = s.p_tilde;
  if (shaken) {
    v.Gamma = s.Gamma;
    v.A_tilde = s.A_tilde;
    v.f_tilde = s.f_tilde;
  }
  if (temperature_law_) {
    // mu(I, Theta, p_tilde): the vibration acts only through Theta (the field the solver carries).
    const auto value = temperature_law_->mu(I, Theta, s.p_tilde);
    const double mu_0 = temperature_law_->unvibrated(I, s.p_tilde);
    v.mu_s_ratio = mu_0 > 0.0 ? value.value / mu_0 : 1.0;
    {
      const double n = (value.value > 0.0 && std::isfinite(value.d_I)) ? I * value.d_I / value.value : 0.0;
      v.well_posedness = rheology::well_posedness_indicator(value.value, n);
    }
    eta_from_mu(r, value.value, value.d_I, floored ? 0.0 : value.d_p_tilde / m.E, value.d_Theta, v);
    return v;
  }
  double mu = 0.0, dmu_dI = 0.0, dmu_dp_direct = 0.0;
  double mu_s_local = law_->parameters().mu_s0;
  const auto value = law_->mu(I, s);
  mu = value.value;
  dmu_dI = value.d_I;
  if (shaken) {
    // Gamma = A (2 pi f)^2 rho d / p and p_tilde = p / E both move with p.
    if (!floored) dmu_dp_direct = value.d_Gamma * (-s.Gamma / pe) + value.d_p_tilde / m.E;
    v.mu_s_ratio = law_->weakening(s).value;
    mu_s_local = law_->static_friction(s.p_tilde) * v.mu_s_ratio;
  } else {
    // Unshaken: mu_0(I) with the law's static friction at this pressure (mu_s0(p_tilde) with mu_s0=pressure,
    // else mu_s0 itself), the same value the shaken branch reaches as A -> 0.
    if (!floored) dmu_dp_direct = value.d_p_tilde / m.E;
    mu_s_local = law_->static_friction(s.p_tilde);
  }
  if (regularisation_.kind == RegularisationKind::barker_gray) {
    // Below the local curve's lower well-posed bound, the Barker-Gray branch. Its constant follows mu_s,
    // which moves with p under shaking: d mu/d mu_s by a central difference of two branch constructions.
    // (A static friction other than mu_s0 without shaking: a pressure-dependent mu_s0, read like a shaken one.)
    const bool own_mu_s = shaken || mu_s_local != law_->parameters().mu_s0;
    auto branch_at = [&](double ms) { return branch_for(ms, own_mu_s); };
    const auto branch = branch_at(mu_s_local);
    if (branch && I < branch->I_1N) {
      v.regularised_branch = true;
      const double mu_b = branch->mu(I);
      double dmu_dmu_s = 0.0;
      if (own_mu_s && dmu_dp_direct != 0.0) {
        const double h = 1e-6 * std::max(mu_s_local, 1e-3);
        const auto up = branch_at(mu_s_local + h), down = branch_at(mu_s_local - h);
        if (up && down && I < up->I_1N && I < down->I_1N) dmu_dmu_s = (up->mu(I) - down->mu(I)) / (2.0 * h);
      }
      mu = mu_b;
      dmu_dI = branch->dmu_dI(I);
      // dmu_dp_direct was d mu_s / d p (the rate part does not depend on p at fixed I).
      dmu_dp_direct *= dmu_dmu_s;
    }
  }
  {
    const double n = (mu > 0.0 && std::isfinite(dmu_dI)) ? I * dmu_dI / mu : 0.0;
    v.well_posedness = rheology::well_posedness_indicator(mu, n);
  }
  eta_from_mu(r, mu, dmu_dI, dmu_dp_direct, 0.0, v);
  return v;
}

void GranularRheology::eta_from_mu(const Rate& r, double mu, double dmu_dI, double dmu_dp_direct, double dmu_dTheta,
                                   Viscosity& v) const {
  const double I = r.I, pe = r.pe, g = r.g, g_reg = r.g_reg;
  // At I = 0 exactly (a cap without flow) a power law's slope is infinite; it is not needed there.
  const double slope = std::isfinite(dmu_dI) ? dmu_dI : 0.0;
  v.I = I;
  v.mu = mu;
  v.d_mu_d_gamma_dot = slope * r.dI_dg;
  v.d_mu_d_p = slope * r.dI_dp + dmu_dp_direct;
  v.d_mu_d_Theta = dmu_dTheta;
  if (r.be_rate) {
    // eta = mu p / g_reg.
    v.eta = mu * pe / g_reg;
    v.d_eta_d_gamma_dot = v.d_mu_d_gamma_dot * pe / g_reg - v.eta / g_reg * r.dg_reg;
    v.d_eta_d_p = (v.d_mu_d_p * pe + (r.floored ? 0.0 : mu)) / g_reg;
    v.d_eta_d_Theta = dmu_dTheta * pe / g_reg;
  } else {
    // eta = (mu p / g) eta_max / (mu p / g + eta_max) = q c / (q + c g) with q = mu p, c = eta_max: finite at
    // g = 0 (eta = c). g dmu/dg = I dmu/dI stays finite where dmu/dI does not. d eta / d q = c^2 g / s^2.
    const double c = regularisation_.eta_max, q = mu * pe, s = q + c * g;
    v.eta = q * c / s;
    const double g_dmu_dg = std::isfinite(dmu_dI) ? I * dmu_dI : 0.0;
    v.d_eta_d_gamma_dot = c * c * pe * (g_dmu_dg - mu) / (s * s);
    v.d_eta_d_p = c * c * g * (v.d_mu_d_p * pe + (r.floored ? 0.0 : mu)) / (s * s);
    v.d_eta_d_Theta = c * c * g * pe * dmu_dTheta / (s * s);
  }
  v.tangent = v.eta + g * v.d_eta_d_gamma_dot;
}

TemperatureCoefficient GranularRheology::bulk_temperature(double gamma_dot, double p, double A, double f,
                                                         double bulk_share) const {
  const Rate r = rate(gamma_dot, p);
  const double c_s = temperature_law().parameters().shear_temperature;
  // Theta_b = c_s I + s_v Theta_v.
  TemperatureCoefficient out = vibration_temperature(p, A, f);
  out.value *= bulk_share;
  out.d_p *= bulk_share;
  out.value += c_s * r.I;
  out.d_gamma_dot += c_s * r.dI_dg;
  out.d_p += c_s * r.dI_dp;
  return out;
}

TemperatureCoefficient GranularRheology::vibration_temperature(double p, double A, double f) const {
  const double pe = std::max(p, pressure_floor_);
  const auto s = groups(pe, A, f);
  // Theta_v(Gamma, f_tilde, A_tilde): Gamma ~ 1/p.
  const auto v = temperature_law().bulk_temperature(s);
  TemperatureCoefficient out;
  out.value = v.value;
  out.d_p = p < pressure_floor_ ? 0.0 : v.d_Gamma * (-s.Gamma / pe) + v.d_p_tilde / material_.E;
  return out;
}

TemperatureCoefficient GranularRheology::wall_temperature(double p, double A, double f) const {
  const auto& law = temperature_law();
  const double pe = std::max(p, pressure_floor_);
  const auto s = groups(pe, A, f);
  const auto w = law.wall_temperature(s);
  TemperatureCoefficient out;
  out.value = w.value;
  out.d_p = p < pressure_floor_ ? 0.0 : w.d_Gamma * (-s.Gamma / pe) + w.d_p_tilde / material_.E;
  return out;
}

double GranularRheology::diffusion_length() const {
  return temperature_law().parameters().diffusion_length * material_.d;
}

}  // namespace vibrheo::fem
