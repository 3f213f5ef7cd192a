// Newmark's rigid sliding block against closed forms: a rectangular pulse, a sinusoid, no sliding below a_c;
// the critical acceleration and the infinite slope's factor of safety.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/scenario/newmark.hpp"

using namespace vibrheo;
using std::numbers::pi;

namespace {

// A rectangular pulse of a_p on [t0, t0 + T] sampled at dt (t0 = m dt, T = 2 m dt), 0 elsewhere on [0, t_end].
scenario::AccelerationRecord rectangular_pulse(double a_p, double t0, double T, double t_end, int m) {
  const double dt = t0 / m;
  scenario::AccelerationRecord r;
  const auto n = static_cast<int>(std::llround(t_end / dt));
  const int first = m, last = static_cast<int>(std::llround((t0 + T) / dt));
  for (int k = 0; k <= n; ++k) {
    r.t.push_back(k * dt);
    r.a.push_back(k >= first && k <= last ? a_p : 0.0);
  }
  return r;
}

}  // namespace

TEST_CASE("a rectangular pulse slides the block by the closed form and converges as dt goes to 0",
          "[scenario][newmark]") {
  // The closed form. During the pulse (0 < s < T) the block slides with relative acceleration a_p - a_c from
  // rest: v(T) = (a_p - a_c) T and D_1 = (a_p - a_c) T^2 / 2. After it the ground is at rest and the block
  // decelerates at a_c until v = 0, after v(T) / a_c, sliding D_2 = v(T)^2 / (2 a_c) = (a_p - a_c)^2 T^2 / (2 a_c).
  // D = D_1 + D_2 = (a_p - a_c) T^2 / 2 [1 + (a_p - a_c) / a_c] = (a_p - a_c) T^2 / 2 (a_p / a_c), and the block
  // slides for T + (a_p - a_c) T / a_c = T a_p / a_c.
  const double a_p = 3.0, a_c = 1.0, t0 = 0.1, T = 0.2;
  const double D_exact = (a_p - a_c) * T * T / 2.0 * (a_p / a_c);
  const double sliding_exact = T * a_p / a_c;
  // The sampled pulse is linear between samples: its edges are ramps one step wide, so it carries up to one
  // step dt more of a_p than the rectangle. D grows with the pulse's length at dD/dT = (a_p - a_c)(a_p / a_c) T
  // and the sliding time at a_p / a_c, so the integration (exact for the sampled signal) lies above the closed
  // form by at most those times dt, and converges to it at first order: halving dt halves the error.
  double previous_error = 0.0;
  for (int m : {10, 20, 40, 80, 160}) {
    const double dt = t0 / m;
    const auto result = scenario::newmark_displacement(rectangular_pulse(a_p, t0, T, 1.0, m), a_c);
    const double error = result.final_displacement - D_exact;
    INFO("dt = " << dt << " s: D = " << result.final_displacement << " m (exact " << D_exact << "), error "
                 << error << ", sliding " << result.sliding_time << " s");
    CHECK(result.sliding_episodes == 1);
    CHECK(error > 0.0);
    CHECK(error <= (a_p - a_c) * (a_p / a_c) * T * dt);
    CHECK(result.sliding_time >= sliding_exact);
    CHECK(result.sliding_time - sliding_exact <= (a_p / a_c) * dt);
    if (previous_error > 0.0) CHECK(previous_error / error == Approx(2.0).epsilon(0.05));
    previous_error = error;
    if (m == 160) CHECK(result.final_displacement == Approx(D_exact).epsilon(6e-3));
    // The history: v >= 0, D never decreases, the block at rest again at the end.
    for (std::size_t k = 1; k < result.t.size(); ++k) {
      CHECK(result.velocity[k] >= 0.0);
      CHECK(result.displacement[k] >= result.displacement[k - 1]);
    }
    CHECK(result.velocity.back() == 0.0);
    CHECK(result.displacement.back() == result.final_displacement);
  }
}

