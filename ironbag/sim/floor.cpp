#include "ironbag/sim/floor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "ironbag/sim/depth_sensor_rng.hpp"

namespace ironbag::sim {
namespace {
constexpr double kMinCross = 1e-9;  // a degenerate (collinear) sample has no plane
constexpr std::uint64_t kSampleStream = 11, kHypothesisStream = 12;
constexpr int kPointsPerHypothesis = 3;
constexpr double kTwelve = 12.0;   // variance of a uniform step: step^2 / 12

struct PointSigma {
  Eigen::Vector3d ray = Eigen::Vector3d::UnitZ();  // unit direction from the sensor
  double range = 0.0;    // along the ray: depth noise and quantisation [m]
  double lateral = 0.0;  // across it: the pixel's ray jitter at the point's depth [m]
};

std::vector<PointSigma> point_sigmas(const Cloud& points, const FloorRemovalConfig& c, const SensorConfig* sensor) {
  std::vector<PointSigma> s(points.size());
  const NoiseConfig* noise = sensor != nullptr ? &sensor->noise : nullptr;
  const double lateral_rad = noise != nullptr && noise->lateral
                                 ? noise->lateral_sigma_px / std::min(sensor->intrinsics.fx, sensor->intrinsics.fy) : 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double norm = points[i].norm();
    s[i].ray = norm > 0 ? Eigen::Vector3d(points[i].cast<double>() / norm) : Eigen::Vector3d::UnitZ();
    if (noise == nullptr) {
      s[i].range = c.fixed_threshold_m / c.noise_sigmas;
      continue;
    }
    const double z = points[i].z();
    const double axial = noise->axial ? axial_sigma(*noise, z, 0.0) : 0.0;
    const double step = noise->quantisation ? quantisation_step(*noise, z) : 0.0;
    s[i].range = std::sqrt(axial * axial + step * step / kTwelve) * norm / std::max(z, 1e-9);
    s[i].lateral = lateral_rad * z;
  }
  return s;
}

struct Scorer {
  const Cloud& points;
  const std::vector<PointSigma>& sigma;
  const FloorRemovalConfig& config;
  // A point's error along its ray moves it off the plane by |n . ray| times as much; a jitter
  // of its ray (back-projected at the pixel centre) by z |(n_x, n_y)| times the angle.
  // `normal_xy` is |(n_x, n_y)| of the plane, computed once per plane.
  double threshold_sq(const Plane& p, double normal_xy, std::size_t i) const {
    const double along = sigma[i].range * p.normal.dot(sigma[i].ray);
    const double across = sigma[i].lateral * normal_xy;
    const double k = config.noise_sigmas;
    return std::max(config.min_threshold_m * config.min_threshold_m, k * k * (along * along + across * across));
  }
  bool inlier(const Plane& p, double normal_xy, std::size_t i) const {
    const double d = p.distance(points[i]);
    return d * d <= threshold_sq(p, normal_xy, i);
  }
  // Inlier and "below the floor" tests of one point, sharing its distance and threshold.
  void classify(const Plane& p, double normal_xy, std::size_t i, std::size_t& inliers, std::size_t& below) const {
    const double d = p.distance(points[i]);
    const double t_sq = threshold_sq(p, normal_xy, i);
    inliers += d * d <= t_sq ? 1 : 0;
    if (d < -config.below_margin_m && d < -(std::sqrt(t_sq) + config.below_margin_m)) ++below;
  }
};

double normal_xy(const Plane& p) { return p.normal.head<2>().norm(); }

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
std::optional<Plane> best_hypothesis(const Scorer& s, const std::vector<std::uint32_t>& sample,
                                     const std::optional<Eigen::Vector3d>& expected, std::uint64_t seed) {
  const double min_cos = std::cos(s.config.max_normal_angle_deg * std::numbers::pi / 180.0);
  std::optional<Plane> best;
  std::size_t best_count = 0;
  for (int h = 0; h < s.config.iterations; ++h) {
    std::uint32_t idx[kPointsPerHypothesis];
    for (int k = 0; k < kPointsPerHypothesis; ++k)
      idx[k] = sample[static_cast<std::size_t>(
          uniform01(seed, static_cast<std::uint64_t>(h * kPointsPerHypothesis + k), kHypothesisStream) * sample.size())];
    const auto plane = plane_through(s.points[idx[0]], s.points[idx[1]], s.points[idx[2]]);
    if (!plane || (expected && plane->normal.dot(*expected) < min_cos)) continue;
    std::size_t count = 0, below = 0;
    const double n_xy = normal_xy(*plane);
    for (auto i : sample) s.classify(*plane, n_xy, i, count, below);
    if (static_cast<double>(below) > s.config.max_below_fraction * static_cast<double>(sample.size())) continue;
    if (count > best_count) { best_count = count; best = plane; }
  }
  return best;
}
}  // namespace

FloorRemoval find_floor(const Cloud& points, const FloorRemovalConfig& config, const SensorConfig* sensor,
                        const std::optional<Eigen::Vector3d>& expected_normal, std::uint64_t seed) {
  FloorRemoval out;
  for (std::size_t i = 0; i < points.size(); ++i) out.kept.push_back(static_cast<std::uint32_t>(i));
  if (points.size() < kPointsPerHypothesis) return out;
  const std::vector<PointSigma> sigma = point_sigmas(points, config, sensor);
  const Scorer scorer{points, sigma, config};
  std::optional<Eigen::Vector3d> expected;
  if (expected_normal) expected = expected_normal->normalized();
  auto plane = best_hypothesis(scorer, draw_sample(points.size(), config.sample_points, seed), expected, seed);
  if (!plane) return out;
  std::vector<std::uint32_t> inliers;
  for (int r = 0; r <= config.refine_iterations; ++r) {
    inliers.clear();
    const double n_xy = normal_xy(*plane);
    for (std::size_t i = 0; i < points.size(); ++i)
      if (scorer.inlier(*plane, n_xy, i)) inliers.push_back(static_cast<std::uint32_t>(i));
    if (r == config.refine_iterations) break;
    const auto refined = refit(points, inliers);
    if (!refined) break;
    plane = refined;
  }
  if (static_cast<double>(inliers.size()) < config.min_inlier_fraction * static_cast<double>(points.size())) return out;
  out.found = true;
  out.plane = *plane;
  out.removed = inliers.size();
  out.kept.clear();
  std::size_t next = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (next < inliers.size() && inliers[next] == i) { ++next; continue; }
    out.kept.push_back(static_cast<std::uint32_t>(i));
  }
  return out;
}

Cloud select(const Cloud& cloud, const std::vector<std::uint32_t>& indices) {
  Cloud out;
  out.reserve(indices.size());
  for (auto i : indices) out.push_back(cloud[i]);
  return out;
}

}  // namespace ironbag::sim
