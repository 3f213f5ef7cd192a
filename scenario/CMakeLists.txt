# vibrheo::scenario: field scenarios from a ground motion: acceleration records and their (A, f) per window or
# per octave band, the Newmark rigid sliding block, the Jibson (2007) regression, synthetic example records.
add_library(vibrheo_scenario
  src/acceleration_record.cpp
  src/field_report.cpp
  src/field_scenario.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp
  src/fourier.cpp
  src/jibson2007.cpp
  src/newmark.cpp
  src/record_analysis.cpp
  src/synthetic_record.cpp
  src/temperature_verdict.cpp)
add_library(vibrheo::scenario ALIAS vibrheo_scenario)
target_include_directories(vibrheo_scenario PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(vibrheo_scenario PUBLIC cxx_std_20)
# fem::GroundMotion appears in record_analysis.hpp, so vibrheo::fem is public; its deal.II stays private to it.
target_link_libraries(vibrheo_scenario
  PUBLIC vibrheo::fem vibrheo::rheology
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json $<BUILD_INTERFACE:vibrheo_warnings>)
target_include_directories(vibrheo_scenario PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)

# The main job's default scene is embedded in the library from its example file (one source of truth).
set(vibrheo_default_scene ${PROJECT_SOURCE_DIR}/examples/scenarios/shallow-fault.toml)
file(READ ${vibrheo_default_scene} VIBRHEO_DEFAULT_SCENE)
configure_file(src/default_scene.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${vibrheo_default_scene})

# Writes the example records in examples/records/ from the generators (not built by default:
# `cmake --build BUILD --target vibrheo_make_example_records` then run it with the output folder).
add_executable(vibrheo_make_example_records EXCLUDE_FROM_ALL tools/make_example_records.cpp)
target_link_libraries(vibrheo_make_example_records PRIVATE vibrheo::scenario vibrheo_warnings)
