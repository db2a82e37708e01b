# Warnings for our own targets only: never global, never forced on a parent project.
function(ironbag_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  endif()
endfunction()

# Opt-in CPU-specific code generation (IRONBAG_NATIVE), per target, never on by default.
function(ironbag_optimise target)
  if(IRONBAG_NATIVE AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -march=native)
  endif()
endfunction()
