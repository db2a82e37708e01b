#pragma once
// The neighbour search of IRON (docs/method.md §2: every pair of surfels within r): a dense grid
// of buckets of edge r over the surfels' bounding box, filled by a counting sort. Every
// neighbour within r of a surfel lies in the 3 x 3 x 3 buckets around its own.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

namespace ironbag::detail {

/// The candidate neighbours of one surfel: up to nine runs of consecutive sorted surfels
/// [begin[r], begin[r] + len[r]), one per (x, y) column of buckets (its three z buckets are
/// adjacent in the sorted order).
struct CandidateRuns {
  std::array<std::size_t, 9> begin, len;
  std::size_t count = 0;
};

class NeighbourBuckets {
 public:
  /// Buckets of edge `r` for the n points (x, y, z); order() then lists them bucket by bucket.
  /// Throws InputError when the points span more than 2^24 buckets.
  void build(const float* x, const float* y, const float* z, std::size_t n, double r);
  /// Sorted position k holds point order()[k].
  const std::vector<int>& order() const { return order_; }

  /// The candidates of sorted point i: the sorted points after i (so each pair is seen once) in
  /// the 27 buckets around its own.
  CandidateRuns after(std::size_t i) const {
    const int b = bucket_[i];
    const int bx = b / x_stride_, by = (b / y_stride_) % dims_.y(), bz = b % dims_.z();
    const int z0 = std::max(0, bz - 1), z1 = std::min(dims_.z() - 1, bz + 1);
    CandidateRuns runs;
    for (int ox = std::max(0, bx - 1); ox <= std::min(dims_.x() - 1, bx + 1); ++ox)
      for (int oy = std::max(0, by - 1); oy <= std::min(dims_.y() - 1, by + 1); ++oy) {
        const int column = ox * x_stride_ + oy * y_stride_;
        const std::size_t begin = std::max<std::size_t>(i + 1, static_cast<std::size_t>(start_[static_cast<std::size_t>(column + z0)]));
        const std::size_t end = static_cast<std::size_t>(start_[static_cast<std::size_t>(column + z1) + 1]);
        if (begin >= end) continue;
        runs.begin[runs.count] = begin;
        runs.len[runs.count] = end - begin;
        ++runs.count;
      }
    return runs;
  }

 private:
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();  // buckets along x, y, z
  int x_stride_ = 0, y_stride_ = 0;                 // bucket index = (x * dims_y + y) * dims_z + z
  std::vector<int> start_;   // bucket b holds sorted points [start_[b], start_[b + 1])
  std::vector<int> bucket_;  // the bucket of every sorted point
  std::vector<int> order_;
  // Scratch of build(): every point's bucket coordinates and bucket, the next free position per
  // bucket.
  std::vector<Eigen::Vector3i> cell_;
  std::vector<int> point_bucket_, fill_;
};

}  // namespace ironbag::detail
