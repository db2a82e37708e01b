#include "ironbag/segment/stacking.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "ironbag/core/error.hpp"

namespace ironbag {
namespace {

// A square's two coordinates in 21 bits each, offset so that a room's few metres stay positive.
constexpr std::int64_t kSquareBits = 21, kSquareOffset = std::int64_t{1} << (kSquareBits - 1);
constexpr std::uint64_t kSquareMask = (std::uint64_t{1} << (2 * kSquareBits)) - 1;

std::uint64_t pack_square(std::int64_t a, std::int64_t b) {
  const auto clamp = [](std::int64_t v) {
    return static_cast<std::uint64_t>(std::clamp<std::int64_t>(v + kSquareOffset, 1, 2 * kSquareOffset - 2));
  };
  return (clamp(a) << kSquareBits) | clamp(b);
}

}  // namespace

void StackingConfig::validate() const {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw ConfigError(what);
  };
  require(std::isfinite(min_lift_m) && min_lift_m >= 0.0, "stacking.min_lift_m must be >= 0");
  require(std::isfinite(max_gap_m) && max_gap_m >= 0.0, "stacking.max_gap_m must be >= 0");
  require(std::isfinite(tolerance_m) && tolerance_m >= 0.0, "stacking.tolerance_m must be >= 0");
  require(std::isfinite(footprint_cell_m) && footprint_cell_m >= 0.01, "stacking.footprint_cell_m must be >= 0.01");
  require(std::isfinite(min_under_share) && min_under_share > 0.0 && min_under_share <= 1.0,
          "stacking.min_under_share must be in (0, 1]");
  require(std::isfinite(overhang_gap_m) && overhang_gap_m >= 0.0, "stacking.overhang_gap_m must be >= 0");
}

StackJoin::StackJoin(StackingConfig config) : config_(config) { config_.validate(); }

// The share of `lower`'s squares next to one of `upper`'s that passes `over` (given that square's
// lowest height).
template <class Over>
double StackJoin::share_under(const Extent& lower, const Extent& upper, Over over) const {
  const auto begin = squares_.begin() + static_cast<std::ptrdiff_t>(upper.first);
  const auto end = squares_.begin() + static_cast<std::ptrdiff_t>(upper.last);
  const std::uint64_t upper_tag = *begin & ~kSquareMask;
  std::size_t near = 0;
  for (std::size_t s = lower.first; s < lower.last; ++s) {
    const std::uint64_t square = squares_[s] & kSquareMask;
    bool found = false;
    for (std::uint64_t da = 0; da < 3 && !found; ++da)
      for (std::uint64_t db = 0; db < 3 && !found; ++db) {
        // The neighbour (a + da - 1, b + db - 1); coordinates stay inside their 21 bits (clamped).
        const std::uint64_t key = upper_tag | (square + ((da << kSquareBits) + db) - ((1ull << kSquareBits) + 1));
        const auto it = std::lower_bound(begin, end, key);
        found = it != end && *it == key && over(square_bottom_[static_cast<std::size_t>(it - squares_.begin())]);
      }
    near += found ? 1 : 0;
  }
  return static_cast<double>(near) / static_cast<double>(lower.last - lower.first);
}

// Whether `lower` stands under the floating `upper` (the header's rule), or with `overhang` under
// the squares of `upper` whose lowest point is lifted, just above `lower`'s top.
bool StackJoin::under(const Extent& lower, const Extent& upper) const {
  // `lower` ends just under a part of `upper` whose lowest point is `bottom` high: that part is
  // lifted, `lower` reaches below it and its top lies at most `gap` under it.
  const auto ends_under = [&](double bottom, double gap) {
    return bottom >= config_.min_lift_m && lower.top <= bottom + config_.tolerance_m &&
           lower.bottom <= bottom - config_.tolerance_m && bottom - lower.top <= gap;
  };
  if (ends_under(upper.bottom, config_.max_gap_m) &&
      share_under(lower, upper, [](double) { return true; }) >= config_.min_under_share)
    return true;
  if (!config_.overhang) return false;
  const auto overhangs = [&](double bottom) { return ends_under(bottom, config_.overhang_gap_m); };
  return share_under(lower, upper, overhangs) >= config_.min_under_share;
}

int StackJoin::run(std::span<const Eigen::Vector3d> points, const Plane& floor, Clusters& clusters) {
  const int count = clusters.count;
  if (!config_.enabled || count < 2 || count >= (1 << kSquareBits)) return 0;  // labels fit the key's top bits
  // Two directions along the floor.
  const Eigen::Vector3d n = floor.normal.normalized();
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  const auto k = static_cast<std::size_t>(count);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  extent_.assign(k, Extent{kInf, -kInf, 0, 0});
  keyed_.clear();
  for (std::size_t i = 0; i < points.size() && i < clusters.label.size(); ++i) {
    const int label = clusters.label[i];
    if (label < 0) continue;
    const Eigen::Vector3d& p = points[i];
    Extent& e = extent_[static_cast<std::size_t>(label)];
    const double h = floor.distance(p);
    e.bottom = std::min(e.bottom, h), e.top = std::max(e.top, h);
    const auto a = static_cast<std::int64_t>(std::floor(u.dot(p) / config_.footprint_cell_m));
    const auto b = static_cast<std::int64_t>(std::floor(v.dot(p) / config_.footprint_cell_m));
    keyed_.emplace_back((static_cast<std::uint64_t>(label) << (2 * kSquareBits)) | pack_square(a, b), h);
  }
  // One entry per (cluster, square), with its lowest height.
  std::sort(keyed_.begin(), keyed_.end());
  squares_.clear(), square_bottom_.clear();
  for (const auto& [key, h] : keyed_)
    if (squares_.empty() || squares_.back() != key) squares_.push_back(key), square_bottom_.push_back(h);
  for (std::size_t s = 0; s < squares_.size();) {
    const std::size_t label = static_cast<std::size_t>(squares_[s] >> (2 * kSquareBits));
    std::size_t end = s;
    while (end < squares_.size() && (squares_[end] >> (2 * kSquareBits)) == label) ++end;
    extent_[label].first = s, extent_[label].last = end;
    s = end;
  }
  groups_.reset(count);
  int joins = 0;
  for (std::size_t a = 0; a < k; ++a)
    for (std::size_t b = 0; b < k; ++b) {
      if (a == b || extent_[a].first == extent_[a].last || extent_[b].first == extent_[b].last) continue;
      if (under(extent_[b], extent_[a]) && groups_.join(static_cast<int>(a), static_cast<int>(b))) ++joins;
    }
  if (joins > 0) groups_.relabel(clusters);
  return joins;
}

}  // namespace ironbag
