# cmake -P script run by the test "install: ..." (tests/install/CMakeLists.txt):
#   1. cmake --install VIBRHEO_BUILD_DIR --prefix WORK_DIR/prefix, and check the install tree;
#   2. configure, build and run examples/consumer/ against that prefix alone (CMAKE_PREFIX_PATH), checking that
#      it found this vibrheo and printed the paper's field example's groups and verdicts; the same for
#      tests/install/all_modules/, which links every library and finds every dependency of the package;
#   3. run the installed `vibrheo scenario` on the installed copy of examples/paper-field-example.toml.
cmake_minimum_required(VERSION 3.25)

foreach(var VIBRHEO_BUILD_DIR VIBRHEO_SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER BINDIR INCLUDEDIR DATADIR CMAKEDIR
            MODULES)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "consumer_test.cmake: -D${var}=... is missing")
  endif()
endforeach()
string(REPLACE "," ";" MODULES "${MODULES}")

set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

set(config_args)
if(CONFIG)
  set(config_args --config ${CONFIG})
endif()

# Runs a command; on failure prints its output and stops the test.
function(run_step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name} failed (${rc}):\n${ARGN}\n--- stdout\n${out}\n--- stderr\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
  set(step_error "${err}" PARENT_SCOPE)
endfunction()

function(expect_match text regex what)
  if(NOT text MATCHES "${regex}")
    message(FATAL_ERROR "${what}: no match for '${regex}' in:\n${text}")
  endif()
endfunction()

# 1. The install and its tree.
run_step("cmake --install" ${CMAKE_COMMAND} --install ${VIBRHEO_BUILD_DIR} --prefix ${prefix} ${config_args})

set(expected
  ${BINDIR}/vibrheo
  ${CMAKEDIR}/vibrheoConfig.cmake
  ${CMAKEDIR}/vibrheoConfigVersion.cmake
  ${CMAKEDIR}/vibrheoTargets.cmake
  ${DATADIR}/vibrheo/scripts/plot_scenario.py
  ${DATADIR}/vibrheo/scripts/plot_calibration.py
  ${DATADIR}/vibrheo/examples/paper-field-example.toml
  ${DATADIR}/vibrheo/examples/scenarios/shallow-fault.toml
  ${DATADIR}/vibrheo/examples/scenarios/seismic-slope.toml
  ${DATADIR}/vibrheo/examples/records/kanai-tajimi-broadband.csv)
foreach(f IN LISTS expected)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "the install lacks ${prefix}/${f}")
  endif()
endforeach()
if(EXISTS ${prefix}/${DATADIR}/vibrheo/examples/consumer)
  message(FATAL_ERROR "the install has examples/consumer/ among the example scenes")
