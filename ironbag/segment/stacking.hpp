#pragma once
// Joining the parts of an object that something in front cut apart (docs/method.md §9). Things in
// a room stand on the floor: a cluster that floats above it (a person's body above a table top
// that hides the hips, a table top above the legs it hides) belongs with the cluster right under
// it. With the floor known, a floating cluster A is joined with a cluster B when B reaches lower
// than A, B's top lies at most max_gap_m below A's bottom, and most of B's footprint on the floor
// lies under A's. Objects standing side by side on the floor float nowhere and are never joined
// this way; nor is a thing on a table with the table: most of the table's footprint lies outside
// the thing's. An A that reaches the floor elsewhere (a table top with one of its legs) is joined
// with a B that ends just under the part of A that overhangs it (another leg).
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ironbag/segment/cluster_union.hpp"
#include "ironbag/segment/dbscan.hpp"
#include "ironbag/segment/floor.hpp"

namespace ironbag {

struct StackingConfig {
  bool enabled = true;
  double min_lift_m = 0.15;        ///< A floats: its lowest cell mean is at least this high above the floor
  double max_gap_m = 0.6;          ///< most height between B's top and A's bottom [m]
  /// B's top may reach this far above A's bottom, and B's bottom lies at least this far below it [m]
  double tolerance_m = 0.1;
  double footprint_cell_m = 0.1;   ///< footprints are sets of squares of this edge on the floor [m]
  double min_under_share = 0.6;    ///< share of B's squares next to (within one square of) one of A's
  /// Also join B with an A that does not float as a whole when B stands under the squares where
  /// A's lowest point is at least min_lift_m high (A overhangs B: a table top with one of its legs
  /// in A), B's top at most overhang_gap_m below A's lowest point there
  bool overhang = true;
  double overhang_gap_m = 0.2;     ///< [m]
  /// Throws ConfigError naming the first field out of range.
  void validate() const;
};

/// Joins stacked clusters in place: labels are renumbered 0..count-1 in the order of each joined
/// group's lowest old label, so an unjoined frame keeps its numbering. Keeps its buffers between
/// calls (one per thread).
class StackJoin {
 public:
  explicit StackJoin(StackingConfig config = {});
  /// `points` are the points `clusters` labels (the cell means), `floor` the frame's floor.
  /// Returns the number of joins made (none for more than 2^21 clusters, far beyond a frame's).
  int run(std::span<const Eigen::Vector3d> points, const Plane& floor, Clusters& clusters);
  const StackingConfig& config() const { return config_; }

 private:
  struct Extent {
    double bottom, top;
    std::size_t first, last;  // the cluster's squares in squares_[first, last)
  };
  bool under(const Extent& lower, const Extent& upper) const;
  template <class Over>
  double share_under(const Extent& lower, const Extent& upper, Over over) const;

  StackingConfig config_;
  std::vector<Extent> extent_;
  std::vector<std::uint64_t> squares_;  // (cluster << 42) | packed square, sorted
  std::vector<double> square_bottom_;   // the lowest height of the cluster's points in each square
  std::vector<std::pair<std::uint64_t, double>> keyed_;  // (square key, height) of every clustered point
  ClusterUnion groups_;
};

}  // namespace ironbag
