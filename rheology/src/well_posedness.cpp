#include "vibrheo/rheology/well_posedness.hpp"

#include <cmath>

#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::rheology {

double well_posedness_indicator(double mu, double n) {
  const double m = 1.0 - 0.5 * n;
  return 4.0 * n * n - 4.0 * n + mu * mu * m * m;
}

double well_posedness_indicator(double mu_s, const MuOfILaw& rate_law, double I) {
  const double mu = mu_s + rate_law.mu(I) - rate_law.mu_s();
  const double slope = rate_law.dmu_dI(I);
  const double n = (mu > 0.0 && std::isfinite(slope)) ? I * slope / mu : 0.0;
  return well_posedness_indicator(mu, n);
}

BarkerGrayBranch BarkerGrayBranch::joined_at(double I_1N, double mu_1N, double alpha) {
  BarkerGrayBranch b;
  b.alpha = alpha;
  b.I_1N = I_1N;
  b.mu_1N = mu_1N;
  // ln A_minus = ln I_1N + alpha / mu_1N^2, kept in logs: exp(alpha / mu_1N^2) overflows once mu_1N < ~0.04,
  // which a curve weakened to mu_s ~ 0 reaches (the branch then came out as mu = 0 with a zero tangent).
  b.log_A_minus = std::log(I_1N) + alpha / (mu_1N * mu_1N);
  return b;
}

double BarkerGrayBranch::mu(double I) const {
  if (I <= 0.0) return 0.0;
  return std::sqrt(alpha / (log_A_minus - std::log(I)));
}

double BarkerGrayBranch::dmu_dI(double I) const {
  if (I <= 0.0) return 0.0;
  const double L = log_A_minus - std::log(I);
  return mu(I) / (2.0 * I * L);
}

std::optional<BarkerGrayBranch> barker_gray_branch(double mu_s, const MuOfILaw& rate_law, double alpha) {
  require_in_interval("alpha", alpha, 0.0, false, 2.0, false);
  // C(I) > 0 as I -> 0 (n -> 0, C -> mu_s^2). Scan log10 I upwards for the first sign change, then bisect
  // in log I to round-off: the branch's continuity constant depends on I_1N exponentially.
  auto C = [&](double log_I) { return well_posedness_indicator(mu_s, rate_law, std::exp(log_I)); };
  const double lo_end = std::log(1e-14), hi_end = std::log(10.0);
  const int scan = 160;
  double a = lo_end;
  if (!(C(a) > 0.0)) return std::nullopt;  // mu_s = 0 and a well-posed start: nothing to regularise
  std::optional<double> b;
  for (int k = 1; k <= scan; ++k) {
    const double x = lo_end + (hi_end - lo_end) * k / scan;
    if (C(x) < 0.0) {
      b = x;
      break;
    }
    a = x;
  }
  if (!b) return std::nullopt;
  double lo = a, hi = *b;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(1.0, std::abs(lo)); ++it) {
    const double mid = 0.5 * (lo + hi);
    (C(mid) > 0.0 ? lo : hi) = mid;
  }
  const double I_1N = std::exp(0.5 * (lo + hi));
  return BarkerGrayBranch::joined_at(I_1N, mu_s + rate_law.mu(I_1N) - rate_law.mu_s(), alpha);
}

}  // namespace vibrheo::rheology
