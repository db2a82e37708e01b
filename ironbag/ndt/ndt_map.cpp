#include "ironbag/ndt/ndt_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ironbag/core/error.hpp"
#include "ironbag/core/parallel.hpp"

namespace ironbag {

namespace {

// A dense index grid is used while the bounding box has at most this many voxels (32 MiB of
// int32); larger boxes (whole rooms at fine cells) fall back to sorting voxel keys.
constexpr std::int64_t kMaxDenseVoxels = std::int64_t{1} << 23;
// Voxel coordinates are packed into 21 bits each for the sort fallback.
constexpr std::int64_t kKeyBits = 21;
constexpr std::int64_t kKeyOffset = std::int64_t{1} << (kKeyBits - 1);
// Marks a point that is not used (non-finite, out of range, not drawn) in the voxel buffer.
constexpr int kSkipped = std::numeric_limits<int>::min();

bool keep_point(const Point& p, const NdtConfig& config, std::uint64_t seed, std::size_t i) {
  if (!p.allFinite()) return false;
  if (config.max_range_m > 0.0 && p.cast<double>().squaredNorm() > config.max_range_m * config.max_range_m)
    return false;
  if (config.subsample_fraction < 1.0) {
    const double u = static_cast<double>(mix64(seed ^ mix64(i)) >> 11) * 0x1.0p-53;
    if (u >= config.subsample_fraction) return false;
  }
  return true;
}

// floor() without a libm call (baseline x86-64 has no SSE4.1 round instruction): truncate,
// then step down for negative non-integers. Exact for |v| < 2^31.
inline int floor_int(double v) {
  const int t = static_cast<int>(v);
  return t - (v < static_cast<double>(t) ? 1 : 0);
}

Eigen::Vector3i voxel_of(const Point& p, double inv_cell) {
  return Eigen::Vector3i(floor_int(p.x() * inv_cell), floor_int(p.y() * inv_cell), floor_int(p.z() * inv_cell));
}

std::int64_t pack_key(const Eigen::Vector3i& v) {
  return ((v.x() + kKeyOffset) << (2 * kKeyBits)) | ((v.y() + kKeyOffset) << kKeyBits) | (v.z() + kKeyOffset);
}

}  // namespace

NdtBuilder::NdtBuilder(NdtConfig config) : config_(config) {
  if (!(config_.cell_size_m > 0.0)) throw ConfigError("ndt.cell_size_m must be > 0");
}

NdtMap NdtBuilder::build(const Cloud& cloud, std::uint64_t seed) {
  NdtMap map;
  build(cloud, map, seed);
  return map;
}

void NdtBuilder::build(const Cloud& cloud, NdtMap& map, std::uint64_t seed) {
  const double inv_cell = 1.0 / config_.cell_size_m;
  map.cell_size_m = config_.cell_size_m;
  map.cells.clear();
  slots_.clear();

  // Pass 1: voxel bounding box of the kept points (method.md §1: index = floor(x / c)).
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  Eigen::Vector3i hi = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
  std::size_t kept = 0;
  const double limit = static_cast<double>(kKeyOffset - 1) * config_.cell_size_m;
  voxels_.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Point& p = cloud[i];
    if (!keep_point(p, config_, seed, i)) {
      voxels_[i].x() = kSkipped;
      continue;
    }
    if (std::abs(p.x()) >= limit || std::abs(p.y()) >= limit || std::abs(p.z()) >= limit)
      throw InputError("point " + std::to_string(i) + " lies too far from the origin for the NDT grid");
    const Eigen::Vector3i v = voxel_of(p, inv_cell);
    voxels_[i] = v;
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
    ++kept;
  }
  if (kept == 0) return;

  const Eigen::Vector3i extent = hi - lo + Eigen::Vector3i::Ones();
  const std::int64_t voxels = std::int64_t{extent.x()} * extent.y() * extent.z();

  auto add = [&](std::int32_t& slot, const Point& p, const Eigen::Vector3i& v) {
    if (slot < 0) {
      slot = static_cast<std::int32_t>(slots_.size());
      slots_.push_back(Accumulator{{0, 0, 0}, {0, 0, 0, 0, 0, 0}, v, 0});
    }
    Accumulator& a = slots_[slot];
    if (a.count >= config_.max_points_per_cell) return;
    const double x = p.x(), y = p.y(), z = p.z();
    a.sum[0] += x, a.sum[1] += y, a.sum[2] += z;
    a.sq[0] += x * x, a.sq[1] += x * y, a.sq[2] += x * z, a.sq[3] += y * y, a.sq[4] += y * z, a.sq[5] += z * z;
    ++a.count;
  };

  if (voxels <= kMaxDenseVoxels) {
    grid_.assign(static_cast<std::size_t>(voxels), -1);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3i& v = voxels_[i];
      if (v.x() == kSkipped) continue;
      const Eigen::Vector3i r = v - lo;
      add(grid_[(std::int64_t{r.x()} * extent.y() + r.y()) * extent.z() + r.z()], cloud[i], v);
    }
  } else {
    // Sparse fallback: sort (key, point) pairs so that equal voxels are adjacent; cells are then
    // re-ordered by their first point to match the dense path's order.
    sparse_.clear();
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (voxels_[i].x() != kSkipped) sparse_.emplace_back(pack_key(voxels_[i]), static_cast<std::int64_t>(i));
    auto& pairs = sparse_;
    const std::size_t n = pairs.size();
    std::sort(pairs.begin(), pairs.end());
    std::vector<std::pair<std::int64_t, std::int32_t>> first_point;  // (first point, slot)
    std::int32_t slot = -1;
    for (std::size_t k = 0; k < n; ++k) {
      if (k == 0 || pairs[k].first != pairs[k - 1].first) {
        slot = -1;
      }
      const auto point = static_cast<std::size_t>(pairs[k].second);
      const bool fresh = slot < 0;
      add(slot, cloud[point], voxels_[point]);
      if (fresh) first_point.emplace_back(pairs[k].second, slot);
    }
    std::sort(first_point.begin(), first_point.end());
    std::vector<Accumulator> ordered;
    ordered.reserve(slots_.size());
    for (const auto& fp : first_point) ordered.push_back(slots_[fp.second]);
    slots_.swap(ordered);
  }

  // Mean and covariance (divided by N, as the IRON reference) of every cell with enough points.
  map.cells.reserve(slots_.size());
  for (const Accumulator& a : slots_) {
    if (a.count < config_.min_points_per_cell) continue;
    const double inv_n = 1.0 / a.count;
    NdtCell cell;
    cell.mean = Eigen::Vector3d(a.sum[0], a.sum[1], a.sum[2]) * inv_n;
    const Eigen::Vector3d& m = cell.mean;
    Eigen::Matrix3d& c = cell.covariance;
    c(0, 0) = a.sq[0] * inv_n - m.x() * m.x();
    c(0, 1) = c(1, 0) = a.sq[1] * inv_n - m.x() * m.y();
    c(0, 2) = c(2, 0) = a.sq[2] * inv_n - m.x() * m.z();
    c(1, 1) = a.sq[3] * inv_n - m.y() * m.y();
    c(1, 2) = c(2, 1) = a.sq[4] * inv_n - m.y() * m.z();
    c(2, 2) = a.sq[5] * inv_n - m.z() * m.z();
    cell.index = a.index;
    cell.points = a.count;
    map.cells.push_back(cell);
  }
}

}  // namespace ironbag
