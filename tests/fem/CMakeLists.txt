add_executable(vibrheo_fem_tests
  test_granular_rheology.cpp
  test_layer_1d.cpp)
target_link_libraries(vibrheo_fem_tests PRIVATE vibrheo::fem Catch2::Catch2WithMain vibrheo_warnings)
catch_discover_tests(vibrheo_fem_tests TEST_PREFIX "fem: ")
