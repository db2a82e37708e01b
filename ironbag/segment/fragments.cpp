#include "ironbag/segment/fragments.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ironbag/core/error.hpp"

namespace ironbag {

void FragmentConfig::validate() const {
  if (max_cells < 0) throw ConfigError("fragments.max_cells must be >= 0");
  if (!std::isfinite(max_gap_m) || max_gap_m < 0.0) throw ConfigError("fragments.max_gap_m must be finite and >= 0");
}

FragmentJoin::FragmentJoin(FragmentConfig config) : config_(config) { config_.validate(); }

int FragmentJoin::run(std::span<const Eigen::Vector3d> points, std::span<const int> cells,
                      std::span<const std::uint8_t> object, Clusters& clusters) {
  const int count = clusters.count;
  if (!config_.enabled || count < 2) return 0;
  const auto k = static_cast<std::size_t>(count);
  if (cells.size() < k || object.size() < k) throw InputError("fragment join: fewer cell counts than clusters");
  const auto is_fragment = [&](std::size_t c) { return object[c] && cells[c] <= config_.max_cells; };
  bool any = false;
  for (std::size_t c = 0; c < k && !any; ++c) any = is_fragment(c);
  if (!any) return 0;

  // Each cluster's points (counting sort by label) and box.
  const std::size_t n = std::min(points.size(), clusters.label.size());
  start_.assign(k + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (clusters.label[i] >= 0) ++start_[static_cast<std::size_t>(clusters.label[i]) + 1];
  for (std::size_t c = 0; c < k; ++c) start_[c + 1] += start_[c];
  members_.resize(static_cast<std::size_t>(start_[k]));
  next_.assign(start_.begin(), start_.end() - 1);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  low_.assign(k, Eigen::Vector3d::Constant(kInf));
  high_.assign(k, Eigen::Vector3d::Constant(-kInf));
  for (std::size_t i = 0; i < n; ++i) {
    const int label = clusters.label[i];
    if (label < 0) continue;
    const auto c = static_cast<std::size_t>(label);
    members_[static_cast<std::size_t>(next_[c]++)] = static_cast<std::int32_t>(i);
    low_[c] = low_[c].cwiseMin(points[i]);
    high_[c] = high_[c].cwiseMax(points[i]);
  }

  // Every fragment's nearest object within the gap, among the clusters as given. Boxes (or a
  // point and a box) farther apart than the gap along some axis hold no pair within it.
  const double gap = config_.max_gap_m, gap_sq = gap * gap;
  const auto apart = [gap](const Eigen::Vector3d& low_a, const Eigen::Vector3d& high_a, const Eigen::Vector3d& low_b,
                           const Eigen::Vector3d& high_b) {
    return ((low_a.array() - gap) > high_b.array()).any() || ((high_a.array() + gap) < low_b.array()).any();
  };
  target_.assign(k, -1);
  for (std::size_t f = 0; f < k; ++f) {
    if (!is_fragment(f)) continue;
    double nearest = kInf;
    for (std::size_t o = 0; o < k; ++o) {
      if (o == f || !object[o] || apart(low_[o], high_[o], low_[f], high_[f])) continue;
      double d = kInf;
      for (std::int32_t b = start_[o]; b < start_[o + 1]; ++b) {
        const Eigen::Vector3d& q = points[static_cast<std::size_t>(members_[static_cast<std::size_t>(b)])];
        if (apart(q, q, low_[f], high_[f])) continue;
        for (std::int32_t a = start_[f]; a < start_[f + 1]; ++a)
          d = std::min(d, (points[static_cast<std::size_t>(members_[static_cast<std::size_t>(a)])] - q).squaredNorm());
      }
      if (d <= gap_sq && d < nearest) {  // strict: a tie keeps the lower label
        nearest = d;
        target_[f] = static_cast<int>(o);
      }
    }
  }

  groups_.reset(count);
  int joins = 0;
  for (std::size_t f = 0; f < k; ++f) {
    if (target_[f] < 0) continue;
    ++joins;
    groups_.join(static_cast<int>(f), target_[f]);
  }
  if (joins > 0) groups_.relabel(clusters);
  return joins;
}

}  // namespace ironbag
