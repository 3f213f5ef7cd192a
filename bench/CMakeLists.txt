# Benchmarks and validation runs: not part of the test suite (docs/validation.md, docs/performance.md).
add_executable(vibrheo_lammps_crosscheck lammps_crosscheck.cpp)
target_link_libraries(vibrheo_lammps_crosscheck PRIVATE vibrheo::dem vibrheo_warnings)
