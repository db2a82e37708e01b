#pragma once
// IRON's pair binning by comparison (docs/method.md §2) in portable C++: the reference the table
// kernels are checked against. The scalar kernel is this code compiled for baseline x86-64; the
// AVX2 and AVX-512 kernels compile the same code for their instruction set when the angle table
// does not hold the edges (more than 8 angle bins). Everything here is inlined into the kernel
// that uses it; the loops are written for the vectoriser (no branches, no aliasing: GCC honours
// restrict on parameters, also once inlined, but not on local copies of struct fields).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "ironbag/iron/detail/pair_kernels.hpp"

namespace ironbag::detail {

/// The geometry of one run of candidates j against q: d^2 = |mu_i - mu_j|^2, its distance row
/// (linear in d^2) as the base of the three codes, and the folded angles as |cosines|: between
/// the normals (c1) and between each normal and the line joining the means (c2 seen from i and
/// from j).
[[gnu::always_inline]] inline void pair_geometry(const float* __restrict px, const float* __restrict py,
                                                 const float* __restrict pz, const float* __restrict qx,
                                                 const float* __restrict qy, const float* __restrict qz,
                                                 std::size_t len, Query q, float dist_scale, int last_row, int A,
                                                 float* __restrict o_dsq, float* __restrict o_c1,
                                                 float* __restrict o_c2i, float* __restrict o_c2j,
                                                 int* __restrict o_code1, int* __restrict o_code2i,
                                                 int* __restrict o_code2j) {
  for (std::size_t k = 0; k < len; ++k) {
    const float dx = q.x - px[k], dy = q.y - py[k], dz = q.z - pz[k];
    const float d_sq = dx * dx + dy * dy + dz * dz;
    const float inv_d = 1.0f / std::sqrt(std::max(d_sq, 1e-30f));
    o_dsq[k] = d_sq;
    const int base = std::min(last_row, static_cast<int>(d_sq * dist_scale)) * A;
    o_code1[k] = base, o_code2i[k] = base, o_code2j[k] = base;
    o_c1[k] = std::abs(q.nx * qx[k] + q.ny * qy[k] + q.nz * qz[k]);
    o_c2i[k] = std::abs(q.nx * dx + q.ny * dy + q.nz * dz) * inv_d;
    o_c2j[k] = std::abs(qx[k] * dx + qy[k] * dy + qz[k] * dz) * inv_d;
  }
}

/// Adds to each code the number of edge cosines its |cosine| is at or below: its angle bin.
[[gnu::always_inline]] inline void angle_bins(const float* __restrict c1, const float* __restrict c2i,
                                              const float* __restrict c2j, std::size_t len,
                                              const float* __restrict edges, int count, int* __restrict code1,
                                              int* __restrict code2i, int* __restrict code2j) {
  for (int e = 0; e < count; ++e) {
    const float edge = edges[e];
    for (std::size_t k = 0; k < len; ++k) {
      code1[k] += c1[k] <= edge ? 1 : 0;
      code2i[k] += c2i[k] <= edge ? 1 : 0;
      code2j[k] += c2j[k] <= edge ? 1 : 0;
    }
  }
}

/// pair_geometry and angle_bins in one pass, for up to kFusedAngleBins angle bins: the edge
/// cosines stay in registers (padded with -1, which no |cosine| is at or below) and the cosines
/// are never stored.
inline constexpr int kFusedAngleBins = 8;  // the paper's A
using FusedEdges = std::array<float, kFusedAngleBins - 1>;

[[gnu::always_inline]] inline void pair_geometry_binned(const float* __restrict px, const float* __restrict py,
                                                        const float* __restrict pz, const float* __restrict qx,
                                                        const float* __restrict qy, const float* __restrict qz,
                                                        std::size_t len, Query q, float dist_scale, int last_row,
                                                        int A, FusedEdges edges, float* __restrict o_dsq,
                                                        int* __restrict o_packed) {
  for (std::size_t k0 = 0; k0 < len; k0 += kBlock)  // whole blocks
    for (std::size_t k = k0; k < k0 + kBlock; ++k) {
      const float dx = q.x - px[k], dy = q.y - py[k], dz = q.z - pz[k];
      const float d_sq = dx * dx + dy * dy + dz * dz;
      const float inv_d = 1.0f / std::sqrt(std::max(d_sq, 1e-30f));
      o_dsq[k] = d_sq;
      const int base = std::min(last_row, static_cast<int>(d_sq * dist_scale)) * A;
      const float c1 = std::abs(q.nx * qx[k] + q.ny * qy[k] + q.nz * qz[k]);
      const float c2i = std::abs(q.nx * dx + q.ny * dy + q.nz * dz) * inv_d;
      const float c2j = std::abs(qx[k] * dx + qy[k] * dy + qz[k] * dz) * inv_d;
      int a1 = base, a2i = base, a2j = base;
      for (const float edge : edges) {
        a1 += c1 <= edge ? 1 : 0;
        a2i += c2i <= edge ? 1 : 0;
        a2j += c2j <= edge ? 1 : 0;
      }
      o_packed[k] = pack_bins(a1, a2i, a2j);
    }
}

/// Every candidate of `runs` binned into out.d_sq, out.packed and out.jrow (= j * D * A), the
/// runs one after the other, each rounded up to whole blocks whose entries past the run get
/// d^2 = infinity (never within r). Returns the number of entries written. All runs go through
/// one call: a call per run would cost as much as a run's work.
[[gnu::always_inline]] inline std::size_t bin_by_comparison(const Query& q, const Surfels& s, const CandidateRuns& runs,
                                                            const Binning& bin, const PairBuffers& out) {
  const int DA = bin.distance_bins * bin.angle_bins;
  FusedEdges edges;
  edges.fill(-1.0f);
  const bool fused = bin.angle_bins <= kFusedAngleBins;
  if (fused) std::copy(bin.cos_edges, bin.cos_edges + (bin.angle_bins - 1), edges.begin());
  std::size_t at = 0;
  for (std::size_t r = 0; r < runs.count; ++r) {
    const std::size_t b = runs.begin[r], len = runs.len[r], padded = (len + kBlock - 1) / kBlock * kBlock;
    if (fused) {
      pair_geometry_binned(s.x + b, s.y + b, s.z + b, s.nx + b, s.ny + b, s.nz + b, len, q, bin.dist_scale,
                           bin.distance_bins - 1, bin.angle_bins, edges, out.d_sq + at, out.packed + at);
    } else {
      pair_geometry(s.x + b, s.y + b, s.z + b, s.nx + b, s.ny + b, s.nz + b, padded, q, bin.dist_scale,
                    bin.distance_bins - 1, bin.angle_bins, out.d_sq + at, out.c1 + at, out.c2i + at, out.c2j + at,
                    out.code1 + at, out.code2i + at, out.code2j + at);
      angle_bins(out.c1 + at, out.c2i + at, out.c2j + at, padded, bin.cos_edges, bin.angle_bins - 1, out.code1 + at,
                 out.code2i + at, out.code2j + at);
      for (std::size_t k = at; k < at + padded; ++k) out.packed[k] = pack_bins(out.code1[k], out.code2i[k], out.code2j[k]);
    }
    const int first = static_cast<int>(b) * DA;
    for (std::size_t k = 0; k < padded; ++k) out.jrow[at + k] = first + static_cast<int>(k) * DA;
    for (std::size_t k = len; k < padded; ++k) out.d_sq[at + k] = std::numeric_limits<float>::infinity();
    at += padded;
  }
  return at;
}

}  // namespace ironbag::detail
