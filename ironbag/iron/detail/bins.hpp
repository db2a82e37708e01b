#pragma once
// IRON's bins (docs/method.md §2; the histograms of paper IV): a value v in [0, range] falls in
// bin floor(v * bins / (range + 1e-6)). Distances are binned on |mu_i - mu_j|^2 by one multiply;
// angles in [0, pi/2] are binned on their |cosine| against the edge cosines, so no acos is
// needed, either edge by edge or by the lookup table of the vector pair kernels.
#include <array>
#include <vector>

namespace ironbag::detail {

/// The 1e-6 of docs/method.md §2 that keeps the top of a range inside the last bin.
inline constexpr double kBinEpsilon = 1e-6;

/// The angle bin edges of IRON as cosines: cos(b w) for b = 1 .. angle_bins - 1, descending,
/// with w = (pi / 2 + 1e-6) / angle_bins. An angle is in bin b when its |cosine| is at or below
/// exactly b of them.
std::vector<float> iron_cos_edges(int angle_bins);

/// The angle bins by table lookup. The bin of a |cosine| c is the number of edges at or above c.
/// [0, 1] is cut into kCells cells of 1 / kCells; c lies in cell min(floor(kCells c), kCells - 1).
/// When no cell holds two edges (`valid`), the bin is the number of edges in the cells above c's
/// plus one when c is at or below the edge in its own cell: the outcome of the same comparisons
/// as counting the edges one by one. Sixteen cells fit one AVX-512 register (two AVX2 ones) and
/// are valid up to 8 angle bins, the paper's A.
struct AngleTable {
  static constexpr int kCells = 16;
  std::array<float, kCells> edge{};  ///< the edge in each cell, -1 (below every c) when none
  std::array<int, kCells> above{};   ///< the number of edges in the cells above
  bool valid = false;                ///< no cell holds two edges
  AngleTable() = default;
  explicit AngleTable(const std::vector<float>& descending_edges);
  /// The bin of c >= 0, looked up as the vector kernels do (needs `valid`).
  int bin(float c) const;
};

}  // namespace ironbag::detail
