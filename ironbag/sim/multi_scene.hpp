#pragma once
// A room: several objects standing on the floor (z = 0 of the world, z up) and optionally walls,
// seen by the depth sensor of depth_sensor.hpp (docs/sim.md "Scenes"). Rendered by the same
// renderer as a single object (scene.hpp), with the full noise model; every pixel is labelled with
// what its ray hit (io/scene_truth.hpp: none, floor, wall or object i), and each object's pixels
// are also counted as they would be with no other object in the room, so that its visible
// fraction is known.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "ironbag/io/scene_truth.hpp"
#include "ironbag/sim/depth_sensor.hpp"
#include "ironbag/sim/mesh.hpp"
#include "ironbag/sim/raycaster.hpp"

namespace ironbag::sim {

/// A wall: a vertical rectangle standing on the floor from `start` to `end` (world x, y [m]),
/// `height_m` high, seen from both sides. Walls bound the room the camera and the objects are in:
/// they cast no projector shadow (layouts keep the camera and every object on one side).
struct Wall {
  Eigen::Vector2d start = Eigen::Vector2d::Zero(), end = Eigen::Vector2d::UnitX();
  double height_m = 2.5;
  /// Unit horizontal normal on the left of start -> end (seen from above, z up): the room's side.
  Eigen::Vector2d inward_normal() const;
  /// Signed distance of a floor point from the wall's line, positive on the room's side [m].
  double signed_distance(const Eigen::Vector2d& p) const;
};

/// An object of a room: a mesh placed as place() places it (mesh.hpp: bounding box centred on its
/// z axis, bottom on z = 0), turned by `yaw_rad` about that axis and moved to `position` on the floor.
struct SceneObject {
  const Raycaster* raycaster = nullptr;  ///< the placed mesh, in its own frame; must not be null
  Box box;                               ///< its bounding box in that frame
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< world x, y of its axis [m]
  double yaw_rad = 0.0;                  ///< rotation about z [rad]
  /// The transform from the mesh's frame to the world (the floor at floor_z_m).
  Pose world_from_object(double floor_z_m = 0.0) const;
};

struct MultiScene {
  std::vector<SceneObject> objects;      ///< at most io::kMaxLabelledObjects
  std::vector<Wall> walls;
  bool floor = true;                     ///< the infinite floor plane z = floor_z_m
  double floor_z_m = 0.0;
};

/// One rendered frame of a room with its ground truth.
struct SceneFrame {
  int width = 0, height = 0;
  std::vector<float> depth;           ///< z along the optical axis [m], row-major, 0 = no depth
  std::vector<std::uint16_t> label;   ///< io::kLabelNone where depth is 0, else floor, wall or object
  std::vector<std::size_t> visible_pixels;     ///< per object: pixels labelled with it
  std::vector<std::size_t> unoccluded_pixels;  ///< per object: io::TruthObject::unoccluded_pixels
  std::size_t floor_pixels = 0, wall_pixels = 0;
};

/// Renders one frame of `scene` from `pose` with the sensor's noise (each term as `sensor` sets
/// it), labels it, and counts every object's pixels alone (the same pose, seed and noise draws
/// with the other objects removed). Deterministic for a seed. Throws ConfigError for an invalid
/// sensor config, InputError for an object without ray caster or more objects than labels.
SceneFrame render_scene(const MultiScene& scene, const Pose& pose, const SensorConfig& sensor, std::uint64_t seed);

}  // namespace ironbag::sim
