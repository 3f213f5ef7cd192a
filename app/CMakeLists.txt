# The `vibrheo` command: argument parsing, config files and output formatting
# only; every computation lives in the libraries.
add_executable(vibrheo
  main.cpp
  inputs.cpp
  scenario_command.cpp
  law_command.cpp
  dem_command.cpp
  dem_incline_command.cpp
  dem_profile_command.cpp
  fem_command.cpp
  predict_command.cpp
  predict_incline_command.cpp
  sweep_command.cpp
  dataset_command.cpp
  fit_command.cpp
  fit_figures_json.cpp
  fit_output.cpp
  fit_temperature.cpp
  run_command.cpp)
target_link_libraries(vibrheo PRIVATE
  vibrheo::rheology vibrheo::dem vibrheo::calibration vibrheo::fem vibrheo::scenario CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
  vibrheo_warnings)
# `vibrheo run` finds scripts/plot_scenario.py in the source tree it was built from, or installed.
target_compile_definitions(vibrheo PRIVATE VIBRHEO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The installed copy: ${CMAKE_INSTALL_PREFIX}/share/vibrheo/scripts (cmake/Install.cmake installs it there).
target_compile_definitions(vibrheo PRIVATE VIBRHEO_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/vibrheo")
