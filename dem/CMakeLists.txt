# vibrheo::dem: the embedded DEM engine and the vibrated shear cell.
add_library(vibrheo_dem
  src/contact_model.cpp
  src/contact_passes_simd.cpp
  src/contact_parameters.cpp
  src/hdf5_file.cpp
  src/lammps_export.cpp
  src/lammps_engine.cpp
  src/neighbor_list.cpp
  src/height_profiles.cpp
  src/incline.cpp
  src/profile_analysis.cpp
  src/packing.cpp
  src/particles.cpp
  src/scene_common.cpp
  src/run_record.cpp
  src/shear_cell.cpp
  src/simulation.cpp
  src/simulation_checkpoint.cpp
  src/snapshot.cpp
  src/worker_team.cpp
  src/statistics.cpp)
add_library(vibrheo::dem ALIAS vibrheo_dem)
target_include_directories(vibrheo_dem PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(vibrheo_dem PUBLIC cxx_std_20)
find_package(Threads REQUIRED)
target_link_libraries(vibrheo_dem
  PUBLIC vibrheo::rheology
  PRIVATE hdf5::hdf5 MPI::MPI_C hwy::hwy Threads::Threads $<BUILD_INTERFACE:vibrheo_warnings>)
# Highway's foreach_target re-includes the SIMD source by its name from this folder.
target_include_directories(vibrheo_dem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)

# The code version recorded in every output: the project version and, in a git checkout, the commit (with
# "-dirty" for uncommitted changes), found at every build, not at configure time (cmake/code_version.cmake).
set(code_version_cpp ${CMAKE_CURRENT_BINARY_DIR}/code_version.cpp)
set(code_version_args -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION} -DOUT=${code_version_cpp}
    -P ${PROJECT_SOURCE_DIR}/cmake/code_version.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${code_version_args})
add_custom_target(vibrheo_code_version COMMAND ${CMAKE_COMMAND} ${code_version_args} BYPRODUCTS ${code_version_cpp}
                  COMMENT "The code version (git commit)" VERBATIM)
target_sources(vibrheo_dem PRIVATE ${code_version_cpp})
add_dependencies(vibrheo_dem vibrheo_code_version)
