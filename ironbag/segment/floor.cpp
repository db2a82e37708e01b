#include "ironbag/segment/floor.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <utility>

#include <Eigen/Eigenvalues>

#include "ironbag/core/random.hpp"
#include "ironbag/core/simd.hpp"

namespace ironbag {
// Which normals a plane may have: any, within an angle of an axis (the floor around "up"), or
// within an angle of the plane perpendicular to it (a wall).
struct PlaneFinder::Orientation {
  enum class Kind { Any, Along, Across } kind = Kind::Any;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit
  double limit = 0.0;  // Along: the smallest cosine; Across: the largest |cosine|
  static Orientation along(const Eigen::Vector3d& axis, double max_angle_deg) {
    return {Kind::Along, axis.normalized(), std::cos(max_angle_deg * std::numbers::pi / 180.0)};
  }
  static Orientation across(const Eigen::Vector3d& axis, double max_angle_deg) {
    return {Kind::Across, axis.normalized(), std::sin(max_angle_deg * std::numbers::pi / 180.0)};
  }
  bool accepts(const Eigen::Vector3d& normal) const {
    if (kind == Kind::Along) return !(normal.dot(axis) < limit);
    if (kind == Kind::Across) return std::abs(normal.dot(axis)) <= limit;
    return true;
  }
};

namespace {
constexpr double kMinCross = 1e-9;  // a degenerate (collinear) sample has no plane
constexpr std::uint64_t kSampleStream = 11, kHypothesisStream = 12;
constexpr int kPointsPerHypothesis = 3;
// The least-squares refit and a wall's extent use at most this many inliers, evenly spread over
// the cloud: the plane's parameters and percentiles are then exact to well below the sensor's noise.
constexpr std::size_t kMaxFitPoints = 20000;
constexpr double kTwelve = 12.0;   // variance of a uniform step: step^2 / 12

// The points and their sensor sigmas as a structure of arrays, in double: the loops below run
// over them vectorised (IRONBAG_HOT_LOOP). They make the same operations in the same order as
// the scalar formulas (a dot product of three as (a0 b0 + a1 b1) + a2 b2, as Eigen's), and the
// library builds with -ffp-contract=off, so every version finds the same planes.
struct FloorView {
  const double *x, *y, *z;     // the point [m]
  const double *rx, *ry, *rz;  // unit direction from the sensor
  const double* range;         // sigma along the ray: depth noise and quantisation [m]
  const double* lateral;       // sigma across it: the pixel's ray jitter at its depth [m]
  std::size_t n;
};

// The arrays of n points in a buffer that grows only (PlaneFinder keeps it between frames).
class FloorPoints {
 public:
  enum : std::size_t { kX, kY, kZ, kRx, kRy, kRz, kRange, kLateral, kArrays };
  FloorPoints(std::vector<double>& storage, std::size_t n) : n_(n) {
    if (storage.size() < kArrays * n) storage.resize(kArrays * n);
    data_ = storage.data();
  }
  double* array(std::size_t a) { return data_ + a * n_; }
  const double* array(std::size_t a) const { return data_ + a * n_; }
  FloorView view() const {
    return {array(kX), array(kY), array(kZ), array(kRx), array(kRy), array(kRz), array(kRange), array(kLateral), n_};
  }

