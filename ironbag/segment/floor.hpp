#pragma once
// Floor removal with RANSAC, as the paper prepares its training and test data (section VI:
// "Using RANSAC, we removed the ground plane from all point clouds"), and as a whole frame needs
// before its objects are clustered (docs/method.md §9): find the dominant supporting plane and
// drop its inliers. The inlier distance is a fixed one, or follows a depth sensor's noise at each
// point (DepthNoise; the simulator passes its sensor model).
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "ironbag/core/types.hpp"

namespace ironbag {

struct FloorRemovalConfig {
  int iterations = 200;             ///< RANSAC hypotheses at least ...
  int max_iterations = 2000;        ///< ... and at most: more while `confidence` is not reached
  /// RANSAC stops (after `iterations`) once a hypothesis of three of the best plane's inliers has
  /// been drawn with this probability, judged from its inlier share w: 1 - (1 - w^3)^hypotheses.
  /// A frame that an object fills leaves the floor a small share, which 200 draws can miss.
  double confidence = 0.999;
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

/// The noise of a depth sensor at a point of depth z, for inlier distances that follow it: along
/// the ray, the depth noise sigma_z = a + b (z - z0)^2 (Nguyen et al. 2012, at normal incidence)
/// and the disparity quantisation step k z^2 (Khoshelham & Elberink 2012) as a uniform error of
/// variance step^2 / 12; across it, a ray jitter of `lateral_rad` (back-projected: z times it).
/// Zero terms are off. sim::depth_noise gives the virtual sensor's (../shared/docs/sensor.md).
struct DepthNoise {
  double axial_a_m = 0.0;             ///< a [m]
  double axial_b_per_m = 0.0;         ///< b [1/m]
  double axial_z0_m = 0.0;            ///< z0 [m]
  double quantisation_k_per_m = 0.0;  ///< k [1/m]
  double lateral_rad = 0.0;           ///< ray jitter, 1 sigma [rad]
  /// A PrimeSense sensor (Asus Xtion, Kinect v1) in its VGA mode, as published
  /// (../shared/docs/sensor.md): a = 1.2 mm, b = 1.9 mm/m^2, z0 = 0.4 m, k = 0.0028 /m, 0.8 px
  /// of lateral noise at fx = 525 px.
  static DepthNoise primesense() { return {0.0012, 0.0019, 0.4, 0.0028, 0.8 / 525.0}; }
};

/// Plane n . p + d = 0 with unit n pointing to the camera side (d > 0 for the camera origin).
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  double distance(const Point& p) const { return normal.dot(p.cast<double>()) + offset; }
  double distance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
};

struct FloorRemoval {
  bool found = false;                 ///< false: no floor plane, nothing removed
  Plane plane;                        ///< the floor (valid when found)
  std::vector<std::uint32_t> kept;    ///< indices of the points that are not floor
  std::size_t removed = 0;            ///< floor points removed
};

/// Walls: large vertical planes behind the objects, which would join everything near them into
/// one cluster. Each is the largest plane whose normal is within max_normal_angle_deg of
/// horizontal ("up" known: the floor's normal or the camera's tilt) and that passes the floor's
/// tests (inlier distance, nothing behind it), with enough inliers spread at least min_width_m
/// and min_height_m (between the 2nd and 98th percentile): a person's back, a chair's seat or a
/// cabinet door is smaller.
struct WallRemovalConfig {
  bool enabled = true;
  int max_walls = 3;
  double max_normal_angle_deg = 10.0;  ///< tilt of the normal from horizontal [deg]
  double min_inlier_fraction = 0.1;    ///< of the points left after the floor
  int min_inliers = 2000;
  double min_width_m = 1.2;            ///< horizontal spread of the inliers [m]
  double min_height_m = 1.2;           ///< vertical spread of the inliers [m]
};

struct WallRemoval {
  std::vector<Plane> walls;          ///< in the order found
  std::vector<std::uint32_t> kept;   ///< indices of the points that are on no wall
  std::size_t removed = 0;
};

/// Support planes of whole frames: the floor, then walls. Keeps its buffers between calls, so a
/// video's frames allocate nothing after the first few. Not thread-safe: one per thread.
class PlaneFinder {
 public:
  /// As find_floor below, into `out` (reusing its storage).
  void find_floor(const Cloud& points, const FloorRemovalConfig& config, const DepthNoise* noise,
                  const std::optional<Eigen::Vector3d>& expected_normal, std::uint64_t seed, FloorRemoval& out);
  /// The walls among `points` (the floor already removed), with the floor's RANSAC settings.
  void find_walls(const Cloud& points, const FloorRemovalConfig& ransac, const WallRemovalConfig& config,
                  const DepthNoise* noise, const Eigen::Vector3d& up, std::uint64_t seed, WallRemoval& out);
  struct Orientation;  // which normals a plane may have (floor.cpp)

 private:
  std::optional<Plane> fit(const Cloud& points, const FloorRemovalConfig& config, const DepthNoise* noise,
                           const Orientation& orientation, double min_share, std::uint64_t seed);
  void list_inliers(std::size_t n);
  void keep_outliers(std::size_t n, std::vector<std::uint32_t>& kept) const;
  double inlier_extent(const Cloud& points, const Eigen::Vector3d& direction);

  std::vector<double> sample_;         // the sample's arrays (floor.cpp)
  Cloud sample_points_;
  std::vector<float> norms_;
  std::vector<std::uint32_t> sample_index_, inliers_;  // inliers_: at most 20,000, evenly spread
  std::size_t inlier_count_ = 0;
  std::vector<std::uint8_t> is_inlier_;
  std::vector<double> projections_;
  Cloud remaining_;
};

/// Finds the floor among `points` (finite, camera frame, origin = sensor). `noise` (optional)
/// makes the inlier distance follow the sensor's noise at each point (noise_sigmas of it, never
/// below min_threshold_m); without it the distance is fixed_threshold_m. `expected_normal`
/// (optional, camera frame: "up", from gravity or the known camera tilt) restricts the plane's
/// orientation. A cloud without a floor keeps every point. Deterministic for a seed.
FloorRemoval find_floor(const Cloud& points, const FloorRemovalConfig& config, const DepthNoise* noise,
                        const std::optional<Eigen::Vector3d>& expected_normal, std::uint64_t seed);

/// The points of `cloud` listed in `indices`.
Cloud select(const Cloud& cloud, const std::vector<std::uint32_t>& indices);

}  // namespace ironbag
