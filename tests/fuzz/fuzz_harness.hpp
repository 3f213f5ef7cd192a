// The fuzz harnesses of vibrheo's input parsers, shared by the two drivers (docs/reliability.md, "Sanitizers
// and fuzzing"): the seeded random-mutation driver of the normal test suite (mutation_driver.cpp, one ctest per
// harness) and the libFuzzer targets (libfuzzer_main.cpp, built with clang in their own build folder).
//
// A harness takes arbitrary bytes and feeds them to one parser. What it may do, and what is a finding:
//   - the parser accepts the input, or refuses it with one of the documented error types: rheology::InputError,
//     std::invalid_argument, std::runtime_error (dem::h5::Error, toml and filesystem errors derive from it):
//     fine, the harness returns;
//   - any other exception (std::out_of_range, std::length_error, std::bad_alloc, a library's own exception type
//     that escaped, ...): a finding; run_harness() lets it out of the harness;
//   - a crash, an abort, a sanitizer report, a hang: a finding (the drivers report them);
//   - an accepted input that breaks a property the parser promises (e.g. a law file that does not read back
//     what it wrote, an acceleration record with a non-finite value, an HDF5 object left open): the harness
//     throws Finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace vibrheo::fuzz {

using Bytes = std::span<const std::uint8_t>;

/// A broken promise of an accepted input (not an input error): always a finding.
class Finding : public std::logic_error {
public:
  using std::logic_error::logic_error;
};

/// What a harness's seeds are: text files or binary files (which mutations suit them), and for the
/// structured HDF5 harnesses, which HDF5 files their edit scripts start from.
enum class InputKind { text, binary, hdf5_edits };

struct Harness {
  const char* name;         ///< e.g. "law_file": the ctest "fuzz: law_file ...", the libFuzzer target vibrheo_fuzz_law_file
  const char* what;         ///< one line: the parser and the checks
  InputKind kind;
  void (*run)(Bytes input); ///< throws only the documented input errors (swallowed by run_harness) or findings
};

/// Every harness, in a fixed order (harness_table.cpp: the mutation driver links it, the libFuzzer targets do not).
const std::vector<Harness>& harnesses();
/// The harness named `name`, or nullptr.
const Harness* find_harness(std::string_view name);

/// Runs the harness on `input`: returns true when the parser accepted it, false when it refused it with a
/// documented error; lets every other exception (Finding included) out.
bool run_harness(const Harness& harness, Bytes input);

/// Settings the harnesses read (set once by the driver before the first input).
struct Settings {
  /// A folder of the process's own for the files the HDF5 and CSV harnesses write their input to.
  std::string scratch_dir;
  /// The HDF5 files the structured harnesses (InputKind::hdf5_edits) edit: run records and datasets.
  std::vector<std::string> run_record_models, dataset_models;
  /// Where parse_scene / parse_field_scene believe the text came from (relative paths in a scene resolve
  /// from its folder): a path inside examples/, so that a mutated scene can name the shipped meshes,
  /// records and laws.
  std::string fem_scene_origin = "scene.toml", field_scene_origin = "scene.toml";
  /// The same for parse_sweep (`known` datasets resolve from the sweep file's folder): data/, where the
  /// reference sweep's known datasets are.
  std::string sweep_origin = "sweep.toml";
};
Settings& settings();

/// The process's scratch folder, made on first use (settings().scratch_dir, or a folder of its own under the
/// system's temporary directory); removed at exit.
const std::string& scratch_dir();
/// Writes `input` to the file `name` in the scratch folder (replacing it) and returns its path.
std::string write_scratch_file(const std::string& name, Bytes input);

/// Writes a small but complete run record with the project's writer (a 10-grain shear cell run to a strain
/// of 0.05, well under a second) to `path`: the structured and byte-level run-record harnesses' seed.
void write_small_run_record(const std::string& path);
/// Writes a small dataset in the current format (three rows, one with a series, one with a height profile)
/// with calibration::write_dataset to `path`: a seed of the dataset harnesses beside the committed files.
void write_small_dataset(const std::string& path);

/// The seeds a harness gets beside the shipped files, made with the project's own writers (so that they follow
/// the formats as they change): for law_file the paper-figures law and a JFP variant of it; for the run-record
/// harnesses a small run record; for the dataset harnesses a small dataset in the current format. Written as
/// `dir`/NAME/FILE; returns the files (none for the other harnesses).
std::vector<std::filesystem::path> write_generated_seeds(const std::string& harness,
                                                         const std::filesystem::path& dir);

// The harnesses: harness_law_sweep.cpp, harness_scenes_csv.cpp (fem, scenario), harness_hdf5.cpp.
void law_file(Bytes input);
void sweep_file(Bytes input);
void fem_scene(Bytes input);
void field_scene(Bytes input);
void acceleration_record(Bytes input);
void ground_motion_series(Bytes input);
void run_record_bytes(Bytes input);
void dataset_bytes(Bytes input);
void run_record_edits(Bytes input);
void dataset_edits(Bytes input);

/// The text of `input` (any bytes, NUL included).
inline std::string as_text(Bytes input) { return std::string(reinterpret_cast<const char*>(input.data()), input.size()); }

}  // namespace vibrheo::fuzz