 private:
  std::size_t n_;
  double* data_ = nullptr;
};

// The per-point loops, in three passes that each vectorise: the norms in float, the rays, the
// sigmas. (The loops that take a view, terms or a config copy them into locals first: then the
// compiler knows that their stores cannot change them.)
IRONBAG_HOT_LOOP
void point_norms(const float* __restrict xyz, std::size_t n, float* __restrict norm) {
  for (std::size_t i = 0; i < n; ++i) {
    const float x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
    norm[i] = std::sqrt(x * x + y * y + z * z);  // Point::norm(), in float as Eigen computes it
  }
}

IRONBAG_HOT_LOOP
void point_rays(const float* __restrict xyz, const float* __restrict norm, std::size_t n, double* __restrict x,
                double* __restrict y, double* __restrict z, double* __restrict rx, double* __restrict ry,
                double* __restrict rz) {
  for (std::size_t i = 0; i < n; ++i) {
    const double px = xyz[3 * i], py = xyz[3 * i + 1], pz = xyz[3 * i + 2], r = norm[i];
    const bool ok = r > 0;
    const double safe = ok ? r : 1.0;
    x[i] = px; y[i] = py; z[i] = pz;
    rx[i] = ok ? px / safe : 0.0;
    ry[i] = ok ? py / safe : 0.0;
    rz[i] = ok ? pz / safe : 1.0;
  }
}

IRONBAG_HOT_LOOP
void sensor_sigmas(const double* __restrict z, const float* __restrict norm, std::size_t n, const DepthNoise& model,
                   double* __restrict range, double* __restrict lateral) {
  const DepthNoise noise = model;
  const double lateral_rad = noise.lateral_rad;
  for (std::size_t i = 0; i < n; ++i) {
    const double dz = z[i] - noise.axial_z0_m;
    const double axial = noise.axial_a_m + noise.axial_b_per_m * dz * dz;
    const double step = noise.quantisation_k_per_m * z[i] * z[i];
    const double r = norm[i];
    range[i] = std::sqrt(axial * axial + step * step / kTwelve) * r / std::max(z[i], 1e-9);
    lateral[i] = lateral_rad * z[i];
  }
}

FloorPoints floor_points(const Cloud& points, const FloorRemovalConfig& c, const DepthNoise* noise,
                         std::vector<double>& storage, std::vector<float>& norms) {
  const std::size_t n = points.size();
  FloorPoints s(storage, n);
  if (n == 0) return s;
  static_assert(sizeof(Point) == 3 * sizeof(float), "a Cloud is packed x y z floats");
  const float* xyz = points.data()->data();
  if (norms.size() < n) norms.resize(n);
  float* norm = norms.data();
  point_norms(xyz, n, norm);
  point_rays(xyz, norm, n, s.array(s.kX), s.array(s.kY), s.array(s.kZ), s.array(s.kRx), s.array(s.kRy),
             s.array(s.kRz));
  if (noise != nullptr) {
    sensor_sigmas(s.array(s.kZ), norm, n, *noise, s.array(s.kRange), s.array(s.kLateral));
  } else {
    std::fill_n(s.array(s.kRange), n, c.fixed_threshold_m / c.noise_sigmas);
    std::fill_n(s.array(s.kLateral), n, 0.0);
  }
  return s;
}

// The points listed in `sample`, gathered so that the hypotheses' loop reads them in order.
Cloud& gather(const Cloud& points, const std::vector<std::uint32_t>& sample, Cloud& out) {
  out.clear();
  for (const std::uint32_t i : sample) out.push_back(points[i]);
  return out;
}

// One plane's terms for the loops: its normal, offset and |(n_x, n_y)|, and the config's.
struct PlaneTerms {
  double nx, ny, nz, offset, normal_xy;
  double min_threshold_sq, sigmas_sq, below_margin;
};

PlaneTerms terms(const Plane& p, const FloorRemovalConfig& c) {
  return {p.normal.x(), p.normal.y(), p.normal.z(), p.offset, p.normal.head<2>().norm(),
          c.min_threshold_m * c.min_threshold_m, c.noise_sigmas * c.noise_sigmas, c.below_margin_m};
}

// A point's squared inlier distance: its error along its ray moves it off the plane by
// |n . ray| times as much, a jitter of its ray (back-projected at the pixel centre) by
// z |(n_x, n_y)| times the angle; never below min_threshold_m.
inline double threshold_sq(const FloorView& s, const PlaneTerms& t, std::size_t i) {
  const double along = s.range[i] * (t.nx * s.rx[i] + t.ny * s.ry[i] + t.nz * s.rz[i]);
  const double across = s.lateral[i] * t.normal_xy;
  const double v = t.sigmas_sq * (along * along + across * across);
  return t.min_threshold_sq < v ? v : t.min_threshold_sq;  // std::max, written to vectorise
}

inline double signed_distance(const FloorView& s, const PlaneTerms& t, std::size_t i) {
  return t.nx * s.x[i] + t.ny * s.y[i] + t.nz * s.z[i] + t.offset;
}

/// Points a hypothesis is scored on between two checks whether it can still be chosen.
constexpr std::size_t kCountBlock = 256;

// Scoring of one hypothesis: its inliers, when it can be chosen, that is when they are more than
// `must_beat` and at most `max_below` points lie below it by more than the margin beyond their
// inlier distance (the floor supports everything). Counting stops, block by block, as soon as
// either fails: the hypothesis is discarded either way (a classic RANSAC shortcut; most random
// hypotheses are far from the best one).
IRONBAG_HOT_LOOP
std::optional<std::size_t> count_plane(const FloorView& view, const PlaneTerms& plane, std::size_t must_beat,
                                       double max_below) {
  const FloorView s = view;
  const PlaneTerms t = plane;
  std::size_t inliers = 0, below = 0;
  const std::size_t n = s.n;
  for (std::size_t start = 0; start < n; start += kCountBlock) {
    const std::size_t end = std::min(n, start + kCountBlock);
    for (std::size_t i = start; i < end; ++i) {
      const double d = signed_distance(s, t, i);
      const double t_sq = threshold_sq(s, t, i);
      inliers += d * d <= t_sq ? 1 : 0;
      below += ((d < -t.below_margin) & (d < -(std::sqrt(t_sq) + t.below_margin))) ? 1 : 0;
    }
    if (inliers + (n - end) <= must_beat || static_cast<double>(below) > max_below) return std::nullopt;
  }
  return inliers;
}

// inlier[i] = 1 for the plane's inliers among all n points of `xyz`. Each point's arrays of
// floor_points are computed on the fly, operation for operation as there, so the inliers are the
// same; a frame's 300,000 points then never pass through eight arrays of doubles.
template <bool kNoise>
[[gnu::always_inline]] inline void mark_cloud_inliers(const float* __restrict xyz, std::size_t n,
                                                      const DepthNoise& model, double fixed_range,
                                                      const PlaneTerms& plane, std::uint8_t* __restrict inlier) {
  const DepthNoise noise = model;
  const PlaneTerms t = plane;
  for (std::size_t i = 0; i < n; ++i) {
    const float fx = xyz[3 * i], fy = xyz[3 * i + 1], fz = xyz[3 * i + 2];
    const float norm = std::sqrt(fx * fx + fy * fy + fz * fz);  // point_norms
    const double px = fx, py = fy, pz = fz, r = norm;             // point_rays
    const bool ok = r > 0;
    const double safe = ok ? r : 1.0;
    const double rx = ok ? px / safe : 0.0, ry = ok ? py / safe : 0.0, rz = ok ? pz / safe : 1.0;
    double range = fixed_range, lateral = 0.0;
    if constexpr (kNoise) {  // sensor_sigmas
      const double dz = pz - noise.axial_z0_m;
      const double axial = noise.axial_a_m + noise.axial_b_per_m * dz * dz;
      const double step = noise.quantisation_k_per_m * pz * pz;
      range = std::sqrt(axial * axial + step * step / kTwelve) * r / std::max(pz, 1e-9);
      lateral = noise.lateral_rad * pz;
    }
    const double d = t.nx * px + t.ny * py + t.nz * pz + t.offset;  // signed_distance
    const double along = range * (t.nx * rx + t.ny * ry + t.nz * rz);  // threshold_sq
    const double across = lateral * t.normal_xy;
    const double v = t.sigmas_sq * (along * along + across * across);
    const double t_sq = t.min_threshold_sq < v ? v : t.min_threshold_sq;
    inlier[i] = d * d <= t_sq ? 1 : 0;
  }
}

IRONBAG_HOT_LOOP
void mark_inliers_with_noise(const float* __restrict xyz, std::size_t n, const DepthNoise& noise,
                             const PlaneTerms& plane, std::uint8_t* __restrict inlier) {
  mark_cloud_inliers<true>(xyz, n, noise, 0.0, plane, inlier);
}

IRONBAG_HOT_LOOP
void mark_inliers_fixed(const float* __restrict xyz, std::size_t n, double range, const PlaneTerms& plane,
                        std::uint8_t* __restrict inlier) {
  mark_cloud_inliers<false>(xyz, n, DepthNoise{}, range, plane, inlier);
}

std::optional<Plane> plane_through(const Point& a, const Point& b, const Point& c) {
  const Eigen::Vector3d n = (b - a).cast<double>().cross((c - a).cast<double>());
  if (n.norm() < kMinCross) return std::nullopt;
  Plane p{n.normalized(), 0.0};
  p.offset = -p.normal.dot(a.cast<double>());
  if (p.offset < 0) { p.normal = -p.normal; p.offset = -p.offset; }  // camera on the positive side
  return p;
}

// Least-squares plane of the inliers listed: centroid and smallest principal axis.
std::optional<Plane> refit(const Cloud& points, const std::vector<std::uint32_t>& inliers) {
  if (inliers.size() < kPointsPerHypothesis) return std::nullopt;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (auto i : inliers) mean += points[i].cast<double>();
  mean /= static_cast<double>(inliers.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (auto i : inliers) {
    const Eigen::Vector3d d = points[i].cast<double>() - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Plane p{eig.eigenvectors().col(0).normalized(), 0.0};
  p.offset = -p.normal.dot(mean);
  if (p.offset < 0) { p.normal = -p.normal; p.offset = -p.offset; }
  return p;
}

void draw_sample(std::size_t n, int count, std::uint64_t seed, std::vector<std::uint32_t>& sample) {
  sample.clear();
  if (n <= static_cast<std::size_t>(count)) {
    for (std::size_t i = 0; i < n; ++i) sample.push_back(static_cast<std::uint32_t>(i));
    return;
  }
  for (int i = 0; i < count; ++i)
    sample.push_back(static_cast<std::uint32_t>(uniform01(seed, static_cast<std::uint64_t>(i), kSampleStream) * n));
}

// The number of ones among mask[0, n) (each 0 or 1).
IRONBAG_HOT_LOOP
std::size_t count_marked(const std::uint8_t* __restrict mask, std::size_t n) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) count += mask[i];
  return count;
}

// The vertical plane through a and b (a wall, "up" being `axis`): two points define it.
std::optional<Plane> vertical_plane_through(const Point& a, const Point& b, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d n = (b - a).cast<double>().cross(axis);
  if (n.norm() < kMinCross) return std::nullopt;
  Plane p{n.normalized(), 0.0};
  p.offset = -p.normal.dot(a.cast<double>());
  if (p.offset < 0) { p.normal = -p.normal; p.offset = -p.offset; }
  return p;
}

struct Hypothesis {
  std::optional<Plane> plane;
  std::size_t inliers = 0;  // among the sample
};

// RANSAC over the sample: the plane with the most inliers that passes the orientation and
// "nothing below (behind) the plane" tests. A vertical plane (Orientation::Kind::Across) is
// drawn through two points, any other through three.
Hypothesis best_hypothesis(const FloorPoints& sample, const FloorRemovalConfig& config,
                           const PlaneFinder::Orientation& orientation, double min_share, std::uint64_t seed) {
  const FloorView v = sample.view();
  const std::size_t n = v.n;
  const bool vertical = orientation.kind == PlaneFinder::Orientation::Kind::Across;
  const int points = vertical ? 2 : kPointsPerHypothesis;
  auto point = [&](std::size_t j) {
    return Point(static_cast<float>(v.x[j]), static_cast<float>(v.y[j]), static_cast<float>(v.z[j]));
  };
  Hypothesis best;
  // Hypotheses needed for `confidence` at the best plane's inlier share, or at the smallest share
  // that counts (a smaller plane is of no use, so it need not be searched for).
  auto needed = [&] {
    const double w = std::max(min_share, static_cast<double>(best.inliers) / static_cast<double>(n));
    const double miss = 1.0 - std::pow(w, points);  // a draw that is not all inliers
    if (!(miss > 0.0)) return 0;
    const double draws = std::ceil(std::log(1.0 - config.confidence) / std::log(miss));
    return static_cast<int>(std::min<double>(config.max_iterations, draws));
  };
  const double max_below = config.max_below_fraction * static_cast<double>(n);
  for (int h = 0; h < config.max_iterations && (h < config.iterations || h < needed()); ++h) {
    std::size_t idx[kPointsPerHypothesis];
    for (int k = 0; k < points; ++k)
      idx[k] = static_cast<std::size_t>(
          uniform01(seed, static_cast<std::uint64_t>(h * kPointsPerHypothesis + k), kHypothesisStream) * n);
    const auto plane = vertical ? vertical_plane_through(point(idx[0]), point(idx[1]), orientation.axis)
                                : plane_through(point(idx[0]), point(idx[1]), point(idx[2]));
    if (!plane || !orientation.accepts(plane->normal)) continue;
    if (const auto inliers = count_plane(v, terms(*plane, config), best.inliers, max_below))
      best = {plane, *inliers};
  }
  return best;
}
}  // namespace

// The best plane of `points` for RANSAC and its least-squares refits; is_inlier_ then marks its
// inliers among all points, `inliers` lists them. Empty when no hypothesis passes.
std::optional<Plane> PlaneFinder::fit(const Cloud& points, const FloorRemovalConfig& config, const DepthNoise* noise,
                                      const Orientation& orientation, double min_share, std::uint64_t seed) {
  draw_sample(points.size(), config.sample_points, seed, sample_index_);
  const FloorPoints sample = floor_points(gather(points, sample_index_, sample_points_), config, noise, sample_, norms_);
  const Hypothesis best = best_hypothesis(sample, config, orientation, min_share, seed);
  // Too few inliers in the sample already: the whole cloud need not be looked at.
  if (!best.plane || static_cast<double>(best.inliers) < 0.5 * min_share * static_cast<double>(sample_index_.size()))
    return std::nullopt;
  std::optional<Plane> plane = best.plane;
  is_inlier_.resize(points.size());
  for (int r = 0; r <= config.refine_iterations; ++r) {
    const float* xyz = points.data()->data();
    if (noise != nullptr) mark_inliers_with_noise(xyz, points.size(), *noise, terms(*plane, config), is_inlier_.data());
    else mark_inliers_fixed(xyz, points.size(), config.fixed_threshold_m / config.noise_sigmas, terms(*plane, config),
                            is_inlier_.data());
    list_inliers(points.size());
    if (r == config.refine_iterations) break;
    const auto refined = refit(points, inliers_);
    if (!refined) break;
    plane = refined;
  }
  return plane;
}

// inlier_count_ and inliers_: every k-th inlier, at most kMaxFitPoints of them.
void PlaneFinder::list_inliers(std::size_t n) {
  inlier_count_ = count_marked(is_inlier_.data(), n);
  const std::size_t stride = std::max<std::size_t>(1, (inlier_count_ + kMaxFitPoints - 1) / kMaxFitPoints);
  inliers_.clear();
  for (std::size_t i = 0, seen = 0, next = 0; i < n; ++i) {
    if (!is_inlier_[i]) continue;
    if (seen++ == next) {
      inliers_.push_back(static_cast<std::uint32_t>(i));
      next += stride;
    }
  }
}

// The points that are not inliers of the last fit (is_inlier_ holds its last pass).
void PlaneFinder::keep_outliers(std::size_t n, std::vector<std::uint32_t>& kept) const {
  kept.clear();
  kept.reserve(n - inlier_count_);
  for (std::size_t i = 0; i < n; ++i)
    if (!is_inlier_[i]) kept.push_back(static_cast<std::uint32_t>(i));
}

void PlaneFinder::find_floor(const Cloud& points, const FloorRemovalConfig& config, const DepthNoise* noise,
                             const std::optional<Eigen::Vector3d>& expected_normal, std::uint64_t seed,
                             FloorRemoval& out) {
  out.found = false;
  out.removed = 0;
  auto no_floor = [&] {  // no floor: every point kept
    out.kept.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) out.kept[i] = static_cast<std::uint32_t>(i);
  };
  if (points.size() < kPointsPerHypothesis) return no_floor();
  const Orientation orientation =
      expected_normal ? Orientation::along(*expected_normal, config.max_normal_angle_deg) : Orientation{};
  const std::optional<Plane> plane = fit(points, config, noise, orientation, config.min_inlier_fraction, seed);
  if (!plane || static_cast<double>(inlier_count_) < config.min_inlier_fraction * static_cast<double>(points.size()))
    return no_floor();
  out.found = true;
  out.plane = *plane;
  out.removed = inlier_count_;
  keep_outliers(points.size(), out.kept);
}

