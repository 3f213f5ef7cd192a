# A project of its own that uses an installed vibrheo (docs/user-guide.md, "Using vibrheo as a library"):
#
#   cmake --install build --prefix $HOME/opt/vibrheo
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=$HOME/opt/vibrheo
#   cmake --build build-consumer && build-consumer/vibrheo_consumer
#
# The test "install: ..." (tests/install/) does exactly this against a fresh install in the build tree.
cmake_minimum_required(VERSION 3.25)

# C++ alone: the components asked for below need no C (a static vibrheo's vibrheo::dem and vibrheo::calibration
# would: they link HDF5 and MPI, which CMake finds with FindHDF5 and FindMPI, and these need the C language).
project(vibrheo_consumer LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(vibrheo 0.1 REQUIRED COMPONENTS rheology scenario)
message(STATUS "vibrheo ${vibrheo_VERSION} from ${vibrheo_DIR}")

# The targets bring their include folders, C++20 and their dependencies (vibrheo::scenario brings vibrheo::fem).
add_executable(vibrheo_consumer main.cpp)
target_link_libraries(vibrheo_consumer PRIVATE vibrheo::rheology vibrheo::scenario)
