add_executable(vibrheo_fem_tests
  test_granular_rheology.cpp
  test_layer_1d.cpp
  test_temperature_layer.cpp
  test_solver_messages.cpp
  test_shear_cell_prediction.cpp
  test_incline_prediction.cpp)
target_link_libraries(vibrheo_fem_tests PRIVATE vibrheo_test_support vibrheo::fem Catch2::Catch2WithMain vibrheo_warnings)
vibrheo_discover_tests(vibrheo_fem_tests "fem: ")

# The 2D solver needs MPI (and PETSc) initialised once per process: its own main.
add_executable(vibrheo_flow_2d_tests test_flow_2d.cpp)
target_link_libraries(vibrheo_flow_2d_tests PRIVATE vibrheo_test_support vibrheo::fem Catch2::Catch2 vibrheo_warnings)
target_compile_definitions(vibrheo_flow_2d_tests PRIVATE VIBRHEO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vibrheo_discover_tests(vibrheo_flow_2d_tests "fem: ")

# The same scene on one and on two MPI ranks gives the same answer (the CLI under mpirun).
add_test(NAME "fem: 2D strip on two MPI ranks equals one rank"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_same_answer.sh $<TARGET_FILE:vibrheo>
                 ${PROJECT_SOURCE_DIR}/examples/fem/bagnold-2d.toml)
