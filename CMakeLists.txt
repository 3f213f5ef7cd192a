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
include(GNUInstallDirs)

include(cmake/Warnings.cmake)
# -DVIBRHEO_SANITIZE=ON: AddressSanitizer + UndefinedBehaviorSanitizer on every target, in a build folder of its
# own (scripts/sanitizer_tests.sh, docs/reliability.md).
option(VIBRHEO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (a build folder of its own)" OFF)
include(cmake/Sanitizers.cmake)
include(cmake/Dependencies.cmake)

# Static libraries by default (the build's own executables and benchmarks); -DBUILD_SHARED_LIBS=ON builds
# shared ones, the lighter choice for installing vibrheo for other projects (docs/user-guide.md).
option(BUILD_SHARED_LIBS "Build the vibrheo libraries as shared libraries" OFF)
# Installed binaries find the installed shared libraries next to them ($ORIGIN), and the dependencies
# outside the system's default folders where they were found at link time.
if(NOT DEFINED CMAKE_INSTALL_RPATH)
  file(RELATIVE_PATH vibrheo_bin_to_lib ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
  set(CMAKE_INSTALL_RPATH "$ORIGIN" "$ORIGIN/${vibrheo_bin_to_lib}")
endif()
if(NOT DEFINED CMAKE_INSTALL_RPATH_USE_LINK_PATH)
  set(CMAKE_INSTALL_RPATH_USE_LINK_PATH TRUE)
endif()

add_subdirectory(rheology)
add_subdirectory(dem)
add_subdirectory(calibration)
add_subdirectory(fem)
add_subdirectory(scenario)
add_subdirectory(app)
add_subdirectory(bench)

# `cmake --install`: libraries, headers, the command, its scripts and examples, the CMake package.
include(cmake/Install.cmake)

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
