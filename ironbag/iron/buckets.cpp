#include "ironbag/iron/detail/buckets.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "ironbag/core/error.hpp"

namespace ironbag::detail {

namespace {
// 2^24 buckets at most: a 1 km box at r = 0.5 m would need more; such clouds are rejected, not
// silently mis-handled.
constexpr std::int64_t kMaxBuckets = std::int64_t{1} << 24;
// Bucket coordinates floor(m / r) must fit an int with room for the extent: a tiny radius or far
// coordinates are refused before any conversion could overflow.
constexpr float kMaxBucketCoordinate = 0x1p30f;

std::string shortest(double value) {
  char text[32];
  return std::string(text, std::to_chars(text, text + sizeof text, value).ptr);
}
}  // namespace

void NeighbourBuckets::build(const float* x, const float* y, const float* z, std::size_t n, double r) {
  order_.resize(n);
  bucket_.resize(n);
  dims_.setZero();  // a cloud without points leaves no dimensions of an earlier one behind
  x_stride_ = y_stride_ = 0;
  if (n == 0) return;
  const float inv_r = static_cast<float>(1.0 / r);
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max()), hi = -lo;
  cell_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f f(std::floor(x[i] * inv_r), std::floor(y[i] * inv_r), std::floor(z[i] * inv_r));
    if (!(f.cwiseAbs().maxCoeff() < kMaxBucketCoordinate))
      throw InputError("a cell mean lies " + shortest(f.cwiseAbs().maxCoeff()) + " IRON radii (iron.radius_m = " +
                       shortest(r) + " m) from the origin, more than the limit of 2^30");
    cell_[i] = f.cast<int>();
    lo = lo.cwiseMin(cell_[i]);
    hi = hi.cwiseMax(cell_[i]);
  }
  const Eigen::Matrix<std::int64_t, 3, 1> dims = (hi.cast<std::int64_t>() - lo.cast<std::int64_t>()).array() + 1;
  if (dims.maxCoeff() > kMaxBuckets || dims.x() * dims.y() > kMaxBuckets || dims.prod() > kMaxBuckets)
    throw InputError("the cloud spans " + std::to_string(dims.x()) + " x " + std::to_string(dims.y()) + " x " +
                     std::to_string(dims.z()) + " IRON neighbour buckets of iron.radius_m = " + shortest(r) +
                     " m, more than the limit of " + std::to_string(kMaxBuckets));
  dims_ = dims.cast<int>();
  const std::int64_t buckets = dims.prod();
  y_stride_ = dims_.z();
  x_stride_ = dims_.y() * dims_.z();
  // Counting sort: bucket sizes, their running sum, then every point to its bucket's next slot.
  start_.assign(static_cast<std::size_t>(buckets) + 1, 0);
  point_bucket_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3i c = cell_[i] - lo;
    point_bucket_[i] = c.x() * x_stride_ + c.y() * y_stride_ + c.z();
    ++start_[static_cast<std::size_t>(point_bucket_[i]) + 1];
  }
  for (std::size_t b = 1; b < start_.size(); ++b) start_[b] += start_[b - 1];
  fill_.assign(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    order_[static_cast<std::size_t>(fill_[static_cast<std::size_t>(point_bucket_[i])]++)] = static_cast<int>(i);
  for (std::size_t k = 0; k < n; ++k) bucket_[k] = point_bucket_[static_cast<std::size_t>(order_[k])];
}

}  // namespace ironbag::detail
