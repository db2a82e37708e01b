#include "ironbag/bag/shape.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <utility>

#include "ironbag/core/error.hpp"
#include "ironbag/core/simd.hpp"

namespace ironbag {

namespace {

constexpr int kSpread = 0, kLogSpread = 3, kExtent = 6, kLogExtent = 9, kLogCells = 12, kPairs = 13,
              kRelative = kPairs + static_cast<int>(ShapeFeatures::kPairEdgesM.size()),
              kRadial = kRelative + ShapeFeatures::kRelativeBins,
              kDescribed = kRadial + static_cast<int>(ShapeFeatures::kRadialEdgesM.size());
static_assert(kDescribed + 1 == ShapeFeatures::kInvariant);
// The upright part, relative to its start.
constexpr int kHeight = 0, kLogHeight = 1, kLogHorizontal = 2, kTallness = 4, kCentroidHeight = 5, kBandShare = 6,
              kBandRadius = kBandShare + ShapeFeatures::kBands;
static_assert(kBandRadius + ShapeFeatures::kBands == ShapeFeatures::kUpright);

// Bin of a distance among ascending edges starting at 0: the number of edges after the first
// that it reaches (the last bin is open).
template <std::size_t N>
int edge_bin(double d, const std::array<double, N>& edges) {
  int bin = 0;
  for (std::size_t e = 1; e < N; ++e) bin += d >= edges[e] ? 1 : 0;
  return bin;
}

// How many of values[0, n) are >= limit (n < 2^32; a loop the compiler vectorises).
IRONBAG_HOT_LOOP std::size_t count_at_least(const float* values, std::size_t n, float limit) {
  std::uint32_t count = 0;
  for (std::size_t i = 0; i < n; ++i) count += values[i] >= limit ? 1u : 0u;
  return count;
}

// Squared distances of every pair i < j of the m points (x, y, z) into sq, row by row; returns
// the largest. Exact whatever the instruction set: element-wise arithmetic and a maximum.
IRONBAG_HOT_LOOP float pair_distances(const float* x, const float* y, const float* z, std::size_t m, float* sq) {
  float max_sq = 0.0f;
  for (std::size_t i = 0; i < m; ++i) {
    const float xi = x[i], yi = y[i], zi = z[i];
    const std::size_t len = m - i - 1;
    const float *xj = x + i + 1, *yj = y + i + 1, *zj = z + i + 1;
    for (std::size_t j = 0; j < len; ++j) {
      const float dx = xj[j] - xi, dy = yj[j] - yi, dz = zj[j] - zi;
      sq[j] = dx * dx + dy * dy + dz * dz;
    }
    for (std::size_t j = 0; j < len; ++j) max_sq = std::max(max_sq, sq[j]);
    sq += len;
  }
  return max_sq;
}

}  // namespace

void ShapeExtractor::compute(const NdtMap& map, int descriptors, Eigen::Ref<VectorXf> out,
                             const std::optional<Eigen::Vector3d>& up) {
  if (out.size() != ShapeFeatures::size(config_))
    throw InputError("shape features: the output needs " + std::to_string(ShapeFeatures::size(config_)) + " values");
  out.setZero();
  const std::size_t n = map.cells.size();
  if (n < 2) return;
  Eigen::Vector3d mu = Eigen::Vector3d::Zero();
  for (const NdtCell& c : map.cells) mu += c.mean;
  mu /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const NdtCell& c : map.cells) {
    const Eigen::Vector3d d = c.mean - mu;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // ascending eigenvalues
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
  std::array<double, ShapeFeatures::kRadialEdgesM.size()> radial{};
  for (const NdtCell& c : map.cells) {
    const Eigen::Vector3d d = c.mean - mu;
    const Eigen::Vector3d q = eig.eigenvectors().transpose() * d;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
    radial[static_cast<std::size_t>(edge_bin(d.norm(), ShapeFeatures::kRadialEdgesM))] += 1.0;
  }
  for (int k = 0; k < 3; ++k) {
    const int axis = 2 - k;  // largest first
    const double spread = std::sqrt(std::max(0.0, eig.eigenvalues()(axis)));
    const double extent = hi(axis) - lo(axis) + map.cell_size_m;
    out(kSpread + k) = static_cast<float>(spread);
    out(kLogSpread + k) = static_cast<float>(std::log(spread + ShapeFeatures::kLogFloorM));
    out(kExtent + k) = static_cast<float>(extent);
    out(kLogExtent + k) = static_cast<float>(std::log(extent));
  }
  out(kLogCells) = static_cast<float>(std::log(static_cast<double>(n)));
  for (std::size_t b = 0; b < radial.size(); ++b)
    out(kRadial + static_cast<int>(b)) = static_cast<float>(radial[b] / static_cast<double>(n));
  out(kDescribed) = static_cast<float>(static_cast<double>(descriptors) / static_cast<double>(n));

  // Pair distances over an evenly strided subset of the cells (relative to mu: float keeps
  // the precision of metres at any distance from the sensor).
  const std::size_t cap = static_cast<std::size_t>(std::max(2, config_.max_pair_cells));
  const std::size_t stride = (n + cap - 1) / cap;
  x_.clear(), y_.clear(), z_.clear();
  for (std::size_t i = 0; i < n; i += stride) {
    const Eigen::Vector3d d = map.cells[i].mean - mu;
    x_.push_back(static_cast<float>(d.x())), y_.push_back(static_cast<float>(d.y())), z_.push_back(static_cast<float>(d.z()));
  }
  pair_histograms(out);
  int next = ShapeFeatures::kInvariant;
  if (config_.upright) {
    if (up && !(up->allFinite() && up->norm() > 0.0)) throw InputError("shape features: up must be a finite non-zero vector");
    upright(map, mu, up ? up->normalized() : Eigen::Vector3d(0.0, -1.0, 0.0), out.segment(next, ShapeFeatures::kUpright));
    next += ShapeFeatures::kUpright;
  }
  if (config_.cell_shapes) cell_shapes(map, out.segment(next, ShapeFeatures::kCellShapes));
}

namespace {

// Adds one covariance's linearity, planarity and scattering to the three histograms of `out`
// (kShapeBins each); false for a covariance without spread.
bool add_cell_shape(const Eigen::Matrix3d& covariance, Eigen::Ref<VectorXf> out) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(covariance, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d l = eig.eigenvalues().cwiseMax(0.0);  // ascending
  if (!(l(2) > 0.0)) return false;
  const double shape[3] = {(l(2) - l(1)) / l(2), (l(1) - l(0)) / l(2), l(0) / l(2)};
  constexpr int bins = ShapeFeatures::kShapeBins;
  for (int k = 0; k < 3; ++k)
    out(k * bins + std::clamp(static_cast<int>(shape[k] * bins), 0, bins - 1)) += 1.0f;
  return true;
}

void normalise(Eigen::Ref<VectorXf> histograms, int cells) {
  if (cells > 0) histograms /= static_cast<float>(cells);
}

}  // namespace

void ShapeExtractor::cell_shapes(const NdtMap& map, Eigen::Ref<VectorXf> out) {
  constexpr int half = 3 * ShapeFeatures::kShapeBins;
  int fine = 0;
  for (const NdtCell& c : map.cells) fine += add_cell_shape(c.covariance, out.head(half)) ? 1 : 0;
  normalise(out.head(half), fine);
  // Cells of twice the edge: the map's cells grouped by their index halved (floor: an
  // arithmetic shift), and each group's points' covariance from its cells' counts, means and
  // covariances.
  auto coarse_index = [&](std::uint32_t i) {
    const Eigen::Vector3i& v = map.cells[i].index;
    return std::array<int, 3>{v.x() >> 1, v.y() >> 1, v.z() >> 1};
  };
  coarse_.resize(map.cells.size());
  std::iota(coarse_.begin(), coarse_.end(), 0u);
  // Ties in map order: each group's sums run in a fixed order.
  std::sort(coarse_.begin(), coarse_.end(), [&](std::uint32_t a, std::uint32_t b) {
    return std::pair(coarse_index(a), a) < std::pair(coarse_index(b), b);
  });
  int coarse = 0;
  for (std::size_t b = 0; b < coarse_.size();) {
    std::size_t e = b;
    double n = 0.0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // sum of p p^T over the points
    for (; e < coarse_.size() && coarse_index(coarse_[e]) == coarse_index(coarse_[b]); ++e) {
      const NdtCell& c = map.cells[coarse_[e]];
      const double k = c.points;
      n += k;
      sum += k * c.mean;
      second += k * (c.covariance + c.mean * c.mean.transpose());
    }
    b = e;
    if (!(n > 0.0)) continue;
    const Eigen::Vector3d mean = sum / n;
    coarse += add_cell_shape(second / n - mean * mean.transpose(), out.tail(half)) ? 1 : 0;
  }
  normalise(out.tail(half), coarse);
}

void ShapeExtractor::upright(const NdtMap& map, const Eigen::Vector3d& mu, const Eigen::Vector3d& up,
                             Eigen::Ref<VectorXf> out) const {
  const double n = static_cast<double>(map.cells.size());
  // Two horizontal directions: for the camera's -y, its x and z (any pair gives the same values:
  // spreads and band radii do not depend on the turn about the vertical).
  const Eigen::Vector3d across = std::abs(up.x()) < 0.9 ? up.cross(Eigen::Vector3d::UnitX()).normalized()
                                                         : up.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d along = up.cross(across);
  double low = INFINITY, high = -INFINITY;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const NdtCell& c : map.cells) {
    const Eigen::Vector3d d = c.mean - mu;
    const double h = up.dot(d);
    low = std::min(low, h), high = std::max(high, h);
    const Eigen::Vector2d p(across.dot(d), along.dot(d));
    cov += p * p.transpose();
  }
  cov /= n;
  const Eigen::Vector2d spread = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov, Eigen::EigenvaluesOnly)
                                     .eigenvalues().cwiseMax(0.0).cwiseSqrt();  // ascending
  const double height = high - low + map.cell_size_m;
  out(kHeight) = static_cast<float>(height);
  out(kLogHeight) = static_cast<float>(std::log(height));
  out(kLogHorizontal) = static_cast<float>(std::log(spread(1) + ShapeFeatures::kLogFloorM));
  out(kLogHorizontal + 1) = static_cast<float>(std::log(spread(0) + ShapeFeatures::kLogFloorM));
  out(kTallness) = static_cast<float>(std::log(height / (spread(1) + ShapeFeatures::kLogFloorM)));
  out(kCentroidHeight) = static_cast<float>(-low / height);

  constexpr int kBands = ShapeFeatures::kBands;
  std::array<double, kBands> count{}, sum_x{}, sum_z{}, sum_sq{};
  const double band_height = (high - low) / kBands;
  for (const NdtCell& c : map.cells) {
    const Eigen::Vector3d d = c.mean - mu;
    const double h = up.dot(d) - low;
    const int band = band_height > 0 ? std::min(kBands - 1, static_cast<int>(h / band_height)) : 0;
    const double x = across.dot(d), z = along.dot(d);
    const auto k = static_cast<std::size_t>(band);
    count[k] += 1, sum_x[k] += x, sum_z[k] += z, sum_sq[k] += x * x + z * z;
  }
  const double radius = std::sqrt(cov.trace());
  for (int b = 0; b < kBands; ++b) {
    const auto k = static_cast<std::size_t>(b);
    out(kBandShare + b) = static_cast<float>(count[k] / n);
    if (count[k] == 0 || !(radius > 0)) continue;
    const double mx = sum_x[k] / count[k], mz = sum_z[k] / count[k];
    out(kBandRadius + b) = static_cast<float>(std::sqrt(std::max(0.0, sum_sq[k] / count[k] - mx * mx - mz * mz)) / radius);
  }
}

