#pragma once
// Fragments that DBSCAN cut off an object (docs/method.md §9). A thin connection (a chair's
// tube, a table's leg, a basin's rim) leaves too few points in its cells, and one missing cell
// more than eps bridges separates a part: a seat from its back, a handlebar from its bike. Such a
// part is small. A cluster of at most max_cells described cells is joined with the nearest other
// object whose cell means come within max_gap_m of its own. Objects larger than that are never
// joined with each other, so things standing side by side keep apart.
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "ironbag/segment/cluster_union.hpp"
#include "ironbag/segment/dbscan.hpp"

namespace ironbag {

struct FragmentConfig {
  bool enabled = true;
  int max_cells = 30;       ///< a cluster of at most this many described cells is a fragment
  double max_gap_m = 0.2;   ///< most distance of the nearest cell means of fragment and object [m]
  /// Throws ConfigError naming the first field out of range.
  void validate() const;
};

/// Joins fragments with their nearest object in place. Every fragment picks its object among the
/// clusters as DBSCAN (and the stacked parts) left them, so the result does not depend on the
/// clusters' order; labels are then renumbered 0..count-1 in the order of each joined group's
/// lowest old label, so a frame without fragments keeps its numbering. Keeps its buffers between
/// calls (one per thread).
class FragmentJoin {
 public:
  explicit FragmentJoin(FragmentConfig config = {});
  /// `points` are the points `clusters` labels (the cell means); per cluster, `cells` its
  /// described cells and `object` whether it is an object at all (the only clusters that join or
  /// are joined). Returns the number of fragments joined.
  int run(std::span<const Eigen::Vector3d> points, std::span<const int> cells, std::span<const std::uint8_t> object,
          Clusters& clusters);
  const FragmentConfig& config() const { return config_; }

 private:
  FragmentConfig config_;
  std::vector<std::int32_t> start_, members_;  // each cluster's points, compressed rows ...
  std::vector<std::int32_t> next_;             // ... and the next free slot of each while filling
  std::vector<Eigen::Vector3d> low_, high_;    // each cluster's box
  std::vector<int> target_;                    // each fragment's object, or -1
  ClusterUnion groups_;
};

}  // namespace ironbag
