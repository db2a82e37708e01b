#pragma once
// NDT map: a voxel grid of `cell_size_m` aligned to the world grid (cell index =
// floor(coordinate / c)); every cell with enough points holds their mean and covariance
// (docs/method.md §1).
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "ironbag/core/config.hpp"
#include "ironbag/core/types.hpp"
#include "ironbag/ndt/voxel_table.hpp"

namespace ironbag {

struct NdtCell {
  Eigen::Vector3d mean;
  Eigen::Matrix3d covariance;  ///< divided by N (as the IRON reference does), not N-1
  Eigen::Vector3i index;       ///< integer voxel coordinates
  int points = 0;
};

struct NdtMap {
  double cell_size_m = 0.0;
  std::vector<NdtCell> cells;  ///< ordered by first point falling into the cell
};

/// Builds NDT maps. Keeps its buffers between calls, so a builder reused for many clouds does
/// not allocate per point. Not thread-safe: use one builder per thread.
class NdtBuilder {
 public:
  explicit NdtBuilder(NdtConfig config = {});
  /// Builds the map of `cloud` into `map` (reusing its storage). `seed` drives subsampling
  /// only (when config.subsample_fraction < 1). A Cloud converts to the span; so do points
  /// held elsewhere (the Python module's numpy arrays), without a copy.
  void build(std::span<const Point> cloud, NdtMap& map, std::uint64_t seed = 0);
  NdtMap build(std::span<const Point> cloud, std::uint64_t seed = 0);
  /// After build(): for each point of that cloud, the index into map.cells of its cell, or -1
  /// for a point that was skipped (not finite, filtered out) or whose cell was dropped.
  void point_cells(std::vector<std::int32_t>& cell_of_point) const;
  const NdtConfig& config() const { return config_; }

 private:
  // Sums of one cell's point offsets from the cell's corner (the count is kept apart, in counts_):
  // x y z xx | xy xz yy yz | zz, added four at a time (ndt_map.cpp).
  struct Moments {
    static constexpr int kSize = 9;
    double v[kSize] = {};
    void merge(const Moments& other);
  };
  bool passes_filters(const Point& p, std::size_t i, std::uint64_t seed) const;
  void apply_filters(std::span<const Point> cloud, std::uint64_t seed);
  void sum_points(std::size_t n);

  NdtConfig config_;
  std::vector<std::int64_t> keys_;        // packed voxel key of every point (VoxelTable::kEmpty: unused)
  std::vector<double> rx_, ry_, rz_;      // every point's offset from its voxel's corner
  detail::VoxelTable table_;              // voxel key -> slot
  std::vector<Eigen::Vector3i> index_;    // voxel of every slot, in order of first point
  std::vector<Moments> even_, odd_;       // moments of every slot: even and odd points; then all
  std::vector<int> counts_;               // points counted per slot (at most max_points_per_cell, if set)
  std::vector<std::int32_t> cell_of_slot_;  // index into map.cells of every slot, -1 when dropped
  std::size_t points_ = 0;                // points of the last cloud built
};

}  // namespace ironbag
