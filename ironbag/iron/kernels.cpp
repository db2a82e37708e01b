#include "ironbag/iron/detail/kernels.hpp"

#include <atomic>

namespace ironbag::detail {

namespace {

constexpr IronKernels kScalar{"scalar", cell_normals_scalar, pairs_by_comparison_scalar, nullptr};
#if IRONBAG_HAVE_DISPATCH
constexpr IronKernels kAvx2{"avx2", cell_normals_avx2, pairs_by_comparison_avx2, pairs_by_table_avx2};
#endif
#if IRONBAG_HAVE_AVX512
constexpr IronKernels kAvx512{"avx512", cell_normals_avx512, pairs_by_comparison_avx512, pairs_by_table_avx512};
#endif

// The features of IRONBAG_TARGET_AVX2 and IRONBAG_TARGET_AVX512 (detail/kernels.hpp).
const IronKernels& best_for_cpu() {
  __builtin_cpu_init();  // needed when called before the constructors ran (a static initialiser)
#if IRONBAG_HAVE_AVX512
  if (__builtin_cpu_supports("avx512f")) return kAvx512;
#endif
#if IRONBAG_HAVE_DISPATCH
  if (__builtin_cpu_supports("avx2")) return kAvx2;
#endif
  return kScalar;
}

std::atomic<const IronKernels*> forced{nullptr};

}  // namespace

const IronKernels& iron_kernels() {
  static const IronKernels& best = best_for_cpu();
  const IronKernels* f = forced.load(std::memory_order_relaxed);
  return f != nullptr ? *f : best;
}

std::vector<const IronKernels*> available_iron_kernels() {
  __builtin_cpu_init();
  std::vector<const IronKernels*> out{&kScalar};
#if IRONBAG_HAVE_DISPATCH
  if (__builtin_cpu_supports("avx2")) out.push_back(&kAvx2);
#endif
#if IRONBAG_HAVE_AVX512
  if (__builtin_cpu_supports("avx512f")) out.push_back(&kAvx512);
#endif
  return out;
}

void force_iron_kernels(const IronKernels* kernels) { forced.store(kernels, std::memory_order_relaxed); }

}  // namespace ironbag::detail
