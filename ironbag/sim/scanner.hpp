#pragma once
// Scanning an object as the paper records it (section VI; sensor.md "Capture as in the
// paper"): the object stands on a floor, a person or robot carries the depth camera around it
// (0.8-3.5 m away, 0.3-1.8 m high, all azimuths, a few degrees of roll, some views cutting
// the object at the image border); each depth image becomes one scan with the floor removed.
#include <cstdint>
#include <vector>

#include "ironbag/core/types.hpp"
#include "ironbag/sim/depth_sensor.hpp"
#include "ironbag/sim/floor.hpp"
#include "ironbag/sim/scene.hpp"

namespace ironbag::sim {

struct ViewConfig {
  double min_distance_m = 0.8;   ///< horizontal distance camera - object axis [m]
  double max_distance_m = 3.5;
  double clearance_m = 0.3;      ///< the camera stays this far outside the object's footprint [m]
  double min_height_m = 0.3;     ///< camera height above the floor [m]: a robot's ...
  double max_height_m = 1.8;     ///< ... to a person's head
  double roll_sigma_deg = 3.0;   ///< roll about the optical axis, Gaussian, clipped ...
  double max_roll_deg = 8.0;     ///< ... at this
  double target_spread = 0.5;    ///< the camera aims at a point of the box shrunk to this fraction
  double cut_fraction = 0.25;    ///< share of views that put the object's centre near the border
  double cut_border = 0.12;      ///< ... within this fraction of the image size from an edge
};

/// One camera placement.
struct View {
  Pose pose = Pose::Identity();
  bool cut = false;  ///< aimed so that the image border cuts the object
};

/// Draws a view of an object with world bounding box `box` (floor z = 0). Deterministic.
View sample_view(const Box& box, const ViewConfig& views, const CameraIntrinsics& intrinsics, std::uint64_t seed);

struct ScanConfig {
  SensorConfig sensor;
  FloorRemovalConfig floor;
  ViewConfig views;
  bool gravity_prior = true;    ///< floor RANSAC knows "up" in the camera frame (an IMU would)
  int min_points = 50;          ///< a view keeping fewer points is redrawn ...
  int max_attempts = 8;         ///< ... at most this many times
};

struct Scan {
  Cloud points;                       ///< camera frame, floor removed
  std::vector<std::uint32_t> pixels;  ///< row-major pixel of every point
  View view;
  int attempts = 1;                   ///< views drawn until one kept min_points
  bool floor_found = false;
  std::size_t floor_removed = 0;      ///< points the RANSAC removed
  // Ground truth from the renderer: how well the floor removal did.
  std::size_t object_rendered = 0;    ///< object pixels with depth
  std::size_t object_kept = 0;        ///< ... that survived the floor removal
  std::size_t floor_rendered = 0;     ///< floor pixels with depth
  std::size_t floor_left = 0;         ///< floor points the floor removal missed
};

/// Renders `view` and removes the floor. Deterministic for a seed.
Scan scan_view(const Scene& scene, const View& view, const ScanConfig& config, std::uint64_t seed);

/// Draws views until one keeps config.min_points (at most config.max_attempts; the last is
/// returned even when it keeps fewer).
Scan scan_object(const Scene& scene, const ScanConfig& config, std::uint64_t seed);

}  // namespace ironbag::sim
