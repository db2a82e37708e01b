# Warnings for our own targets only: never global, never forced on a parent project.
function(ironbag_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  endif()
endfunction()

# Code generation for our own targets. -fno-math-errno -fno-trapping-math let sqrt and
# float-to-int loops vectorise (we never read errno or trap on floating-point exceptions);
# IRONBAG_NATIVE opts into this CPU's instruction set (not by default).
function(ironbag_optimise target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -fno-math-errno -fno-trapping-math)
    if(IRONBAG_NATIVE)
      target_compile_options(${target} PRIVATE -march=native)
    endif()
  endif()
endfunction()
