// The vibration amplitude and frequency taken from a record per window and per octave band, and their series
// driving fem::GroundMotion.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <utility>

#include "vibrheo/fem/granular_rheology.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/scenario/record_analysis.hpp"
#include "vibrheo/scenario/synthetic_record.hpp"
#include "test_support.hpp"

using namespace vibrheo;
using std::numbers::pi;

namespace {

template <class Signal>
scenario::AccelerationRecord sampled(Signal a, double duration, double dt) {
  scenario::AccelerationRecord r;
  const auto n = static_cast<std::size_t>(std::llround(duration / dt)) + 1;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    r.t.push_back(t);
    r.a.push_back(a(t));
  }
  return r;
}

// A Tukey taper of `ramp` seconds at both ends of [0, duration].
double taper(double t, double duration, double ramp) {
  const double s = std::min(t, duration - t);
  return s >= ramp ? 1.0 : 0.5 * (1.0 - std::cos(pi * std::max(0.0, s) / ramp));
}

}  // namespace

TEST_CASE("a pure sinusoid gives its amplitude and frequency in every window within 1 percent",
          "[scenario][analysis]") {
  // Frequencies off the FFT bins, one with only 3.3 cycles a window; a phase so that no window starts at 0.
  for (const double f : {7.3, 3.3, 23.7}) {
    const double a0 = 2.0;
    const auto record = sampled([&](double t) { return a0 * std::sin(2.0 * pi * f * t + 0.4); }, 10.0, 0.002);
    const auto windows = scenario::estimate_per_window(record);
    REQUIRE(windows.size() == 10);
    const double A_exact = a0 / std::pow(2.0 * pi * f, 2);
    for (const auto& w : windows) {
      INFO("f = " << f << " Hz, window [" << w.t_start << ", " << w.t_end << "]: f = " << w.f << ", a_peak = "
                  << w.a_peak << ", A = " << w.A);
      CHECK(w.f == Approx(f).epsilon(0.01));
      CHECK(w.a_peak == Approx(a0).epsilon(0.01));
      CHECK(w.A == Approx(A_exact).epsilon(0.01));
      CHECK(w.A == Approx(scenario::displacement_amplitude(w.a_peak, w.f)));
      CHECK_FALSE(w.frequency_at_limit);
    }
    CHECK(windows.front().t_start == record.t.front());
    CHECK(windows.back().t_end == record.t.back());
  }
  // A baseline offset and a weak tone above do not move the dominant frequency.
  const auto offset = sampled([](double t) { return 0.5 + 2.0 * std::sin(2.0 * pi * 7.3 * t) + 0.3 * std::sin(2.0 * pi * 31.0 * t); },
                              4.0, 0.002);
  for (const auto& w : scenario::estimate_per_window(offset)) CHECK(w.f == Approx(7.3).epsilon(0.01));
}

TEST_CASE("silent windows give no shaking and a fixed frequency overrides the spectral peak", "[scenario][analysis]") {
  scenario::SineBurst burst;
  burst.lead = 1.0;
  const auto record = scenario::make_sine_burst(burst);
  scenario::WindowOptions options;
  options.length = 0.5;
  const auto windows = scenario::estimate_per_window(record, options);
  REQUIRE(windows.size() == 11);  // 5.5 s in windows of 0.5 s
  for (int j : {0, 1}) {
    CHECK(windows[j].a_peak == 0.0);
    CHECK(windows[j].f == 0.0);
    CHECK(windows[j].A == 0.0);
  }
  CHECK(windows[4].f == Approx(10.0).epsilon(0.01));
  options.fixed_frequency = 12.5;
  const auto fixed = scenario::estimate_per_window(record, options);
  CHECK(fixed[0].f == 0.0);  // still silent
  CHECK(fixed[4].f == 12.5);
  CHECK(fixed[4].A == Approx(scenario::displacement_amplitude(fixed[4].a_peak, 12.5)));
}

TEST_CASE("window options out of range are refused by name", "[scenario][analysis]") {
  const auto record = scenario::make_sine_burst(scenario::SineBurst{});
  scenario::WindowOptions options;
  options.length = 0.0;
  CHECK_THROWS_WITH(scenario::estimate_per_window(record, options, "shaking.record"), Catch::Contains("shaking.record.window"));
  options.length = 0.02;  // 5 samples at 5 ms
  CHECK_THROWS_WITH(scenario::estimate_per_window(record, options), Catch::Contains("record.window") && Catch::Contains("at least 9"));
  options.length = 1.0;
  options.f_min = 20.0;
  options.f_max = 10.0;
  CHECK_THROWS_WITH(scenario::estimate_per_window(record, options), Catch::Contains("record.f_max"));
  scenario::BandOptions bands;
  bands.f_centre_min = 200.0;
  bands.f_centre_max = 400.0;  // above the Nyquist frequency's half (50 Hz)
  CHECK_THROWS_WITH(scenario::split_into_octave_bands(record, bands), Catch::Contains("record.bands") && Catch::Contains("fits"));
}

