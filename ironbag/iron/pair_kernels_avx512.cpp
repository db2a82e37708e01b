// The AVX-512 pair kernels (detail/pair_kernels.hpp), sixteen candidates at a time: by the angle
// table, and by comparison for bin counts the table does not hold. Both give the scalar kernel's
// pairs, bins and order. Intrinsics, because GCC's vectoriser turns neither the table lookups
// into permutations nor the compaction into vpcompressd.
#include "ironbag/iron/detail/kernels.hpp"

#if IRONBAG_HAVE_AVX512
#include <immintrin.h>

#include "ironbag/iron/detail/pair_binning.hpp"

namespace ironbag::detail {

namespace {

// The maskz forms with every lane set are the plain instructions: the plain intrinsics start
// from an "undefined" register, which GCC 12 reports as maybe uninitialised once inlined.
constexpr __mmask16 kAll = 0xFFFF;

// The angle bins of sixteen |cosines| by AngleTable: one register holds its 16 cells, so a
// lookup is two permutations and one comparison instead of seven comparisons and seven adds.
[[gnu::always_inline]] IRONBAG_TARGET_AVX512 inline __m512i table_bins(__m512 c, __m512 edge, __m512i above) {
  const __m512 cells = _mm512_set1_ps(static_cast<float>(AngleTable::kCells));
  const __m512i cell = _mm512_maskz_min_epi32(kAll, _mm512_maskz_cvttps_epi32(kAll, _mm512_mul_ps(c, cells)),
                                              _mm512_set1_epi32(AngleTable::kCells - 1));
  const __m512i count = _mm512_maskz_permutexvar_epi32(kAll, cell, above);
  const __mmask16 at_or_below = _mm512_cmp_ps_mask(c, _mm512_maskz_permutexvar_ps(kAll, cell, edge), _CMP_LE_OQ);
  return _mm512_mask_add_epi32(count, at_or_below, count, _mm512_set1_epi32(1));
}

// a0 b0 + a1 b1 + a2 b2, summed left to right as the scalar expression is.
[[gnu::always_inline]] IRONBAG_TARGET_AVX512 inline __m512 dot3(__m512 a0, __m512 b0, __m512 a1, __m512 b1,
                                                                __m512 a2, __m512 b2) {
  return _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(a0, b0), _mm512_mul_ps(a1, b1)), _mm512_mul_ps(a2, b2));
}

}  // namespace

