// Writes the example acceleration records of examples/records/ from the generators of synthetic_record.hpp
// with their default parameters (the test "the shipped example records are the generators' output" checks that
// the files and the generators agree).
//   cmake --build BUILD --target vibrheo_make_example_records
//   BUILD/scenario/vibrheo_make_example_records examples/records
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "vibrheo/scenario/acceleration_record.hpp"
#include "vibrheo/scenario/synthetic_record.hpp"

namespace {

std::vector<std::string> header(const std::string& what, std::vector<std::string> parameters) {
  std::vector<std::string> lines = {what,
                                    "made by vibrheo::scenario (scenario/src/synthetic_record.cpp) through "
                                    "scenario/tools/make_example_records.cpp; docs/scenarios.md",
                                    "columns: time [s], ground acceleration [m/s^2] (slope-parallel, positive downslope "
                                    "when used for a slope)"};
  for (auto& p : parameters) lines.push_back("  " + p);
  return lines;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "examples/records";
  try {
    using namespace vibrheo::scenario;
    const SineBurst burst;
    write_acceleration_record(dir + "/sine-burst-10hz.csv", make_sine_burst(burst),
                              header("Synthetic record: a 10 Hz sine burst of 0.3 g, tapered", burst.describe()));
    const KanaiTajimiMotion kt;
    write_acceleration_record(dir + "/kanai-tajimi-broadband.csv", make_kanai_tajimi_record(kt),
                              header("Synthetic record: a broadband accelerogram of 0.35 g (Kanai-Tajimi, firm soil)",
                                     kt.describe()));
    std::cout << "wrote " << dir << "/sine-burst-10hz.csv and " << dir << "/kanai-tajimi-broadband.csv\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
