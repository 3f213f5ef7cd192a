# vibrheo::calibration: sweeps of shear-cell runs (resumable, parallel, MPI-aware, adaptive) and the dataset they make.
add_library(vibrheo_calibration
  src/adaptive.cpp
  src/adaptive_log.cpp
  src/adaptive_sweep_source.cpp
  src/adaptive_synthetic_source.cpp
  src/cross_validation.cpp
  src/dataset.cpp
  src/fit.cpp
  src/fit_figures.cpp
  src/known_runs.cpp
  src/least_squares.cpp
  src/record_info.cpp
  src/sweep_design.cpp
  src/sweep_runner.cpp
  src/temperature_fit.cpp)
add_library(vibrheo::calibration ALIAS vibrheo_calibration)
target_include_directories(vibrheo_calibration PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(vibrheo_calibration PUBLIC cxx_std_20)
find_package(Threads REQUIRED)
find_package(NLopt REQUIRED)
target_link_libraries(vibrheo_calibration
  PUBLIC vibrheo::dem vibrheo::rheology
  PRIVATE NLopt::nlopt Boost::headers Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
          $<BUILD_INTERFACE:vibrheo_warnings>)
