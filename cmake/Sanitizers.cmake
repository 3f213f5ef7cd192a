# -DVIBRHEO_SANITIZE=ON: every target of the build (libraries, tests, the command) compiled and linked with
# AddressSanitizer and UndefinedBehaviorSanitizer (docs/reliability.md, "Sanitizers and fuzzing").
#
#   -fsanitize=address,undefined        heap/stack/global overflows, use after free/return, leaks (LeakSanitizer,
#                                       on at exit with ASAN_OPTIONS=detect_leaks=1), and undefined behaviour:
#                                       signed overflow, bad shifts, misaligned or null access, bad enum or bool
#                                       loads, out-of-bounds array indexing the compiler can see, ...
#   -fsanitize=float-cast-overflow      a double converted to an integer that cannot hold it (GCC leaves it out
#                                       of -fsanitize=undefined; clang has it there already)
#   -fno-sanitize-recover=undefined     the first undefined behaviour stops the program (exit code != 0), so
#                                       that a test cannot pass with a UBSan report in its output
#   -fno-omit-frame-pointer             whole stack traces in every report
#
# Use it in a build folder of its own (scripts/sanitizer_tests.sh: build-asan at -O1 -g1);
# the system libraries (deal.II, HDF5, Open MPI, Highway, ...) are not instrumented, only vibrheo's code is.
# Highway's run-time dispatch is unaffected (it picks the best target the CPU has; every target is compiled
# with the same sanitizer flags). Leaks inside Open MPI / HDF5 at exit are filtered by
# tests/fuzz/lsan.supp (scripts/sanitizer_tests.sh passes it to LeakSanitizer).
#
# VIBRHEO_SANITIZE_FLAGS replaces the list (e.g. "-fsanitize=undefined" alone, or "-fsanitize=thread").
if(VIBRHEO_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    message(FATAL_ERROR "VIBRHEO_SANITIZE needs GCC or Clang (got ${CMAKE_CXX_COMPILER_ID})")
  endif()
  set(vibrheo_sanitize_default -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    list(APPEND vibrheo_sanitize_default -fsanitize=float-cast-overflow)
  endif()
  set(VIBRHEO_SANITIZE_FLAGS "${vibrheo_sanitize_default}" CACHE STRING "The sanitizer flags of -DVIBRHEO_SANITIZE=ON")
  # Every target of this build, C and C++ (add_compile_options applies to the folders added after it: include
  # this file before the add_subdirectory calls).
  add_compile_options(${VIBRHEO_SANITIZE_FLAGS})
  # libstdc++'s cheap checks (operator[] of vector, string, span and array in bounds, front()/back() of an empty
  # container, ...): out-of-bounds reads that stay inside a container's capacity are invisible to ASan.
  add_compile_definitions(_GLIBCXX_ASSERTIONS)
  # The link step needs the -fsanitize flags too (the runtime libraries); -fno-omit-frame-pointer is harmless.
  add_link_options(${VIBRHEO_SANITIZE_FLAGS})
  message(STATUS "vibrheo: sanitizers on: ${VIBRHEO_SANITIZE_FLAGS}")
endif()
