// The analysis of a steady height profile: shear rate, the lower half's share of the velocity jump, and the
// exponential decay fit of the granular temperature (dem/profile_analysis.hpp).
#include <catch2/catch.hpp>
#include <cmath>

#include "vibrheo/dem/profile_analysis.hpp"

using vibrheo::dem::analyse_profile;
using vibrheo::dem::fit_exponential_decay;
using vibrheo::dem::HeightProfile;

namespace {

// A profile of `n` one-d bins with v_x = vx(z) and T = T(z), every bin holding grains.
template <class V, class T>
HeightProfile profile_of(std::size_t n, V vx, T temperature) {
  HeightProfile p;
  for (std::size_t k = 0; k < n; ++k) {
    const double z = static_cast<double>(k) + 0.5;
    p.z.push_back(z);
    p.grains.push_back(10.0);
    p.vx.push_back(vx(z));
    p.T.push_back(temperature(z));
    p.T_inst.push_back(0.5 * temperature(z));
    p.phi.push_back(0.6);
  }
  return p;
}

}  // namespace

TEST_CASE("the decay fit recovers a known length, level and excess through noise", "[profiles]") {
  std::vector<double> z, y;
  for (int k = 0; k < 60; ++k) {
    const double h = 0.5 + k;
    // 1 % deterministic noise of alternating sign.
    const double noise = 0.01 * ((k % 2) ? 1.0 : -1.0) * (0.3 + 2.0 * std::exp(-(h - 2.0) / 4.5));
    z.push_back(h);
    y.push_back(0.3 + 2.0 * std::exp(-(h - 2.0) / 4.5) + noise);
  }
  const auto fit = fit_exponential_decay(z, y, 2.0, 58.0);
  CHECK(fit.resolved);
  CHECK(fit.significant);
  CHECK(fit.length == Approx(4.5).epsilon(0.03));
  CHECK(fit.far == Approx(0.3).epsilon(0.03));
  CHECK(fit.excess == Approx(2.0).epsilon(0.03));
  CHECK(fit.points == 56);
}

TEST_CASE("a flat or rising profile has no resolved decay, and says why", "[profiles]") {
  std::vector<double> z, flat, rising;
  for (int k = 0; k < 30; ++k) {
    z.push_back(0.5 + k);
    flat.push_back(1.0 + 1e-3 * ((k % 3) - 1.0));
    rising.push_back(1.0 + 0.05 * k);
  }
  const auto f = fit_exponential_decay(z, flat, 2.0, 28.0);
  CHECK_FALSE(f.resolved);
  CHECK_FALSE(f.significant);
  CHECK_FALSE(f.note.empty());
  const auto r = fit_exponential_decay(z, rising, 2.0, 28.0);
  CHECK_FALSE(r.resolved);
  CHECK_FALSE(fit_exponential_decay(z, flat, 2.0, 4.0).resolved);  // too few bins
  // A sharp decay (0.4 d) on 1 d bins: significant, but shorter than a bin, so not resolved.
  std::vector<double> sharp;
  for (double h : z) sharp.push_back(1.0 + 5.0 * std::exp(-(h - 2.5) / 0.4));
  const auto s = fit_exponential_decay(z, sharp, 2.5, 28.0);
  CHECK(s.significant);
  CHECK_FALSE(s.resolved);
  CHECK(s.within_range);  // its length an upper bound
  CHECK_THAT(s.note, Catch::Contains("shorter than one bin"));
  CHECK_FALSE(f.within_range);
  // A slow decay (40 d) over a 26 d range: significant, but longer than half the range.
  std::vector<double> slow;
  for (double h : z) slow.push_back(1.0 + 5.0 * std::exp(-(h - 2.0) / 40.0));
  const auto l = fit_exponential_decay(z, slow, 2.0, 28.0);
  CHECK(l.significant);
  CHECK_FALSE(l.resolved);
  CHECK_FALSE(l.within_range);
}

TEST_CASE("uniform shear: the local rate is the mean rate and the lower half takes half the jump", "[profiles]") {
  const double H = 40.0, v_top = 0.04;  // gamma_dot = 1e-3
  const auto p = profile_of(40, [&](double z) { return v_top * z / H; }, [](double) { return 1e-6; });
  const auto a = analyse_profile(p, H, v_top);
  for (double g : a.gamma_dot) CHECK(g == Approx(1e-3).epsilon(1e-9));
  CHECK(a.lower_half_share == Approx(0.5).epsilon(1e-9));
}

TEST_CASE("shear localised at the vibrated wall: the lower half takes most of the jump, T decays", "[profiles]") {
  const double H = 80.0, v_top = 0.08;
  const auto p = profile_of(
      80, [&](double z) { return v_top * (1.0 - std::exp(-z / 5.0)) / (1.0 - std::exp(-H / 5.0)); },
      [](double z) { return 1e-6 + 1e-4 * std::exp(-z / 6.0); });
  const auto a = analyse_profile(p, H, v_top);
  CHECK(a.lower_half_share > 0.99);
  CHECK(a.gamma_dot[5] > 10.0 * a.gamma_dot[40]);
  CHECK(a.T_decay.resolved);
  CHECK(a.T_decay.length == Approx(6.0).epsilon(1e-3));
  CHECK(a.T_inst_decay.length == Approx(6.0).epsilon(1e-3));
  CHECK(a.fit_from == 2.0);
  CHECK(a.fit_to == 78.0);
}
