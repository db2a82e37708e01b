#pragma once
// The settings of the frame pipeline (segment/scene.hpp), with their defaults, and their JSON
// form (`ironbag scene --config FILE`). They belong to a deployment (camera, room), not to a
// model: a model travels with the method's config only.
#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "ironbag/segment/dbscan.hpp"
#include "ironbag/segment/floor.hpp"
#include "ironbag/segment/fragments.hpp"
#include "ironbag/segment/stacking.hpp"

namespace ironbag {

struct SceneConfig {
  bool remove_floor = true;            ///< find the floor with RANSAC and drop it first
  FloorRemovalConfig floor;            ///< the floor finder's settings
  /// The floor's inlier distance follows this depth noise at each point (floor.noise_sigmas of
  /// it); off: floor.fixed_threshold_m everywhere.
  bool noise_model = true;
  DepthNoise noise = DepthNoise::primesense();
  /// Large vertical planes removed after the floor (needs "up": the floor's normal, or `up`).
  WallRemovalConfig walls;
  /// "Up" in the camera frame (gravity from an IMU, or the known camera tilt): restricts the
  /// floor's orientation to floor.max_normal_angle_deg around it. Empty: level_max_angle_deg.
  std::optional<Eigen::Vector3d> up;
  /// Without `up`: the camera stands roughly level or pitched down, as on a robot or a tripod, so
  /// the floor's normal lies within this angle of the camera's -y (the camera's y points down)
  /// [deg]. A wall that faces the camera, often larger in the image than the floor, is then never
  /// taken for it. 90: any orientation (a camera looking steeply down: give `up` or raise this).
  double level_max_angle_deg = 50.0;
  /// On the NDT cell means (docs/method.md §9). eps 0.125 m bridges one missing 5 cm cell, so
  /// that an object seen through a gap stays whole; 0.15 and more joins objects that stand close
  /// (docs/evaluation.md, scenes).
  DbscanConfig dbscan{0.125, 4};
  /// DBSCAN runs on the means of the grid's cells with at least this many points; only those with
  /// the model's ndt.min_points_per_cell (5) are described and counted. A thin rim, a leg or a
  /// surface seen at a grazing angle fills its cells with fewer points: without them the object
  /// falls apart (docs/studies.md). Their points belong to the object.
  int cluster_min_points_per_cell = 3;
  /// With a floor: clusters that float above another one, as the parts of an object that a nearer
  /// surface cuts apart, are joined (segment/stacking.hpp).
  StackingConfig stacking;
  /// Clusters of few cells within a short gap of another object are parts of it that DBSCAN cut
  /// off (segment/fragments.hpp).
  FragmentConfig fragments;
  int min_object_cells = 12;           ///< smaller clusters are noise, not objects
  /// With a floor: a cluster whose cells' means all lie lower above it is floor the RANSAC left
  /// (a sensor's depth distortion bends the floor), not an object [m].
  double min_object_height_m = 0.05;
  double max_range_m = 0.0;            ///< drop points farther than this from the sensor (0 = off)
  bool reject = true;                  ///< outlier rejection of each object's class (docs/method.md §8)
  /// With a model whose rejection is the neighbour distance (the default method, docs/method.md
  /// §10): the share of the training objects' scores that its objects' threshold accepts, read
  /// off the model's quantile table. Empty: the model's own outlier.acceptance (0.8, chosen for
  /// single objects). Lower values trade recall for precision; 0.7 suits rooms, where unknown
  /// things stand in every frame (docs/studies.md). A chi-squared model keeps its own threshold.
  std::optional<double> acceptance = 0.7;
  std::uint64_t seed = 1;              ///< the floor RANSAC's draws
  /// Throws ConfigError naming the first field out of range.
  void validate() const;
};

/// The floor finder's settings and expected normal for `config`: `up` within
/// floor.max_normal_angle_deg when given, else the camera's -y within level_max_angle_deg (none
/// at 90).
FloorRemovalConfig floor_search(const SceneConfig& config, std::optional<Eigen::Vector3d>& up);

/// SceneConfig <-> JSON: keys remove_floor, floor.{iterations, sample_points, ...},
/// level_max_angle_deg, noise_model, walls.{enabled, max_walls, max_normal_angle_deg,
/// min_inlier_fraction, min_inliers, min_width_m, min_height_m}, min_object_height_m,
/// noise.{axial_a_m, axial_b_per_m, axial_z0_m, quantisation_k_per_m, lateral_rad}, up ([x, y, z]
/// or null), dbscan.{eps_m, min_points}, cluster_min_points_per_cell, stacking.{enabled,
/// min_lift_m, max_gap_m, tolerance_m, footprint_cell_m, min_under_share, overhang,
/// overhang_gap_m}, fragments.{enabled, max_cells, max_gap_m}, min_object_cells, max_range_m,
/// reject, acceptance (a number or null), seed. Missing keys keep their defaults; an unknown
/// key, a wrong type or a value out of range throws ConfigError naming it (`origin` starts the
/// message).
SceneConfig scene_config_from_json(const std::string& json_text, const std::string& origin = "scene config");
std::string scene_config_to_json(const SceneConfig& config);

}  // namespace ironbag
