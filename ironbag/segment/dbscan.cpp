#include "ironbag/segment/dbscan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "ironbag/core/error.hpp"

namespace ironbag {
namespace {

// Bucket coordinates are packed into 21 bits each, relative to the points' lowest corner.
constexpr int kKeyBits = 21;
constexpr std::int64_t kMaxBucket = (std::int64_t{1} << kKeyBits) - 2;  // room for the +1 neighbour
/// Most neighbour-list entries (pairs within eps, each counted from both ends) kept at once: 64 MB.
/// The cell means of a frame have a few dozen neighbours each at the scene's eps; a far larger eps
/// or many points in one spot are refused instead of exhausting memory.
constexpr std::size_t kMaxNeighbourEntries = std::size_t{1} << 24;

std::int64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (x << (2 * kKeyBits)) | (y << kKeyBits) | z;
}

}  // namespace

void DbscanConfig::validate() const {
  if (!std::isfinite(eps_m) || eps_m <= 0.0) throw ConfigError("dbscan.eps_m must be finite and > 0");
  if (min_points < 1) throw ConfigError("dbscan.min_points must be >= 1");
}

Dbscan::Dbscan(DbscanConfig config) : config_(config) { config_.validate(); }

Clusters Dbscan::run(std::span<const Eigen::Vector3d> points) {
  Clusters out;
  run(points, out);
  return out;
}

// Every point's bucket floor((p - lowest) / eps), and the points sorted by bucket: the points of
// one (x, y) column of buckets are then contiguous and ordered by z.
void Dbscan::bucket(std::span<const Eigen::Vector3d> points) {
  const std::size_t n = points.size();
  Eigen::Vector3d lowest = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d highest = -lowest;
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) throw InputError("DBSCAN needs finite points");
    lowest = lowest.cwiseMin(p);
    highest = highest.cwiseMax(p);
  }
  const double extent = (highest - lowest).maxCoeff();
  if (extent / config_.eps_m >= static_cast<double>(kMaxBucket))
    throw InputError("the points span " + std::to_string(extent) + " m, more than " + std::to_string(kMaxBucket) +
                     " DBSCAN buckets of eps = " + std::to_string(config_.eps_m) + " m");
  keys_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d b = ((points[i] - lowest) / config_.eps_m).array().floor();
    keys_[i] = pack(static_cast<std::int64_t>(b.x()), static_cast<std::int64_t>(b.y()), static_cast<std::int64_t>(b.z()));
  }
  order_.resize(n);
  std::iota(order_.begin(), order_.end(), 0);
  std::sort(order_.begin(), order_.end(), [&](std::int32_t a, std::int32_t b) {
    return keys_[static_cast<std::size_t>(a)] < keys_[static_cast<std::size_t>(b)] ||
           (keys_[static_cast<std::size_t>(a)] == keys_[static_cast<std::size_t>(b)] && a < b);
  });
  sorted_keys_.resize(n);
  for (std::size_t k = 0; k < n; ++k) sorted_keys_[k] = keys_[static_cast<std::size_t>(order_[k])];
}

// The neighbour lists (within eps, self excluded), as compressed rows in increasing index: for
// each of the nine bucket columns around a point, the run of buckets z-1 .. z+1 is one range of
// the sorted points, found by binary search.
void Dbscan::find_neighbours(std::span<const Eigen::Vector3d> points) {
  const std::size_t n = points.size();
  const double eps_sq = config_.eps_m * config_.eps_m;
  const std::int64_t mask = (std::int64_t{1} << kKeyBits) - 1;
  start_.assign(n + 1, 0);
  neighbours_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t key = keys_[i];
    const std::int64_t bx = key >> (2 * kKeyBits), by = (key >> kKeyBits) & mask, bz = key & mask;
    const std::size_t first = neighbours_.size();
    for (std::int64_t x = std::max<std::int64_t>(0, bx - 1); x <= bx + 1; ++x)
      for (std::int64_t y = std::max<std::int64_t>(0, by - 1); y <= by + 1; ++y) {
        const auto lo = std::lower_bound(sorted_keys_.begin(), sorted_keys_.end(), pack(x, y, std::max<std::int64_t>(0, bz - 1)));
        const auto hi = std::upper_bound(lo, sorted_keys_.end(), pack(x, y, bz + 1));
        if (neighbours_.size() + static_cast<std::size_t>(hi - lo) > kMaxNeighbourEntries)
          throw InputError("DBSCAN: the points have more than " + std::to_string(kMaxNeighbourEntries) +
                           " neighbours within eps = " + std::to_string(config_.eps_m) + " m in all (the limit)");
        for (auto k = lo; k != hi; ++k) {
          const std::int32_t j = order_[static_cast<std::size_t>(k - sorted_keys_.begin())];
          if (static_cast<std::size_t>(j) != i && (points[static_cast<std::size_t>(j)] - points[i]).squaredNorm() <= eps_sq)
            neighbours_.push_back(j);
        }
      }
    std::sort(neighbours_.begin() + static_cast<std::ptrdiff_t>(first), neighbours_.end());
    start_[i + 1] = static_cast<std::int32_t>(neighbours_.size());
  }
}

int Dbscan::find_root(int i) {
  while (parent_[static_cast<std::size_t>(i)] != i) {
    parent_[static_cast<std::size_t>(i)] = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(i)])];
    i = parent_[static_cast<std::size_t>(i)];
  }
  return i;
}

void Dbscan::run(std::span<const Eigen::Vector3d> points, Clusters& out) {
  const std::size_t n = points.size();
  out.label.assign(n, Clusters::kNoise);
  out.core.assign(n, 0);
  out.count = 0;
  if (n == 0) return;
  bucket(points);
  find_neighbours(points);
  for (std::size_t i = 0; i < n; ++i) out.core[i] = start_[i + 1] - start_[i] + 1 >= config_.min_points ? 1 : 0;
  // Core points within eps of each other: one cluster (union-find; the root is the lowest index).
  parent_.resize(n);
  std::iota(parent_.begin(), parent_.end(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!out.core[i]) continue;
    for (std::int32_t k = start_[i]; k < start_[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(neighbours_[static_cast<std::size_t>(k)]);
      if (!out.core[j]) continue;
      const int a = find_root(static_cast<int>(i)), b = find_root(static_cast<int>(j));
      if (a != b) parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  }
  // Clusters numbered by their lowest core point.
  for (std::size_t i = 0; i < n; ++i) {
    if (!out.core[i]) continue;
    const auto root = static_cast<std::size_t>(find_root(static_cast<int>(i)));
    if (root == i) out.label[i] = out.count++;
    else out.label[i] = out.label[root];
  }
  // Border points: the cluster of the nearest core neighbour.
  for (std::size_t i = 0; i < n; ++i) {
    if (out.core[i]) continue;
    double nearest = std::numeric_limits<double>::infinity();
    for (std::int32_t k = start_[i]; k < start_[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(neighbours_[static_cast<std::size_t>(k)]);
      const double d = (points[j] - points[i]).squaredNorm();
      if (out.core[j] && d < nearest) {
        nearest = d;
        out.label[i] = out.label[j];
      }
    }
  }
}

}  // namespace ironbag
