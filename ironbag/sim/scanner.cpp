#include "ironbag/sim/scanner.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "ironbag/sim/depth_sensor_rng.hpp"

namespace ironbag::sim {
namespace {
enum Stream : std::uint64_t { kAzimuth = 21, kDistance, kHeight, kRoll, kTargetX, kTargetY, kTargetZ, kCut, kCutSide, kCutAlong };
constexpr std::uint64_t kRenderStream = 31, kFloorStream = 32, kAttemptStream = 33;
constexpr double kDegToRad = std::numbers::pi / 180.0;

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
}  // namespace

View sample_view(const Box& box, const ViewConfig& c, const CameraIntrinsics& k, std::uint64_t seed) {
  const Eigen::Vector3d centre = box.centre();
  const double footprint = 0.5 * Eigen::Vector2d(box.size().x(), box.size().y()).norm();
  const double d_min = std::max(c.min_distance_m, footprint + c.clearance_m);
  const double d_max = std::max(c.max_distance_m, d_min);
  const double azimuth = 2.0 * std::numbers::pi * draw(seed, kAzimuth);
  const double distance = lerp(d_min, d_max, draw(seed, kDistance));
  const double height = lerp(c.min_height_m, c.max_height_m, draw(seed, kHeight));
  const Eigen::Vector3d eye(centre.x() + distance * std::cos(azimuth), centre.y() + distance * std::sin(azimuth), height);
  const Eigen::Vector3d half = 0.5 * c.target_spread * box.size();
  const Eigen::Vector3d target = centre + Eigen::Vector3d(lerp(-half.x(), half.x(), draw(seed, kTargetX)),
                                                          lerp(-half.y(), half.y(), draw(seed, kTargetY)),
                                                          lerp(-half.z(), half.z(), draw(seed, kTargetZ)));
  const double roll = std::clamp(c.roll_sigma_deg * standard_normal(seed, 0, kRoll), -c.max_roll_deg, c.max_roll_deg);
  View view;
  view.pose = look_at(eye, target, Eigen::Vector3d::UnitZ(), roll * kDegToRad);
  view.cut = uniform01(seed, 1, kCut) < c.cut_fraction;
  if (view.cut) {
    // Turn the camera so that the ray of a pixel near the border points at the target.
    const Eigen::Vector2d px = border_pixel(k, c.cut_border, seed);
    const Eigen::Vector3d ray((px.x() - k.cx) / k.fx, (px.y() - k.cy) / k.fy, 1.0);
    view.pose.linear() = view.pose.linear() * Eigen::Quaterniond::FromTwoVectors(ray, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  return view;
}

Scan scan_view(const Scene& scene, const View& view, const ScanConfig& config, std::uint64_t seed) {
  const DepthFrame frame = render(scene, view.pose, config.sensor, hash_combine(seed, kRenderStream));
  std::vector<std::uint32_t> pixels;
  const Cloud cloud = frame_to_cloud(frame, config.sensor.intrinsics, &pixels);
  std::optional<Eigen::Vector3d> up;
  if (config.gravity_prior) up = view.pose.linear().transpose() * Eigen::Vector3d::UnitZ();
  const FloorRemoval floor = find_floor(cloud, config.floor, &config.sensor, up, hash_combine(seed, kFloorStream));
  Scan scan;
  scan.view = view;
  scan.floor_found = floor.found;
  scan.floor_removed = floor.removed;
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

}  // namespace ironbag::sim
