# vibrheo::rheology: dimensionless groups, mu(I) laws, the vibration-weakening
# law, the classic criteria, the law file.  No dependency on other modules;
# nlohmann_json (header-only) is used privately for the law file.
#
# The default law is the project's reference calibration, data/reference-law.json (written by
# scripts/reference_calibration.sh): its text is built into the library (default_law.cpp, generated here), and
# CMake re-configures when the file changes.
set(VIBRHEO_DEFAULT_LAW_RELATIVE data/reference-law.json)
set(vibrheo_default_law_file ${CMAKE_CURRENT_SOURCE_DIR}/../${VIBRHEO_DEFAULT_LAW_RELATIVE})
file(READ ${vibrheo_default_law_file} VIBRHEO_DEFAULT_LAW_JSON)
if(VIBRHEO_DEFAULT_LAW_JSON MATCHES "\\)vibrheo_law\"")
  message(FATAL_ERROR "${vibrheo_default_law_file} contains the raw-string delimiter )vibrheo_law\"")
endif()
# The reference temperature law (data/reference-temperature-law.json, vibrheo fit --form temperature) likewise: the
# built-in "builtin:temperature".
set(VIBRHEO_TEMPERATURE_LAW_RELATIVE data/reference-temperature-law.json)
set(vibrheo_temperature_law_file ${CMAKE_CURRENT_SOURCE_DIR}/../${VIBRHEO_TEMPERATURE_LAW_RELATIVE})
file(READ ${vibrheo_temperature_law_file} VIBRHEO_TEMPERATURE_LAW_JSON)
if(VIBRHEO_TEMPERATURE_LAW_JSON MATCHES "\\)vibrheo_law\"")
  message(FATAL_ERROR "${vibrheo_temperature_law_file} contains the raw-string delimiter )vibrheo_law\"")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${vibrheo_default_law_file} ${vibrheo_temperature_law_file})
configure_file(src/default_law.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_law.cpp @ONLY)

add_library(vibrheo_rheology
  ${CMAKE_CURRENT_BINARY_DIR}/default_law.cpp
  src/atomic_write.cpp
  src/criteria.cpp
  src/file_lock.cpp
  src/fft.cpp
  src/fnv1a.cpp
  src/dimensionless_groups.cpp
  src/input_error.cpp
  src/law_file.cpp
  src/law_json.cpp
  src/temperature_law.cpp
  src/temperature_law_file.cpp
  src/mu_of_i.cpp
  src/numeric_csv.cpp
  src/order_statistics.cpp
  src/golden_section.cpp
  src/scenario.cpp
  src/toml_table.cpp
  src/smooth_functions.cpp
  src/vibration_law.cpp
  src/well_posedness.cpp)
add_library(vibrheo::rheology ALIAS vibrheo_rheology)
target_include_directories(vibrheo_rheology PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_include_directories(vibrheo_rheology PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(vibrheo_rheology PUBLIC cxx_std_20)
target_link_libraries(vibrheo_rheology
  PUBLIC tomlplusplus::tomlplusplus
  PRIVATE nlohmann_json::nlohmann_json $<BUILD_INTERFACE:vibrheo_warnings>)
set_target_properties(vibrheo_rheology PROPERTIES OUTPUT_NAME vibrheo_rheology)
