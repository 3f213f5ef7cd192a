add_executable(vibrheo_calibration_tests
  test_sweep_design.cpp
  test_sweep_runner.cpp
  test_fit.cpp)
target_link_libraries(vibrheo_calibration_tests PRIVATE
  vibrheo::calibration nlohmann_json::nlohmann_json Catch2::Catch2WithMain vibrheo_warnings)
catch_discover_tests(vibrheo_calibration_tests TEST_PREFIX "calibration: ")
