// The example records shipped in examples/records/: they are what the generators make, they read, and their
// analysis says what they were made to be.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <string>

#include "vibrheo/scenario/jibson2007.hpp"
#include "vibrheo/scenario/newmark.hpp"
#include "vibrheo/scenario/record_analysis.hpp"
#include "vibrheo/scenario/synthetic_record.hpp"

using namespace vibrheo;

namespace {

const std::string records = std::string(VIBRHEO_SOURCE_DIR) + "/examples/records/";

// The file and the generator agree sample by sample (the file prints shortest round-trip doubles; the margin
// covers a libm that rounds sin, log or exp differently in the last place).
void check_same(const scenario::AccelerationRecord& file, const scenario::AccelerationRecord& made) {
  REQUIRE(file.size() == made.size());
  const double scale = scenario::peak_ground_acceleration(made);
  for (std::size_t k = 0; k < file.size(); ++k) {
    CHECK(file.t[k] == Approx(made.t[k]).margin(1e-12));
    CHECK(file.a[k] == Approx(made.a[k]).margin(1e-9 * scale));
  }
}

}  // namespace

TEST_CASE("the shipped example records are the generators' output", "[scenario][examples]") {
  check_same(scenario::read_acceleration_record(records + "sine-burst-10hz.csv", "record"),
             scenario::make_sine_burst(scenario::SineBurst{}));
  check_same(scenario::read_acceleration_record(records + "kanai-tajimi-broadband.csv", "record"),
             scenario::make_kanai_tajimi_record(scenario::KanaiTajimiMotion{}));
}

TEST_CASE("the sine burst record has its stated peak and frequency", "[scenario][examples]") {
  const auto r = scenario::read_acceleration_record(records + "sine-burst-10hz.csv", "record");
  CHECK(scenario::peak_ground_acceleration(r) == Approx(0.3 * scenario::standard_gravity).epsilon(1e-9));
  const auto windows = scenario::estimate_per_window(r);
  REQUIRE(windows.size() == 5);
  for (std::size_t j = 1; j + 1 < windows.size(); ++j) CHECK(windows[j].f == Approx(10.0).epsilon(0.01));
  // The burst lies in the 8 Hz octave band (10 Hz is u = log2(10/8) = 0.32 octave above its centre: gain
  // cos^2(pi/2 u) = 0.765) and the 16 Hz one (u = -0.68: gain 0.235; the two add up to 1), nothing in the
  // bands further away.
  for (const auto& b : scenario::split_into_octave_bands(r)) {
    INFO("band " << b.f_centre << " Hz: a_peak " << b.a_peak);
    if (b.f_centre == 8.0) CHECK(b.a_peak == Approx(0.765 * 0.3 * scenario::standard_gravity).epsilon(0.03));
    if (b.f_centre == 16.0) CHECK(b.a_peak == Approx(0.235 * 0.3 * scenario::standard_gravity).epsilon(0.03));
    if (b.f_centre <= 2.0 || b.f_centre >= 32.0) CHECK(b.a_peak < 0.01 * 0.3 * scenario::standard_gravity);
  }
}

TEST_CASE("the broadband record is earthquake-like: its PGA and site band and a Newmark displacement in Jibson's band",
          "[scenario][examples]") {
  const scenario::KanaiTajimiMotion made;
  const auto r = scenario::read_acceleration_record(records + "kanai-tajimi-broadband.csv", "record");
  const double pga = scenario::peak_ground_acceleration(r);
  CHECK(pga == Approx(made.pga).epsilon(1e-9));
  // The strongest octave band lies within an octave of the Kanai-Tajimi site frequency.
  const auto bands = scenario::split_into_octave_bands(r);
  const auto strongest = *std::max_element(bands.begin(), bands.end(), [](const auto& a, const auto& b) { return a.a_peak < b.a_peak; });
  INFO("strongest band " << strongest.f_centre << " Hz");
  CHECK(strongest.f_centre >= made.site_frequency / 2.0);
  CHECK(strongest.f_centre <= made.site_frequency * 2.0);
  // Its content below 2 Hz, which a 1 s window cannot resolve, puts some windows' spectral peak at the search's
  // lower end (2 cycles a window), and they say so; the tonal burst's windows do not.
  const auto windows = scenario::estimate_per_window(r);
  CHECK(std::any_of(windows.begin(), windows.end(), [](const auto& w) { return w.frequency_at_limit; }));
  for (const auto& w : windows)
    if (w.frequency_at_limit) CHECK(w.f == Approx(2.0 / (w.t_end - w.t_start)));
  for (const auto& w : scenario::estimate_per_window(scenario::make_sine_burst(scenario::SineBurst{})))
    CHECK_FALSE(w.frequency_at_limit);
  // The Clough-Penzien high-pass keeps the ground velocity bounded: it ends small against its peak.
  const auto ground = scenario::integrate_record(r);
  CHECK(std::abs(ground.velocity.back()) < 0.2 * ground.peak_velocity);
  // Newmark displacements against Jibson's regression (fitted to 2270 real records) within 2 sigma, both ways.
  for (const double ratio : {0.2, 0.4, 0.6}) {
    const double a_c = ratio * pga;
    const double D = std::max(scenario::newmark_displacement(r, a_c).final_displacement,
                              scenario::newmark_displacement(r, a_c, scenario::Polarity::reversed).final_displacement);
    const auto band = scenario::jibson2007_displacement(a_c, pga, 2.0);
    INFO("a_c/PGA = " << ratio << ": Newmark " << D << " m, Jibson " << band.median << " m [" << band.lower << ", "
                      << band.upper << "]");
    CHECK(D > band.lower);
    CHECK(D < band.upper);
  }
}
