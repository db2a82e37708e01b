#include "ironbag/iron/detail/buckets.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include "ironbag/core/error.hpp"

namespace ironbag::detail {

namespace {
// 2^24 buckets at most: a 1 km box at r = 0.5 m would need more; such clouds are rejected, not
// silently mis-handled.
constexpr std::int64_t kMaxBuckets = std::int64_t{1} << 24;
}  // namespace

void NeighbourBuckets::build(const float* x, const float* y, const float* z, std::size_t n, double r) {
  order_.resize(n);
  bucket_.resize(n);
  if (n == 0) return;
  const float inv_r = static_cast<float>(1.0 / r);
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max()), hi = -lo;
  cell_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    cell_[i] = Eigen::Vector3i(static_cast<int>(std::floor(x[i] * inv_r)), static_cast<int>(std::floor(y[i] * inv_r)),
                               static_cast<int>(std::floor(z[i] * inv_r)));
    lo = lo.cwiseMin(cell_[i]);
    hi = hi.cwiseMax(cell_[i]);
  }
  dims_ = hi - lo + Eigen::Vector3i::Ones();
  const std::int64_t buckets = std::int64_t{dims_.x()} * dims_.y() * dims_.z();
  if (buckets > kMaxBuckets) throw InputError("the cloud spans too large a volume for IRON neighbour buckets");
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
