#pragma once
// IRON's kernels behind one function table: the eigenvalue filter and normals of every cell
// (cell_normals.cpp) and the pair kernels (detail/pair_kernels.hpp), each for baseline x86-64
// ("scalar"), AVX2 and AVX-512. The table is chosen once, from the CPU's features; every kernel
// gives the same bits as the scalar one (the library is built with -ffp-contract=off, and the
// vector kernels do the scalar operations in the scalar order), so the choice changes speed only.
// IRONBAG_NO_DISPATCH leaves only the scalar kernels in the build, IRONBAG_NO_AVX512 leaves out
// the AVX-512 ones (ironbag/core/simd.hpp).
#include <cstddef>
#include <vector>

#include "ironbag/core/simd.hpp"
#include "ironbag/iron/detail/pair_kernels.hpp"

// The instruction sets of the vector kernels; kernels.cpp checks the CPU for the same features.
#if IRONBAG_HAVE_DISPATCH
#define IRONBAG_TARGET_AVX2 __attribute__((target("avx2")))
#endif
#if IRONBAG_HAVE_AVX512
#define IRONBAG_TARGET_AVX512 __attribute__((target("avx512f")))
#endif

namespace ironbag::detail {

/// The covariances of n cells, one column per entry, and what cell_normals writes: the normal
/// (eigenvector of the smallest eigenvalue) and `ok`, 1 when the cell passes the eigenvalue
/// filter of docs/method.md §2 and 0 otherwise.
struct CellColumns {
  std::size_t n;
  const double *xx, *xy, *xz, *yy, *yz, *zz;
  double *nx, *ny, *nz, *ok;
};
using CellNormalsKernel = void (*)(const CellColumns& cells, double max_planarity_ratio, double min_linearity_ratio);

struct IronKernels {
  const char* name;                  ///< "scalar", "avx2" or "avx512"
  CellNormalsKernel cell_normals;
  PairKernel pairs_by_comparison;    ///< any bin count
  PairKernel pairs_by_table;         ///< when the AngleTable is valid; null for the scalar reference
};

/// The kernels IRON runs: the best set this CPU runs (chosen on first use), unless a test forced
/// another with force_iron_kernels.
const IronKernels& iron_kernels();
/// Every set this build has and this CPU runs, the scalar reference first.
std::vector<const IronKernels*> available_iron_kernels();
/// For tests: iron_kernels() returns `kernels` from now on (nullptr: the CPU's choice again).
/// IronExtractor reads the choice when constructed.
void force_iron_kernels(const IronKernels* kernels);

// The kernels of each instruction set.
void cell_normals_scalar(const CellColumns& cells, double max_planarity_ratio, double min_linearity_ratio);
std::size_t pairs_by_comparison_scalar(const Query&, const Surfels&, const CandidateRuns&, const Binning&,
                                       const PairBuffers&);
#if IRONBAG_HAVE_DISPATCH
void cell_normals_avx2(const CellColumns& cells, double max_planarity_ratio, double min_linearity_ratio);
std::size_t pairs_by_comparison_avx2(const Query&, const Surfels&, const CandidateRuns&, const Binning&,
                                     const PairBuffers&);
std::size_t pairs_by_table_avx2(const Query&, const Surfels&, const CandidateRuns&, const Binning&,
                                const PairBuffers&);
#endif
#if IRONBAG_HAVE_AVX512
void cell_normals_avx512(const CellColumns& cells, double max_planarity_ratio, double min_linearity_ratio);
std::size_t pairs_by_comparison_avx512(const Query&, const Surfels&, const CandidateRuns&, const Binning&,
                                       const PairBuffers&);
std::size_t pairs_by_table_avx512(const Query&, const Surfels&, const CandidateRuns&, const Binning&,
                                  const PairBuffers&);
#endif

}  // namespace ironbag::detail
