#include "vibrheo/rheology/temperature_law.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::rheology {

namespace {
constexpr double infinity = std::numeric_limits<double>::infinity();
}  // namespace

void TemperatureLawParameters::validate() const {
  require_in_interval("mu_s0", mu_s0, 0.0, false, 2.0, true);
  require_positive("mu_s0_pressure.p_tilde_c", mu_s0_p_tilde_c);
  require_in_interval("mu_s0_pressure.exponent", mu_s0_exponent, 0.0, false, 10.0, true);
  make_rate_law(rate, 0.0);  // validates the rate part
  require_positive("weakening.Theta_scale", Theta_scale);
  require_positive("weakening.I_c", I_c);
  // n >= 1 keeps dW/dTheta finite at Theta = 0 (C^1).
  require_in_interval("weakening.exponent", weakening_exponent, 1.0, true, 10.0, true);
  require_in_interval("heat.diffusion_length", diffusion_length, 0.0, false, 100.0, true);
  require_non_negative("heat.shear_temperature", shear_temperature);
  require_positive("wall.c0", wall_c0);
  require_in_interval("wall.en_slope", wall_en_slope, -20.0, true, 20.0, true);
  require_in_interval("wall.V2_exponent", wall_V2_exponent, 0.0, false, 3.0, true);
  // Theta_w ~ A_tilde^(a_V + 2 a_A) as A -> 0 at fixed f: it must vanish and grow with the amplitude.
  require_in_interval("wall.A2p_exponent", wall_A2p_exponent, -wall_V2_exponent / 2.0, false, 3.0, true);
  require_positive("wall.f_tilde", wall_f_tilde);
  // Theta_w ~ f_tilde^(2 a_V - q) as f -> infinity at fixed A: no heating above the elastic frequency.
  if (!(wall_f_exponent > 2.0 * wall_V2_exponent && wall_f_exponent <= 20.0))
    throw InputError("wall.f_exponent", "got " + format_number(wall_f_exponent) + "; allowed: (2 wall.V2_exponent = " +
                                            format_number(2.0 * wall_V2_exponent) + ", 20] (no heating as f_tilde -> infinity)");
  require_non_negative("bulk.c", bulk_c);
  require_positive("bulk.f_tilde", bulk_f_tilde);
  envelope.validate();
  require_in_interval("weakened_below", weakened_below, 0.0, false, 1.0, false);
}

// ------------------------------------------------------------ the profile
double TemperatureProfile::at(double z) const {
  // cosh((H - z)/ell) / cosh(H/ell) written with decaying exponentials only (no overflow for H >> ell).
  const double a = z / ell, b = (H - z) / ell, h = H / ell;
  return Theta_b + Theta_w * std::exp(-a) * (1.0 + std::exp(-2.0 * b)) / (1.0 + std::exp(-2.0 * h));
}

double TemperatureProfile::mean(double z0, double z1) const {
  if (!(z1 > z0)) return at(z0);
  // integral of cosh((H - z)/ell) over [z0, z1] = ell [sinh((H - z0)/ell) - sinh((H - z1)/ell)], over cosh(H/ell).
  const double h = H / ell;
  auto sinh_over_cosh_h = [&](double z) {
    const double b = (H - z) / ell;
    return (std::exp(b - h) - std::exp(-b - h)) / (1.0 + std::exp(-2.0 * h));
  };
  return Theta_b + Theta_w * ell * (sinh_over_cosh_h(z0) - sinh_over_cosh_h(z1)) / (z1 - z0);
}

// ------------------------------------------------------------ the law
TemperatureLaw::TemperatureLaw(TemperatureLawParameters parameters) : parameters_(std::move(parameters)) {
  parameters_.validate();
  rate_law_ = make_rate_law(parameters_.rate, 0.0);
  power_rate_ = parameters_.rate.form == "power";
}

double TemperatureLaw::static_friction(double p_tilde) const {
  const auto& P = parameters_;
  return P.mu_s0 / (1.0 + std::pow(p_tilde / P.mu_s0_p_tilde_c, P.mu_s0_exponent));
}

double TemperatureLaw::unvibrated(double I, double p_tilde) const {
  return static_friction(p_tilde) + rate_law_->mu(std::max(I, 0.0));
}

TemperatureLaw::StaticPart TemperatureLaw::static_part(double p_tilde) const {
  const auto& P = parameters_;
  const double q = std::pow(p_tilde / P.mu_s0_p_tilde_c, P.mu_s0_exponent);
  StaticPart s;
  s.mu_s = P.mu_s0 / (1.0 + q);
  s.d_p_tilde = p_tilde > 0.0 ? -P.mu_s0 * P.mu_s0_exponent * q / (p_tilde * (1.0 + q) * (1.0 + q)) : 0.0;
  return s;
}

