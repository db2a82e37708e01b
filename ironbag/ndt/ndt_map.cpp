#include "ironbag/ndt/ndt_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ironbag/core/error.hpp"
#include "ironbag/core/parallel.hpp"
#include "ironbag/core/simd.hpp"
#include "ironbag/ndt/voxel_table.hpp"

namespace ironbag {

namespace {

// Sizing the voxel table: a cell of a depth image holds about this many points or more.
constexpr std::size_t kExpectedPointsPerCell = 16;
// Voxel coordinates are packed into 21 bits each for the voxel table's key.
constexpr std::int64_t kKeyBits = 21;
constexpr std::int64_t kKeyOffset = std::int64_t{1} << (kKeyBits - 1);

// floor() without a libm call (baseline x86-64 has no SSE4.1 round instruction): truncate,
// then step down for negative non-integers. Exact for |v| < 2^31.
inline int floor_int(double v) {
  const int t = static_cast<int>(v);
  return t - (v < static_cast<double>(t) ? 1 : 0);
}

// docs/method.md §1: voxel = floor(coordinate / c) of every point, as a packed key, with the
// point's offset from the voxel's corner (in double). A point with a coordinate that is not finite
// or not below `limit` in magnitude (its voxel would not fit the key) gets key kEmpty (its offsets
// are meaningless and never read); returns how many. One loop, in double, of a shape GCC
// vectorises (in the AVX2 and AVX-512 versions of IRONBAG_HOT_LOOP); the count is 64-bit like the
// keys, so it vectorises too. (The float limit converts to double exactly, as every float does,
// so comparing in double is comparing in float.)
IRONBAG_HOT_LOOP
std::size_t voxelise(const float* __restrict xyz, std::size_t n, double cell, float limit, double* __restrict rx,
                     double* __restrict ry, double* __restrict rz, std::int64_t* __restrict key) {
  const double bound = limit, inv_cell = 1.0 / cell;
  std::int64_t skipped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
    // |v| < bound is false for NaN and infinities, so the floors never see them.
    const bool ux = std::abs(x) < bound, uy = std::abs(y) < bound, uz = std::abs(z) < bound;
    const double xs = ux ? x : 0.0, ys = uy ? y : 0.0, zs = uz ? z : 0.0;
    const int ix = floor_int(xs * inv_cell), iy = floor_int(ys * inv_cell), iz = floor_int(zs * inv_cell);
    const std::int64_t packed = ((ix + kKeyOffset) << (2 * kKeyBits)) | ((iy + kKeyOffset) << kKeyBits) | (iz + kKeyOffset);
    const bool use = ux & uy & uz;
    key[i] = use ? packed : detail::VoxelTable::kEmpty;
    skipped += use ? 0 : 1;
    rx[i] = xs - static_cast<double>(ix) * cell;
    ry[i] = ys - static_cast<double>(iy) * cell;
    rz[i] = zs - static_cast<double>(iz) * cell;
  }
  return static_cast<std::size_t>(skipped);
}

// The voxel a packed key stands for (the inverse of the packing in voxelise).
Eigen::Vector3i voxel_of(std::int64_t key) {
  constexpr std::int64_t mask = (std::int64_t{1} << kKeyBits) - 1;
  return Eigen::Vector3i(static_cast<int>(((key >> (2 * kKeyBits)) & mask) - kKeyOffset),
                         static_cast<int>(((key >> kKeyBits) & mask) - kKeyOffset),
                         static_cast<int>((key & mask) - kKeyOffset));
}

template <typename... Vectors>
void grow_to(std::size_t n, Vectors&... vectors) {
  ((vectors.size() < n ? vectors.resize(n) : void()), ...);
}

}  // namespace

void NdtBuilder::Moments::merge(const Moments& other) {
  for (int k = 0; k < kSize; ++k) v[k] += other.v[k];
}

NdtBuilder::NdtBuilder(NdtConfig config) : config_(config) {
  if (!(config_.cell_size_m > 0.0)) throw ConfigError("ndt.cell_size_m must be > 0");
}

