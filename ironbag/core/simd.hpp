#pragma once
// Runtime instruction-set dispatch for the few hot loops (IRON pairs, NDT accumulation, signature
// distances). IRONBAG_HOT_LOOP compiles a function three times, for the x86-64-v4 level (AVX-512),
// the x86-64-v3 level (AVX2, FMA) and the baseline, and the loader picks the best one the CPU
// runs (GCC/Clang function multiversioning through an ifunc). The default build therefore runs on
// every x86-64 CPU and still uses AVX2 or AVX-512 where they exist, without -march=native and
// without changing any type's layout: Eigen's
// alignment follows the baseline in every translation unit, so the library's ABI is the same for
// every consumer. Elsewhere (other compilers, other architectures) the attribute is empty.
//
// Results do not depend on the version that runs: the library is compiled with
// -ffp-contract=off (cmake/ironbagWarnings.cmake), so no multiply-add is fused in one version and
// not in the other, and the hot loops use no reductions whose order could change
// (tests/isa checks the dispatched build against one with dispatch off).
//
// IRONBAG_NO_AVX512 leaves the AVX-512 versions out (IRONBAG_HAVE_AVX512 0): the tests build the
// library so too, to check the AVX2 versions on CPUs that have AVX-512.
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
// Where a loop needs intrinsics, IRONBAG_HAVE_DISPATCH guards a pair of functions of one name,
// __attribute__((target("avx2"))) and __attribute__((target("default"))), which the loader
// chooses between in the same way; or one function per instruction set, chosen once by
// __builtin_cpu_supports (the IRON pair kernels).
