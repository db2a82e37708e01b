#pragma once
// The renderer both scene kinds share (scene.hpp: one object; multi_scene.hpp: several objects and
// walls): one jittered ray per pixel against the analytic floor and walls and the objects' meshes,
// then the sensor's missing-depth and noise terms (depth_sensor.hpp, ../shared/docs/sensor.md).
// With one untransformed object, a floor and no wall it performs exactly the operations the
// single-object renderer always performed, so those frames keep their bytes.
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "ironbag/sim/depth_sensor.hpp"
#include "ironbag/sim/mesh.hpp"
#include "ironbag/sim/raycaster.hpp"
#include "ironbag/sim/scene.hpp"

namespace ironbag::sim::detail {

/// An object for the renderer: its mesh's ray caster and bounding box in the mesh's own frame,
/// and where that frame stands in the world. `identity`: the mesh is already in the world frame,
/// and rays are cast as they are (no transform, not even by an identity matrix).
struct RenderObject {
  const Raycaster* raycaster = nullptr;
  Box box;
  Pose world_from_object = Pose::Identity();
  bool identity = true;
};

/// A wall as the renderer sees it: the vertical rectangle origin + s along + h up, s in
/// [0, length_m], h in [0, height_m], with horizontal unit normal `normal`.
struct RenderWall {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d along = Eigen::Vector3d::UnitX();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();
  double length_m = 0.0, height_m = 0.0;
};

struct RenderInput {
  std::span<const RenderObject> objects;
  std::span<const RenderWall> walls;
  bool floor = true;
  double floor_z_m = 0.0;
};

/// A rectangle of pixels, bounds inclusive (empty when u1 < u0).
struct PixelRect {
  int u0 = 0, v0 = 0, u1 = -1, v1 = -1;
  bool contains(int u, int v) const { return u >= u0 && u <= u1 && v >= v0 && v <= v1; }
};

/// A rendered image, or a window of one: width x height pixels from (u0, v0) of the image.
struct RenderedFrame {
  int width = 0, height = 0;
  int u0 = 0, v0 = 0;
  std::vector<float> depth;          ///< [m], 0 = no depth
  std::vector<PixelSource> source;   ///< None where depth is 0
  std::vector<std::int32_t> object;  ///< index into RenderInput::objects where source is Object, else -1
};

/// One object's pixels as it would have them alone in the room (the same rays, noise draws, floor
/// and walls; its own projector shadow only): a window of the image, row-major, around the pixels
/// it can cover.
struct AlonePixels {
  int u0 = 0, v0 = 0, width = 0, height = 0;
  std::vector<std::uint8_t> has_depth;  ///< 1 where the object alone has depth
};

/// Renders one frame; with `alone`, also each object's pixels alone (alone[j] for object j):
/// casting then follows every object's ray up to the floor or wall behind it, which finds the
/// same nearest hits. Deterministic for a seed: every pixel's noise depends on (seed, pixel)
/// only. Throws ConfigError for an invalid sensor config.
RenderedFrame render_frame(const RenderInput& input, const Pose& pose, const SensorConfig& sensor, std::uint64_t seed,
                           std::vector<AlonePixels>* alone = nullptr);

}  // namespace ironbag::sim::detail
