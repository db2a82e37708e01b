#pragma once
// IRON descriptors: one per NDT cell with a well-defined normal and enough neighbours
// (method.md §2). Each descriptor is two D x A histograms side by side (angles between normals,
// and between a normal and the line to the neighbour), rows normalised so each sums to 1.
#include <array>
#include <cstdint>
#include <vector>

#include "ironbag/core/config.hpp"
#include "ironbag/core/types.hpp"
#include "ironbag/ndt/ndt_map.hpp"

namespace ironbag {

struct Descriptors {
  RowMatrixf values;           ///< rows = descriptors, cols = 2*D*A
  std::vector<int> cell;       ///< index into NdtMap::cells of each row
  int rows() const { return static_cast<int>(values.rows()); }
};

namespace detail {
/// IRON's angle bins by table lookup (the AVX-512 and AVX2 pair kernels in descriptor.cpp). The
/// bin of a |cosine| c is the number of bin edges (cosines, descending) at or above c. [0, 1] is
/// cut into kCells cells of 1 / kCells; c lies in cell min(floor(kCells c), kCells - 1). When no
/// cell holds two edges (`valid`), the bin is the number of edges in the cells above c's plus one
/// when c is at or below the edge in its own cell: the same comparisons' outcome as counting the
/// edges one by one.
struct AngleTable {
  static constexpr int kCells = 16;
  std::array<float, kCells> edge{};  ///< the edge in each cell, -1 (below every c) when none
  std::array<int, kCells> above{};   ///< the number of edges in the cells above
  bool valid = false;                ///< no cell holds two edges
  AngleTable() = default;
  explicit AngleTable(const std::vector<float>& descending_edges);
  /// The bin of c >= 0, looked up as the kernels do (needs `valid`).
  int bin(float c) const;
};
/// The angle bin edges of IRON (method.md §2), as cosines: cos(b w) for b = 1 .. angle_bins - 1,
/// descending, with w = (pi / 2 + 1e-6) / angle_bins.
std::vector<float> iron_cos_edges(int angle_bins);
}  // namespace detail

/// Computes descriptors. Reuses buffers between calls; one instance per thread.
class IronExtractor {
 public:
  explicit IronExtractor(IronConfig config = {});
  void compute(const NdtMap& map, Descriptors& out);
  Descriptors compute(const NdtMap& map);
  const IronConfig& config() const { return config_; }

 private:
  void collect_surfels(const NdtMap& map);
  void sort_into_buckets();
  void accumulate_pairs();
  void count_pairs(std::size_t near);
  void normalise(Descriptors& out) const;

  IronConfig config_;
  // Surfels (cells with a normal), structure of arrays, sorted by neighbour bucket, with kBlock
  // entries of room after the last (descriptor.cpp).
  std::vector<float> mx_, my_, mz_, nx_, ny_, nz_;
  std::vector<int> cell_;
  std::vector<double> cov_;              // every cell's covariance entries and normal, one column each
  std::vector<double> normal_ok_;        // per cell: passes the eigenvalue filter (1) or not (0)
  // Dense grid of buckets of edge r over the surfels' bounding box: bucket b holds sorted
  // surfels [bucket_start_[b], bucket_start_[b + 1]).
  std::vector<int> bucket_start_;
  std::vector<int> bucket_of_;
  Eigen::Vector3i bucket_dims_ = Eigen::Vector3i::Zero();  // of the last cloud: zero when it had no surfel
  std::vector<int> order_;
  std::vector<std::int32_t> hist1_, hist2_;   // per surfel D*A counts
  std::vector<std::int32_t> local1_, local2_; // the current surfel's counts, in interleaved lanes
  std::vector<float> cos_edges_;
  detail::AngleTable table_;
  // Per-pair scratch of the vectorised inner loop.
  std::vector<float> d_sq_, c1_, c2i_, c2j_;
  std::vector<int> code1_, code2i_, code2j_, packed_, jrow_;
  std::vector<int> near_packed_, near_row1_;  // bins of the pairs within r, compacted
};

/// True when a cell passes the eigenvalue filter of method.md §2 (l0/l1 <= 0.9, l1/l2 >= 0.1);
/// `normal` receives the eigenvector of the smallest eigenvalue.
bool cell_normal(const Eigen::Matrix3d& covariance, const IronConfig& config, Eigen::Vector3d& normal);

}  // namespace ironbag
