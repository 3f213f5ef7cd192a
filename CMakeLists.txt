# vibrheo: predicting when vibration weakens granular flows.
#
# One build, one library target per module (vibrheo::rheology, ...), and the
# `vibrheo` command in app/.  All dependencies come from Debian packages and
# are found through their own CMake package configurations (see
# cmake/Dependencies.cmake and docs/dependencies.md for why each is here).
cmake_minimum_required(VERSION 3.25)

# FindHDF5 needs the C language enabled.
project(vibrheo VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(CTest)
include(cmake/Warnings.cmake)
include(cmake/Dependencies.cmake)

add_subdirectory(rheology)
add_subdirectory(dem)
add_subdirectory(calibration)
add_subdirectory(fem)
add_subdirectory(scenario)
add_subdirectory(app)
add_subdirectory(bench)

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
