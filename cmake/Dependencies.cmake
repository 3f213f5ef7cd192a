# Every dependency is found through its own CMake package configuration (or
# CMake's own find module, for HDF5).  docs/dependencies.md says why each one
# is part of the project.

# HDF5: deal.II in Debian links the Open MPI build of HDF5.  Selecting the
# parallel build everywhere guarantees that one process never loads two HDF5
# libraries (serial and parallel), whichever of our modules it links.
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "vibrheo needs the Open MPI build of HDF5 (libhdf5-openmpi-dev), "
                      "the one deal.II links; found a serial HDF5 at ${HDF5_INCLUDE_DIRS}")
endif()

# The Open MPI HDF5 headers include mpi.h.
find_package(MPI REQUIRED COMPONENTS C)

find_package(Boost 1.74 REQUIRED)                      # Boost::headers (Boost.Math: distributions)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)            # Eigen3::Eigen
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR}) # deal.II targets / macros
find_package(SUNDIALS 6 REQUIRED)                     # SUNDIALS::ida, ::arkode, ::kinsol
find_package(NLopt 2.7 REQUIRED)                      # NLopt::nlopt
find_package(hwy 1.0 REQUIRED)                        # hwy::hwy (Highway: portable SIMD with run-time dispatch)
find_package(CLI11 2.1 REQUIRED)                      # CLI11::CLI11
find_package(tomlplusplus 3.3 REQUIRED)               # tomlplusplus::tomlplusplus
find_package(fmt 9 REQUIRED)                          # fmt::fmt
find_package(nlohmann_json 3.10 REQUIRED)             # nlohmann_json::nlohmann_json
if(BUILD_TESTING)
  find_package(Catch2 2.13 REQUIRED)                  # Catch2::Catch2WithMain
  include(Catch)
endif()

message(STATUS "vibrheo dependencies: HDF5 ${HDF5_VERSION} (parallel), Eigen ${Eigen3_VERSION}, "
               "deal.II ${DEAL_II_PACKAGE_VERSION}, SUNDIALS ${SUNDIALS_VERSION}, NLopt ${NLopt_VERSION}, "
               "CLI11 ${CLI11_VERSION}, toml++ ${tomlplusplus_VERSION}, fmt ${fmt_VERSION}, "
               "nlohmann_json ${nlohmann_json_VERSION}")
