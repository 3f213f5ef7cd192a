// A program of another project, built against an installed vibrheo (examples/consumer/README.md).
//
// With vibrheo::rheology: the paper's field example (a 10 Hz, 1 mm wave in 0.1 mm quartz grains at 0.25 MPa)
// through the library's default law (the reference calibration built into it), its dimensionless groups and the verdicts of Dijksman, Melosh and the law.
// With vibrheo::scenario: Newmark's rigid sliding block on a slope with FS = 1.2 and a 30 degree angle under a
// 10 Hz sine burst of 0.3 g, beside Jibson's (2007) regression for the same critical acceleration ratio.
#include <cmath>
#include <cstdio>
#include <exception>
#include <numbers>

#include "vibrheo/rheology/law_file.hpp"
#include "vibrheo/rheology/scenario.hpp"
#include "vibrheo/rheology/vibration_law.hpp"
#include "vibrheo/scenario/jibson2007.hpp"
#include "vibrheo/scenario/newmark.hpp"
#include "vibrheo/scenario/synthetic_record.hpp"

namespace {

const char* verdict(bool weakened) { return weakened ? "WEAKENED" : "not weakened"; }

void field_example() {
  namespace rh = vibrheo::rheology;
  const rh::VibrationLaw law(rh::default_law());
  const rh::ScenarioPoint point = rh::evaluate_scenario(rh::paper_example_inputs(), law);
  const rh::DimensionlessGroups& g = point.groups;

  std::printf("law: %s\n", rh::law_origin("").c_str());
  std::printf("groups: p_tilde = %.4g, A_tilde = %.4g, Gamma = %.4g, f_tilde = %.4g, A_tilde^2/p_tilde = %.4g, "
              "Melosh ratio = %.4g, e_n = %.4g\n",
              g.p_tilde, g.A_tilde, g.Gamma, g.f_tilde, g.A2_over_p, g.melosh_ratio, g.e_n);
  std::printf("verdicts: Dijksman %s, Melosh %s, vibrheo law %s (mu_s/mu_s0 = %.3f)\n",
              verdict(point.verdicts.dijksman), verdict(point.verdicts.melosh), verdict(point.verdicts.vibrheo),
              point.weakening.value);
  std::printf("outside the law's validity envelope: %zu group(s)\n", point.envelope_notes.size());
}

void sliding_block() {
  namespace sc = vibrheo::scenario;
  sc::SineBurst burst;  // 10 Hz, 0.3 g, 4 s
  const sc::AccelerationRecord record = sc::make_sine_burst(burst);
  const double a_c = sc::critical_acceleration(1.2, 30.0 * std::numbers::pi / 180.0);
  const double a_max = sc::peak_ground_acceleration(record);
  const sc::NewmarkResult newmark = sc::newmark_displacement(record, a_c);
  const sc::JibsonEstimate jibson = sc::jibson2007_displacement(a_c, a_max);

  std::printf("newmark: a_c = %.4g m/s^2, a_max = %.4g m/s^2, D = %.4g m in %zu episode(s)\n", a_c, a_max,
              newmark.final_displacement, newmark.sliding_episodes);
  std::printf("jibson 2007: D_n = %.4g m (1 sigma: %.4g - %.4g m)\n", jibson.median, jibson.lower, jibson.upper);
}

}  // namespace

int main() {
  try {
    std::printf("vibrheo consumer: the paper's field example\n");
    field_example();
    sliding_block();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vibrheo_consumer: %s\n", e.what());
    return 1;
  }
}