LocalFriction TemperatureLaw::mu(double I, double Theta, double p_tilde) const {
  return mu_with(I, Theta, static_part(p_tilde));
}

LocalFriction TemperatureLaw::mu_with(double I, double Theta, const StaticPart& s) const {
  const auto& P = parameters_;
  I = std::max(I, 0.0);
  Theta = std::max(Theta, 0.0);
  // mu_0 = mu_s0(p) + r(I); the power law's r and r' share one pow.
  double r = 0.0, dr = 0.0;
  if (power_rate_) {
    if (I > 0.0) {
      r = P.rate.b * std::pow(I, P.rate.a);
      dr = P.rate.a * r / I;
    } else {
      dr = P.rate.a < 1.0 ? infinity : (P.rate.a == 1.0 ? P.rate.b : 0.0);
    }
  } else {
    r = rate_law_->mu(I);
    dr = rate_law_->dmu_dI(I);
  }
  const double M = s.mu_s + r;
  // W = 1/(1 + X^n), X = Theta / [K (I + I_c)]
  const double n = P.weakening_exponent;
  const double scale = P.Theta_scale * (I + P.I_c);
  const double X = Theta / scale;
  const double Xn = X > 0.0 ? std::pow(X, n) : 0.0;
  const double Xn1 = X > 0.0 ? Xn / X : (n == 1.0 ? 1.0 : 0.0);  // X^(n-1)
  const double W = 1.0 / (1.0 + Xn);
  const double dW_dX = -n * Xn1 * W * W;
  LocalFriction out;
  out.value = M * W;
  out.d_Theta = M * dW_dX / scale;
  out.d_I = (dr == infinity ? infinity : dr * W) + M * dW_dX * (-X / (I + P.I_c));
  out.d_p_tilde = s.d_p_tilde * W;
  return out;
}

double TemperatureLaw::I_of_mu(double target, double Theta, double p_tilde) const {
  return invert(target, Theta, static_part(p_tilde), -1.0);
}

double TemperatureLaw::invert(double target, double Theta, const StaticPart& s, double hint) const {
  if (!(target > mu_with(0.0, Theta, s).value)) return 0.0;
  // mu(I, Theta) increases with I: bracket (from the hint when there is one), then Newton steps kept inside the
  // bracket (bisection otherwise).
  double lo = 0.0, hi = 0.0;
  if (hint > 0.0 && std::isfinite(hint)) {
    if (mu_with(hint, Theta, s).value < target) {
      lo = hint;
      hi = 1.5 * hint;
    } else {
      hi = hint;
      lo = mu_with(hint / 1.5, Theta, s).value < target ? hint / 1.5 : 0.0;
    }
  } else {
    hi = std::max(rate_law_->I_of_mu(std::max(target - s.mu_s, 0.0)), 1e-12);
    if (!std::isfinite(hi)) hi = 1.0;
  }
  while (mu_with(hi, Theta, s).value < target) {
    lo = hi;
    hi *= 4.0;
    if (hi > 1e6) return infinity;
  }
  double I = hint > lo && hint < hi ? hint : 0.5 * (lo + hi);
  for (int it = 0; it < 100; ++it) {
    const LocalFriction m = mu_with(I, Theta, s);
    const double f = m.value - target;
    if (f > 0.0) hi = I; else lo = I;
    if (hi - lo <= 1e-13 * hi || f == 0.0) break;
    double next = m.d_I > 0.0 && std::isfinite(m.d_I) ? I - f / m.d_I : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = lo > 0.0 ? std::sqrt(lo * hi) : 0.5 * (lo + hi);
    if (std::abs(next - I) <= 1e-14 * hi) { I = next; break; }
    I = next;
  }
  return I;
}

WallValue TemperatureLaw::wall_temperature(const VibrationState& s) const {
  const auto& P = parameters_;
  WallValue out;
  if (!(s.Gamma > 0.0 && s.A_tilde > 0.0 && s.f_tilde > 0.0 && s.p_tilde > 0.0)) return out;
  const double V2 = s.Gamma * s.A_tilde, A2p = s.A_tilde * s.A_tilde / s.p_tilde;
  const double g = std::pow(s.f_tilde / P.wall_f_tilde, P.wall_f_exponent);
  const double value = P.wall_c0 * std::exp(P.wall_en_slope * s.e_n) * std::pow(V2, P.wall_V2_exponent) *
                       std::pow(A2p, P.wall_A2p_exponent) / (1.0 + g);
  out.value = value;
  // ln Theta_w = ln c0 + k e_n + a_V (ln Gamma + ln A) + a_A (2 ln A - ln p) - ln(1 + (f/f_w)^q)
  out.d_Gamma = value * P.wall_V2_exponent / s.Gamma;
  out.d_A_tilde = value * (P.wall_V2_exponent + 2.0 * P.wall_A2p_exponent) / s.A_tilde;
  out.d_p_tilde = -value * P.wall_A2p_exponent / s.p_tilde;
  out.d_e_n = value * P.wall_en_slope;
  out.d_f_tilde = -value * P.wall_f_exponent * g / (s.f_tilde * (1.0 + g));
  return out;
}

