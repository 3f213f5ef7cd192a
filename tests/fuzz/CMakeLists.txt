# Fuzz harnesses of every input parser (docs/reliability.md, "Sanitizers and fuzzing"):
#
#   law file (JSON)           rheology::parse_law_json
#   sweep file (TOML)         calibration::parse_sweep
#   FEM scene (TOML)          fem::parse_scene
#   field scene (TOML)        scenario::parse_field_scene
#   acceleration record (CSV) scenario::read_acceleration_record
#   ground-motion series (CSV) fem::read_ground_motion_record
#   run record (HDF5)         dem::read_run_record, calibration::read_run_row   (bytes, and edits of a good file)
#   dataset (HDF5)            calibration::read_dataset                          (bytes, and edits of a good file)
#
# The harnesses (harness_*.cpp, fuzz_harness.hpp) are two libraries, those that need deal.II (the scenes and
# the CSV records: fem, scenario) apart, which two drivers use:
#   vibrheo_fuzz_mutations  always built: the seeded random-mutation driver, one ctest per harness ("fuzz: NAME
#                           ..."): the regression inputs of regressions/NAME/, the seeds, then a fixed number of
#                           deterministic mutations; fails on any finding.
#   vibrheo_fuzz_NAME       with -DVIBRHEO_LIBFUZZER=ON and clang: libFuzzer targets (scripts/fuzz.sh builds and
#                           runs them in build-fuzz).
#
# Each harness has its own number of mutations (below: 1 - 8 s each in Release on the project's 2-core machine,
# about 30 s for the ten); -DVIBRHEO_FUZZ_PERCENT=P runs P % of them (the sanitizer build: 10),
# -DVIBRHEO_FUZZ_ITERATIONS=N exactly N each; -DVIBRHEO_FUZZ_TIME_BUDGET=S stops a test's mutations after S
# seconds (its seeds and regressions still all run), so that a slow machine keeps the suite's time bounded.
set(VIBRHEO_FUZZ_PERCENT 100 CACHE STRING "Percentage of each fuzz ctest's mutations to run")
set(VIBRHEO_FUZZ_ITERATIONS 0 CACHE STRING "Mutations per fuzz ctest (0: each harness's own, times VIBRHEO_FUZZ_PERCENT)")
set(VIBRHEO_FUZZ_TIME_BUDGET 40 CACHE STRING "Seconds after which a fuzz ctest stops mutating")
option(VIBRHEO_LIBFUZZER "Build the libFuzzer targets vibrheo_fuzz_NAME (clang, -fsanitize=fuzzer)" OFF)

add_library(vibrheo_fuzz_core STATIC harness_common.cpp harness_law_sweep.cpp harness_hdf5.cpp)
target_include_directories(vibrheo_fuzz_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vibrheo_fuzz_core
  PUBLIC vibrheo::calibration vibrheo::dem vibrheo::rheology
  PRIVATE hdf5::hdf5 MPI::MPI_C vibrheo_warnings)
add_library(vibrheo_fuzz_scenes STATIC harness_scenes_csv.cpp)
target_link_libraries(vibrheo_fuzz_scenes PUBLIC vibrheo_fuzz_core vibrheo::scenario vibrheo::fem PRIVATE vibrheo_warnings)

add_executable(vibrheo_fuzz_mutations mutation_driver.cpp harness_table.cpp)
target_link_libraries(vibrheo_fuzz_mutations PRIVATE vibrheo_fuzz_core vibrheo_fuzz_scenes vibrheo_warnings)

