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

# IRONBAG_NATIVE: this CPU's whole instruction set (-march=native), also inside Eigen. It changes
# the alignment of Eigen types in our public headers, so it must reach every translation unit
# that includes them: it is a PUBLIC option of the library, passed on to the command, the tests
# and, through the exported target, to consumers (a mix of flags would corrupt memory).
function(ironbag_native target)
  if(IRONBAG_NATIVE AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PUBLIC -march=native)
  endif()
endfunction()
