#include "ironbag/sim/footprint.hpp"

#include <algorithm>
#include <cmath>

namespace ironbag::sim {
namespace {
double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// True when `p` lies strictly inside the convex counter-clockwise polygon `f`.
bool strictly_inside(const Footprint& f, const Eigen::Vector2d& p) {
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Eigen::Vector2d e = f[(i + 1) % f.size()] - f[i], q = p - f[i];
    if (e.x() * q.y() - e.y() * q.x() <= 0.0) return false;
  }
  return true;
}

// Separating axis test on the edge normals of both rectangles: they overlap unless the
// projections on one normal are disjoint or only touch.
bool separated_on(const Footprint& a, const Footprint& b, const Eigen::Vector2d& edge) {
  const Eigen::Vector2d n(-edge.y(), edge.x());
  const Eigen::Vector2d ea = extent_along(a, n), eb = extent_along(b, n);
  return ea.y() <= eb.x() || eb.y() <= ea.x();
}
}  // namespace

Footprint footprint(const Box& box, double yaw_rad, const Eigen::Vector2d& position) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  const Eigen::Vector2d lo = box.min.head<2>(), hi = box.max.head<2>();
  const Eigen::Vector2d local[4] = {{lo.x(), lo.y()}, {hi.x(), lo.y()}, {hi.x(), hi.y()}, {lo.x(), hi.y()}};
  Footprint f;
  for (int i = 0; i < 4; ++i) f[i] = position + Eigen::Vector2d(c * local[i].x() - s * local[i].y(), s * local[i].x() + c * local[i].y());
  return f;
}

Eigen::Vector2d extent_along(const Footprint& f, const Eigen::Vector2d& axis) {
  double lo = 1e300, hi = -1e300;
  for (const auto& p : f) {
    lo = std::min(lo, p.dot(axis));
    hi = std::max(hi, p.dot(axis));
  }
  return {lo, hi};
}

bool overlap(const Footprint& a, const Footprint& b) {
  for (const Footprint* f : {&a, &b})
    for (std::size_t i = 0; i < 2; ++i)  // a rectangle has two edge directions
      if (separated_on(a, b, (*f)[i + 1] - (*f)[i])) return false;
  return true;
}

double gap(const Footprint& a, const Footprint& b) {
  if (overlap(a, b)) return 0.0;
  double d = 1e300;
  for (std::size_t i = 0; i < 4; ++i)
    for (std::size_t j = 0; j < 4; ++j) {
      d = std::min(d, point_segment_distance(a[i], b[j], b[(j + 1) % 4]));
      d = std::min(d, point_segment_distance(b[j], a[i], a[(i + 1) % 4]));
    }
  return d;
}

double nearest_distance(const Footprint& f, const Eigen::Vector2d& p) {
  if (strictly_inside(f, p)) return 0.0;
  double d = 1e300;
  for (std::size_t i = 0; i < 4; ++i) d = std::min(d, point_segment_distance(p, f[i], f[(i + 1) % 4]));
  return d;
}

double farthest_distance(const Footprint& f, const Eigen::Vector2d& p) {
  double d = 0.0;
  for (const auto& c : f) d = std::max(d, (c - p).norm());
  return d;
}

}  // namespace ironbag::sim
