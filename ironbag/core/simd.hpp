#pragma once
// Runtime instruction-set dispatch for plain hot loops (NDT accumulation, signature and kNN
// distances, the simulator's loops). IRONBAG_HOT_LOOP compiles a function three times, for the
// x86-64-v4 level (AVX-512), the x86-64-v3 level (AVX2, FMA) and the baseline, and the loader
// picks the best one the CPU runs (GCC/Clang function multiversioning through an ifunc). The
// default build therefore runs on every x86-64 CPU and still uses AVX2 or AVX-512 where they
// exist, without -march=native and without changing any type's layout: Eigen's alignment follows
// the baseline in every translation unit, so the library's ABI is the same for every consumer.
// Elsewhere (other compilers, other architectures) the attribute is empty.
//
// Results do not depend on the version that runs: the library is compiled with
// -ffp-contract=off (cmake/ironbagWarnings.cmake), so no multiply-add is fused in one version and
// not in the other, and the hot loops use no reductions whose order could change (the tests
// compare the dispatched build with one built with dispatch off).
//
// IRONBAG_NO_DISPATCH turns dispatch off (IRONBAG_HAVE_DISPATCH 0: baseline code only);
// IRONBAG_NO_AVX512 leaves the AVX-512 versions out (IRONBAG_HAVE_AVX512 0), so that the AVX2
// versions can be checked on CPUs that have AVX-512 too.
#if defined(__GNUC__) && defined(__x86_64__) && defined(__ELF__) && !defined(IRONBAG_NO_DISPATCH)
#define IRONBAG_HAVE_DISPATCH 1
#if defined(IRONBAG_NO_AVX512)
#define IRONBAG_HAVE_AVX512 0
#define IRONBAG_HOT_LOOP __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define IRONBAG_HAVE_AVX512 1
#define IRONBAG_HOT_LOOP __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
#else
#define IRONBAG_HAVE_DISPATCH 0
#define IRONBAG_HAVE_AVX512 0
#define IRONBAG_HOT_LOOP
#endif
// Loops that need intrinsics do not use IRONBAG_HOT_LOOP: the IRON module compiles its kernels
// for each instruction set under these two macros and chooses among them through one function
// table (ironbag/iron/detail/kernels.hpp).
