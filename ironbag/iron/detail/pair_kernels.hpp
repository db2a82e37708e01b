#pragma once
// The pair kernels of IRON (docs/method.md §2): for one surfel i and its candidate neighbours j,
// the distance bin and the three angle bins of every pair, and the pairs within r. One scalar
// kernel is the reference (pair_kernels.cpp, binning by comparing with the edges); the AVX2 and
// AVX-512 kernels (pair_kernels_avx2.cpp, pair_kernels_avx512.cpp) give the same pairs with the
// same bins in the same order. detail/kernels.hpp chooses among them.
#include <cstddef>
#include <vector>

#include "ironbag/core/config.hpp"
#include "ironbag/iron/detail/bins.hpp"
#include "ironbag/iron/detail/buckets.hpp"

namespace ironbag::detail {

/// Candidates are binned in whole blocks of this many (the floats of one AVX-512 vector), so no
/// kernel has a remainder loop. The surfel arrays have kBlock entries of room past their end;
/// what is computed from them is never counted (beyond a run's end).
inline constexpr std::size_t kBlock = 16;

/// The three bins of a pair, d * A + a for a1, a2 seen from i and a2 seen from j, packed in one
/// word of three fields of kPackBits (D * A <= kMaxIronHistogramBins fits one field).
inline constexpr int kPackBits = 10;
inline constexpr int kPackMask = (1 << kPackBits) - 1;
static_assert(kMaxIronHistogramBins <= (1 << kPackBits));
[[gnu::always_inline]] inline int pack_bins(int a1, int a2i, int a2j) {
  return a1 | (a2i << kPackBits) | (a2j << (2 * kPackBits));
}

/// The surfels (means and normals), structure of arrays, sorted by bucket, kBlock entries of
/// room after the last.
struct Surfels {
  const float *x, *y, *z, *nx, *ny, *nz;
};
/// Surfel i, whose pairs a kernel bins.
struct Query {
  float x, y, z, nx, ny, nz;
};
struct Binning {
  int distance_bins, angle_bins;
  float dist_scale;               ///< D / (r^2 + 1e-6): the distance bin is floor(d^2 dist_scale)
  float r_sq;
  const float* cos_edges;         ///< angle_bins - 1 descending edge cosines (iron_cos_edges)
  const AngleTable* table;        ///< the same edges as a table (the table kernels only)
};

/// What a kernel writes. For each pair within r (0 < d^2 <= r^2), in candidate order: `packed`,
/// its three bins (pack_bins), and `row1` = j * D * A + a1 bin, the entry of j's first histogram
/// it increments. The rest is per-candidate scratch of the comparing kernels: every run's
/// candidates one after the other, each run rounded up to whole blocks.
struct PairBuffers {
  float *d_sq, *c1, *c2i, *c2j;
  int *code1, *code2i, *code2j, *packed, *jrow;
  int *near_packed, *near_row1;
};

/// One surfel's pairs: bins q against every candidate of `runs` and writes the pairs within r to
/// out.near_packed and out.near_row1; returns how many.
using PairKernel = std::size_t (*)(const Query& q, const Surfels& s, const CandidateRuns& runs, const Binning& bin,
                                   const PairBuffers& out);

/// Owns the arrays of PairBuffers, sized for `surfels` surfels.
class PairBufferStore {
 public:
  /// Room for every candidate of one surfel: at most all surfels, in up to nine runs rounded up to
  /// whole blocks; the compacted pairs get room for one more vector store (16 entries). The
  /// scratch is only for kernels that need it (`scratch`).
  PairBuffers resize(std::size_t surfels, bool scratch) {
    const std::size_t room = surfels + 9 * kBlock;
    if (scratch && d_sq_.size() < room) {
      for (auto* v : {&d_sq_, &c1_, &c2i_, &c2j_}) v->resize(room);
      for (auto* v : {&code1_, &code2i_, &code2j_, &packed_, &jrow_}) v->resize(room);
    }
    if (near_packed_.size() < room + kBlock)
      for (auto* v : {&near_packed_, &near_row1_}) v->resize(room + kBlock);
    return {d_sq_.data(),   c1_.data(),     c2i_.data(),     c2j_.data(),         code1_.data(),    code2i_.data(),
            code2j_.data(), packed_.data(), jrow_.data(), near_packed_.data(), near_row1_.data()};
  }

 private:
  std::vector<float> d_sq_, c1_, c2i_, c2j_;
  std::vector<int> code1_, code2i_, code2j_, packed_, jrow_, near_packed_, near_row1_;
};

}  // namespace ironbag::detail