NdtMap NdtBuilder::build(std::span<const Point> cloud, std::uint64_t seed) {
  NdtMap map;
  build(cloud, map, seed);
  return map;
}

// The optional filters of docs/method.md §1 (range clipping, random subsampling): off by default.
bool NdtBuilder::passes_filters(const Point& p, std::size_t i, std::uint64_t seed) const {
  if (config_.max_range_m > 0.0 && p.cast<double>().squaredNorm() > config_.max_range_m * config_.max_range_m)
    return false;
  if (config_.subsample_fraction < 1.0)
    return static_cast<double>(mix64(seed ^ mix64(i)) >> 11) * 0x1.0p-53 < config_.subsample_fraction;
  return true;
}

void NdtBuilder::apply_filters(std::span<const Point> cloud, std::uint64_t seed) {
  if (config_.max_range_m <= 0.0 && config_.subsample_fraction >= 1.0) return;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (keys_[i] != detail::VoxelTable::kEmpty && !passes_filters(cloud[i], i, seed)) keys_[i] = detail::VoxelTable::kEmpty;
}

namespace {
// One point's moments added to a cell's (Moments: x y z xx | xy xz yy yz | zz), four sums per
// vector add: fewer instructions than adding the nine one by one, and the same products and sums
// (multiplying by 1 is exact, and -ffp-contract=off keeps multiplies and adds apart), so every
// version gives the same bits.
using Sum4 = double __attribute__((vector_size(32)));
[[gnu::always_inline]] inline void add_point(double* __restrict m, double x, double y, double z) {
  const Sum4 a = Sum4{x, y, z, x} * Sum4{1.0, 1.0, 1.0, x};
  const Sum4 b = Sum4{x, x, y, y} * Sum4{y, z, y, z};
  Sum4 m0, m1;
  __builtin_memcpy(&m0, m, sizeof m0);
  __builtin_memcpy(&m1, m + 4, sizeof m1);
  m0 += a, m1 += b;
  __builtin_memcpy(m, &m0, sizeof m0);
  __builtin_memcpy(m + 4, &m1, sizeof m1);
  m[8] += z * z;
}
}  // namespace

// The per-point loop of build(), compiled for AVX2 and AVX-512 too (IRONBAG_HOT_LOOP).
IRONBAG_HOT_LOOP
void NdtBuilder::sum_points(std::size_t n) {
  // The first `cap` points of a cell count; 0 = every point (a cell cannot reach INT_MAX).
  const int cap = config_.max_points_per_cell > 0 ? config_.max_points_per_cell : std::numeric_limits<int>::max();
  // The arrays in locals, refreshed only when a cell is added: otherwise every store of the loop
  // could change a member, and GCC reloads them all on every point.
  const std::int64_t* __restrict keys = keys_.data();
  const double *__restrict rx = rx_.data(), *__restrict ry = ry_.data(), *__restrict rz = rz_.data();
  detail::VoxelTable::View table = table_.view();
  Moments *even = even_.data(), *odd = odd_.data();
  int* counts = counts_.data();
  // Point i into the bank of its parity, `odd_bank`.
  auto point = [&](std::size_t i, bool odd_bank) __attribute__((always_inline)) {
    const std::int64_t key = keys[i];
    if (key == detail::VoxelTable::kEmpty) return;
    std::int32_t slot = table.find(key);
    if (slot < 0) {
      slot = static_cast<std::int32_t>(index_.size());
      index_.push_back(voxel_of(key));
      even_.emplace_back();
      odd_.emplace_back();
      counts_.push_back(0);
      table_.insert(key, slot);
      table = table_.view();
      even = even_.data(), odd = odd_.data();
      counts = counts_.data();
    }
    const auto s = static_cast<std::size_t>(slot);
    if (counts[s] >= cap) return;
    ++counts[s];
    add_point((odd_bank ? odd : even)[s].v, rx[i], ry[i], rz[i]);
  };
  // Two points a step, even then odd, so each point's bank is known at compile time rather than
  // chosen per point.
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2) {
    point(i, false);
    point(i + 1, true);
  }
  if (i < n) point(i, false);
}

