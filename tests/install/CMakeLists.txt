# Installation as a library (consumer_test.cmake): `cmake --install` this build into a prefix inside the build
# tree, then build and run, against that prefix alone, examples/consumer/ (find_package(vibrheo COMPONENTS
# rheology scenario)) and all_modules/ (every library, every dependency the package declares), and run the
# installed `vibrheo` on an installed example.  It runs at ctest time, after the build, and needs every
# installed target built (the default `all`); about 20 s here.
#
# Linking deal.II's ~200 libraries (with a static vibrheo::fem) takes GNU ld over a minute on a busy 2-core
# machine and lld or gold a few seconds, so the consumers are linked with one of those when the compiler can
# use it (the linker is the consumer's choice; what is tested is the package, not the linker).
include(CheckLinkerFlag)
set(vibrheo_consumer_linker_flags "${CMAKE_EXE_LINKER_FLAGS}")
if(NOT CMAKE_EXE_LINKER_FLAGS MATCHES "-fuse-ld=")
  check_linker_flag(CXX -fuse-ld=lld VIBRHEO_LINKER_LLD)
  if(VIBRHEO_LINKER_LLD)
    string(APPEND vibrheo_consumer_linker_flags " -fuse-ld=lld")
  else()
    check_linker_flag(CXX -fuse-ld=gold VIBRHEO_LINKER_GOLD)
    if(VIBRHEO_LINKER_GOLD)
      string(APPEND vibrheo_consumer_linker_flags " -fuse-ld=gold")
    endif()
  endif()
endif()
string(STRIP "${vibrheo_consumer_linker_flags}" vibrheo_consumer_linker_flags)

string(REPLACE ";" "," vibrheo_modules_csv "${vibrheo_library_modules}")
add_test(NAME "install: the consumer example builds and runs against an installed vibrheo"
         COMMAND ${CMAKE_COMMAND}
                 -DVIBRHEO_BUILD_DIR=${PROJECT_BINARY_DIR}
                 -DVIBRHEO_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-test
                 -DCONFIG=$<CONFIG>
                 "-DGENERATOR=${CMAKE_GENERATOR}"
                 "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
                 "-DC_COMPILER=${CMAKE_C_COMPILER}"
                 "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
                 "-DEXE_LINKER_FLAGS=${vibrheo_consumer_linker_flags}"
                 -DBINDIR=${CMAKE_INSTALL_BINDIR}
                 -DINCLUDEDIR=${CMAKE_INSTALL_INCLUDEDIR}
                 -DDATADIR=${CMAKE_INSTALL_DATADIR}
                 -DCMAKEDIR=${VIBRHEO_INSTALL_CMAKEDIR}
                 -DMODULES=${vibrheo_modules_csv}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
set_tests_properties("install: the consumer example builds and runs against an installed vibrheo" PROPERTIES
  LABELS install
  TIMEOUT 600)