TEST_CASE("a block still sliding at the record's end runs out as if the ground were at rest", "[scenario][newmark]") {
  // The pulse's block stops at 0.1 + 0.6 s: a record cut at 0.4 s (zeros after it implied) gives the same.
  const auto full = scenario::newmark_displacement(rectangular_pulse(3.0, 0.1, 0.2, 1.0, 40), 1.0);
  const auto cut = scenario::newmark_displacement(rectangular_pulse(3.0, 0.1, 0.2, 0.4, 40), 1.0);
  CHECK(cut.final_displacement == Approx(full.final_displacement).epsilon(1e-12));
  CHECK(cut.sliding_time == Approx(full.sliding_time).epsilon(1e-12));
  CHECK(cut.t.size() == static_cast<std::size_t>(std::llround(0.4 / 0.0025)) + 2);  // the record plus the stop
  CHECK(cut.t.back() == Approx(0.1 + full.sliding_time).margin(0.0025));  // start (within a step of 0.1 s) + sliding
}

TEST_CASE("a sinusoid slides the block once a cycle by the semi-analytic displacement", "[scenario][newmark]") {
  // a(t) = a_m sin(w t) for 3 cycles, then rest. The block starts where a = a_c, w t_1 = asin(a_c / a_m), with
  //   v(t) = (a_m / w)(cos w t_1 - cos w t) - a_c (t - t_1)
  // until v(t_2) = 0 (found here by bisection); each cycle slides
  //   D_cycle = int_{t_1}^{t_2} v dt = (a_m / w) cos(w t_1)(t_2 - t_1) - (a_m / w^2)(sin w t_2 - sin w t_1) - a_c (t_2 - t_1)^2 / 2,
  // the same each cycle as long as the block stops before a rises through a_c again (t_2 < t_1 + 1/f) and, in
  // the last cycle, before the sine ends (t_2 < 1/f).
  const double a_m = 2.0, a_c = 1.0, f = 2.0, w = 2.0 * pi * f;
  const double t1 = std::asin(a_c / a_m) / w;
  auto v = [&](double t) { return a_m / w * (std::cos(w * t1) - std::cos(w * t)) - a_c * (t - t1); };
  double lo = (pi - std::asin(a_c / a_m)) / w, hi = t1 + 1.0 / f;  // v > 0 where a falls back to a_c; v < 0 a cycle on
  REQUIRE(v(lo) > 0.0);
  REQUIRE(v(hi) < 0.0);
  for (int i = 0; i < 200; ++i) (v(0.5 * (lo + hi)) > 0.0 ? lo : hi) = 0.5 * (lo + hi);
  const double t2 = 0.5 * (lo + hi);
  REQUIRE(t2 < 1.0 / f);
  const double D_cycle = a_m / w * std::cos(w * t1) * (t2 - t1) - a_m / (w * w) * (std::sin(w * t2) - std::sin(w * t1)) -
                         a_c * (t2 - t1) * (t2 - t1) / 2.0;
  double previous_error = 0.0;
  for (double dt : {2e-3, 1e-3, 5e-4}) {
    scenario::AccelerationRecord r;
    for (int k = 0; k * dt <= 2.0 + 1e-12; ++k) {
      const double t = k * dt;
      r.t.push_back(t);
      r.a.push_back(t <= 3.0 / f ? a_m * std::sin(w * t) : 0.0);
    }
    const auto result = scenario::newmark_displacement(r, a_c);
    const double error = std::abs(result.final_displacement - 3.0 * D_cycle);
    INFO("dt = " << dt << ": D = " << result.final_displacement << " m, semi-analytic " << 3.0 * D_cycle << " m");
    CHECK(result.sliding_episodes == 3);
    CHECK(result.final_displacement == Approx(3.0 * D_cycle).epsilon(5e-4));
    CHECK(result.sliding_time == Approx(3.0 * (t2 - t1)).epsilon(5e-4));
    // A smooth signal interpolated linearly: second order.
    if (previous_error > 0.0) CHECK(previous_error / error > 3.0);
    previous_error = error;
  }
}

