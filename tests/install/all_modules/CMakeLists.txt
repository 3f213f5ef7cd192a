# Every installed target at once, as a project of its own (run by tests/install/consumer_test.cmake): without
# COMPONENTS, find_package(vibrheo) must find everything that vibrheo's libraries need.  For static libraries
# this is where a private dependency missing from the package shows up, as an undefined reference or an
# unknown target at link time; for shared ones, as a library the program cannot load.
cmake_minimum_required(VERSION 3.25)
# C: a static vibrheo::dem links HDF5 and MPI, found with FindHDF5 and FindMPI (which need it).
project(vibrheo_all_modules LANGUAGES C CXX)

find_package(vibrheo 0.1 REQUIRED)

add_executable(vibrheo_all_modules main.cpp)
target_link_libraries(vibrheo_all_modules PRIVATE
  vibrheo::rheology vibrheo::dem vibrheo::calibration vibrheo::fem vibrheo::scenario)
target_compile_definitions(vibrheo_all_modules PRIVATE VIBRHEO_EXE="$<TARGET_FILE:vibrheo::vibrheo>")
