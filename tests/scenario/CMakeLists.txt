add_executable(vibrheo_scenario_tests
  test_acceleration_record.cpp
  test_record_analysis.cpp
  test_newmark.cpp
  test_jibson2007.cpp
  test_example_records.cpp
  test_field_scenario.cpp
  test_temperature_verdict.cpp)
target_link_libraries(vibrheo_scenario_tests PRIVATE vibrheo_test_support vibrheo::scenario Catch2::Catch2WithMain vibrheo_warnings)
target_compile_definitions(vibrheo_scenario_tests PRIVATE VIBRHEO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vibrheo_discover_tests(vibrheo_scenario_tests "scenario: ")
