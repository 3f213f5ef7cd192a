// The table of every harness (the mutation driver's --harness NAME and --list). The libFuzzer targets do not
// link it: each calls its own harness, so that one that needs neither deal.II nor the scenario library builds
// without them (scripts/fuzz.sh).
#include "fuzz_harness.hpp"

namespace vibrheo::fuzz {

const std::vector<Harness>& harnesses() {
  static const std::vector<Harness> all{
      {"law_file", "rheology::parse_law_json (parse_temperature_law_json for a temperature law); an accepted law "
                   "writes and reads back to the same text, builds its law and evaluates it",
       InputKind::text, &law_file},
      {"sweep_file", "calibration::parse_sweep; every run of an accepted design has a name, a description and a "
                     "canonical text, every scan a coverage",
       InputKind::text, &sweep_file},
      {"fem_scene", "fem::parse_scene (the TOML of `vibrheo fem`, ground-motion files it names included)",
       InputKind::text, &fem_scene},
      {"field_scene", "scenario::parse_field_scene (the TOML of `vibrheo run`); an accepted scene validates",
       InputKind::text, &field_scene},
      {"acceleration_record", "scenario::read_acceleration_record (CSV t,a), strict and resampling; an accepted "
                              "record validates (finite, increasing, uniform, >= 16 samples)",
       InputKind::text, &acceleration_record},
      {"ground_motion_series", "fem::read_ground_motion_record (CSV t_s,A_m,f_Hz); an accepted series has "
                               "increasing times and A, f >= 0",
       InputKind::text, &ground_motion_series},
      {"run_record_bytes", "dem::read_run_record and calibration::read_run_row on the bytes as an HDF5 file; no "
                           "HDF5 object is left open",
       InputKind::binary, &run_record_bytes},
      {"dataset_bytes", "calibration::read_dataset and dataset_hash on the bytes as an HDF5 file; no HDF5 object "
                        "is left open",
       InputKind::binary, &dataset_bytes},
      {"run_record_edits", "dem::read_run_record and calibration::read_run_row on a well-formed HDF5 run record "
                           "whose values, shapes, types and members the input edits",
       InputKind::hdf5_edits, &run_record_edits},
      {"dataset_edits", "calibration::read_dataset on a well-formed HDF5 dataset whose values, shapes, types and "
                        "members the input edits",
       InputKind::hdf5_edits, &dataset_edits},
  };
  return all;
}

const Harness* find_harness(std::string_view name) {
  for (const auto& h : harnesses())
    if (name == h.name) return &h;
  return nullptr;
}

}  // namespace vibrheo::fuzz
