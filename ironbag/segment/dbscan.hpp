#pragma once
// DBSCAN (Ester, Kriegel, Sander & Xu 1996) over points in 3-D, such as the means of a frame's NDT
// cells (paper VI-E, docs/method.md §9): a point with at least `min_points` points (itself
// included) within eps is a core point; core points within eps of each other share a cluster;
// a point within eps of a core point but not core itself is a border point of one of those
// clusters; every other point is noise. Neighbours are found on a grid of buckets of edge eps
// (a point's neighbours lie in the 3 x 3 x 3 buckets around its own), not by testing all pairs.
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace ironbag {

struct DbscanConfig {
  double eps_m = 0.1;   ///< neighbourhood radius [m] (distances <= eps are neighbours)
  int min_points = 4;   ///< points within eps, the point itself included, that make it a core point
  /// Throws ConfigError naming the field unless eps_m is finite and > 0 and min_points >= 1.
  void validate() const;
};

struct Clusters {
  static constexpr int kNoise = -1;
  std::vector<int> label;        ///< per point: its cluster 0..count-1, or kNoise
  std::vector<std::uint8_t> core;  ///< per point: 1 for a core point
  int count = 0;                 ///< number of clusters
};

/// Runs DBSCAN. Keeps its buffers between calls (one per thread). Deterministic: clusters are
/// numbered in the order of their lowest-index core point, and a border point joins the cluster
/// of its nearest core neighbour (the lowest index among equally near ones).
class Dbscan {
 public:
  explicit Dbscan(DbscanConfig config = {});
  /// Clusters `points` into `out`. Throws InputError when more than 2^24 neighbour entries lie within
  /// eps (a memory bound), or when the points' extent would need a grid
  /// of more than 2^21 buckets along an axis (coordinates far beyond a room), naming the extent.
  void run(std::span<const Eigen::Vector3d> points, Clusters& out);
  Clusters run(std::span<const Eigen::Vector3d> points);
  const DbscanConfig& config() const { return config_; }

 private:
  void bucket(std::span<const Eigen::Vector3d> points);
  void find_neighbours(std::span<const Eigen::Vector3d> points);
  int find_root(int i);

  DbscanConfig config_;
  std::vector<std::int64_t> keys_;       // bucket key of every point
  std::vector<std::int32_t> order_;      // points sorted by bucket key
  std::vector<std::int64_t> sorted_keys_;
  std::vector<std::int32_t> start_, neighbours_;  // neighbour lists, compressed rows (self excluded)
  std::vector<std::int32_t> parent_;     // union-find over the core points
};

}  // namespace ironbag
