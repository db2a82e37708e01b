#pragma once
// Random rooms for scene data (docs/sim.md "Scenes"): objects placed on the floor within the
// sensor's working range as a person or robot would see them (../shared/docs/sensor.md), some
// close together and some behind others, never interpenetrating; optionally one wall behind them
// or two at a corner; and the poses of the camera looking at the group. World frame: z up, floor
// z = 0; the nominal camera stands at the origin and looks along +y.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ironbag/sim/depth_sensor.hpp"
#include "ironbag/sim/footprint.hpp"
#include "ironbag/sim/mesh.hpp"
#include "ironbag/sim/multi_scene.hpp"

namespace ironbag::sim {

struct LayoutConfig {
  // Objects. Distances are horizontal, from the nominal camera; footprints are the placed
  // bounding boxes' bases (footprint.hpp).
  double min_near_m = 0.8;        ///< every footprint at least this far [m] ...
  double max_near_m = 3.5;        ///< ... a free one's nearest point at most this far [m] ...
  double max_far_m = 3.7;         ///< ... and every footprint point within this [m]: with camera_offset_m,
                                  ///<     0.5-4 m from every pose, the sensor's working range
  double half_angle_deg = 25.0;   ///< footprint centres within this angle of +y (the field of view is +-29)
  double beside_share = 0.4;      ///< of the objects after the first: placed beside another ...
  double behind_share = 0.3;      ///< ... or behind another, seen from the nominal camera; the rest free
  double max_beside_gap_m = 0.3;  ///< beside: the footprint gap is uniform in [min_gap_m, this]
  double max_behind_gap_m = 0.6;  ///< behind: the same, along the line of sight
  double min_gap_m = 1e-4;        ///< no two footprints closer than this [m] (they never overlap)
  int max_attempts = 100;         ///< placements drawn per object before it is left out
  // Walls (walls = true): one behind every object, turned by up to max_wall_turn_deg from facing
  // the nominal camera, and in corner_share of the rooms a second one at a right angle, left or right.
  bool walls = false;
  double corner_share = 0.5;
  double max_wall_gap_m = 0.5;    ///< a wall stands behind the objects' farthest point by [0, this] [m]
  double max_wall_turn_deg = 30.0;
  double wall_height_m = 2.5, wall_length_m = 10.0;
  // Camera poses (scene_pose).
  double camera_offset_m = 0.3;   ///< the camera within this of the nominal position (horizontal) [m]
  double wall_clearance_m = 0.3;  ///< ... and at least this far from every wall [m]
  double min_height_m = 0.3, max_height_m = 1.8;  ///< a robot's to a person's head (sensor.md)
  double roll_sigma_deg = 3.0, max_roll_deg = 8.0;
  double aim_spread = 0.5;        ///< aims at a point of the group's box shrunk to this fraction
  /// Throws ConfigError naming the first field out of range.
  void validate() const;
};

enum class PlacementKind { Free, Beside, Behind };
std::string to_string(PlacementKind kind);  ///< "free", "beside", "behind"

struct LayoutObject {
  std::size_t item = 0;            ///< index into the boxes given to layout_scene
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< world x, y of its axis [m]
  double yaw_rad = 0.0;
  PlacementKind kind = PlacementKind::Free;
  int relative_to = -1;            ///< the layout object it was placed beside or behind
  double gap_m = 0.0;              ///< the gap asked for [m]
  Footprint footprint = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
};

struct SceneLayout {
  std::vector<LayoutObject> objects;   ///< in placement order
  std::vector<Wall> walls;             ///< their room side (inward_normal) faces the camera
  std::vector<std::size_t> left_out;   ///< items that found no place within max_attempts
};

/// Places the objects whose placed bounding boxes (mesh.hpp place(): centred on their axis,
/// bottom on z = 0) are `boxes`, in order: the first free, each further one beside or behind an
/// object already placed or free (LayoutConfig shares), every one at a uniform yaw; then the walls.
/// Deterministic for a seed. Throws ConfigError for an invalid config.
SceneLayout layout_scene(const std::vector<Box>& boxes, const LayoutConfig& config, std::uint64_t seed);

/// A camera pose for the layout: within camera_offset_m of the nominal position (and
/// wall_clearance_m from every wall), at a height in [min_height_m, max_height_m], aimed at a
/// point of the group's box, rolled by N(0, roll_sigma_deg) clipped at max_roll_deg.
/// Deterministic for a seed. Without objects it aims at the floor 2 m ahead.
Pose scene_pose(const SceneLayout& layout, const std::vector<Box>& boxes, const LayoutConfig& config, std::uint64_t seed);

/// The room to render: the layout's objects with their ray casters (`raycasters[item]`, one per
/// box given to layout_scene) and its walls.
MultiScene make_scene(const SceneLayout& layout, const std::vector<Box>& boxes,
                      const std::vector<const Raycaster*>& raycasters);

}  // namespace ironbag::sim
