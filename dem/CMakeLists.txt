# vibrheo::dem: the embedded DEM engine and the vibrated shear cell.
add_library(vibrheo_dem
  src/contact_model.cpp
  src/contact_parameters.cpp
  src/hdf5_file.cpp
  src/lammps_export.cpp
  src/neighbor_list.cpp
  src/particles.cpp
  src/shear_cell.cpp
  src/simulation.cpp
  src/statistics.cpp)
add_library(vibrheo::dem ALIAS vibrheo_dem)
target_include_directories(vibrheo_dem PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(vibrheo_dem PUBLIC cxx_std_20)
target_link_libraries(vibrheo_dem
  PUBLIC vibrheo::rheology
  PRIVATE hdf5::hdf5 MPI::MPI_C $<BUILD_INTERFACE:vibrheo_warnings>)
