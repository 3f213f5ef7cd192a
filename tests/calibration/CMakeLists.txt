add_executable(vibrheo_calibration_tests
  test_sweep_design.cpp
  test_sweep_runner.cpp
  test_fit.cpp
  test_adaptive.cpp
  test_known_runs.cpp
  test_temperature_fit.cpp)
target_link_libraries(vibrheo_calibration_tests PRIVATE
  vibrheo_test_support vibrheo::calibration nlohmann_json::nlohmann_json Catch2::Catch2WithMain vibrheo_warnings)
target_compile_definitions(vibrheo_calibration_tests PRIVATE VIBRHEO_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
vibrheo_discover_tests(vibrheo_calibration_tests "calibration: ")

# scripts/plot_calibration.py on synthetic datasets written in the dataset's layout, fitted by `vibrheo fit`
# (Debian's python3 with python3-matplotlib and python3-h5py; skipped when they are missing).
find_program(VIBRHEO_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(VIBRHEO_PYTHON3 NAMES python3)
if(VIBRHEO_PYTHON3)
  add_test(NAME "calibration: plot_calibration.py draws every figure"
           COMMAND ${VIBRHEO_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/plot_calibration_test.py
                   --script ${PROJECT_SOURCE_DIR}/scripts/plot_calibration.py
                   --vibrheo $<TARGET_FILE:vibrheo>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/plot_calibration)
  set_tests_properties("calibration: plot_calibration.py draws every figure" PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
  add_test(NAME "calibration: plot_cross_validation.py draws predicted against measured"
           COMMAND ${VIBRHEO_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/plot_cross_validation_test.py
                   --script ${PROJECT_SOURCE_DIR}/scripts/plot_cross_validation.py
                   --work ${CMAKE_CURRENT_BINARY_DIR}/plot_cross_validation)
  set_tests_properties("calibration: plot_cross_validation.py draws predicted against measured"
                       PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
  add_test(NAME "calibration: the reference sweep resumes on a fresh clone and reproduces its law"
           COMMAND ${VIBRHEO_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reference_resume_test.py
                   --vibrheo $<TARGET_FILE:vibrheo> --root ${PROJECT_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/reference_resume)
  set_tests_properties("calibration: the reference sweep resumes on a fresh clone and reproduces its law"
                       PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
else()
  message(STATUS "python3 not found: the tests of scripts/plot_calibration.py and the reference resume are not registered")
endif()