set(fuzz_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
file(GLOB fuzz_fem_scenes CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/fem/*.toml)
file(GLOB fuzz_field_scenes CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/scenarios/*.toml)
file(GLOB fuzz_records CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/records/*.csv)

# NAME  default mutations  then the seeds and options (the driver adds the seeds it writes with the project's
# writers: the paper-figures laws, a small run record, a small dataset).
set(fuzz_law_file 20000 ${PROJECT_SOURCE_DIR}/data/reference-law.json ${PROJECT_SOURCE_DIR}/data/reference-temperature-law.json)
set(fuzz_sweep_file 6000 --sweep-origin ${PROJECT_SOURCE_DIR}/data/fuzz-sweep.toml
    ${PROJECT_SOURCE_DIR}/data/reference-sweep.toml ${PROJECT_SOURCE_DIR}/data/paper-resolution-sweep.toml
    ${fuzz_corpus}/sweep_file)
set(fuzz_fem_scene 30000 --scene-origin ${fuzz_corpus}/fem_scene/scene.toml ${fuzz_fem_scenes} ${fuzz_corpus}/fem_scene)
set(fuzz_field_scene 30000 --field-scene-origin ${PROJECT_SOURCE_DIR}/examples/scenarios/scene.toml ${fuzz_field_scenes})
set(fuzz_acceleration_record 8000 ${fuzz_records} ${fuzz_corpus}/acceleration_record)
set(fuzz_ground_motion_series 30000 ${fuzz_corpus}/ground_motion_series)
set(fuzz_run_record_bytes 8000)
# The format-1 dataset is in HDF5's original format (superblock 0, no metadata checksums), which the readers
# refuse before HDF5 parses it (dem::h5::LegacyFormat): as bytes, its mutations check that refusal. Its layout
# (format 1: a variable-length source, HDF5's global heap) is read by the dataset_edits harness, which rewrites it
# with the project's writer; `vibrheo dataset upgrade`, which trusts such a file, is not fuzzed (regressions/
# third_party/, docs/reliability.md).
set(fuzz_dataset_bytes 4000 ${PROJECT_SOURCE_DIR}/data/reference-new-runs.h5
    ${PROJECT_SOURCE_DIR}/tests/calibration/data/dataset-format-1.h5)
set(fuzz_run_record_edits 3000)
set(fuzz_dataset_edits 3000 --dataset-model ${PROJECT_SOURCE_DIR}/tests/calibration/data/dataset-format-1.h5)
set(fuzz_harness_names law_file sweep_file fem_scene field_scene acceleration_record ground_motion_series
    run_record_bytes dataset_bytes run_record_edits dataset_edits)

foreach(name ${fuzz_harness_names})
  set(args ${fuzz_${name}})
  list(POP_FRONT args iterations)
  math(EXPR iterations "${iterations} * ${VIBRHEO_FUZZ_PERCENT} / 100")
  if(VIBRHEO_FUZZ_ITERATIONS GREATER 0)
    set(iterations ${VIBRHEO_FUZZ_ITERATIONS})
  endif()
  add_test(NAME "fuzz: ${name} takes its seeds, regressions and ${iterations} seeded mutations"
           COMMAND vibrheo_fuzz_mutations --harness ${name} --iterations ${iterations} --seed 1
                   --time-budget ${VIBRHEO_FUZZ_TIME_BUDGET} --input-timeout 30
                   --findings ${CMAKE_CURRENT_BINARY_DIR}/findings
                   --regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name} ${args})
  set_tests_properties("fuzz: ${name} takes its seeds, regressions and ${iterations} seeded mutations" PROPERTIES
    LABELS fuzz
    TIMEOUT 300)
endforeach()

if(VIBRHEO_LIBFUZZER)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VIBRHEO_LIBFUZZER needs clang (CMAKE_CXX_COMPILER=clang++; scripts/fuzz.sh)")
  endif()
  foreach(name ${fuzz_harness_names})
    add_executable(vibrheo_fuzz_${name} libfuzzer_main.cpp)
    target_compile_definitions(vibrheo_fuzz_${name} PRIVATE
      VIBRHEO_FUZZ_HARNESS=${name} VIBRHEO_FUZZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    if(name MATCHES "^(fem_scene|field_scene|acceleration_record|ground_motion_series)$")
      target_link_libraries(vibrheo_fuzz_${name} PRIVATE vibrheo_fuzz_scenes vibrheo_warnings)
    else()
      target_link_libraries(vibrheo_fuzz_${name} PRIVATE vibrheo_fuzz_core vibrheo_warnings)
    endif()
    target_link_options(vibrheo_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
