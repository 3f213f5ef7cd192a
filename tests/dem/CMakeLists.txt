add_executable(vibrheo_dem_tests
  test_contacts.cpp
  test_engine.cpp
  test_statistics.cpp
  test_hdf5_file.cpp
  test_shear_cell.cpp
  test_incline.cpp
  test_height_profiles.cpp
  test_profile_analysis.cpp
  test_lammps_engine.cpp)
target_link_libraries(vibrheo_dem_tests PRIVATE vibrheo_test_support vibrheo::dem hdf5::hdf5 MPI::MPI_C Catch2::Catch2WithMain vibrheo_warnings)
vibrheo_discover_tests(vibrheo_dem_tests "dem: ")