void ShapeExtractor::pair_histograms(Eigen::Ref<VectorXf> out) {
  const std::size_t m = x_.size();
  const std::size_t pairs = m * (m - 1) / 2;
  if (pairs == 0) return;
  sq_.resize(pairs);
  const float max_sq = pair_distances(x_.data(), y_.data(), z_.data(), m, sq_.data());
  // A bin's share is the count at or above its lower edge less the count at or above the next.
  const double total = static_cast<double>(pairs);
  const auto& edges = ShapeFeatures::kPairEdgesM;
  std::size_t above = pairs;  // every distance is >= the first edge, 0
  for (std::size_t b = 0; b < edges.size(); ++b) {
    const std::size_t next =
        b + 1 < edges.size() ? count_at_least(sq_.data(), pairs, static_cast<float>(edges[b + 1] * edges[b + 1])) : 0;
    out(kPairs + static_cast<int>(b)) = static_cast<float>(static_cast<double>(above - next) / total);
    above = next;
  }
  if (!(max_sq > 0.0f)) return;
  above = pairs;
  for (int b = 0; b < ShapeFeatures::kRelativeBins; ++b) {
    const double edge = static_cast<double>(b + 1) / ShapeFeatures::kRelativeBins;
    const std::size_t next = b + 1 < ShapeFeatures::kRelativeBins
                                 ? count_at_least(sq_.data(), pairs, static_cast<float>(edge * edge) * max_sq)
                                 : 0;
    out(kRelative + b) = static_cast<float>(static_cast<double>(above - next) / total);
    above = next;
  }
}

VectorXf shape_features(const NdtMap& map, int descriptors, const ShapeConfig& config,
                        const std::optional<Eigen::Vector3d>& up) {
  VectorXf out(ShapeFeatures::size(config));
  ShapeExtractor(config).compute(map, descriptors, out, up);
  return out;
}

}  // namespace ironbag
