add_executable(vibrheo_rheology_tests
  test_dimensionless_groups.cpp
  test_mu_of_i.cpp
  test_vibration_law.cpp
  test_law_forms.cpp
  test_fft.cpp
  test_order_statistics.cpp
  test_golden_section.cpp
  test_law_file.cpp
  test_scenario.cpp
  test_toml_table.cpp
  test_temperature_law.cpp
  test_well_posedness.cpp)
target_link_libraries(vibrheo_rheology_tests PRIVATE vibrheo_test_support vibrheo::rheology Catch2::Catch2WithMain vibrheo_warnings)
vibrheo_discover_tests(vibrheo_rheology_tests "rheology: ")
# The default-law test compares the library's built-in law with the committed data/reference-law.json.
target_compile_definitions(vibrheo_rheology_tests PRIVATE VIBRHEO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
