#include "vibrheo/calibration/fit_figures.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <limits>
#include <stdexcept>

#include "group_key.hpp"
#include "vibrheo/rheology/order_statistics.hpp"

namespace vibrheo::calibration {

namespace {

// n points from lo to hi, equally spaced in log10; none for bounds that are not 0 < lo <= hi (finite) or n < 2
// (a curve not drawn rather than a fit's output lost).
std::vector<double> log_grid(double lo, double hi, std::size_t n) {
  if (!(lo > 0.0) || !(hi >= lo) || !std::isfinite(hi) || n < 2) return {};
  std::vector<double> x(n);
  const double a = std::log10(lo), b = std::log10(hi);
  for (std::size_t i = 0; i < n; ++i) x[i] = std::pow(10.0, a + (b - a) * static_cast<double>(i) / static_cast<double>(n - 1));
  return x;
}

// The value of a fitted parameter, or nothing when the data do not determine it.
std::optional<double> determined(const LeastSquaresResult& f, const std::string& name) {
  for (const auto& p : f.parameters)
    if (p.name == name) return p.identifiable ? std::optional<double>(p.value) : std::nullopt;
  return std::nullopt;
}

const SigmoidFit* sigmoid_of(const std::vector<SigmoidFit>& sigmoids, double p_tilde, double e_n) {
  for (const auto& s : sigmoids)
    if (pressure_group_key(s.p_tilde, s.e_n) == pressure_group_key(p_tilde, e_n)) return &s;
  return nullptr;
}

}  // namespace

double sigmoid_read_through_gates(double mu_min, double mu_s0, double open) {
  return 1.0 - (1.0 - mu_min / mu_s0) / open;
}

std::vector<RunStaticPart> run_static_parts(const Dataset& dataset, const Calibration& c) {
  std::vector<RunStaticPart> out;
  out.reserve(dataset.rows.size());
  for (const auto& r : dataset.rows) {
    RunStaticPart p{r.name, "", r.mu - rate_part(c.rate, c.mu_s0, inertial_number(r)), c.mu_s0, false};
    if (!is_unvibrated(r) && r.A_tilde > 0.0 && r.p_tilde > 0.0)  // fit_staged's scans
      p.scan = std::to_string(decade_key(r.p_tilde)) + "/" + std::to_string(restitution_key(r.e_n)) + "/" +
               std::to_string(decade_key(r.A_tilde));
    if (const auto* g = group_normaliser(c.mu_s0_by_group, r); g && g->mu_s0 > 0.0) {
      p.mu_s0 = g->mu_s0;
      p.own_mu_s0 = true;
    }
    out.push_back(p);
  }
  return out;
}

std::vector<MinimumReading> minimum_readings(const Calibration& c) {
  std::vector<MinimumReading> out;
  out.reserve(c.minima.size());
  for (const auto& m : c.minima) {
    MinimumReading r;
    const double mu0 = m.mu_s0 > 0.0 ? m.mu_s0 : c.mu_s0;  // fit_sigmoid's normaliser
    const double open = std::clamp(m.open, 0.0, 1.0);
    r.ratio = m.mu_min / mu0;
    r.ratio_stderr = m.stderr_ / mu0;
    if (open > min_readable_opening) {
      r.S = sigmoid_read_through_gates(m.mu_min, mu0, open);
      r.S_stderr = r.ratio_stderr / open;
    }
    if (const auto* s = sigmoid_of(c.sigmoids, m.p_tilde, m.e_n); s && s->identifiable)
      r.model = gated_sigmoid_mu_min(std::log10(m.A_tilde * m.A_tilde), s->fit.parameters[0].value, mu0, open);
    out.push_back(r);
  }
  return out;
}

Curve mu_of_I_curve(const Dataset& dataset, const Calibration& c, const std::string& form, std::size_t n) {
  const std::optional<LeastSquaresResult>* fit = form == "power" ? &c.mu_of_I.power : form == "jfp" ? &c.mu_of_I.jfp : nullptr;
  if (!fit || !*fit) return {};
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const auto& r : dataset.rows)
    if (const double I = inertial_number(r); is_unvibrated(r) && I > 0.0) {
      lo = std::min(lo, I);
      hi = std::max(hi, I);
    }
  const auto mu_s = determined(**fit, "mu_s");
  if (!(hi > 0.0) || !mu_s) return {};
  rheology::RatePart rate;
  if (form == "power") {
    const auto b = determined(**fit, "b"), a = determined(**fit, "a");
    if (!b || !a) return {};
    rate = {"power", *b, *a, 0.0, 1.0};
  } else {
    const auto mu_2 = determined(**fit, "mu_2"), log10_I_0 = determined(**fit, "log10_I_0");
    if (!mu_2 || !log10_I_0) return {};
    rate = {"jfp", 0.0, 1.0, *mu_2, std::pow(10.0, *log10_I_0)};
  }
  Curve out;
  out.x = log_grid(lo / std::pow(10.0, 0.3), hi * std::pow(10.0, 0.3), n);
  for (double I : out.x) out.y.push_back(*mu_s + rate_part(rate, *mu_s, I));
  return out;
}

