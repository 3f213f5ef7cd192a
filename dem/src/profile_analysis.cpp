#include "vibrheo/dem/profile_analysis.hpp"

#include "vibrheo/rheology/golden_section.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vibrheo::dem {

namespace {

struct LinearFit {
  double far = 0.0, excess = 0.0, sse = std::numeric_limits<double>::infinity();
};

// For a given length, y = far + excess * b(z) with b = exp(-(z - z0)/length) is linear in (far, excess):
// the normal equations of the two-column least-squares problem.
LinearFit fit_at_length(const std::vector<double>& z, const std::vector<double>& y, double z0, double length) {
  double n = 0, sb = 0, sbb = 0, sy = 0, sby = 0;
  for (std::size_t k = 0; k < z.size(); ++k) {
    const double b = std::exp(-(z[k] - z0) / length);
    n += 1;
    sb += b;
    sbb += b * b;
    sy += y[k];
    sby += b * y[k];
  }
  LinearFit f;
  const double det = n * sbb - sb * sb;
  if (!(std::abs(det) > 1e-14 * n * sbb)) return f;  // b constant over the range: no decay to fit
  f.excess = (n * sby - sb * sy) / det;
  f.far = (sy - f.excess * sb) / n;
  f.sse = 0.0;
  for (std::size_t k = 0; k < z.size(); ++k) {
    const double r = y[k] - f.far - f.excess * std::exp(-(z[k] - z0) / length);
    f.sse += r * r;
  }
  return f;
}

// v_x at height h, linear between bin centres (clamped to the end bins).
double interpolate(const std::vector<double>& z, const std::vector<double>& v, double h) {
  if (z.empty()) return 0.0;
  if (h <= z.front()) return v.front();
  if (h >= z.back()) return v.back();
  const auto it = std::upper_bound(z.begin(), z.end(), h);
  const std::size_t k = static_cast<std::size_t>(it - z.begin());
  const double t = (h - z[k - 1]) / (z[k] - z[k - 1]);
  return v[k - 1] + t * (v[k] - v[k - 1]);
}

}  // namespace

ExponentialDecay fit_exponential_decay(const std::vector<double>& z_all, const std::vector<double>& y_all,
                                       double z_min, double z_max) {
  ExponentialDecay out;
  std::vector<double> z, y;
  for (std::size_t k = 0; k < z_all.size() && k < y_all.size(); ++k)
    if (z_all[k] >= z_min && z_all[k] <= z_max && std::isfinite(y_all[k])) {
      z.push_back(z_all[k]);
      y.push_back(y_all[k]);
    }
  out.points = z.size();
  const double range = z_max - z_min;
  if (z.size() < 5 || !(range > 0.0)) {
    out.note = "fewer than 5 bins in the fitted range";
    return out;
  }
  // Coarse search over lengths from a tenth of a grain to ten ranges, then golden section around the best.
  const double lo = 0.1, hi = 10.0 * range;
  const int n_trial = 121;
  double best_length = lo;
  LinearFit best;
  for (int i = 0; i < n_trial; ++i) {
    const double length = lo * std::pow(hi / lo, static_cast<double>(i) / (n_trial - 1));
    const LinearFit f = fit_at_length(z, y, z_min, length);
    if (f.sse < best.sse) {
      best = f;
      best_length = length;
    }
  }
  const double step = std::pow(hi / lo, 1.0 / (n_trial - 1));
  const double refined = std::exp(rheology::golden_section_minimum(
      [&](double x) { return fit_at_length(z, y, z_min, std::exp(x)).sse; },
      std::log(std::max(lo, best_length / step)), std::log(std::min(hi, best_length * step)), 1e-6, 60));
  const LinearFit f = fit_at_length(z, y, z_min, refined);
  if (f.sse <= best.sse) {
    best = f;
    best_length = refined;
  }
  out.length = best_length;
  out.far = best.far;
  out.excess = best.excess;
  out.rms = std::sqrt(best.sse / static_cast<double>(z.size()));
  const double spacing = range / static_cast<double>(z.size() - 1);
  // Significant: the excess stands above three times the scatter at the second point too (one point alone
  // can always be fitted by a decay shorter than a bin).
  out.significant = best.excess > 0.0 && best.excess * std::exp(-spacing / best_length) > 3.0 * out.rms;
  out.within_range = out.significant && best_length < 0.5 * range;
  if (!(best.excess > 0.0))
    out.note = "no excess next to the wall (the profile does not fall away from it)";
  else if (!out.significant)
    out.note = "the excess next to the wall is within three times the fit's scatter past the first bin (no decay "
               "above the noise)";
  else if (!(best_length >= spacing))
    out.note = "the decay is shorter than one bin (not resolved by the profile)";
  else if (!(best_length < 0.5 * range))
    out.note = "the decay is longer than half the fitted range (not resolved by this cell)";
  else
    out.resolved = true;
  return out;
}

ProfileAnalysis analyse_profile(const HeightProfile& p, double H, double v_top, double wall_layer) {
  ProfileAnalysis a;
  const std::size_t n = p.z.size();
  a.gamma_dot.assign(n, 0.0);
  // Bins are kept only up to the last one holding grains: beyond the gap (the top wall's layer) nothing flows.
  std::size_t used = n;
  while (used > 0 && !(p.grains[used - 1] > 0.0)) --used;
  for (std::size_t k = 0; k < used; ++k) {
    // Central differences inside, one-sided at the ends.
    const std::size_t lo = k == 0 ? 0 : k - 1, hi = k + 1 < used ? k + 1 : k;
    if (hi > lo) a.gamma_dot[k] = (p.vx[hi] - p.vx[lo]) / (p.z[hi] - p.z[lo]);
  }
  const std::vector<double> z(p.z.begin(), p.z.begin() + static_cast<std::ptrdiff_t>(used));
  const std::vector<double> vx(p.vx.begin(), p.vx.begin() + static_cast<std::ptrdiff_t>(used));
  a.lower_half_share = v_top != 0.0 ? interpolate(z, vx, 0.5 * H) / v_top : 0.0;
  a.fit_from = wall_layer;
  a.fit_to = H - wall_layer;
  a.T_decay = fit_exponential_decay(p.z, p.T, a.fit_from, a.fit_to);
  a.T_inst_decay = fit_exponential_decay(p.z, p.T_inst, a.fit_from, a.fit_to);
  return a;
}

}  // namespace vibrheo::dem
