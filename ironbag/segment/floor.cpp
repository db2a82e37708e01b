#include "ironbag/segment/floor.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <utility>

#include <Eigen/Eigenvalues>

#include "ironbag/core/random.hpp"
#include "ironbag/core/simd.hpp"

namespace ironbag {
namespace {
constexpr double kMinCross = 1e-9;  // a degenerate (collinear) sample has no plane
constexpr std::uint64_t kSampleStream = 11, kHypothesisStream = 12;
constexpr int kPointsPerHypothesis = 3;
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

class FloorPoints {
 public:
  explicit FloorPoints(std::size_t n) : n_(n), data_(std::make_unique_for_overwrite<double[]>(kArrays * n)) {}
  double* array(std::size_t a) { return data_.get() + a * n_; }
  const double* array(std::size_t a) const { return data_.get() + a * n_; }
  FloorView view() const {
    return {array(kX), array(kY), array(kZ), array(kRx), array(kRy), array(kRz), array(kRange), array(kLateral), n_};
  }
  enum : std::size_t { kX, kY, kZ, kRx, kRy, kRz, kRange, kLateral, kArrays };

 private:
  std::size_t n_;
  std::unique_ptr<double[]> data_;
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

FloorPoints floor_points(const Cloud& points, const FloorRemovalConfig& c, const DepthNoise* noise) {
  const std::size_t n = points.size();
  FloorPoints s(n);
  if (n == 0) return s;
  static_assert(sizeof(Point) == 3 * sizeof(float), "a Cloud is packed x y z floats");
  const float* xyz = points.data()->data();
  const auto norm = std::make_unique_for_overwrite<float[]>(n);
  point_norms(xyz, n, norm.get());
  point_rays(xyz, norm.get(), n, s.array(s.kX), s.array(s.kY), s.array(s.kZ), s.array(s.kRx), s.array(s.kRy),
             s.array(s.kRz));
  if (noise != nullptr) {
    sensor_sigmas(s.array(s.kZ), norm.get(), n, *noise, s.array(s.kRange), s.array(s.kLateral));
  } else {
    std::fill_n(s.array(s.kRange), n, c.fixed_threshold_m / c.noise_sigmas);
    std::fill_n(s.array(s.kLateral), n, 0.0);
  }
  return s;
}

// The points listed in `sample`, gathered so that the hypotheses' loop reads them in order.
FloorPoints gather(const FloorPoints& all, const std::vector<std::uint32_t>& sample) {
  FloorPoints s(sample.size());
  for (std::size_t a = 0; a < FloorPoints::kArrays; ++a) {
    const double* from = all.array(a);
    double* to = s.array(a);
    for (std::size_t j = 0; j < sample.size(); ++j) to[j] = from[sample[j]];
  }
  return s;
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

struct Counts {
  std::size_t inliers = 0, below = 0;
};

// Scoring of one hypothesis: its inliers, and the points below it by more than the margin
// beyond their inlier distance (the floor supports everything).
IRONBAG_HOT_LOOP
Counts count_plane(const FloorView& view, const PlaneTerms& plane) {
  const FloorView s = view;
  const PlaneTerms t = plane;
  std::size_t inliers = 0, below = 0;
  const std::size_t n = s.n;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = signed_distance(s, t, i);
    const double t_sq = threshold_sq(s, t, i);
    inliers += d * d <= t_sq ? 1 : 0;
    below += ((d < -t.below_margin) & (d < -(std::sqrt(t_sq) + t.below_margin))) ? 1 : 0;
  }
  return {inliers, below};
}

// inlier[i] = 1 for the plane's inliers among all points.
IRONBAG_HOT_LOOP
void mark_inliers(const FloorView& view, const PlaneTerms& plane, std::uint8_t* __restrict inlier) {
  const FloorView s = view;
  const PlaneTerms t = plane;
  const std::size_t n = s.n;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = signed_distance(s, t, i);
    inlier[i] = d * d <= threshold_sq(s, t, i) ? 1 : 0;
  }
}

std::optional<Plane> plane_through(const Point& a, const Point& b, const Point& c) {
  const Eigen::Vector3d n = (b - a).cast<double>().cross((c - a).cast<double>());
  if (n.norm() < kMinCross) return std::nullopt;
  Plane p{n.normalized(), 0.0};
  p.offset = -p.normal.dot(a.cast<double>());
  if (p.offset < 0) { p.normal = -p.normal; p.offset = -p.offset; }  // camera on the positive side
  return p;
}

// Least-squares plane of the inliers: centroid and smallest principal axis.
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

std::vector<std::uint32_t> draw_sample(std::size_t n, int count, std::uint64_t seed) {
  std::vector<std::uint32_t> sample;
  if (n <= static_cast<std::size_t>(count)) {
    for (std::size_t i = 0; i < n; ++i) sample.push_back(static_cast<std::uint32_t>(i));
    return sample;
  }
  for (int i = 0; i < count; ++i)
    sample.push_back(static_cast<std::uint32_t>(uniform01(seed, static_cast<std::uint64_t>(i), kSampleStream) * n));
  return sample;
}

// RANSAC over the sample: the plane with the most inliers that passes the orientation and
// "nothing below the floor" tests.
std::optional<Plane> best_hypothesis(const FloorPoints& sample, const FloorRemovalConfig& config,
                                     const std::optional<Eigen::Vector3d>& expected, std::uint64_t seed) {
  const double min_cos = std::cos(config.max_normal_angle_deg * std::numbers::pi / 180.0);
  const FloorView v = sample.view();
  const std::size_t n = v.n;
  auto point = [&](std::size_t j) {
    return Point(static_cast<float>(v.x[j]), static_cast<float>(v.y[j]), static_cast<float>(v.z[j]));
  };
  std::optional<Plane> best;
  std::size_t best_count = 0;
  for (int h = 0; h < config.iterations; ++h) {
    std::size_t idx[kPointsPerHypothesis];
    for (int k = 0; k < kPointsPerHypothesis; ++k)
      idx[k] = static_cast<std::size_t>(
          uniform01(seed, static_cast<std::uint64_t>(h * kPointsPerHypothesis + k), kHypothesisStream) * n);
    const auto plane = plane_through(point(idx[0]), point(idx[1]), point(idx[2]));
    if (!plane || (expected && plane->normal.dot(*expected) < min_cos)) continue;
    const Counts c = count_plane(v, terms(*plane, config));
    if (static_cast<double>(c.below) > config.max_below_fraction * static_cast<double>(n)) continue;
    if (c.inliers > best_count) { best_count = c.inliers; best = plane; }
  }
  return best;
}
}  // namespace

FloorRemoval find_floor(const Cloud& points, const FloorRemovalConfig& config, const DepthNoise* noise,
                        const std::optional<Eigen::Vector3d>& expected_normal, std::uint64_t seed) {
  FloorRemoval out;
  auto no_floor = [&] {  // no floor: every point kept
    out.kept.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) out.kept[i] = static_cast<std::uint32_t>(i);
    return std::move(out);
  };
  if (points.size() < kPointsPerHypothesis) return no_floor();
  const FloorPoints all = floor_points(points, config, noise);
  std::optional<Eigen::Vector3d> expected;
  if (expected_normal) expected = expected_normal->normalized();
  auto plane = best_hypothesis(gather(all, draw_sample(points.size(), config.sample_points, seed)), config, expected, seed);
  if (!plane) return no_floor();
  std::vector<std::uint32_t> inliers;
  std::vector<std::uint8_t> is_inlier(points.size());
  for (int r = 0; r <= config.refine_iterations; ++r) {
    inliers.clear();
    mark_inliers(all.view(), terms(*plane, config), is_inlier.data());
    for (std::size_t i = 0; i < points.size(); ++i)
      if (is_inlier[i]) inliers.push_back(static_cast<std::uint32_t>(i));
    if (r == config.refine_iterations) break;
    const auto refined = refit(points, inliers);
    if (!refined) break;
    plane = refined;
  }
  if (static_cast<double>(inliers.size()) < config.min_inlier_fraction * static_cast<double>(points.size()))
    return no_floor();
  out.found = true;
  out.plane = *plane;
  out.removed = inliers.size();
  out.kept.reserve(points.size() - inliers.size());
  for (std::size_t i = 0; i < points.size(); ++i)  // is_inlier holds the last pass: the inliers
    if (!is_inlier[i]) out.kept.push_back(static_cast<std::uint32_t>(i));
  return out;
}

Cloud select(const Cloud& cloud, const std::vector<std::uint32_t>& indices) {
  Cloud out;
  out.reserve(indices.size());
  for (auto i : indices) out.push_back(cloud[i]);
  return out;
}

}  // namespace ironbag
