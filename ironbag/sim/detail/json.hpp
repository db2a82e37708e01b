#pragma once
// JSON of the simulator's types, for the files data sets write (manifest.json, scenes.json).
#include <nlohmann/json.hpp>

#include "ironbag/sim/depth_sensor.hpp"

namespace ironbag::sim::detail {

/// A camera-to-world pose: {"position_m": [x, y, z], "rotation_wxyz": [w, x, y, z]}.
nlohmann::json pose_json(const Pose& pose);
/// The sensor: image size, intrinsics, range and every noise term with its parameters.
nlohmann::json sensor_json(const SensorConfig& sensor);

}  // namespace ironbag::sim::detail
