# `cmake --install BUILD [--prefix PREFIX]`: what another project needs to use vibrheo as a library, and the
# `vibrheo` command with the files it reads at run time (docs/user-guide.md, "Using vibrheo as a library").
#
#   bin/vibrheo
#   lib/libvibrheo_<module>.a (or .so with -DBUILD_SHARED_LIBS=ON)
#   include/vibrheo/<module>/*.hpp
#   lib/cmake/vibrheo/vibrheoConfig.cmake, vibrheoConfigVersion.cmake, vibrheoTargets*.cmake
#   share/vibrheo/scripts/plot_scenario.py, plot_calibration.py
#   share/vibrheo/examples/  (the example scenes, records and meshes, in the source tree's layout)
#
# Another project then says find_package(vibrheo REQUIRED) and links vibrheo::rheology, vibrheo::dem,
# vibrheo::calibration, vibrheo::fem or vibrheo::scenario; vibrheo::vibrheo is the installed command.
# examples/consumer/ is such a project, built against a fresh install by the test "install: ..."
# (tests/install/).  The rules live here rather than in each module's CMakeLists.txt so that those stay
# about building.
include(CMakePackageConfigHelpers)

set(VIBRHEO_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/vibrheo CACHE STRING
    "Where the CMake package files go, relative to the prefix")
mark_as_advanced(VIBRHEO_INSTALL_CMAKEDIR)

set(vibrheo_library_modules rheology dem calibration fem scenario)
set(vibrheo_installed_targets vibrheo)
foreach(module IN LISTS vibrheo_library_modules)
  # vibrheo_<module> is exported as vibrheo::<module>, the name the build tree's alias already uses.
  set_target_properties(vibrheo_${module} PROPERTIES
    EXPORT_NAME ${module}
    VERSION ${PROJECT_VERSION}
    # Before 1.0 a minor version may change the interface, so the shared library's soname carries it.
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  list(APPEND vibrheo_installed_targets vibrheo_${module})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${module}/include/vibrheo/${module}
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vibrheo
          COMPONENT Development
          FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
endforeach()

install(TARGETS ${vibrheo_installed_targets}
  EXPORT vibrheoTargets
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Runtime
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Runtime NAMELINK_COMPONENT Development
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Development)

# The plotting scripts: `vibrheo run` looks for scripts/plot_scenario.py under VIBRHEO_INSTALL_DATADIR
# (app/CMakeLists.txt), i.e. ${CMAKE_INSTALL_FULL_DATADIR}/vibrheo.
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot_scenario.py ${PROJECT_SOURCE_DIR}/scripts/plot_calibration.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/vibrheo/scripts
        COMPONENT Runtime)

# The example scenes keep their layout: scenes name their records and meshes by relative paths
# (e.g. record = "../records/kanai-tajimi-broadband.csv").  examples/consumer/ is a source project, not a scene.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/vibrheo/examples
        COMPONENT Runtime
        PATTERN "consumer" EXCLUDE)

# The package: targets, config and version files.
install(EXPORT vibrheoTargets
        NAMESPACE vibrheo::
        FILE vibrheoTargets.cmake
        DESTINATION ${VIBRHEO_INSTALL_CMAKEDIR}
        COMPONENT Development)

# Static libraries carry their private dependencies to whoever links them, so the package config must find
# those too; shared ones only need what their public headers use.
if(BUILD_SHARED_LIBS)
  set(VIBRHEO_PACKAGE_SHARED_LIBS ON)
else()
  set(VIBRHEO_PACKAGE_SHARED_LIBS OFF)
endif()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/vibrheoConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/vibrheoConfig.cmake
                              INSTALL_DESTINATION ${VIBRHEO_INSTALL_CMAKEDIR})
# Before 1.0 only the same minor version is compatible (0.1.x with 0.1.y, not with 0.2).
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vibrheoConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION}
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vibrheoConfig.cmake ${PROJECT_BINARY_DIR}/vibrheoConfigVersion.cmake
        DESTINATION ${VIBRHEO_INSTALL_CMAKEDIR}
        COMPONENT Development)