TEST_CASE("the octave bands split a two-tone signal into its two tones", "[scenario][analysis]") {
  // 1.0 m/s^2 at 2 Hz and 0.5 m/s^2 at 8 Hz, tapered over 2 s at both ends of 20 s: the 2 Hz and 8 Hz bands
  // (gain 1 at their centre) each hold one tone, the 4 Hz band between them (gain 0 one octave away) neither.
  const double duration = 20.0;
  const auto record = sampled(
      [&](double t) {
        return taper(t, duration, 2.0) * (1.0 * std::sin(2.0 * pi * 2.0 * t) + 0.5 * std::sin(2.0 * pi * 8.0 * t + 1.0));
      },
      duration, 0.005);
  const auto bands = scenario::split_into_octave_bands(record);
  REQUIRE(bands.size() == 7);  // 0.5, 1, ..., 32 Hz
  std::vector<double> sum(record.size(), 0.0);
  for (const auto& b : bands) {
    INFO("band " << b.f_centre << " Hz: a_peak " << b.a_peak);
    CHECK(b.f_lower == Approx(b.f_centre / std::sqrt(2.0)));
    CHECK(b.f_upper == Approx(b.f_centre * std::sqrt(2.0)));
    CHECK(b.A == Approx(scenario::displacement_amplitude(b.a_peak, b.f_centre)));
    if (b.f_centre == 2.0) {
      CHECK(b.a_peak == Approx(1.0).epsilon(0.01));
      CHECK(b.A == Approx(1.0 / std::pow(4.0 * pi, 2)).epsilon(0.01));
    } else if (b.f_centre == 8.0) {
      CHECK(b.a_peak == Approx(0.5).epsilon(0.01));
    } else {
      // Only the leakage of the tapers: ramps 2 s long widen each line by about 1/(2 s), a few percent of which
      // reaches past the gain's zero one octave away.
      CHECK(b.a_peak < 0.03);
    }
    for (std::size_t k = 0; k < sum.size(); ++k) sum[k] += b.signal.a[k];
  }
  // Adjacent gains add up to 1: the bands sum back to the record.
  double worst = 0.0;
  for (std::size_t k = 0; k < sum.size(); ++k) worst = std::max(worst, std::abs(sum[k] - record.a[k]));
  CHECK(worst < 0.01);
  // A band's series is its windowed peaks at its centre frequency.
  const auto series = scenario::band_shaking_series(bands[2], 1.0);
  REQUIRE(series.t.size() == 22);  // start, 20 window centres, end
  for (double f : series.f) CHECK(f == 2.0);
  CHECK(series.A[10] == Approx(1.0 / std::pow(4.0 * pi, 2)).epsilon(0.01));
}

TEST_CASE("a window series drives fem GroundMotion as its windows say and round-trips through the record file",
          "[scenario][analysis][fem]") {
  const auto record = scenario::make_sine_burst(scenario::SineBurst{});
  const auto windows = scenario::estimate_per_window(record);
  const auto series = scenario::shaking_series(windows);
  REQUIRE(series.t.size() == windows.size() + 2);
  fem::GroundMotion motion;
  scenario::fill_ground_motion(series, motion);
  REQUIRE(motion.has_record());
  for (const auto& w : windows) {
    CHECK(motion.amplitude_at(w.t_centre(), 0.0) == Approx(w.A));
    CHECK(motion.frequency_at(w.t_centre()) == Approx(w.f));
  }
  CHECK(motion.amplitude_at(record.t.front(), 0.0) == Approx(windows.front().A));
  CHECK(motion.amplitude_at(record.t.back() + 0.1, 0.0) == 0.0);  // no shaking after the record
  // The burst's full-amplitude windows: A = 0.3 g / (2 pi 10 Hz)^2.
  CHECK(windows[2].A == Approx(0.3 * scenario::standard_gravity / std::pow(20.0 * pi, 2)).epsilon(0.01));
  // Written in fem's record format, read by fem's reader: the same rows.
  const vibrheo::test::TempDir dir("vibrheo-record-analysis");
  const auto path = dir.file("series.csv");
  scenario::write_shaking_series(path, series, {"from a test"});
  fem::GroundMotion read;
  fem::read_ground_motion_record(path, "shaking.file", read);
  CHECK(read.record_t == series.t);
  CHECK(read.record_A == series.A);
  CHECK(read.record_f == series.f);
  // A series with a time out of order is refused by the FEM's key.
  auto bad = series;
  std::swap(bad.t[1], bad.t[2]);
  CHECK_THROWS_WITH(scenario::fill_ground_motion(bad, motion), Catch::Contains("shaking.file") && Catch::Contains("row 3"));
}
