// The harnesses of the law file (JSON) and the sweep file (TOML): each feeds the bytes to the parser as the
// file's text, lets the documented input errors out to run_harness(), and on an accepted input checks what the
// parser promises about it, throwing Finding when a promise is broken. Needs rheology and calibration only.
#include <cmath>
#include <string>

#include "fuzz_harness.hpp"
#include "vibrheo/calibration/sweep_design.hpp"
#include "vibrheo/rheology/law_file.hpp"
#include "vibrheo/rheology/temperature_law.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::fuzz {

// The law file: parse_law_json either refuses the text (InputError) or returns parameters that validate().
// Promised for an accepted law: to_law_json writes it, and the written text reads back to parameters that
// write the same text (the law file round-trips); the law builds a VibrationLaw (no throw: its parameters
// validated) and evaluates at a few states, inside and outside its envelope, without a crash or UB.
// A temperature law (form "temperature") is read by its own parser, with the same promises, and evaluated: its
// friction, inverse, profile and a cell's friction.
void temperature_law_file(const std::string& text) {
  const auto P = rheology::parse_temperature_law_json(text, "fuzz.json");
  const std::string written = rheology::to_temperature_law_json(P);
  rheology::TemperatureLawParameters back;
  try {
    back = rheology::parse_temperature_law_json(written, "written");
  } catch (const std::exception& e) {
    throw Finding(std::string("law_file: an accepted temperature law does not read back: ") + e.what());
  }
  if (rheology::to_temperature_law_json(back) != written)
    throw Finding("law_file: an accepted temperature law reads back to different parameters");
  const rheology::TemperatureLaw law(P);
  for (const double Gamma : {0.0, 3.0, 1e3})
    for (const double f_tilde : {1e-3, 0.5, 5.0}) {
      const rheology::VibrationState s{Gamma, f_tilde, 0.1, 1e-3, 0.5};
      const double mu = law.cell_friction(s, 1e-3, 20.0);
      if (!(mu >= 0.0) || !std::isfinite(mu)) throw Finding("law_file: a temperature law's cell friction is not a finite mu >= 0");
      (void)law.I_of_mu(0.5 * mu, law.profile(s, 1e-3, 20.0).at(0.0), 1e-3);
    }
}

void law_file(Bytes input) {
  const std::string text = as_text(input);
  if (rheology::law_file_kind(text, "fuzz.json") == "temperature") return temperature_law_file(text);
  const auto P = rheology::parse_law_json(text, "fuzz.json");
  const std::string written = rheology::to_law_json(P);
  rheology::VibrationLawParameters back;
  try {
    back = rheology::parse_law_json(written, "written");
  } catch (const std::exception& e) {
    throw Finding(std::string("law_file: an accepted law does not read back from to_law_json: ") + e.what());
  }
  if (rheology::to_law_json(back) != written)
    throw Finding("law_file: an accepted law reads back from to_law_json to different parameters");
  const rheology::VibrationLaw law(P);
  for (const double Gamma : {0.0, 0.5, 3.0, 1e3})
    for (const double f_tilde : {1e-4, 0.2, 2.0})
      for (const double e_n : {0.05, 0.5, 1.0}) {
        rheology::VibrationState s;
        s.Gamma = Gamma;
        s.f_tilde = f_tilde;
        s.A_tilde = 0.1;
        s.p_tilde = 1e-3;
        s.e_n = e_n;
        (void)law.mu(1e-3, s);
        (void)law.weakens(s);
        (void)law.outside_envelope(s, 1e-3);
      }
}

// The sweep file: parse_sweep refuses (InputError) or expands the design. Promised for an accepted design: at
// least one run; every run has a stable name (run_name of its configuration, which it was given), a
// description and a canonical text (checked on the first 64 runs: the reference sweep has 400); every scan's
// runs and block exist and have a coverage.
void sweep_file(Bytes input) {
  const auto d = calibration::parse_sweep(as_text(input), settings().sweep_origin);
  if (d.runs.empty()) throw Finding("sweep_file: an accepted design has no runs");
  for (std::size_t k = 0; k < d.runs.size() && k < 64; ++k) {
    const auto& run = d.runs[k];
    if (calibration::run_name(run.config) != run.name)
      throw Finding("sweep_file: a run's name is not run_name() of its configuration: " + run.name);
    (void)calibration::describe(run);
    (void)calibration::canonical_text(run.config);
  }
  for (const auto& scan : d.scans) {
    if (scan.block >= d.blocks.size()) throw Finding("sweep_file: a scan names a block that does not exist");
    for (const auto i : scan.runs)
      if (i >= d.runs.size()) throw Finding("sweep_file: a scan names a run that does not exist");
    (void)calibration::scan_coverage(d, scan);
  }
}

}  // namespace vibrheo::fuzz