std::vector<SigmoidDrawing> sigmoid_drawings(const Calibration& c, std::size_t n) {
  std::vector<SigmoidDrawing> out;
  for (const auto& s : c.sigmoids) {
    SigmoidDrawing d;
    std::vector<double> A2, mu0;
    for (const auto& m : c.minima)
      if (pressure_group_key(m.p_tilde, m.e_n) == pressure_group_key(s.p_tilde, s.e_n)) {
        A2.push_back(m.A_tilde * m.A_tilde);
        mu0.push_back(m.mu_s0 > 0.0 ? m.mu_s0 : c.mu_s0);
      }
    if (!mu0.empty()) d.mu_s0 = rheology::median(mu0);
    if (s.identifiable && !A2.empty()) {
      // S itself: the model with mu_s0 = 1 and the gates open.
      const double star = s.fit.parameters[0].value;
      const double lo = std::min(std::log10(*std::min_element(A2.begin(), A2.end())), star) - 1.0;
      const double hi = std::max(std::log10(*std::max_element(A2.begin(), A2.end())), star) + 1.0;
      d.S.x = log_grid(std::pow(10.0, lo), std::pow(10.0, hi), n);
      for (double x : d.S.x) d.S.y.push_back(sigmoid_mu_min(std::log10(x), star, 1.0));
    }
    out.push_back(std::move(d));
  }
  return out;
}

std::vector<Curve> restitution_curves(const Calibration& c, std::size_t n) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const auto& s : c.sigmoids) {
    lo = std::min(lo, s.p_tilde);
    hi = std::max(hi, s.p_tilde);
  }
  std::vector<Curve> out;
  for (const auto& r : c.by_en) {
    Curve curve;
    if (r.identifiable && hi > 0.0) {
      curve.x = log_grid(lo / std::sqrt(10.0), hi * std::sqrt(10.0), n);
      for (double p : curve.x) curve.y.push_back(std::pow(10.0, r.log10_C + r.beta * std::log10(p)));
    }
    out.push_back(std::move(curve));
  }
  return out;
}

std::vector<LocalBeta> local_betas(const std::vector<SigmoidFit>& sigmoids) {
  constexpr double z = 1.96;  // the A*^2 intervals' normal quantile, as their half-width is read
  std::map<long long, std::vector<const SigmoidFit*>> by_en;
  for (const auto& s : sigmoids) {
    const auto& e = s.fit.parameters.at(0);
    if (s.identifiable && e.ci_lo && e.ci_hi) by_en[restitution_key(s.e_n)].push_back(&s);
  }
  std::vector<LocalBeta> out;
  for (auto& [key, fits] : by_en) {
    std::sort(fits.begin(), fits.end(), [](const SigmoidFit* a, const SigmoidFit* b) { return a->p_tilde < b->p_tilde; });
    for (std::size_t k = 0; k + 1 < fits.size(); ++k) {
      const auto& a = fits[k]->fit.parameters[0];
      const auto& b = fits[k + 1]->fit.parameters[0];
      const double dx = std::log10(fits[k + 1]->p_tilde) - std::log10(fits[k]->p_tilde);
      const double slope = (b.value - a.value) / dx;
      const double se_a = (*a.ci_hi - *a.ci_lo) / (2.0 * z), se_b = (*b.ci_hi - *b.ci_lo) / (2.0 * z);
      const double half = z * std::hypot(se_a, se_b) / dx;
      out.push_back({fits[k]->e_n, fits[k]->p_tilde, fits[k + 1]->p_tilde, slope, slope - half, slope + half});
    }
  }
  return out;
}

double sigmoid_point(double x_half, double S) {
  if (!(S > 0.0 && S < 1.0)) throw std::invalid_argument("sigmoid_point: S must lie in (0, 1)");
  return x_half * std::pow(10.0, std::atanh(1.0 - 2.0 * S));
}

}  // namespace vibrheo::calibration
