# vibrheo::rheology: dimensionless groups, mu(I) laws, the vibration-weakening
# law, the classic criteria, the law file.  No dependency on other modules;
# nlohmann_json (header-only) is used privately for the law file.
add_library(vibrheo_rheology
  src/atomic_write.cpp
  src/criteria.cpp
  src/dimensionless_groups.cpp
  src/input_error.cpp
  src/law_file.cpp
  src/mu_of_i.cpp
  src/scenario.cpp
  src/smooth_functions.cpp
  src/vibration_law.cpp
  src/well_posedness.cpp)
add_library(vibrheo::rheology ALIAS vibrheo_rheology)
target_include_directories(vibrheo_rheology PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(vibrheo_rheology PUBLIC cxx_std_20)
target_link_libraries(vibrheo_rheology
  PRIVATE nlohmann_json::nlohmann_json $<BUILD_INTERFACE:vibrheo_warnings>)
set_target_properties(vibrheo_rheology PROPERTIES OUTPUT_NAME vibrheo_rheology)
