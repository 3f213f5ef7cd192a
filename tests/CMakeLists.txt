# The test executables link with gold when the toolchain accepts it: GNU ld takes ~90 s for each executable
# that links deal.II on the project's machine, gold ~4 s. Only here: the same DEM code linked with gold ran
# 10 - 25 % slower (3.7 - 4.1e7 against 4.5 - 4.8e7 particle-steps/s, 2000 grains, one core, 2026-12-16), so
# the vibrheo command and the benchmarks keep the default linker. -DVIBRHEO_TESTS_USE_GOLD=OFF turns it off.
option(VIBRHEO_TESTS_USE_GOLD "Link the test executables with gold when the toolchain accepts -fuse-ld=gold" ON)
if(VIBRHEO_TESTS_USE_GOLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=gold" VIBRHEO_HAVE_GOLD)
  if(VIBRHEO_HAVE_GOLD)
    add_link_options(-fuse-ld=gold)
  endif()
endif()

add_subdirectory(rheology)
add_subdirectory(dem)
add_subdirectory(calibration)
add_subdirectory(fem)
add_subdirectory(scenario)
add_subdirectory(app)
add_subdirectory(install)
