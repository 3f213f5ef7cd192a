// The continuum law at a point: viscosity and its derivatives against finite differences, with and without
// shaking, for both regularisations; the no-shaking path is the unvibrated law.
#include <catch2/catch.hpp>
#include <cmath>

#include "vibrheo/fem/granular_rheology.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"

using namespace vibrheo;

namespace {

const rheology::VibrationLaw& paper_law() {
  static const rheology::VibrationLaw law(rheology::VibrationLawParameters::paper_figures());
  return law;
}

// Central differences of eta and mu at (gamma_dot, p, A, f) = c, steps 1e-6 of gamma_dot and of p.
struct Differences {
  double deta_dg, deta_dp, dmu_dp;
};
Differences central_differences(const fem::GranularRheology& r, const double (&c)[4]) {
  const double hg = 1e-6 * c[0], hp = 1e-6 * c[1];
  const auto gp = r.viscosity(c[0] + hg, c[1], c[2], c[3]), gm = r.viscosity(c[0] - hg, c[1], c[2], c[3]);
  const auto pp = r.viscosity(c[0], c[1] + hp, c[2], c[3]), pm = r.viscosity(c[0], c[1] - hp, c[2], c[3]);
  return {(gp.eta - gm.eta) / (2 * hg), (pp.eta - pm.eta) / (2 * hp), (pp.mu - pm.mu) / (2 * hp)};
}

}  // namespace

TEST_CASE("viscosity derivatives match finite differences, shaken or not, for both regularisations",
          "[fem][rheology]") {
  for (const auto kind : {fem::RegularisationKind::bercovier_engelman, fem::RegularisationKind::viscosity_cap}) {
    fem::Regularisation reg;
    reg.kind = kind;
    reg.lambda = 1e-3;
    reg.eta_max = 1e4;
    const fem::GranularRheology r(paper_law(), fem::GrainMaterial{}, reg);
    // (gamma_dot, p, A, f): a slow and a fast flow, unshaken and shaken at Gamma of order 1 - 10.
    const double cases[][4] = {{0.5, 800.0, 0.0, 0.0}, {20.0, 300.0, 0.0, 0.0}, {0.5, 800.0, 1e-4, 500.0},
                               {5.0, 200.0, 2e-4, 300.0}, {1e-2, 1500.0, 1e-4, 800.0}};
    for (const auto& c : cases) {
      INFO("regularisation " << static_cast<int>(kind) << ", gamma_dot " << c[0] << ", p " << c[1] << ", A " << c[2]);
      const auto v = r.viscosity(c[0], c[1], c[2], c[3]);
      const auto [deta_dg, deta_dp, dmu_dp] = central_differences(r, c);
      CHECK(v.d_eta_d_gamma_dot == Approx(deta_dg).epsilon(1e-5));
      CHECK(v.d_eta_d_p == Approx(deta_dp).epsilon(1e-5));
      CHECK(v.d_mu_d_p == Approx(dmu_dp).epsilon(1e-5).margin(1e-12));
      CHECK(v.tangent == Approx(v.eta + c[0] * v.d_eta_d_gamma_dot));
      if (c[2] > 0.0) CHECK(v.mu_s_ratio < 1.0);  // these shaken states do weaken
    }
  }
}

TEST_CASE("without shaking the viscosity is the unvibrated mu(I) law, and eta stays finite at rest", "[fem][rheology]") {
  fem::Regularisation reg;
  reg.lambda = 1e-6;
  const fem::GranularRheology r(paper_law(), fem::GrainMaterial{}, reg);
  const auto v = r.viscosity(2.0, 1000.0, 0.0, 0.0);
  const double I = 2.0 * 1e-3 * std::sqrt(2500.0 / 1000.0);
  CHECK(v.I == Approx(I).epsilon(1e-9));
  CHECK(v.mu == Approx(paper_law().rate_law().mu(I)).epsilon(1e-12));
  CHECK(v.Gamma == 0.0);
  const auto rest = r.viscosity(0.0, 1000.0, 0.0, 0.0);
  CHECK(std::isfinite(rest.eta));
  CHECK(rest.eta == Approx(0.12 * 1000.0 / 1e-6).epsilon(1e-3));  // mu_s p / lambda
  // A free surface: p = 0 is floored, not NaN.
  const auto top = r.viscosity(1.0, 0.0, 1e-4, 100.0);
  CHECK(std::isfinite(top.eta));
  CHECK(std::isfinite(top.tangent));
}

TEST_CASE("bad material and shaking inputs name their key", "[fem][rheology]") {
  fem::GrainMaterial m;
  m.phi = 0.9;
  CHECK_THROWS_WITH(m.validate(), Catch::Contains("material.phi"));
  m = fem::GrainMaterial{};
  m.e_n = 1.5;
  CHECK_THROWS_WITH(m.validate(), Catch::Contains("material.e_n"));
  fem::GroundMotion g;
  g.A = -1.0;
  CHECK_THROWS_WITH(g.validate(), Catch::Contains("shaking.A"));
  CHECK_THROWS_WITH(fem::Regularisation::kind_from_name("papanastasiou", "numerics.regularisation"),
                    Catch::Contains("numerics.regularisation") && Catch::Contains("bercovier_engelman"));
}