WallValue TemperatureLaw::bulk_temperature(const VibrationState& s) const {
  const auto& P = parameters_;
  WallValue out;
  if (!(s.Gamma > 0.0 && s.A_tilde > 0.0 && s.f_tilde > 0.0) || P.bulk_c == 0.0) return out;
  // Theta_v = c_v V2 / [1 + (f/f_v)^4]: the fourth power makes it vanish as f -> infinity at fixed A (V2 ~ f^2).
  const double V2 = s.Gamma * s.A_tilde;
  const double g = std::pow(s.f_tilde / P.bulk_f_tilde, 4.0);
  const double value = P.bulk_c * V2 / (1.0 + g);
  out.value = value;
  out.d_Gamma = value / s.Gamma;
  out.d_A_tilde = value / s.A_tilde;
  out.d_f_tilde = -value * 4.0 * g / (s.f_tilde * (1.0 + g));
  return out;
}

TemperatureProfile TemperatureLaw::profile(const VibrationState& s, double I_mean, double H) const {
  TemperatureProfile p;
  p.H = H;
  p.ell = parameters_.diffusion_length;
  p.Theta_b = shear_temperature(I_mean) + bulk_temperature(s).value;
  p.Theta_w = wall_temperature(s).value;
  return p;
}

double TemperatureLaw::cell_friction(double I_mean, double H, double p_tilde, const std::vector<double>& z,
                                     const std::vector<double>& width, const std::vector<double>& Theta) const {
  if (z.size() != width.size() || z.size() != Theta.size() || z.empty())
    throw std::invalid_argument("TemperatureLaw::cell_friction: z, width and Theta must have one equal, non-zero length");
  const double v = I_mean * H;
  // g(mu) = sum_i width_i I(mu, Theta_i) - v grows with mu; g'(mu) = sum_i width_i / (dmu/dI)(I_i, Theta_i) over the
  // pieces that flow. Newton steps kept inside a bracket (bisection otherwise).
  const StaticPart s = static_part(p_tilde);
  std::vector<double> rates(z.size(), -1.0);  // each piece's last rate: the next inversion starts there
  auto residual = [&](double m, double& slope) {
    double sum = 0.0;
    slope = 0.0;
    for (std::size_t i = 0; i < z.size(); ++i) {
      const double I = invert(m, Theta[i], s, rates[i]);
      rates[i] = I > 0.0 ? I : -1.0;
      if (!std::isfinite(I)) return infinity;
      sum += width[i] * I;
      if (I > 0.0) {
        const double d = mu_with(I, Theta[i], s).d_I;
        if (d > 0.0 && std::isfinite(d)) slope += width[i] / d;
      }
    }
    return sum - v;
  };
  // At mu_0(I_mean H / sum(width)) every piece shears at least that fast (W <= 1): the root lies below.
  double width_sum = 0.0;
  for (double w : width) width_sum += w;
  double lo = 0.0, hi = unvibrated(I_mean * H / width_sum, p_tilde);
  double m = 0.5 * hi;
  for (int it = 0; it < 100; ++it) {
    double slope = 0.0;
    const double g = residual(m, slope);
    (g > 0.0 ? hi : lo) = m;
    if (hi - lo <= 1e-10 * hi || g == 0.0) break;
    double next = slope > 0.0 && std::isfinite(g) ? m - g / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - m) <= 1e-12 * hi) {
      m = next;
      break;
    }
    m = next;
  }
  return m;
}

double TemperatureLaw::cell_friction(const VibrationState& s, double I_mean, double H) const {
  const TemperatureProfile p = profile(s, I_mean, H);
  // Pieces d/20 wide at the vibrated wall, growing by 10 % up to one d: the boundary layer is ~ell thick.
  std::vector<double> z, width, Theta;
  double z0 = 0.0, w = std::min(0.05 * p.ell, 0.05);
  while (z0 < H) {
    const double z1 = std::min(z0 + w, H);
    z.push_back(0.5 * (z0 + z1));
    width.push_back(z1 - z0);
    Theta.push_back(p.mean(z0, z1));
    z0 = z1;
    w = std::min(w * 1.1, 1.0);
  }
  return cell_friction(I_mean, H, s.p_tilde, z, width, Theta);
}

}  // namespace vibrheo::rheology
