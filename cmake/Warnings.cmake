# Warnings for the project's own targets only (never for imported ones).
add_library(vibrheo_warnings INTERFACE)
target_compile_options(vibrheo_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)
option(VIBRHEO_WERROR "Treat warnings as errors" OFF)
if(VIBRHEO_WERROR)
  target_compile_options(vibrheo_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Werror>)
endif()
