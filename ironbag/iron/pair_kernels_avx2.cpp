// The AVX2 pair kernels (detail/pair_kernels.hpp), eight candidates at a time: by the angle
// table, and by comparison for bin counts the table does not hold. Both give the scalar kernel's
// pairs, bins and order. Intrinsics, because GCC's vectoriser turns neither the table lookups
// into permutations nor the compaction into a permutation looked up by the lanes' mask.
#include "ironbag/iron/detail/kernels.hpp"

#if IRONBAG_HAVE_DISPATCH
#include <immintrin.h>

#include <array>
#include <cstdint>

#include "ironbag/iron/detail/pair_binning.hpp"

namespace ironbag::detail {

namespace {

// For each 8-bit mask, the positions of its set bits packed from the low byte up.
constexpr std::array<std::uint64_t, 256> compaction_table() {
  std::array<std::uint64_t, 256> table{};
  for (unsigned mask = 0; mask < 256; ++mask) {
    std::uint64_t packed = 0;
    int out = 0;
    for (unsigned bit = 0; bit < 8; ++bit)
      if ((mask >> bit) & 1U) packed |= std::uint64_t{bit} << (8 * out++);
    table[mask] = packed;
  }
  return table;
}
constexpr std::array<std::uint64_t, 256> kCompaction = compaction_table();

// Stores the lanes of `packed` and `row1` that are set in the 8-bit `mask`, in lane order, at
// near_packed + count and near_row1 + count (eight entries are written; the arrays have room),
// and returns the new count.
[[gnu::always_inline]] IRONBAG_TARGET_AVX2 inline std::size_t store_within(unsigned mask, __m256i packed, __m256i row1,
                                                                           int* near_packed, int* near_row1,
                                                                           std::size_t count) {
  const __m256i order = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(static_cast<long long>(kCompaction[mask])));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(near_packed + count), _mm256_permutevar8x32_epi32(packed, order));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(near_row1 + count), _mm256_permutevar8x32_epi32(row1, order));
  return count + static_cast<std::size_t>(__builtin_popcount(mask));
}

// The angle bins of eight |cosines| by AngleTable: its 16 cells are two registers of 8, so each
// lookup is two permutations and a blend.
[[gnu::always_inline]] IRONBAG_TARGET_AVX2 inline __m256i table_bins(__m256 c, const __m256 edge[2],
                                                                     const __m256i above[2]) {
  const __m256 cells = _mm256_set1_ps(static_cast<float>(AngleTable::kCells));
  const __m256i cell =
      _mm256_min_epi32(_mm256_cvttps_epi32(_mm256_mul_ps(c, cells)), _mm256_set1_epi32(AngleTable::kCells - 1));
  const __m256i upper = _mm256_cmpgt_epi32(cell, _mm256_set1_epi32(7));  // cells 8-15: the second register
  const __m256 e = _mm256_blendv_ps(_mm256_permutevar8x32_ps(edge[0], cell), _mm256_permutevar8x32_ps(edge[1], cell),
                                    _mm256_castsi256_ps(upper));
  const __m256i count = _mm256_blendv_epi8(_mm256_permutevar8x32_epi32(above[0], cell),
                                           _mm256_permutevar8x32_epi32(above[1], cell), upper);
  // At or below the edge: all ones, which is -1.
  return _mm256_sub_epi32(count, _mm256_castps_si256(_mm256_cmp_ps(c, e, _CMP_LE_OQ)));
}

// a0 b0 + a1 b1 + a2 b2, summed left to right as the scalar expression is.
[[gnu::always_inline]] IRONBAG_TARGET_AVX2 inline __m256 dot3(__m256 a0, __m256 b0, __m256 a1, __m256 b1, __m256 a2,
                                                              __m256 b2) {
  return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(a0, b0), _mm256_mul_ps(a1, b1)), _mm256_mul_ps(a2, b2));
}

}  // namespace

