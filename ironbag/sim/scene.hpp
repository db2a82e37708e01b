#pragma once
// An object standing on an infinite floor (the plane z = 0 of the world, z up), seen by the
// depth sensor of depth_sensor.hpp. Rendering casts one ray per pixel: the floor analytically,
// the object with Embree, then applies the sensor's noise and missing-depth terms. Scenes of
// several objects and walls: multi_scene.hpp (the same renderer).
#include <cstdint>
#include <vector>

#include "ironbag/core/types.hpp"
#include "ironbag/sim/depth_sensor.hpp"
#include "ironbag/sim/mesh.hpp"
#include "ironbag/sim/raycaster.hpp"

namespace ironbag::sim {

struct Scene {
  const Raycaster* object = nullptr;  ///< may be null: floor only
  Box object_box;                     ///< world bounding box of the object (limits the rays cast)
  bool floor = true;                  ///< render the floor plane z = floor_z
  double floor_z_m = 0.0;
};

/// What a pixel of a rendered frame shows (ground truth for tests and floor removal checks).
enum class PixelSource : std::uint8_t { None, Object, Floor, Wall };

struct DepthFrame {
  int width = 0, height = 0;
  std::vector<float> depth;          ///< z along the optical axis [m], row-major, 0 = no depth
  std::vector<PixelSource> source;   ///< ground truth of every pixel (None where depth is 0)
};

/// Renders one depth image of `scene` from `pose`. Deterministic for a given seed (also
/// with the noise on). Throws ConfigError for an invalid sensor config.
DepthFrame render(const Scene& scene, const Pose& pose, const SensorConfig& sensor, std::uint64_t seed);

}  // namespace ironbag::sim
