#include "ironbag/sim/scanner.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "ironbag/core/error.hpp"
#include "ironbag/sim/depth_sensor_rng.hpp"

namespace ironbag::sim {
namespace {
enum Stream : std::uint64_t { kAzimuth = 21, kDistance, kHeight, kRoll, kTargetX, kTargetY, kTargetZ, kCut, kCutSide, kCutAlong };
// Walk: one stream per drift (its two phases at indices 0 and 1), and one for the cut episodes.
enum WalkStream : std::uint64_t {
  kWalkAzimuth = 41, kWalkDirection, kWalkDistance, kWalkHeight, kWalkAimX, kWalkAimY, kWalkAimZ, kWalkRoll, kWalkEpisode
};
constexpr std::uint64_t kRenderStream = 31, kFloorStream = 32, kAttemptStream = 33;
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Aim drift periods of the x, y, z axes relative to aim_period_s: incommensurate, so the aim
// point does not trace a closed curve.
constexpr double kAimPeriodRatio[3] = {1.0, 1.189207115002721 /* 2^(1/4) */, std::numbers::sqrt2};

double draw(std::uint64_t seed, Stream s) { return uniform01(seed, 0, s); }
double lerp(double a, double b, double t) { return a + (b - a) * t; }

// A pixel within `border` (fraction of the image) of a randomly chosen edge.
Eigen::Vector2d border_pixel(const CameraIntrinsics& k, double border, std::uint64_t seed) {
  const int side = std::min(3, static_cast<int>(draw(seed, kCutSide) * 4));
  const double along = draw(seed, kCutAlong);
  const double in = draw(seed, kCut) * border;
  switch (side) {
    case 0: return {in * k.width, along * k.height};
    case 1: return {(1.0 - in) * k.width, along * k.height};
    case 2: return {along * k.width, in * k.height};
    default: return {along * k.width, (1.0 - in) * k.height};
  }
}

// The camera position at a horizontal `distance` and `azimuth` [rad] from the box's axis.
Eigen::Vector3d eye_at(const Box& box, double distance, double azimuth, double height) {
  const Eigen::Vector3d centre = box.centre();
  return {centre.x() + distance * std::cos(azimuth), centre.y() + distance * std::sin(azimuth), height};
}

// The aim point for `u` in [0, 1]^3: a point of the box shrunk about its centre to target_spread.
Eigen::Vector3d aim_point(const Box& box, const ViewConfig& c, const Eigen::Vector3d& u) {
  const Eigen::Vector3d half = 0.5 * c.target_spread * box.size();
  return box.centre() + Eigen::Vector3d(lerp(-half.x(), half.x(), u.x()), lerp(-half.y(), half.y(), u.y()),
                                        lerp(-half.z(), half.z(), u.z()));
}

// The camera at `eye` looking at `target` with `roll_deg`; a cut view is turned so that the ray
// of a pixel near the border (border_pixel of `cut_seed`) points at the target (sensor.md: the
// image cuts the object).
View aim_camera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, double roll_deg, bool cut,
                std::uint64_t cut_seed, const ViewConfig& c, const CameraIntrinsics& k) {
  View view;
  view.pose = look_at(eye, target, Eigen::Vector3d::UnitZ(), roll_deg * kDegToRad);
  view.cut = cut;
  if (cut) {
    const Eigen::Vector2d px = border_pixel(k, c.cut_border, cut_seed);
    const Eigen::Vector3d ray((px.x() - k.cx) / k.fx, (px.y() - k.cy) / k.fy, 1.0);
    view.pose.linear() = view.pose.linear() * Eigen::Quaterniond::FromTwoVectors(ray, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  return view;
}

// A slow drift in [0, 1] (scanner.hpp kDriftWobbleRad): a sine of period T whose phase wobbles
// by kDriftWobbleRad at period golden ratio * T; its phases come from (seed, stream).
double drift(double t, double period_s, std::uint64_t seed, WalkStream s) {
  const double p = kTwoPi * uniform01(seed, 0, s), q = kTwoPi * uniform01(seed, 1, s);
  const double wobble = kDriftWobbleRad * std::sin(kTwoPi * t / (std::numbers::phi * period_s) + q);
  return 0.5 + 0.5 * std::sin(kTwoPi * t / period_s + p + wobble);
}

void check_walk_field(bool ok, const char* field) {
  if (!ok) throw ConfigError(std::string("view config: ") + field + " out of range");
}
bool positive(double x) { return std::isfinite(x) && x > 0; }

void check_region(const ScanConfig& c) {
  if (c.region_margin_m && !(std::isfinite(*c.region_margin_m) && *c.region_margin_m >= 0))
    throw ConfigError("scan config: region_margin_m must be finite and >= 0");
}

// Indices (into `cloud`, camera frame) listed in `kept` whose world position (`camera_to_world`)
// lies in `box` grown by `margin` on every side.
std::vector<std::uint32_t> in_region(const Cloud& cloud, const std::vector<std::uint32_t>& kept, const Pose& camera_to_world,
                                     const Box& box, double margin) {
  const Eigen::Vector3d lo = box.min.array() - margin, hi = box.max.array() + margin;
  std::vector<std::uint32_t> inside;
  inside.reserve(kept.size());
  for (auto i : kept) {
    const Eigen::Vector3d w = camera_to_world * cloud[i].cast<double>();
    if ((w.array() >= lo.array()).all() && (w.array() <= hi.array()).all()) inside.push_back(i);
  }
  return inside;
}
}  // namespace

Capture capture_from_string(const std::string& name) {
  if (name == "views") return Capture::Views;
  if (name == "walk") return Capture::Walk;
  throw InputError("capture must be views or walk, not '" + name + "'");
}

std::string to_string(Capture capture) { return capture == Capture::Walk ? "walk" : "views"; }

void ViewConfig::validate_walk() const {
  check_walk_field(positive(frame_rate_hz), "frame_rate_hz");
  check_walk_field(std::isfinite(walk_speed_mps) && walk_speed_mps >= 0, "walk_speed_mps");
  check_walk_field(positive(distance_period_s), "distance_period_s");
  check_walk_field(positive(height_period_s), "height_period_s");
  check_walk_field(positive(aim_period_s), "aim_period_s");
  check_walk_field(positive(roll_period_s), "roll_period_s");
  check_walk_field(positive(cut_episode_s), "cut_episode_s");
}

void ScanConfig::validate() const {
  sensor.validate();
  if (views.capture == Capture::Walk) views.validate_walk();
  check_region(*this);
}

DistanceRange distance_range(const Box& box, const ViewConfig& c) {
  const double footprint = 0.5 * Eigen::Vector2d(box.size().x(), box.size().y()).norm();
  const double d_min = std::max(c.min_distance_m, footprint + c.clearance_m);
  return {d_min, std::max(c.max_distance_m, d_min)};
}

View sample_view(const Box& box, const ViewConfig& c, const CameraIntrinsics& k, std::uint64_t seed) {
  const DistanceRange d = distance_range(box, c);
  const double azimuth = 2.0 * std::numbers::pi * draw(seed, kAzimuth);
  const double distance = lerp(d.min_m, d.max_m, draw(seed, kDistance));
  const double height = lerp(c.min_height_m, c.max_height_m, draw(seed, kHeight));
  const Eigen::Vector3d u(draw(seed, kTargetX), draw(seed, kTargetY), draw(seed, kTargetZ));
  const double roll = std::clamp(c.roll_sigma_deg * standard_normal(seed, 0, kRoll), -c.max_roll_deg, c.max_roll_deg);
  const bool cut = uniform01(seed, 1, kCut) < c.cut_fraction;
  return aim_camera(eye_at(box, distance, azimuth, height), aim_point(box, c, u), roll, cut, seed, c, k);
}

View walk_view(const Box& box, const ViewConfig& c, const CameraIntrinsics& k, std::uint64_t object_seed, int frame) {
  c.validate_walk();
  if (frame < 0) throw InputError("walk: negative frame " + std::to_string(frame));
  const double t = frame / c.frame_rate_hz;
  const DistanceRange d = distance_range(box, c);
  // Around the object at walk_speed_mps (at the mid distance), clockwise or anticlockwise.
  const double omega = c.walk_speed_mps / (0.5 * (d.min_m + d.max_m));
  const double direction = uniform01(object_seed, 0, kWalkDirection) < 0.5 ? -1.0 : 1.0;
  const double azimuth = kTwoPi * uniform01(object_seed, 0, kWalkAzimuth) + direction * omega * t;
  const double distance = lerp(d.min_m, d.max_m, drift(t, c.distance_period_s, object_seed, kWalkDistance));
  const double height = lerp(c.min_height_m, c.max_height_m, drift(t, c.height_period_s, object_seed, kWalkHeight));
  const Eigen::Vector3d u(drift(t, c.aim_period_s * kAimPeriodRatio[0], object_seed, kWalkAimX),
                          drift(t, c.aim_period_s * kAimPeriodRatio[1], object_seed, kWalkAimY),
                          drift(t, c.aim_period_s * kAimPeriodRatio[2], object_seed, kWalkAimZ));
  const double swing = 2.0 * drift(t, c.roll_period_s, object_seed, kWalkRoll) - 1.0;  // in [-1, 1]
  const double roll = std::clamp(c.roll_sigma_deg * swing, -c.max_roll_deg, c.max_roll_deg);
  // Cut episodes: one border pixel and one decision per window, drawn as sample_view draws them.
  const auto episode = static_cast<std::uint64_t>(std::floor(t / c.cut_episode_s));
  const std::uint64_t episode_seed = hash_combine(hash_combine(object_seed, kWalkEpisode), episode);
  const bool cut = uniform01(episode_seed, 1, kCut) < c.cut_fraction;
  View view = aim_camera(eye_at(box, distance, azimuth, height), aim_point(box, c, u), roll, cut, episode_seed, c, k);
  view.time_s = t;
  return view;
}

Scan scan_view(const Scene& scene, const View& view, const ScanConfig& config, std::uint64_t seed) {
  check_region(config);  // the sensor is checked by render, as the walk by walk_view
  const DepthFrame frame = render(scene, view.pose, config.sensor, hash_combine(seed, kRenderStream));
  std::vector<std::uint32_t> pixels;
  const Cloud cloud = back_project(frame.depth, frame.width, frame.height, config.sensor.intrinsics, &pixels);
  std::optional<Eigen::Vector3d> up;
  if (config.gravity_prior) up = view.pose.linear().transpose() * Eigen::Vector3d::UnitZ();
  const DepthNoise noise = depth_noise(config.sensor);
  FloorRemoval floor = find_floor(cloud, config.floor, &noise, up, hash_combine(seed, kFloorStream));
  Scan scan;
  scan.view = view;
  scan.floor_found = floor.found;
  scan.floor_removed = floor.removed;
  if (config.region_margin_m && scene.object) {  // a floor-only scene has no object to cut around
    const std::size_t before = floor.kept.size();
    floor.kept = in_region(cloud, floor.kept, view.pose, scene.object_box, *config.region_margin_m);
    scan.outside_region = before - floor.kept.size();
  }
  scan.points = select(cloud, floor.kept);
  scan.pixels.reserve(floor.kept.size());
  for (auto i : floor.kept) scan.pixels.push_back(pixels[i]);
  for (auto p : pixels) {
    scan.object_rendered += frame.source[p] == PixelSource::Object ? 1 : 0;
    scan.floor_rendered += frame.source[p] == PixelSource::Floor ? 1 : 0;
  }
  for (auto p : scan.pixels) {
    scan.object_kept += frame.source[p] == PixelSource::Object ? 1 : 0;
    scan.floor_left += frame.source[p] == PixelSource::Floor ? 1 : 0;
  }
  return scan;
}

Scan scan_object(const Scene& scene, const ScanConfig& config, std::uint64_t seed) {
  Scan scan;
  for (int attempt = 0; attempt < std::max(1, config.max_attempts); ++attempt) {
    const std::uint64_t s = attempt == 0 ? seed : hash_combine(seed, kAttemptStream + attempt);
    scan = scan_view(scene, sample_view(scene.object_box, config.views, config.sensor.intrinsics, s), config, s);
    scan.attempts = attempt + 1;
    if (scan.points.size() >= static_cast<std::size_t>(config.min_points)) break;
  }
  return scan;
}

Scan scan_recording(const Scene& scene, const ScanConfig& config, std::uint64_t object_seed, int index) {
  if (index < 0) throw InputError("scan: negative scan index " + std::to_string(index));
  const std::uint64_t seed = hash_combine(object_seed, static_cast<std::uint64_t>(index));
  if (config.views.capture == Capture::Views) return scan_object(scene, config, seed);
  const View view = walk_view(scene.object_box, config.views, config.sensor.intrinsics, object_seed, index);
  return scan_view(scene, view, config, seed);  // attempts = 1: never redrawn
}

}  // namespace ironbag::sim