// Spread of the inliers along a unit direction: the 2nd to 98th percentile, so that a few stray
// points that happen to lie in the plane's extension do not widen it.
double PlaneFinder::inlier_extent(const Cloud& points, const Eigen::Vector3d& direction) {
  projections_.clear();
  for (const std::uint32_t i : inliers_) projections_.push_back(direction.dot(points[i].cast<double>()));
  if (projections_.size() < 2) return 0.0;
  const auto at = [&](double q) {
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(projections_.size() - 1));
    std::nth_element(projections_.begin(), projections_.begin() + k, projections_.end());
    return projections_[static_cast<std::size_t>(k)];
  };
  const double low = at(0.02);
  return at(0.98) - low;
}

void PlaneFinder::find_walls(const Cloud& points, const FloorRemovalConfig& ransac, const WallRemovalConfig& config,
                             const DepthNoise* noise, const Eigen::Vector3d& up, std::uint64_t seed, WallRemoval& out) {
  out.walls.clear();
  out.removed = 0;
  out.kept.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) out.kept[i] = static_cast<std::uint32_t>(i);
  const Eigen::Vector3d vertical = up.normalized();
  for (int w = 0; w < config.max_walls; ++w) {
    remaining_.clear();
    for (const std::uint32_t i : out.kept) remaining_.push_back(points[i]);
    if (remaining_.size() < kPointsPerHypothesis) return;
    const std::optional<Plane> plane =
        fit(remaining_, ransac, noise, Orientation::across(vertical, config.max_normal_angle_deg),
            config.min_inlier_fraction, hash_combine(seed, static_cast<std::uint64_t>(w)));
    if (!plane) return;
    const double needed = std::max(static_cast<double>(config.min_inliers),
                                   config.min_inlier_fraction * static_cast<double>(remaining_.size()));
    if (static_cast<double>(inlier_count_) < needed) return;
    const Eigen::Vector3d across = vertical.cross(plane->normal).normalized();
    if (inlier_extent(remaining_, across) < config.min_width_m || inlier_extent(remaining_, vertical) < config.min_height_m)
      return;  // planar and large, but not a wall: the largest such plane, so no wall remains
    out.walls.push_back(*plane);
    out.removed += inlier_count_;
    std::size_t kept = 0;
    for (std::size_t k = 0; k < out.kept.size(); ++k)
      if (!is_inlier_[k]) out.kept[kept++] = out.kept[k];
    out.kept.resize(kept);
  }
}

FloorRemoval find_floor(const Cloud& points, const FloorRemovalConfig& config, const DepthNoise* noise,
                        const std::optional<Eigen::Vector3d>& expected_normal, std::uint64_t seed) {
  FloorRemoval out;
  PlaneFinder().find_floor(points, config, noise, expected_normal, seed, out);
  return out;
}

Cloud select(const Cloud& cloud, const std::vector<std::uint32_t>& indices) {
  Cloud out;
  out.reserve(indices.size());
  for (auto i : indices) out.push_back(cloud[i]);
  return out;
}

}  // namespace ironbag