// pair_geometry_binned (detail/pair_binning.hpp) operation for operation in the same order,
// with the angle bins looked up in the AngleTable and the pairs within r compacted in registers:
// the same bins, pairs and order as the scalar kernel. Needs bin.table->valid.
IRONBAG_TARGET_AVX2 std::size_t pairs_by_table_avx2(const Query& q, const Surfels& s, const CandidateRuns& runs,
                                                    const Binning& bin, const PairBuffers& out) {
  static_assert(AngleTable::kCells == 16 && kBlock % 8 == 0);
  const AngleTable& t = *bin.table;
  const int DA = bin.distance_bins * bin.angle_bins;
  // In locals: the vector stores may alias anything, so fields would be reloaded after each.
  int *const near_packed = out.near_packed, *const near_row1 = out.near_row1;
  const __m256 edge[2] = {_mm256_loadu_ps(t.edge.data()), _mm256_loadu_ps(t.edge.data() + 8)};
  const __m256i above[2] = {_mm256_loadu_si256(reinterpret_cast<const __m256i*>(t.above.data())),
                            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(t.above.data() + 8))};
  const __m256 x = _mm256_set1_ps(q.x), y = _mm256_set1_ps(q.y), z = _mm256_set1_ps(q.z);
  const __m256 nx = _mm256_set1_ps(q.nx), ny = _mm256_set1_ps(q.ny), nz = _mm256_set1_ps(q.nz);
  const __m256 tiny = _mm256_set1_ps(1e-30f), one = _mm256_set1_ps(1.0f), scale = _mm256_set1_ps(bin.dist_scale);
  const __m256 r_sq = _mm256_set1_ps(bin.r_sq), zero = _mm256_setzero_ps();
  const __m256i rows = _mm256_set1_epi32(bin.distance_bins - 1), bins = _mm256_set1_epi32(bin.angle_bins);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i lane_rows = _mm256_mullo_epi32(lane, _mm256_set1_epi32(DA));
  const __m256i mask_a1 = _mm256_set1_epi32(kPackMask);
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
  std::size_t count = 0;
  for (std::size_t r = 0; r < runs.count; ++r) {
    const std::size_t b = runs.begin[r], len = runs.len[r];
    const float *px = s.x + b, *py = s.y + b, *pz = s.z + b, *qx = s.nx + b, *qy = s.ny + b, *qz = s.nz + b;
    const int first_row = static_cast<int>(b) * DA;
    for (std::size_t k = 0; k < len; k += 8) {
      const __m256 jx = _mm256_loadu_ps(qx + k), jy = _mm256_loadu_ps(qy + k), jz = _mm256_loadu_ps(qz + k);
      const __m256 dx = _mm256_sub_ps(x, _mm256_loadu_ps(px + k)), dy = _mm256_sub_ps(y, _mm256_loadu_ps(py + k)),
                   dz = _mm256_sub_ps(z, _mm256_loadu_ps(pz + k));
      const __m256 d_sq = dot3(dx, dx, dy, dy, dz, dz);
      const __m256 inv_d = _mm256_div_ps(one, _mm256_sqrt_ps(_mm256_max_ps(d_sq, tiny)));
      const __m256i row = _mm256_cvttps_epi32(_mm256_mul_ps(d_sq, scale));
      const __m256i base = _mm256_mullo_epi32(_mm256_min_epi32(rows, row), bins);
      const __m256 c1 = _mm256_and_ps(dot3(nx, jx, ny, jy, nz, jz), abs_mask);
      const __m256 c2i = _mm256_mul_ps(_mm256_and_ps(dot3(nx, dx, ny, dy, nz, dz), abs_mask), inv_d);
      const __m256 c2j = _mm256_mul_ps(_mm256_and_ps(dot3(jx, dx, jy, dy, jz, dz), abs_mask), inv_d);
      const __m256i a1 = _mm256_add_epi32(base, table_bins(c1, edge, above));
      const __m256i a2i = _mm256_add_epi32(base, table_bins(c2i, edge, above));
      const __m256i a2j = _mm256_add_epi32(base, table_bins(c2j, edge, above));
      const __m256i packed = _mm256_or_si256(_mm256_or_si256(a1, _mm256_slli_epi32(a2i, kPackBits)),
                                             _mm256_slli_epi32(a2j, 2 * kPackBits));  // pack_bins
      // Within r, not coincident, and not past the run's end.
      const __m256 within = _mm256_and_ps(_mm256_cmp_ps(d_sq, r_sq, _CMP_LE_OQ), _mm256_cmp_ps(d_sq, zero, _CMP_GT_OQ));
      const __m256i inside = _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(len - k)), lane);
      const auto mask = static_cast<unsigned>(_mm256_movemask_ps(_mm256_and_ps(within, _mm256_castsi256_ps(inside))));
      const __m256i jrow = _mm256_add_epi32(_mm256_set1_epi32(first_row + static_cast<int>(k) * DA), lane_rows);
      const __m256i row1 = _mm256_add_epi32(jrow, _mm256_and_si256(packed, mask_a1));
      count = store_within(mask, packed, row1, near_packed, near_row1, count);
    }
  }
  return count;
}

// The scalar kernel's binning compiled for AVX2, and its compaction eight candidates at a time.
IRONBAG_TARGET_AVX2 std::size_t pairs_by_comparison_avx2(const Query& q, const Surfels& s, const CandidateRuns& runs,
                                                         const Binning& bin, const PairBuffers& out) {
  static_assert(kBlock % 8 == 0);
  const std::size_t candidates = bin_by_comparison(q, s, runs, bin, out);
  const float* d_sq = out.d_sq;
  const int *packed_in = out.packed, *jrow_in = out.jrow;
  int *const near_packed = out.near_packed, *const near_row1 = out.near_row1;
  const __m256 limit = _mm256_set1_ps(bin.r_sq), zero = _mm256_setzero_ps();
  const __m256i mask_a1 = _mm256_set1_epi32(kPackMask);
  std::size_t count = 0;
  for (std::size_t k = 0; k < candidates; k += 8) {
    const __m256 d = _mm256_loadu_ps(d_sq + k);
    const __m256 in = _mm256_and_ps(_mm256_cmp_ps(d, limit, _CMP_LE_OQ), _mm256_cmp_ps(d, zero, _CMP_GT_OQ));
    const auto mask = static_cast<unsigned>(_mm256_movemask_ps(in));
    const __m256i packed = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(packed_in + k));
    const __m256i jrow = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(jrow_in + k));
    const __m256i row1 = _mm256_add_epi32(jrow, _mm256_and_si256(packed, mask_a1));
    count = store_within(mask, packed, row1, near_packed, near_row1, count);
  }
  return count;
}

}  // namespace ironbag::detail
#endif
