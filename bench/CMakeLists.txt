# Benchmarks and validation runs: not part of the test suite (docs/validation.md, docs/performance.md).
# Each benchmark has a script in this folder that builds and runs it.
add_library(vibrheo_bench_common STATIC bench_common.cpp)
target_link_libraries(vibrheo_bench_common PUBLIC vibrheo::dem nlohmann_json::nlohmann_json PRIVATE CLI11::CLI11 vibrheo_warnings)

add_executable(vibrheo_lammps_crosscheck lammps_crosscheck.cpp)
target_link_libraries(vibrheo_lammps_crosscheck PRIVATE vibrheo::dem nlohmann_json::nlohmann_json vibrheo_warnings)

add_executable(vibrheo_bench_lammps_speed lammps_speed.cpp)
target_link_libraries(vibrheo_bench_lammps_speed PRIVATE vibrheo_bench_common vibrheo_warnings)

add_executable(vibrheo_bench_scaling scaling.cpp)
target_link_libraries(vibrheo_bench_scaling PRIVATE vibrheo_bench_common vibrheo_warnings)

add_executable(vibrheo_bench_speed_vs_error speed_vs_error.cpp)
target_link_libraries(vibrheo_bench_speed_vs_error PRIVATE vibrheo_bench_common CLI11::CLI11 nlohmann_json::nlohmann_json
  vibrheo_warnings)

add_executable(vibrheo_bench_threads threads.cpp)
target_link_libraries(vibrheo_bench_threads PRIVATE vibrheo_bench_common vibrheo_warnings)

add_executable(vibrheo_bench_adaptive_sampling adaptive_sampling.cpp)
target_link_libraries(vibrheo_bench_adaptive_sampling PRIVATE
  vibrheo::calibration CLI11::CLI11 nlohmann_json::nlohmann_json vibrheo_warnings)

add_executable(vibrheo_bench_cost_model cost_model.cpp)
target_link_libraries(vibrheo_bench_cost_model PRIVATE vibrheo_bench_common vibrheo_warnings)