endif()
# Every public header of every module, and nothing else under include/vibrheo/.
foreach(module IN LISTS MODULES)
  file(GLOB_RECURSE source_headers RELATIVE ${VIBRHEO_SOURCE_DIR}/${module}/include
       ${VIBRHEO_SOURCE_DIR}/${module}/include/vibrheo/${module}/*.hpp)
  file(GLOB_RECURSE installed_headers RELATIVE ${prefix}/${INCLUDEDIR} ${prefix}/${INCLUDEDIR}/vibrheo/${module}/*)
  list(SORT source_headers)
  list(SORT installed_headers)
  if(NOT source_headers OR NOT source_headers STREQUAL installed_headers)
    message(FATAL_ERROR "installed headers of ${module} differ from the source tree's:\n"
                        "  source:    ${source_headers}\n  installed: ${installed_headers}")
  endif()
endforeach()

# 2. Projects of their own, configured against this prefix only: examples/consumer/, and
#    tests/install/all_modules/ (every library, every dependency of the package).
set(configure_args -G ${GENERATOR} -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_PACKAGE_NO_SYSTEM_PACKAGE_REGISTRY=ON)
if(C_COMPILER)
  list(APPEND configure_args -DCMAKE_C_COMPILER=${C_COMPILER})
endif()
if(MAKE_PROGRAM)
  list(APPEND configure_args -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM})
endif()
if(EXE_LINKER_FLAGS)
  list(APPEND configure_args "-DCMAKE_EXE_LINKER_FLAGS=${EXE_LINKER_FLAGS}")
endif()
if(CONFIG)
  list(APPEND configure_args -DCMAKE_BUILD_TYPE=${CONFIG})
endif()
file(REAL_PATH ${prefix}/${CMAKEDIR} expected_dir)

# Configures and builds the project in `source` under WORK_DIR/`name`; sets `name`_exe to its program `name`.
function(build_project name source)
  set(build ${WORK_DIR}/${name})
  run_step("configuring ${name}" ${CMAKE_COMMAND} -S ${source} -B ${build} ${configure_args})
  # It must have used the fresh install, not another vibrheo on this machine.
  file(STRINGS ${build}/CMakeCache.txt vibrheo_dir_line REGEX "^vibrheo_DIR:")
  string(REGEX REPLACE "^vibrheo_DIR:[A-Z]+=" "" vibrheo_dir "${vibrheo_dir_line}")
  file(REAL_PATH "${vibrheo_dir}" found_dir)
  if(NOT found_dir STREQUAL expected_dir)
    message(FATAL_ERROR "${name} found vibrheo in '${vibrheo_dir}', not in ${expected_dir}")
  endif()
  run_step("building ${name}" ${CMAKE_COMMAND} --build ${build} ${config_args})
  find_program(exe ${name} PATHS ${build} ${build}/${CONFIG} NO_DEFAULT_PATH NO_CACHE REQUIRED)
  set(${name}_exe ${exe} PARENT_SCOPE)
endfunction()

build_project(vibrheo_consumer ${VIBRHEO_SOURCE_DIR}/examples/consumer)
run_step("running examples/consumer" ${vibrheo_consumer_exe})
message(STATUS "vibrheo_consumer:\n${step_output}")
# The paper's field example (docs/user-guide.md, `vibrheo scenario`): Gamma ~ 4e-6, Melosh's ratio 3.42.
expect_match("${step_output}" "law: built-in \"calibrated\" \\(data/reference-law.json, the default\\)" "vibrheo_consumer")
expect_match("${step_output}" "Gamma = 4\\.185e-06" "vibrheo_consumer")
expect_match("${step_output}" "A_tilde = 10," "vibrheo_consumer")
expect_match("${step_output}" "Melosh ratio = 3\\.423" "vibrheo_consumer")
expect_match("${step_output}"
             "verdicts: Dijksman not weakened, Melosh WEAKENED, vibrheo law not weakened \\(mu_s/mu_s0 = 1\\.000\\)"
             "vibrheo_consumer")
expect_match("${step_output}" "newmark: a_c = 0\\.9807 m/s\\^2, a_max = 2\\.94[0-9]* m/s\\^2, D = [0-9.e+-]+ m in [1-9]"
             "vibrheo_consumer")
expect_match("${step_output}" "jibson 2007: D_n = [0-9.e+-]+ m" "vibrheo_consumer")

build_project(vibrheo_all_modules ${CMAKE_CURRENT_LIST_DIR}/all_modules)
run_step("running tests/install/all_modules" ${vibrheo_all_modules_exe})
message(STATUS "vibrheo_all_modules:\n${step_output}")
expect_match("${step_output}" "dem: code version 0\\.1\\.0" "vibrheo_all_modules")
expect_match("${step_output}" "calibration: t\\(0\\.975, 10\\) = 2\\.228[0-9]" "vibrheo_all_modules")
expect_match("${step_output}" "fem: linked\nscenario: linked" "vibrheo_all_modules")
# The imported vibrheo::vibrheo is the installed command.
if(NOT step_output MATCHES "vibrheo::vibrheo: ([^\n]+)")
  message(FATAL_ERROR "vibrheo_all_modules did not print vibrheo::vibrheo:\n${step_output}")
endif()
file(REAL_PATH "${CMAKE_MATCH_1}" imported_exe)
file(REAL_PATH ${prefix}/${BINDIR}/vibrheo installed_exe)
if(NOT imported_exe STREQUAL installed_exe)
  message(FATAL_ERROR "vibrheo::vibrheo is ${imported_exe}, not the installed ${installed_exe}")
endif()

# 3. The installed command, on the installed example.
run_step("the installed vibrheo" ${prefix}/${BINDIR}/vibrheo scenario
         --config ${prefix}/${DATADIR}/vibrheo/examples/paper-field-example.toml)
expect_match("${step_output}" "Melosh \\(ratio > 1\\) +WEAKENED" "installed vibrheo scenario")
message(STATUS "install tree at ${prefix}: ok")
