#!/usr/bin/env bash
# The library tests and the fuzz harnesses' mutation tests under AddressSanitizer + UndefinedBehaviorSanitizer
# (docs/reliability.md, "Sanitizers and fuzzing"); .ci/run runs it after the README's test command.
#
#   scripts/sanitizer_tests.sh            configure + build (incremental) + run, in build-asan
#
#   VIBRHEO_ASAN_BUILD_DIR   the build folder (default: build-asan at the top of the checkout)
#   VIBRHEO_JOBS             parallel compile jobs and ctest processes (default: nproc)
#   VIBRHEO_ASAN_FULL=1      every test of those executables, the slow DEM and sweep ones too (~3x longer)
#   VIBRHEO_FUZZ_SECONDS=S   then, when every test passed, scripts/fuzz.sh (libFuzzer, clang-16) for S seconds
#                            per harness (default 0: not at all; .ci/run asks for 30 s of the six harnesses that
#                            need no deal.II, VIBRHEO_FUZZ_HARNESSES)
#
# What it builds: the four fast library test programs (rheology, dem, calibration, scenario) and the fuzz
# driver, with -DVIBRHEO_SANITIZE=ON (cmake/Sanitizers.cmake: -fsanitize=address,undefined,float-cast-overflow,
# -fno-sanitize-recover=undefined, -fno-omit-frame-pointer, _GLIBCXX_ASSERTIONS) at -O1 -g1. Left out: the FEM
# tests (vibrheo_fem_tests, vibrheo_flow_2d_tests: deal.II's solvers take minutes under ASan, and the 2D ones
# need MPI + PETSc set-up), the CLI tests (they run the `vibrheo` command, whose own code is covered by the
# library tests) and the install test. What it runs: every test of those programs but the slow ones named in
# slow_tests below (long shear-cell runs and sweeps), and the ten fuzz ctests with a tenth of their mutations.
#
# Runtime options: ASAN_OPTIONS detect_leaks=1 (LeakSanitizer at exit), UBSAN_OPTIONS print_stacktrace=1;
# LSAN_OPTIONS suppressions=tests/fuzz/lsan.supp: leaks inside HDF5 (on corrupted files), Open MPI and deal.II's
# SUNDIALS IDA wrapper only.
# Options already in the environment are kept, the ones here added after them.
#
# Measured on the project's 2-core machine (shared with a running sweep): about 12 minutes from an empty build
# folder (9.5 of them building), about 3 minutes when only tests changed (docs/reliability.md).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck source=scripts/install_packages.sh
source "$root/scripts/install_packages.sh"
build=${VIBRHEO_ASAN_BUILD_DIR:-$root/build-asan}
jobs=${VIBRHEO_JOBS:-$(nproc 2>/dev/null || echo 2)}
start=$(date +%s)

# GCC's sanitizer run-times come with g++ (build-essential, scripts/setup.sh); installed here only when missing.
packages=(libasan8 libubsan1)
install_packages sanitizer_tests "${packages[@]}"

# The sanitizers' options, for the test runs and for the test listing that catch_discover_tests runs at build time.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=1:check_initialization_order=1:strict_init_order=1"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:+$UBSAN_OPTIONS:}print_stacktrace=1"
export LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0"
# Open MPI as root (the CI container) in the tests that initialise MPI.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# -O1: the sanitizers' usual level (tests much faster than at -O0); -g1: line tables, enough for file:line in
# every report, and 27 - 30 % less compile time than -g (deal.II's and Catch2's templates).
# Release keeps deal.II's release libraries and NDEBUG for the FEM module (fem/CMakeLists.txt); the other
# modules have no assert() and build without NDEBUG here.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON -DVIBRHEO_SANITIZE=ON \
  "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -g1" "-DCMAKE_C_FLAGS_RELEASE=-O1 -g1" \
  -DVIBRHEO_FUZZ_PERCENT=10 -DVIBRHEO_FUZZ_TIME_BUDGET=30 >/dev/null

targets=(vibrheo_rheology_tests vibrheo_dem_tests vibrheo_calibration_tests vibrheo_scenario_tests vibrheo_fuzz_mutations)
cmake --build "$build" --parallel "$jobs" --target "${targets[@]}"
built=$(date +%s)

# The tests of those programs (ctest names "rheology:...", ...) and the fuzz ctests; the slow ones apart.
include='^(rheology|dem|calibration|scenario|fuzz):'
# The tests that run long shear cells, sweeps or fits: each 15 s to 9 min under ASan here (2309 s for all 153,
# 2100 of them in the first 18); the code they run is run by the shorter tests kept (a 200-grain cell's steps, the
# record and dataset readers and writers, the sweep expansion, the fits on synthetic data; the LAMMPS engine's
# series reader and failure handling).
slow_tests=(
  'dem: ?a vibrated wall heats the grains'
  'dem: ?hard cases run to the end'
  'dem: ?strong vibration'
  'dem: ?the run record holds inputs'
  'dem: ?a small frictionless cell reaches a steady state'
  'dem: ?a resumed run ends bit for bit'
  'dem: ?the neighbour list holds every contact'
  'dem: ?e_n = 1: energy is conserved'
  'dem: ?a lid thrown off the bed'
  'dem: ?LAMMPS shears the prepared cell'
  'calibration: ?cross-validation: noise-level error'
  'calibration: ?cross-validation gives the same folds'
  'calibration: ?a sweep killed'
  'calibration: ?adaptive sampling runs real tiny cells'
  'calibration: ?MPI ranks take disjoint shares'
  'calibration: ?a known row whose inputs'
  'calibration: ?a sweep takes a known dataset'
  'calibration: ?one worker runs the longest runs first'
  'calibration: ?a tiny real sweep goes end to end'
  # python3 and the vibrheo command (not built here)
  'calibration: plot_'
  'calibration: the reference sweep resumes'
)
exclude=""
if [ "${VIBRHEO_ASAN_FULL:-0}" != 1 ]; then
  exclude=$(IFS='|'; echo "^(${slow_tests[*]})")
else
  exclude='^calibration: (plot_|the reference sweep resumes)'
fi
status=0
ctest --test-dir "$build" --output-on-failure --parallel "$jobs" --timeout 900 -R "$include" \
  ${exclude:+-E "$exclude"} || status=$?
end=$(date +%s)
echo "sanitizer_tests: build $((built - start)) s, tests $((end - built)) s, total $((end - start)) s (build folder $build)"
if [ "$status" -ne 0 ]; then
  echo "sanitizer_tests: FAILED (a test failed, or a sanitizer reported; see above)" >&2
  exit "$status"
fi

if [ "${VIBRHEO_FUZZ_SECONDS:-0}" != 0 ]; then
  bash "$root/scripts/fuzz.sh"
fi
