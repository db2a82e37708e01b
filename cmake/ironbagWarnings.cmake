# Warnings for our own targets only: never global, never forced on a parent project.
function(ironbag_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  endif()
endfunction()

# Code generation for our own targets. -fno-math-errno -fno-trapping-math let sqrt and
# float-to-int loops vectorise (we never read errno or trap on floating-point exceptions);
# -ffp-contract=off keeps every multiply and add separately rounded, so the baseline and the AVX2
# versions of the hot loops (ironbag/core/simd.hpp) give bit-identical results.
function(ironbag_optimise target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)
  endif()
endfunction()