TEST_CASE("Barker-Gray partial regularisation: well posed below I_1N, derivatives exact, shaken or not",
          "[fem][rheology]") {
  fem::Regularisation bg;
  bg.kind = fem::RegularisationKind::barker_gray;
  bg.lambda = 1e-8;
  fem::Regularisation be = bg;
  be.kind = fem::RegularisationKind::bercovier_engelman;
  const fem::GranularRheology r(paper_law(), fem::GrainMaterial{}, bg), plain(paper_law(), fem::GrainMaterial{}, be);
  // (gamma_dot, p, A, f): creeping points (I ~ 1e-7 - 1e-9, below the join), unshaken and moderately
  // weakened (mu_s/mu_s0 ~ 0.8), and one fast point above the join. (A strongly weakened curve, mu_s ->
  // 0, is well posed down to I ~ 1e-14 and needs no branch.)
  const double cases[][4] = {{1e-4, 800.0, 0.0, 0.0}, {1e-6, 300.0, 0.0, 0.0}, {1e-4, 200.0, 1e-4, 100.0},
                             {1e-5, 200.0, 1e-5, 300.0}, {5.0, 800.0, 0.0, 0.0}};
  for (const auto& c : cases) {
    INFO("gamma_dot " << c[0] << ", p " << c[1] << ", A " << c[2]);
    const auto v = r.viscosity(c[0], c[1], c[2], c[3]);
    const auto w = plain.viscosity(c[0], c[1], c[2], c[3]);
    const bool slow = c[0] < 1.0;
    CHECK(v.regularised_branch == slow);
    if (c[2] > 0.0) CHECK(v.mu_s_ratio < 0.9);
    if (slow) {
      CHECK(v.well_posedness < 0.0);  // the branch is well posed ...
      CHECK(w.well_posedness > 0.0);  // ... where the plain law is not
      CHECK(v.mu < w.mu);             // and creeps below the yield value
    } else {
      CHECK(v.mu == Approx(w.mu).epsilon(1e-14));  // above the join the law is untouched
    }
    const auto [deta_dg, deta_dp, dmu_dp] = central_differences(r, c);
    CHECK(v.d_eta_d_gamma_dot == Approx(deta_dg).epsilon(1e-5));
    CHECK(v.d_mu_d_p == Approx(dmu_dp).epsilon(1e-4).margin(1e-12));
    CHECK(v.d_eta_d_p == Approx(deta_dp).epsilon(1e-4));
  }
  fem::Regularisation bad = bg;
  bad.alpha = 2.5;
  CHECK_THROWS_AS(fem::GranularRheology(paper_law(), fem::GrainMaterial{}, bad), rheology::InputError);
}

TEST_CASE("viscosity derivatives match finite differences for the default law's JFP rate part", "[fem][rheology]") {
  // The library's default law (the reference calibration) has a JFP rate part, saturating at mu_2, where the
  // paper-figures law has a power law: the same derivative checks, for every regularisation, slow and fast,
  // shaken or not.
  const rheology::VibrationLaw law(rheology::default_law());
  for (const auto kind : {fem::RegularisationKind::bercovier_engelman, fem::RegularisationKind::viscosity_cap,
                          fem::RegularisationKind::barker_gray}) {
    fem::Regularisation reg;
    reg.kind = kind;
    reg.lambda = kind == fem::RegularisationKind::barker_gray ? 1e-8 : 1e-3;
    reg.eta_max = 1e4;
    const fem::GranularRheology r(law, fem::GrainMaterial{}, reg);
    const double cases[][4] = {{0.5, 800.0, 0.0, 0.0},  {20.0, 300.0, 0.0, 0.0}, {0.5, 800.0, 1e-4, 500.0},
                               {5.0, 200.0, 2e-4, 300.0}, {1e-2, 1500.0, 1e-4, 800.0}, {1e-4, 800.0, 0.0, 0.0},
                               {1e-4, 200.0, 1e-4, 100.0}, {200.0, 50.0, 0.0, 0.0}};
    for (const auto& c : cases) {
      INFO("regularisation " << static_cast<int>(kind) << ", gamma_dot " << c[0] << ", p " << c[1] << ", A " << c[2]);
      const auto v = r.viscosity(c[0], c[1], c[2], c[3]);
      const auto [deta_dg, deta_dp, dmu_dp] = central_differences(r, c);
      CHECK(v.d_eta_d_gamma_dot == Approx(deta_dg).epsilon(1e-5));
      CHECK(v.d_eta_d_p == Approx(deta_dp).epsilon(1e-4));
      CHECK(v.d_mu_d_p == Approx(dmu_dp).epsilon(1e-4).margin(1e-12));
      CHECK(v.tangent > 0.0);
    }
  }
}
