#pragma once
// Scanning an object as the paper records it (section VI; sensor.md "Capture as in the
// paper"): the object stands on a floor, a person or robot carries the depth camera around it
// (0.8-3.5 m away, 0.3-1.8 m high, all azimuths, a few degrees of roll, some views cutting
// the object at the image border); each depth image becomes one scan with the floor removed.
// Two capture modes (docs/sim.md "Capture modes"): independent views at random poses, or the
// frames of one continuous walk around the object at the sensor's frame rate (paper section III:
// "more than 1,000 depth images a minute" while moving around the object).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ironbag/core/types.hpp"
#include "ironbag/sim/depth_sensor.hpp"
#include "ironbag/segment/floor.hpp"
#include "ironbag/sim/scene.hpp"

namespace ironbag::sim {

/// Views: every scan an independent random pose (sample_view). Walk: scan i is frame i of one
/// continuous recording around the object (walk_view), so neighbouring scans nearly coincide.
enum class Capture { Views, Walk };
/// Throws InputError unless `name` is "views" or "walk".
Capture capture_from_string(const std::string& name);
std::string to_string(Capture capture);  ///< "views" or "walk"

struct ViewConfig {
  double min_distance_m = 0.8;   ///< horizontal distance camera - object axis [m]
  double max_distance_m = 3.5;
  double clearance_m = 0.3;      ///< the camera stays this far outside the object's footprint [m]
  double min_height_m = 0.3;     ///< camera height above the floor [m]: a robot's ...
  double max_height_m = 1.8;     ///< ... to a person's head
  double roll_sigma_deg = 3.0;   ///< roll about the optical axis, Gaussian (walk: drift amplitude), clipped ...
  double max_roll_deg = 8.0;     ///< ... at this
  double target_spread = 0.5;    ///< the camera aims at a point of the box shrunk to this fraction
  double cut_fraction = 0.25;    ///< share of views (walk: of episodes) putting the object's centre near the border
  double cut_border = 0.12;      ///< ... within this fraction of the image size from an edge
  // Walk mode (walk_view): every quantity is a smooth function of the time t = frame / frame_rate_hz.
  Capture capture = Capture::Views;
  double frame_rate_hz = 30.0;     ///< frames per second of the recording [Hz] (the Xtion's VGA depth rate)
  double walk_speed_mps = 0.5;     ///< tangential speed of the person or robot at the mid distance [m/s]
  double distance_period_s = 23.0; ///< period of the slow drift of the horizontal distance [s] ...
  double height_period_s = 17.0;   ///< ... of the camera height [s] ...
  double aim_period_s = 11.0;      ///< ... of the aim point within the target_spread box [s] (x, y, z:
                                   ///<     this period times 1, 2^(1/4), 2^(1/2)) ...
  double roll_period_s = 7.0;      ///< ... and of the roll [s]
  double cut_episode_s = 3.0;      ///< the recording is cut into windows this long [s]; a share
                                   ///< cut_fraction of them turn the camera to one border pixel
  /// Throws ConfigError naming a walk field out of range (rates, speeds and periods must be
  /// positive and finite; the speed may be 0).
  void validate_walk() const;
};

/// The slow drifts of walk_view, each in [0, 1]: 0.5 + 0.5 sin(2 pi t / T + p + w sin(2 pi t /
/// (g T) + q)) with random phases p, q, w = kDriftWobbleRad and g the golden ratio, so a drift
/// sweeps its whole range in every period but never repeats exactly. Its rate is therefore at
/// most 0.5 (2 pi / T) (1 + w / g).
inline constexpr double kDriftWobbleRad = 0.5;

/// One camera placement.
struct View {
  Pose pose = Pose::Identity();
  bool cut = false;    ///< aimed so that the image border cuts the object
  double time_s = 0;   ///< walk: time of the frame in the recording [s]; views: 0
};

/// Horizontal distances [m] between the camera and the object's vertical axis that views and
/// walks use: min_distance_m (at least clearance_m outside the footprint) to max_distance_m.
struct DistanceRange {
  double min_m = 0, max_m = 0;
};
DistanceRange distance_range(const Box& box, const ViewConfig& views);

/// Draws a view of an object with world bounding box `box` (floor z = 0). Deterministic.
View sample_view(const Box& box, const ViewConfig& views, const CameraIntrinsics& intrinsics, std::uint64_t seed);

/// Frame `frame` (>= 0) of a continuous walk around the object (t = frame / frame_rate_hz):
/// azimuth phi0 +- omega t with omega = walk_speed_mps / mid distance; distance, height, aim
/// point and roll drift smoothly over the ranges sample_view draws from (kDriftWobbleRad); the
/// time is cut into windows of cut_episode_s, a share cut_fraction of which turn the camera by
/// one constant angle so that the aim point is near one border pixel. Path, phases and episodes
/// come from `object_seed` only, so any frame is computed on its own (deterministic, in any
/// order). Throws ConfigError for walk fields out of range, InputError for a negative frame.
View walk_view(const Box& box, const ViewConfig& views, const CameraIntrinsics& intrinsics, std::uint64_t object_seed,
               int frame);

struct ScanConfig {
  SensorConfig sensor;
  FloorRemovalConfig floor;
  ViewConfig views;
  bool gravity_prior = true;    ///< floor RANSAC knows "up" in the camera frame (an IMU would)
  /// The recording's region of interest (docs/sim.md "Region of interest"): after the floor
  /// removal only points within the object's bounding box grown by this margin on every side
  /// are kept [m], as the paper's scans "contain just object points" (section VI-B) and as a
  /// user cuts a box around the spot where the object stands. The floor points the RANSAC
  /// misses within the margin stay. Empty, or a scene without an object: every point the floor
  /// removal keeps stays.
  std::optional<double> region_margin_m = 0.10;
  int min_points = 50;          ///< a view keeping fewer points is redrawn (walk: dropped) ...
  int max_attempts = 8;         ///< ... at most this many times (views only)
  /// Throws ConfigError naming the first field out of range: the sensor's, the walk's (walk
  /// capture only) or region_margin_m (must be finite and >= 0). Callers that write files run it
  /// before touching any.
  void validate() const;
};

struct Scan {
  Cloud points;                       ///< camera frame, floor removed
  std::vector<std::uint32_t> pixels;  ///< row-major pixel of every point
  View view;
  int attempts = 1;                   ///< views drawn until one kept min_points
  bool floor_found = false;
  std::size_t floor_removed = 0;      ///< points the RANSAC removed
  std::size_t outside_region = 0;     ///< points it kept outside the region of interest, removed
  // Ground truth from the renderer: how well the floor removal did.
  std::size_t object_rendered = 0;    ///< object pixels with depth
  std::size_t object_kept = 0;        ///< ... that survived the floor removal and the region
  std::size_t floor_rendered = 0;     ///< floor pixels with depth
  std::size_t floor_left = 0;         ///< floor points the floor removal missed (and the region kept)
};

/// Renders `view`, removes the floor and keeps the region of interest. Deterministic for a seed.
/// Throws ConfigError for a negative or non-finite region margin.
Scan scan_view(const Scene& scene, const View& view, const ScanConfig& config, std::uint64_t seed);

/// Draws independent views (whatever config.views.capture) until one keeps config.min_points
/// (at most config.max_attempts; the last is returned even when it keeps fewer).
Scan scan_object(const Scene& scene, const ScanConfig& config, std::uint64_t seed);

/// Scan `index` of an object's recording; its render seed is hash_combine(object_seed, index).
/// Views: scan_object with that seed. Walk: frame `index` of walk_view(object_seed), rendered
/// once: a frame keeping fewer than config.min_points is returned as it is (the caller drops
/// it), since a redraw would jump off the walk.
Scan scan_recording(const Scene& scene, const ScanConfig& config, std::uint64_t object_seed, int index);

}  // namespace ironbag::sim