// pair_geometry_binned (detail/pair_binning.hpp) operation for operation in the same order,
// with the angle bins looked up in the AngleTable and the pairs within r compacted in registers
// (vpcompressd), so no candidate's distance, bins or row is stored and reloaded: the same bins,
// pairs and order as the scalar kernel. Needs bin.table->valid.
IRONBAG_TARGET_AVX512 std::size_t pairs_by_table_avx512(const Query& q, const Surfels& s, const CandidateRuns& runs,
                                                        const Binning& bin, const PairBuffers& out) {
  static_assert(AngleTable::kCells == 16 && kBlock % 16 == 0);
  const AngleTable& t = *bin.table;
  const int DA = bin.distance_bins * bin.angle_bins;
  // In locals: the vector stores may alias anything, so fields would be reloaded after each.
  int *const near_packed = out.near_packed, *const near_row1 = out.near_row1;
  const __m512 edge = _mm512_loadu_ps(t.edge.data());
  const __m512i above = _mm512_loadu_si512(t.above.data());
  const __m512 x = _mm512_set1_ps(q.x), y = _mm512_set1_ps(q.y), z = _mm512_set1_ps(q.z);
  const __m512 nx = _mm512_set1_ps(q.nx), ny = _mm512_set1_ps(q.ny), nz = _mm512_set1_ps(q.nz);
  const __m512 tiny = _mm512_set1_ps(1e-30f), one = _mm512_set1_ps(1.0f), scale = _mm512_set1_ps(bin.dist_scale);
  const __m512 r_sq = _mm512_set1_ps(bin.r_sq), zero = _mm512_setzero_ps();
  const __m512i rows = _mm512_set1_epi32(bin.distance_bins - 1), bins = _mm512_set1_epi32(bin.angle_bins);
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i lane_rows = _mm512_mullo_epi32(lane, _mm512_set1_epi32(DA));
  const __m512i mask_a1 = _mm512_set1_epi32(kPackMask);
  std::size_t count = 0;
  for (std::size_t r = 0; r < runs.count; ++r) {
    const std::size_t b = runs.begin[r], len = runs.len[r];
    const float *px = s.x + b, *py = s.y + b, *pz = s.z + b, *qx = s.nx + b, *qy = s.ny + b, *qz = s.nz + b;
    const int first_row = static_cast<int>(b) * DA;
    for (std::size_t k = 0; k < len; k += 16) {
      const __m512 jx = _mm512_loadu_ps(qx + k), jy = _mm512_loadu_ps(qy + k), jz = _mm512_loadu_ps(qz + k);
      const __m512 dx = _mm512_sub_ps(x, _mm512_loadu_ps(px + k)), dy = _mm512_sub_ps(y, _mm512_loadu_ps(py + k)),
                   dz = _mm512_sub_ps(z, _mm512_loadu_ps(pz + k));
      const __m512 d_sq = dot3(dx, dx, dy, dy, dz, dz);
      const __m512 inv_d = _mm512_div_ps(one, _mm512_maskz_sqrt_ps(kAll, _mm512_maskz_max_ps(kAll, d_sq, tiny)));
      const __m512i row = _mm512_maskz_cvttps_epi32(kAll, _mm512_mul_ps(d_sq, scale));
      const __m512i base = _mm512_mullo_epi32(_mm512_maskz_min_epi32(kAll, rows, row), bins);
      const __m512 c1 = _mm512_abs_ps(dot3(nx, jx, ny, jy, nz, jz));
      const __m512 c2i = _mm512_mul_ps(_mm512_abs_ps(dot3(nx, dx, ny, dy, nz, dz)), inv_d);
      const __m512 c2j = _mm512_mul_ps(_mm512_abs_ps(dot3(jx, dx, jy, dy, jz, dz)), inv_d);
      const __m512i a1 = _mm512_add_epi32(base, table_bins(c1, edge, above));
      const __m512i a2i = _mm512_add_epi32(base, table_bins(c2i, edge, above));
      const __m512i a2j = _mm512_add_epi32(base, table_bins(c2j, edge, above));
      const __m512i packed = _mm512_or_si512(_mm512_or_si512(a1, _mm512_maskz_slli_epi32(kAll, a2i, kPackBits)),
                                             _mm512_maskz_slli_epi32(kAll, a2j, 2 * kPackBits));  // pack_bins
      // Within r, not coincident, and not past the run's end.
      const __mmask16 near = _mm512_cmp_ps_mask(d_sq, r_sq, _CMP_LE_OQ) & _mm512_cmp_ps_mask(d_sq, zero, _CMP_GT_OQ) &
                             _mm512_cmplt_epi32_mask(_mm512_add_epi32(lane, _mm512_set1_epi32(static_cast<int>(k))),
                                                     _mm512_set1_epi32(static_cast<int>(len)));
      const __m512i jrow = _mm512_add_epi32(_mm512_set1_epi32(first_row + static_cast<int>(k) * DA), lane_rows);
      const __m512i row1 = _mm512_add_epi32(jrow, _mm512_and_si512(packed, mask_a1));
      _mm512_storeu_si512(near_packed + count, _mm512_maskz_compress_epi32(near, packed));
      _mm512_storeu_si512(near_row1 + count, _mm512_maskz_compress_epi32(near, row1));
      count += static_cast<std::size_t>(__builtin_popcount(near));
    }
  }
  return count;
}

// The scalar kernel's binning compiled for AVX-512, and its compaction sixteen candidates at a
// time (vpcompressd).
IRONBAG_TARGET_AVX512 std::size_t pairs_by_comparison_avx512(const Query& q, const Surfels& s,
                                                             const CandidateRuns& runs, const Binning& bin,
                                                             const PairBuffers& out) {
  static_assert(kBlock % 16 == 0);
  const std::size_t candidates = bin_by_comparison(q, s, runs, bin, out);
  const float* d_sq = out.d_sq;
  const int *packed_in = out.packed, *jrow = out.jrow;
  int *const near_packed = out.near_packed, *const near_row1 = out.near_row1;
  const __m512 limit = _mm512_set1_ps(bin.r_sq), zero = _mm512_setzero_ps();
  const __m512i mask_a1 = _mm512_set1_epi32(kPackMask);
  std::size_t count = 0;
  for (std::size_t k = 0; k < candidates; k += 16) {
    const __m512 d = _mm512_loadu_ps(d_sq + k);
    const __mmask16 near = _mm512_cmp_ps_mask(d, limit, _CMP_LE_OQ) & _mm512_cmp_ps_mask(d, zero, _CMP_GT_OQ);
    const __m512i packed = _mm512_loadu_si512(packed_in + k);
    const __m512i row1 = _mm512_add_epi32(_mm512_loadu_si512(jrow + k), _mm512_and_si512(packed, mask_a1));
    _mm512_storeu_si512(near_packed + count, _mm512_maskz_compress_epi32(near, packed));
    _mm512_storeu_si512(near_row1 + count, _mm512_maskz_compress_epi32(near, row1));
    count += static_cast<std::size_t>(__builtin_popcount(near));
  }
  return count;
}

}  // namespace ironbag::detail
#endif
