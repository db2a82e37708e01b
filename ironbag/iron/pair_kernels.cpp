// The scalar pair kernel, the reference of the others (detail/pair_kernels.hpp): binning by
// comparison (detail/pair_binning.hpp), then the pairs within r compacted in order.
#include "ironbag/iron/detail/kernels.hpp"
#include "ironbag/iron/detail/pair_binning.hpp"

namespace ironbag::detail {

std::size_t pairs_by_comparison_scalar(const Query& q, const Surfels& s, const CandidateRuns& runs, const Binning& bin,
                                       const PairBuffers& out) {
  const std::size_t candidates = bin_by_comparison(q, s, runs, bin, out);
  // Branch-free: every entry is written at `count`, which moves on only for a pair within r
  // (about half of the candidates of the 27 buckets lie beyond r).
  const float r_sq = bin.r_sq;
  const float* __restrict d_sq = out.d_sq;
  const int *__restrict packed = out.packed, *__restrict jrow = out.jrow;
  int *__restrict near_packed = out.near_packed, *__restrict near_row1 = out.near_row1;
  std::size_t count = 0;
  for (std::size_t k = 0; k < candidates; ++k) {
    near_packed[count] = packed[k];
    near_row1[count] = jrow[k] + (packed[k] & kPackMask);
    count += (d_sq[k] <= r_sq && d_sq[k] > 0.0f) ? 1 : 0;
  }
  return count;
}

}  // namespace ironbag::detail