void NdtBuilder::build(std::span<const Point> cloud, NdtMap& map, std::uint64_t seed) {
  map.cell_size_m = config_.cell_size_m;
  map.cells.clear();
  index_.clear();
  cell_of_slot_.clear();
  const std::size_t n = cloud.size();
  points_ = n;
  if (n == 0) return;

  // Voxels (docs/method.md §1: index = floor(x / c)), offsets from the cells' corners (so the
  // moments stay small and the covariance does not lose digits to cancellation far from the
  // origin) and keys; then the optional filters.
  // The buffers only grow: shrinking and growing again would zero-fill them every time scan
  // sizes vary (megabytes for a large scan after a small one). Only [0, n) is used.
  grow_to(n, rx_, ry_, rz_, keys_);
  // Two cells of margin below the key range, so float rounding of the limit cannot matter.
  const auto limit = static_cast<float>(static_cast<double>(kKeyOffset - 2) * config_.cell_size_m);
  if (voxelise(cloud.data()->data(), n, config_.cell_size_m, limit, rx_.data(), ry_.data(), rz_.data(),
               keys_.data()) > 0) {
    // Non-finite points are skipped (docs/method.md §1); a finite one beyond the limit is an error.
    for (std::size_t i = 0; i < n; ++i)
      if (cloud[i].allFinite() && cloud[i].cwiseAbs().maxCoeff() >= limit && passes_filters(cloud[i], i, seed))
        throw InputError("point " + std::to_string(i) + " lies too far from the origin for the NDT grid");
  }
  apply_filters(cloud, seed);

  // One table lookup per point (the first probe nearly always decides: the table is sparse), its
  // moments added to its cell's. Slots are created in order of first point, the order of
  // map.cells. Consecutive points of a depth image mostly share a cell, so even and odd points
  // sum into two banks: a point's additions then do not wait for its predecessor's stores.
  table_.reset(n / kExpectedPointsPerCell);
  for (auto* bank : {&even_, &odd_}) bank->clear();
  counts_.clear();
  sum_points(n);
  for (std::size_t c = 0; c < index_.size(); ++c) even_[c].merge(odd_[c]);

  // Mean and covariance (divided by N, as the IRON reference) of every cell with enough points.
  map.cells.reserve(index_.size());
  cell_of_slot_.assign(index_.size(), -1);
  for (std::size_t slot = 0; slot < index_.size(); ++slot) {
    const Moments& a = even_[slot];
    const int count = counts_[slot];
    if (count < config_.min_points_per_cell) continue;
    cell_of_slot_[slot] = static_cast<std::int32_t>(map.cells.size());
    const double inv_n = 1.0 / count;
    NdtCell cell;
    const double* v = a.v;  // x y z xx xy xz yy yz zz
    const Eigen::Vector3d m = Eigen::Vector3d(v[0], v[1], v[2]) * inv_n;  // from the corner
    cell.mean = index_[slot].cast<double>() * config_.cell_size_m + m;
    Eigen::Matrix3d& c = cell.covariance;
    c(0, 0) = v[3] * inv_n - m.x() * m.x();
    c(0, 1) = c(1, 0) = v[4] * inv_n - m.x() * m.y();
    c(0, 2) = c(2, 0) = v[5] * inv_n - m.x() * m.z();
    c(1, 1) = v[6] * inv_n - m.y() * m.y();
    c(1, 2) = c(2, 1) = v[7] * inv_n - m.y() * m.z();
    c(2, 2) = v[8] * inv_n - m.z() * m.z();
    cell.index = index_[slot];
    cell.points = count;
    map.cells.push_back(cell);
  }
}

void NdtBuilder::point_cells(std::vector<std::int32_t>& cell_of_point) const {
  cell_of_point.resize(points_);
  const detail::VoxelTable::View table = table_.view();
  for (std::size_t i = 0; i < points_; ++i) {
    const std::int64_t key = keys_[i];
    const std::int32_t slot = key == detail::VoxelTable::kEmpty ? -1 : table.find(key);
    cell_of_point[i] = slot < 0 ? -1 : cell_of_slot_[static_cast<std::size_t>(slot)];
  }
}

}  // namespace ironbag
