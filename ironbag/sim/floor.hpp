#pragma once
// Floor removal with RANSAC, as the paper prepares its training and test data (section VI:
// "Using RANSAC, we removed the ground plane from all point clouds"): find the dominant
// supporting plane and drop its inliers.
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "ironbag/core/types.hpp"
#include "ironbag/sim/depth_sensor.hpp"

namespace ironbag::sim {

struct FloorRemovalConfig {
  int iterations = 200;             ///< RANSAC hypotheses
  int sample_points = 3000;         ///< hypotheses are scored on this many points drawn at random
  int refine_iterations = 1;        ///< least-squares refits on the inliers of the whole cloud
  double min_threshold_m = 0.006;   ///< inlier distance never below this [m]
  double noise_sigmas = 3.0;        ///< inlier distance: this many sensor sigmas (when a noise model is given)
  double fixed_threshold_m = 0.02;  ///< inlier distance without a noise model [m]
  /// With an expected normal (gravity, e.g. from an IMU or the known camera pose), planes
  /// tilted more than this from it are rejected [deg].
  double max_normal_angle_deg = 15.0;
  /// The floor supports everything: a plane with more than this fraction of the points below
  /// it (by more than below_margin_m) is a table top or a wall, not the floor.
  double max_below_fraction = 0.02;
  double below_margin_m = 0.05;
  double min_inlier_fraction = 0.01;  ///< fewer inliers than this fraction: no floor found
};

/// Plane n . p + d = 0 with unit n pointing to the camera side (d > 0 for the camera origin).
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  double distance(const Point& p) const { return normal.dot(p.cast<double>()) + offset; }
};

struct FloorRemoval {
  bool found = false;                 ///< false: no floor plane, nothing removed
  Plane plane;                        ///< the floor (valid when found)
  std::vector<std::uint32_t> kept;    ///< indices of the points that are not floor
  std::size_t removed = 0;            ///< floor points removed
};

/// Finds the floor among `points` (camera frame, origin = sensor). `sensor` (optional) makes the
/// inlier distance follow the sensor's noise at each point (depth noise and quantisation along
/// the ray, lateral noise across it); `expected_normal`
/// (optional, camera frame) restricts the plane's orientation. Deterministic for a seed.
FloorRemoval find_floor(const Cloud& points, const FloorRemovalConfig& config, const SensorConfig* sensor,
                        const std::optional<Eigen::Vector3d>& expected_normal, std::uint64_t seed);

/// The points of `cloud` listed in `indices`.
Cloud select(const Cloud& cloud, const std::vector<std::uint32_t>& indices);

}  // namespace ironbag::sim
