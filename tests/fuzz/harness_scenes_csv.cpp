// The harnesses of the FEM scene and the field scene (TOML), the acceleration record and the FEM's ground-motion
// series (CSV). Each feeds the bytes to the parser as the file's text (the CSV readers take a path: the bytes are
// written to a scratch file first), lets the documented input errors out to run_harness(), and on an accepted
// input checks what the parser promises about it, throwing Finding when a promise is broken. Needs the fem and
// scenario libraries (deal.II).
#include <cmath>
#include <string>

#include "fuzz_harness.hpp"
#include "vibrheo/fem/granular_rheology.hpp"
#include "vibrheo/fem/scene.hpp"
#include "vibrheo/scenario/acceleration_record.hpp"
#include "vibrheo/scenario/field_scenario.hpp"

namespace vibrheo::fuzz {

// The FEM scene: parse_scene refuses (InputError; a ground-motion file it names is read, and refused the same
// way) or returns a scene that validated. Nothing more is promised; the scene's law is not loaded (a law file
// is a path, which the law_file harness covers).
void fem_scene(Bytes input) {
  const auto scene = fem::parse_scene(as_text(input), settings().fem_scene_origin);
  (void)scene.two_dimensional();
}

// The field scene: parse_field_scene refuses (InputError) or returns a scene; promised: it validates (the
// parser ends with validate(), which must then not throw again) and names a record exactly when it has one.
void field_scene(Bytes input) {
  const auto scene = scenario::parse_field_scene(as_text(input), settings().field_scene_origin);
  try {
    scene.validate();
  } catch (const std::exception& e) {
    throw Finding(std::string("field_scene: an accepted scene does not validate: ") + e.what());
  }
  if (scene.has_record() == scene.record_resolved.empty())
    throw Finding("field_scene: record and record_resolved disagree");
}

// The acceleration record (CSV t,a): read_acceleration_record on the bytes as a file, strictly (a non-uniform
// record refused) and with resampling. Promised for an accepted record: AccelerationRecord::validate() passes
// (paired columns, at least minimum_record_samples, finite values, strictly increasing times, uniform within
// the tolerance asked). Its peak and integrals are computed (no crash, no UB); they are not required finite: the
// reader accepts any finite acceleration, and 1e308 m/s^2 integrates to infinity.
void acceleration_record(Bytes input) {
  const std::string path = write_scratch_file("record.csv", input);
  for (const bool resample : {false, true}) {
    scenario::RecordReadOptions options;
    options.resample_non_uniform = resample;
    scenario::AccelerationRecord r;
    try {
      r = scenario::read_acceleration_record(path, "motion.record", options);
    } catch (const std::invalid_argument&) {
      continue;  // refused: try the other option
    }
    try {
      r.validate("motion.record", true, options.sampling_tolerance);
    } catch (const std::exception& e) {
      throw Finding(std::string("acceleration_record: an accepted record (resample ") + (resample ? "on" : "off") +
                    ") does not validate: " + e.what());
    }
    (void)scenario::peak_ground_acceleration(r);
    (void)scenario::integrate_record(r);
  }
}

// The FEM's ground-motion series (CSV t_s,A_m,f_Hz): fem::read_ground_motion_record on the bytes as a file.
// Promised for an accepted series: three columns of one length, at least two rows, strictly increasing finite
// times, finite A and f >= 0; its first and last shaking times lie within the series.
void ground_motion_series(Bytes input) {
  const std::string path = write_scratch_file("series.csv", input);
  fem::GroundMotion m;
  fem::read_ground_motion_record(path, "shaking.file", m);
  const auto n = m.record_t.size();
  if (n < 2 || m.record_A.size() != n || m.record_f.size() != n)
    throw Finding("ground_motion_series: an accepted series has fewer than two rows or columns of different lengths");
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(m.record_t[k]) || !std::isfinite(m.record_A[k]) || !std::isfinite(m.record_f[k]) ||
        m.record_A[k] < 0.0 || m.record_f[k] < 0.0 || (k > 0 && !(m.record_t[k] > m.record_t[k - 1])))
      throw Finding("ground_motion_series: an accepted series has a bad row " + std::to_string(k + 1));
  }
  const double first = m.first_on(), last = m.last_on();
  if (!(first >= m.record_t.front() && last <= m.record_t.back()))
    throw Finding("ground_motion_series: first_on/last_on outside the series");
  for (const double t : {m.record_t.front(), 0.5 * (m.record_t.front() + m.record_t.back()), m.record_t.back()}) {
    (void)m.active(t);
    (void)m.amplitude_at(t, 1.0);
    (void)m.frequency_at(t);
  }
}

}  // namespace vibrheo::fuzz
