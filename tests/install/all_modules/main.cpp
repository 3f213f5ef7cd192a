// Links every vibrheo library and uses, in each, a source file that needs the library's private dependencies:
// HDF5 (the run record), Highway (SIMD dispatch), threads (the worker count), NLopt (least squares), deal.II
// (the 1D layer), fmt (the field report).  Prints one line per module and the imported vibrheo::vibrheo.
#include <cstdio>
#include <string>

#include "vibrheo/calibration/least_squares.hpp"
#include "vibrheo/dem/contact_model.hpp"
#include "vibrheo/dem/run_record.hpp"
#include "vibrheo/dem/simulation.hpp"
#include "vibrheo/fem/layer_1d.hpp"
#include "vibrheo/rheology/scenario.hpp"
#include "vibrheo/scenario/field_report.hpp"

namespace {
// Stored in and read back from a volatile pointer, so that the compiler keeps the reference to `f` (and the
// linker must resolve it, with everything its source file needs).
template <class F>
bool keep(F* f) {
  static F* volatile sink = nullptr;
  sink = f;
  return sink != nullptr;
}
}  // namespace

int main() {
  std::printf("rheology: A = %g m\n", vibrheo::rheology::paper_example_inputs().A);
  std::printf("dem: code version %s, SIMD %s, %d worker(s) for 1000 particles\n",
              vibrheo::dem::code_version().c_str(), vibrheo::dem::simd_instruction_set().c_str(),
              vibrheo::dem::auto_threads(1000));
  std::printf("calibration: t(0.975, 10) = %.4f\n", vibrheo::calibration::student_t_quantile(0.975, 10.0));
  std::printf("fem: %s\n", keep(&vibrheo::fem::bagnold_velocity) ? "linked" : "?");
  std::printf("scenario: %s\n", keep(&vibrheo::scenario::field_summary_json) ? "linked" : "?");
  std::printf("vibrheo::vibrheo: %s\n", VIBRHEO_EXE);
  return 0;
}