TEST_CASE("below the critical acceleration the block does not move and polarity picks the sliding direction",
          "[scenario][newmark]") {
  scenario::AccelerationRecord r;
  for (int k = 0; k <= 2000; ++k) {
    r.t.push_back(k * 1e-3);
    r.a.push_back(0.9 * std::sin(2.0 * pi * 3.0 * k * 1e-3));
  }
  const auto still = scenario::newmark_displacement(r, 1.0);
  CHECK(still.final_displacement == 0.0);
  CHECK(still.sliding_time == 0.0);
  CHECK(still.sliding_episodes == 0);
  // A pulse upslope (negative) slides the block only with the record's polarity reversed.
  auto up = rectangular_pulse(-3.0, 0.1, 0.2, 1.0, 40);
  CHECK(scenario::newmark_displacement(up, 1.0).final_displacement == 0.0);
  const auto reversed = scenario::newmark_displacement(up, 1.0, scenario::Polarity::reversed);
  const auto down = scenario::newmark_displacement(rectangular_pulse(3.0, 0.1, 0.2, 1.0, 40), 1.0);
  CHECK(reversed.final_displacement == Approx(down.final_displacement));
  CHECK_THROWS_WITH(scenario::newmark_displacement(r, 0.0), Catch::Contains("a_c"));
  auto unordered = r;
  std::swap(unordered.t[5], unordered.t[6]);
  CHECK_THROWS_WITH(scenario::newmark_displacement(unordered, 1.0, scenario::Polarity::as_recorded, "slope.record"),
                    Catch::Contains("slope.record") && Catch::Contains("sample 7"));
}

TEST_CASE("the critical acceleration follows from the infinite slope's factor of safety", "[scenario][newmark]") {
  const double g = scenario::standard_gravity;
  const double theta = 30.0 * pi / 180.0;
  // Dry and cohesionless: FS = tan(phi) / tan(theta), whatever the depth and density.
  scenario::InfiniteSlope slope;
  slope.angle = theta;
  slope.friction_coefficient = 0.7;
  CHECK(scenario::factor_of_safety(slope) == Approx(0.7 / std::tan(theta)));
  slope.depth = 7.0;
  slope.density = 1500.0;
  CHECK(scenario::factor_of_safety(slope) == Approx(0.7 / std::tan(theta)));
  const double fs = scenario::factor_of_safety(slope);
  CHECK(scenario::critical_acceleration(fs, theta) == Approx((0.7 / std::tan(theta) - 1.0) * g * 0.5));
  // Cohesion adds c / tau; pore pressure equal to the normal stress leaves the cohesion alone.
  slope.cohesion = 5e3;
  const double tau = slope.density * g * slope.depth * std::sin(theta) * std::cos(theta);
  const double sigma_n = slope.density * g * slope.depth * std::cos(theta) * std::cos(theta);
  CHECK(scenario::factor_of_safety(slope) == Approx(5e3 / tau + 0.7 / std::tan(theta)));
  slope.pore_pressure = sigma_n;
  CHECK(scenario::factor_of_safety(slope) == Approx(5e3 / tau));
  slope.pore_pressure = 1.01 * sigma_n;
  CHECK_THROWS_WITH(scenario::factor_of_safety(slope), Catch::Contains("slope.pore_pressure"));
  slope.pore_pressure = 0.0;
  slope.angle = 0.0;
  CHECK_THROWS_WITH(scenario::factor_of_safety(slope), Catch::Contains("slope.angle"));
  // FS <= 1: the slope fails statically, no critical acceleration.
  CHECK_THROWS_WITH(scenario::critical_acceleration(1.0, theta), Catch::Contains("FS") && Catch::Contains("> 1"));
  CHECK_THROWS_WITH(scenario::critical_acceleration(1.5, 0.0), Catch::Contains("theta"));
}
