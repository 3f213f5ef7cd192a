// The libFuzzer target of one harness (VIBRHEO_FUZZ_HARNESS, e.g. law_file: the function of that name in
// fuzz_harness.hpp): built with clang and
// -fsanitize=fuzzer,address,undefined when tests/fuzz/CMakeLists.txt is configured with -DVIBRHEO_LIBFUZZER=ON
// (scripts/fuzz.sh does it; docs/reliability.md, "Sanitizers and fuzzing").
//
// libFuzzer mutates its corpus guided by coverage and calls LLVMFuzzerTestOneInput for each input. The harness's
// expected input errors are swallowed (run_harness); any other exception, a Finding included, is printed with
// its type and aborts, which libFuzzer reports as a crash and saves as crash-<sha1>; crashes, sanitizer reports,
// timeouts (-timeout) and out-of-memory (-rss_limit_mb, -malloc_limit_mb) are libFuzzer's own findings.
//
// The structured HDF5 harnesses edit models: the run record this process writes at start-up (and the files in
// VIBRHEO_FUZZ_RUN_RECORD_MODELS, colon-separated), a small dataset written at start-up and
// tests/calibration/data/dataset-format-1.h5 (and VIBRHEO_FUZZ_DATASET_MODELS). The scenes resolve relative
// files as the mutation tests do (tests/fuzz/CMakeLists.txt): VIBRHEO_FUZZ_SCENE_ORIGIN and
// VIBRHEO_FUZZ_FIELD_SCENE_ORIGIN change that.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <typeinfo>

#include <cxxabi.h>

#include "fuzz_harness.hpp"

#ifndef VIBRHEO_FUZZ_HARNESS
#error "VIBRHEO_FUZZ_HARNESS (the harness's function, e.g. law_file) must be defined"
#endif
#define VIBRHEO_FUZZ_STRING2(x) #x
#define VIBRHEO_FUZZ_STRING(x) VIBRHEO_FUZZ_STRING2(x)
#ifndef VIBRHEO_FUZZ_SOURCE_DIR
#error "VIBRHEO_FUZZ_SOURCE_DIR (the project's source folder) must be defined"
#endif

using namespace vibrheo::fuzz;

namespace {

// This target's harness alone (not the table of all of them, which would link every library).
const Harness this_harness{VIBRHEO_FUZZ_STRING(VIBRHEO_FUZZ_HARNESS), "", InputKind::text,
                           &vibrheo::fuzz::VIBRHEO_FUZZ_HARNESS};
const Harness* harness = &this_harness;

void add_list(std::vector<std::string>& to, const char* env) {
  const char* v = std::getenv(env);
  if (!v) return;
  std::string s(v);
  std::size_t b = 0;
  while (b <= s.size()) {
    const std::size_t e = std::min(s.find(':', b), s.size());
    if (e > b) to.push_back(s.substr(b, e - b));
    b = e + 1;
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::filesystem::path source(VIBRHEO_FUZZ_SOURCE_DIR);
  auto& s = settings();
  s.fem_scene_origin = (source / "tests" / "fuzz" / "corpus" / "fem_scene" / "scene.toml").string();
  s.sweep_origin = (source / "data" / "fuzz-sweep.toml").string();
  s.field_scene_origin = (source / "examples" / "scenarios" / "scene.toml").string();
  if (const char* v = std::getenv("VIBRHEO_FUZZ_SCENE_ORIGIN")) s.fem_scene_origin = v;
  if (const char* v = std::getenv("VIBRHEO_FUZZ_FIELD_SCENE_ORIGIN")) s.field_scene_origin = v;
  const std::string name = harness->name;
  // The seeds made with the project's writers: in VIBRHEO_FUZZ_SEED_DIR/NAME/ when it is set (scripts/fuzz.sh
  // passes that folder to libFuzzer as a corpus: LLVMFuzzerInitialize runs before the corpus is read); the
  // models of the *_edits harnesses in any case.
  const bool edits = name.ends_with("_edits");  // whose inputs are edit scripts, not files
  const char* seed_dir = std::getenv("VIBRHEO_FUZZ_SEED_DIR");
  const auto generated = write_generated_seeds(name, seed_dir && !edits
                                                         ? std::filesystem::path(seed_dir)
                                                         : std::filesystem::path(scratch_dir()) / "generated");
  for (const auto& p : generated) {
    if (name == "run_record_edits") s.run_record_models.push_back(p.string());
    if (name == "dataset_edits") s.dataset_models.push_back(p.string());
  }
  if (name == "run_record_edits") add_list(s.run_record_models, "VIBRHEO_FUZZ_RUN_RECORD_MODELS");
  if (name == "dataset_edits") {
    s.dataset_models.push_back((source / "tests" / "calibration" / "data" / "dataset-format-1.h5").string());
    add_list(s.dataset_models, "VIBRHEO_FUZZ_DATASET_MODELS");
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    run_harness(*harness, Bytes(data, size));
  } catch (const std::exception& e) {
    int status = 0;
    char* type = abi::__cxa_demangle(typeid(e).name(), nullptr, nullptr, &status);
    std::fprintf(stderr, "\n==vibrheo fuzz== FINDING in %s: %s: %s\n", harness->name,
                 status == 0 && type ? type : typeid(e).name(), e.what());
    std::free(type);
    std::abort();
  }
  return 0;
}
