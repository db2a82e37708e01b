#include "ironbag/sim/detail/render_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "ironbag/core/simd.hpp"
#include "ironbag/sim/depth_sensor_rng.hpp"

namespace ironbag::sim::detail {
namespace {
constexpr double kMinCameraZ = 0.05;      // [m] box corners nearer than this: cast every pixel
constexpr double kJitterMarginSigmas = 4.0;  // rays may leave their pixel by this many sigmas
// standard_normal_pair's radius is at most sqrt(-2 ln(2^-33)) = 6.77 (its u1 >= 2^-33): no ray
// leaves its pixel by more than this many sigmas, whatever the draw.
constexpr double kMaxJitterSigmas = 6.8;
constexpr double kRangeSlack = 1e-4;          // relative: float rounding of the floor depth
constexpr float kShadowEndFraction = 0.999F; // shadow rays stop just before the lit surface
constexpr double kMinWallCos = 1e-12;         // rays this parallel to a wall never hit it
constexpr std::uint64_t kLateral = 1, kAxial = 3;  // noise streams

struct CleanPixel {
  float z = 0.0F;          // 0: nothing hit
  float cos_incidence = 1.0F;
  PixelSource source = PixelSource::None;
  std::int32_t object = -1;
};

// An object as this pose sees it: the pixels its rays are cast in, those its projector shadow
// may darken, and the transform of world rays into its mesh's frame.
struct ObjectView {
  PixelRect rect, shadow;
  Pose object_from_world = Pose::Identity();
};

double lateral_margin_px(const SensorConfig& s) {
  return s.noise.lateral ? kJitterMarginSigmas * s.noise.lateral_sigma_px + 1.0 : 1.0;
}

// The image rectangle the object's box can cover, widened by `margin_px` (rays elsewhere
// cannot hit it); also returns the nearest camera depth of the box.
PixelRect object_rect(const RenderObject& object, const Pose& world_to_camera, const CameraIntrinsics& k,
                      double margin_px, double& z_near) {
  PixelRect r;
  double umin = 1e30, umax = -1e30, vmin = 1e30, vmax = -1e30;
  z_near = 1e30;
  bool full = false;
  for (int c = 0; c < 8; ++c) {
    Eigen::Vector3d w((c & 1) ? object.box.max.x() : object.box.min.x(),
                      (c & 2) ? object.box.max.y() : object.box.min.y(),
                      (c & 4) ? object.box.max.z() : object.box.min.z());
    if (!object.identity) w = object.world_from_object * w;
    const Eigen::Vector3d p = world_to_camera * w;
    z_near = std::min(z_near, p.z());
    if (p.z() < kMinCameraZ) { full = true; continue; }
    umin = std::min(umin, k.fx * p.x() / p.z() + k.cx); umax = std::max(umax, k.fx * p.x() / p.z() + k.cx);
    vmin = std::min(vmin, k.fy * p.y() / p.z() + k.cy); vmax = std::max(vmax, k.fy * p.y() / p.z() + k.cy);
  }
  z_near = std::max(z_near, kMinCameraZ);
  if (full) return {0, 0, k.width - 1, k.height - 1};
  r.u0 = std::max(0, static_cast<int>(std::floor(umin - margin_px)));
  r.v0 = std::max(0, static_cast<int>(std::floor(vmin - margin_px)));
  r.u1 = std::min(k.width - 1, static_cast<int>(std::ceil(umax + margin_px)));
  r.v1 = std::min(k.height - 1, static_cast<int>(std::ceil(vmax + margin_px)));
  return r;
}

// The nearest hit of the ray eye + t dir (t < t_far) on one of the walls: updates `out` and t_far.
void cast_walls(std::span<const RenderWall> walls, double floor_z, const Eigen::Vector3d& eye,
                const Eigen::Vector3d& dir, CleanPixel& out, double& t_far) {
  for (const RenderWall& wall : walls) {
    const double facing = wall.normal.dot(dir);
    if (std::abs(facing) < kMinWallCos) continue;
    const double t = wall.normal.dot(wall.origin - eye) / facing;
    if (!(t > 0.0) || t >= t_far) continue;
    const Eigen::Vector3d hit = eye + t * dir - wall.origin;
    const double s = hit.dot(wall.along), h = eye.z() + t * dir.z() - floor_z;
    if (s < 0.0 || s > wall.length_m || h < 0.0 || h > wall.height_m) continue;
    t_far = t;
    out = {static_cast<float>(t), static_cast<float>(std::abs(facing) / dir.norm()), PixelSource::Wall, -1};
  }
}

// What casting records when each object's pixels alone are wanted: the floor or wall every pixel
// sees (or nothing), and each object's own nearest hit over its rectangle (row-major in it).
struct AloneSink {
  std::vector<CleanPixel> background;
  std::vector<std::vector<CleanPixel>> own;
};

std::size_t area(const PixelRect& r) {
  return r.u1 < r.u0 || r.v1 < r.v0 ? 0
                                    : static_cast<std::size_t>(r.u1 - r.u0 + 1) * static_cast<std::size_t>(r.v1 - r.v0 + 1);
}

std::size_t index_in(const PixelRect& r, int u, int v) {
  return static_cast<std::size_t>(v - r.v0) * static_cast<std::size_t>(r.u1 - r.u0 + 1) + static_cast<std::size_t>(u - r.u0);
}

// The lateral jitter of pixel `pixel`'s ray (sensor.md: about 0.8 pixel), in pixels.
Eigen::Vector2d ray_jitter(const SensorConfig& s, std::uint64_t seed, std::uint64_t pixel) {
  if (!s.noise.lateral) return Eigen::Vector2d::Zero();
  const NormalPair n = standard_normal_pair(seed, pixel, kLateral);
  return {s.noise.lateral_sigma_px * n.a, s.noise.lateral_sigma_px * n.b};
}

// One ray per pixel, noise-free apart from the lateral jitter of its direction. With a sink,
// every object whose rectangle holds the pixel is cast up to the background, so that its own hit
// is known too; the nearest of them is the pixel's.
CleanPixel cast_pixel(const RenderInput& in, const std::vector<ObjectView>& views, const Pose& pose,
                      const SensorConfig& s, int u, int v, std::uint64_t seed, AloneSink* sink) {
  const auto& k = s.intrinsics;
  const std::uint64_t pixel = static_cast<std::uint64_t>(v) * k.width + u;
  const Eigen::Vector2d jitter = ray_jitter(s, seed, pixel);
  // Direction with unit z in the camera frame: the ray parameter is the depth z.
  const Eigen::Vector3d dir_c((u + jitter.x() - k.cx) / k.fx, (v + jitter.y() - k.cy) / k.fy, 1.0);
  const Eigen::Vector3d dir = pose.linear() * dir_c;
  const Eigen::Vector3d& eye = pose.translation();
  CleanPixel out;
  double t_far = s.max_range_m * 2.0;  // beyond the range: dropped later anyway
  if (in.floor && dir.z() < 0.0 && eye.z() > in.floor_z_m) {
    t_far = (in.floor_z_m - eye.z()) / dir.z();
    out = {static_cast<float>(t_far), static_cast<float>(-dir.z() / dir.norm()), PixelSource::Floor, -1};
    if (out.z > s.max_range_m * 2.0) out = {};
  }
  if (!in.walls.empty()) cast_walls(in.walls, in.floor_z_m, eye, dir, out, t_far);
  if (sink != nullptr) sink->background[pixel] = out;
  const float t_background = static_cast<float>(t_far);
  for (std::size_t j = 0; j < in.objects.size(); ++j) {
    if (!views[j].rect.contains(u, v)) continue;
    const RenderObject& object = in.objects[j];
    const float t_cast = sink != nullptr ? t_background : static_cast<float>(t_far);
    RayHit hit;
    double c = 0.0;
    if (object.identity) {
      hit = object.raycaster->intersect(eye.cast<float>(), dir.cast<float>(), t_cast);
      if (hit.hit) c = std::abs(hit.normal.cast<double>().dot(dir)) / dir.norm();
    } else {  // the ray in the mesh's frame: a rigid motion, so the same t and incidence
      const Eigen::Vector3d eye_o = views[j].object_from_world * eye;
      const Eigen::Vector3d dir_o = views[j].object_from_world.linear() * dir;
      hit = object.raycaster->intersect(eye_o.cast<float>(), dir_o.cast<float>(), t_cast);
      if (hit.hit) c = std::abs(hit.normal.cast<double>().dot(dir_o)) / dir_o.norm();
    }
    if (!hit.hit) continue;
    const CleanPixel p{hit.t, static_cast<float>(c), PixelSource::Object, static_cast<std::int32_t>(j)};
    if (sink != nullptr) sink->own[j][index_in(views[j].rect, u, v)] = p;
    if (sink == nullptr || hit.t <= static_cast<float>(t_far)) {  // nearer than what the ray met so far
      out = p;
      t_far = hit.t;
    }
  }
  return out;
}

bool in_range_and_visible(const CleanPixel& p, const SensorConfig& s, double min_cos) {
  if (p.source == PixelSource::None || p.z < s.min_range_m || p.z > s.max_range_m) return false;
  return !s.noise.grazing_dropout || p.cos_incidence >= min_cos;
}

// One neighbour offset (du, its row given) of edge_mask over the pixels [u_begin, u_end) of a
// row: a lit pixel is dropped when that neighbour has no depth or differs by more than
// jump_relative * z. Vectorised (IRONBAG_HOT_LOOP); the test is exact in every version.
IRONBAG_HOT_LOOP
void edge_row(const float* __restrict row, const float* __restrict neighbour_row, int u_begin, int u_end, int du,
              double jump_relative, std::uint8_t* __restrict drop) {
  for (int u = u_begin; u < u_end; ++u) {
    const float zc = row[u], zn = neighbour_row[u + du];
    const bool jump = static_cast<double>(std::abs(zn - zc)) > jump_relative * static_cast<double>(std::min(zn, zc));
    drop[u] |= static_cast<std::uint8_t>((zc > 0.0F) & ((zn <= 0.0F) | jump));
  }
}

// sensor.md "Missing depth ... at depth discontinuities": a pixel loses its depth when a
// neighbour within edge_dropout_px has none or differs by more than edge_jump_relative * z.
// Each neighbour offset is one vectorised pass over the rows.
std::vector<std::uint8_t> edge_mask(const std::vector<float>& z, int w, int h, const NoiseConfig& n) {
  std::vector<std::uint8_t> drop(z.size(), 0);
  const int r = n.edge_dropout_px;
  for (int v = 0; v < h; ++v) {
    const float* row = z.data() + static_cast<std::size_t>(v) * w;
    std::uint8_t* drop_row = drop.data() + static_cast<std::size_t>(v) * w;
    for (int dv = -r; dv <= r; ++dv) {
      const int vv = v + dv;
      if (vv < 0 || vv >= h) continue;
      const float* neighbour_row = z.data() + static_cast<std::size_t>(vv) * w;
      for (int du = -r; du <= r; ++du)
        edge_row(row, neighbour_row, std::max(0, -du), std::min(w, w - du), du, n.edge_jump_relative, drop_row);
    }
  }
  return drop;
}

// sensor.md: no depth "where the projector is shadowed by the object". Only objects cast
// shadows: the floor and the walls bound the room the projector and every lit point are in. The
// lit point is where the pixel's jittered ray met the surface (the ray of cast_pixel, at depth
// z): a point on the pixel centre's ray at that depth would lie inside slanted surfaces, which
// would then shadow themselves.
bool in_projector_shadow(const RenderObject& object, const ObjectView& view, const Pose& pose, const SensorConfig& s,
                         std::uint64_t seed, int u, int v, double z) {
  const auto& k = s.intrinsics;
  const Eigen::Vector2d jitter =
      ray_jitter(s, seed, static_cast<std::uint64_t>(v) * static_cast<std::uint64_t>(k.width) + static_cast<std::uint64_t>(u));
  const Eigen::Vector3d point =
      pose * Eigen::Vector3d((u + jitter.x() - k.cx) / k.fx * z, (v + jitter.y() - k.cy) / k.fy * z, z);
  const Eigen::Vector3d projector = pose * Eigen::Vector3d(s.noise.projector_baseline_m, 0.0, 0.0);
  if (object.identity)
    return object.raycaster->occluded(projector.cast<float>(), (point - projector).cast<float>(), kShadowEndFraction);
  const Eigen::Vector3d point_o = view.object_from_world * point, projector_o = view.object_from_world * projector;
  return object.raycaster->occluded(projector_o.cast<float>(), (point_o - projector_o).cast<float>(), kShadowEndFraction);
}

// The depth with its axial noise; the quantisation follows in quantise_depths.
double noisy_depth(float z, float cos_incidence, const NoiseConfig& n, std::uint64_t seed, std::uint64_t pixel) {
  double d = z;
  if (n.axial) d += axial_sigma(n, z, std::acos(std::clamp(static_cast<double>(cos_incidence), 0.0, 1.0))) *
                    standard_normal_pair(seed, pixel, kAxial).a;
  return d;
}

// The disparity quantisation of the depths, vectorised (IRONBAG_HOT_LOOP; with
// -ffp-contract=off every version rounds alike). Depths at or below zero stay as they are.
IRONBAG_HOT_LOOP
void quantise_depths(double* __restrict depth, std::size_t n, const NoiseConfig& config) {
  const NoiseConfig noise = config;  // a local copy: the stores cannot change it
  for (std::size_t i = 0; i < n; ++i) {
    const double d = depth[i];
    depth[i] = d > 0.0 ? quantise_depth(noise, d) : d;
  }
}
// One rendering: the scene, the pose, the sensor and what every object covers from there.
struct Pass {
  const RenderInput& in;
  const std::vector<ObjectView>& views;
  const Pose& pose;
  const SensorConfig& s;
  std::uint64_t seed;
  double min_cos;
};

// The sensor's terms over the clean pixels of window `win` (row-major in it): the working range
// and grazing incidence, the edge dropout, the projector shadows of objects [first, last), the
// axial noise and the quantisation. Indices stay within the window; the noise draws use the
// pixel's index in the image, so a window's pixels get what the image's would.
RenderedFrame finish(const Pass& p, const std::vector<CleanPixel>& clean, const PixelRect& win, std::size_t first,
                     std::size_t last) {
  const SensorConfig& s = p.s;
  const auto& k = s.intrinsics;
  const int w = std::max(0, win.u1 - win.u0 + 1), h = std::max(0, win.v1 - win.v0 + 1);
  std::vector<float> z(clean.size(), 0.0F);
  for (std::size_t i = 0; i < clean.size(); ++i)
    if (in_range_and_visible(clean[i], s, p.min_cos)) z[i] = clean[i].z;
  if (s.noise.edge_dropout) {
    const std::vector<std::uint8_t> drop = edge_mask(z, w, h, s.noise);
    for (std::size_t i = 0; i < z.size(); ++i)
      if (drop[i]) z[i] = 0.0F;
  }
  auto shadowed = [&](int u, int v, double depth) {
    for (std::size_t j = first; j < last; ++j)
      if (p.views[j].shadow.contains(u, v) && in_projector_shadow(p.in.objects[j], p.views[j], p.pose, s, p.seed, u, v, depth))
        return true;
    return false;
  };

  // The lit pixels' depths with their noise: each draws its own numbers, then all are quantised
  // in one loop. A depth that ends at or below zero is no depth.
  std::vector<std::uint32_t> lit;
  std::vector<double> depth;
  for (int v = win.v0; v < win.v0 + h; ++v)
    for (int u = win.u0; u < win.u0 + w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v - win.v0) * w + (u - win.u0);
      if (z[i] <= 0.0F) continue;
      if (s.noise.projector_shadow && shadowed(u, v, z[i])) continue;
      lit.push_back(static_cast<std::uint32_t>(i));
      const std::uint64_t pixel = static_cast<std::uint64_t>(v) * static_cast<std::uint64_t>(k.width) + static_cast<std::uint64_t>(u);
      depth.push_back(noisy_depth(z[i], clean[i].cos_incidence, s.noise, p.seed, pixel));
    }
  if (s.noise.quantisation) quantise_depths(depth.data(), depth.size(), s.noise);
  RenderedFrame frame{w, h, win.u0, win.v0, std::vector<float>(z.size(), 0.0F),
                      std::vector<PixelSource>(z.size(), PixelSource::None), std::vector<std::int32_t>(z.size(), -1)};
  for (std::size_t j = 0; j < lit.size(); ++j) {
    const float d = static_cast<float>(depth[j]);
    if (!(d > 0.0F)) continue;
    frame.depth[lit[j]] = d;
    frame.source[lit[j]] = clean[lit[j]].source;
    frame.object[lit[j]] = clean[lit[j]].object;
  }
  return frame;
}

// Object j alone: its rectangle and the ring of neighbours that decide its edge dropout, each
// pixel its own hit or else the background the ray met, then the sensor's terms with its shadow.
AlonePixels alone_pixels(const Pass& p, const AloneSink& sink, std::size_t j) {
  const auto& k = p.s.intrinsics;
  const PixelRect& r = p.views[j].rect;
  const int ring = p.s.noise.edge_dropout ? p.s.noise.edge_dropout_px : 0;
  const PixelRect win{std::max(0, r.u0 - ring), std::max(0, r.v0 - ring), std::min(k.width - 1, r.u1 + ring),
                      std::min(k.height - 1, r.v1 + ring)};
  AlonePixels out;
  if (area(r) == 0) return out;
  std::vector<CleanPixel> clean(area(win));
  for (int v = win.v0; v <= win.v1; ++v)
    for (int u = win.u0; u <= win.u1; ++u) {
      const CleanPixel* own = r.contains(u, v) ? &sink.own[j][index_in(r, u, v)] : nullptr;
      clean[index_in(win, u, v)] = own != nullptr && own->source == PixelSource::Object
                                       ? *own
                                       : sink.background[static_cast<std::size_t>(v) * k.width + u];
    }
  const RenderedFrame f = finish(p, clean, win, j, j + 1);
  out = {f.u0, f.v0, f.width, f.height, std::vector<std::uint8_t>(f.source.size(), 0)};
  for (std::size_t i = 0; i < f.source.size(); ++i) out.has_depth[i] = f.source[i] == PixelSource::Object ? 1 : 0;
  return out;
}
}  // namespace

RenderedFrame render_frame(const RenderInput& in, const Pose& pose, const SensorConfig& s, std::uint64_t seed,
                           std::vector<AlonePixels>* alone) {
  s.validate();
  const auto& k = s.intrinsics;
  const int w = k.width, h = k.height;
  const double margin = lateral_margin_px(s);
  const Pose world_to_camera = pose.inverse();
  std::vector<ObjectView> views(in.objects.size());
  for (std::size_t j = 0; j < views.size(); ++j) {
    double z_near = 0.0;
    views[j].rect = object_rect(in.objects[j], world_to_camera, k, margin, z_near);
    if (!in.objects[j].identity) views[j].object_from_world = in.objects[j].world_from_object.inverse();
    // The shadow of the object falls within b fx / z_near pixels of its image along x.
    const double shadow_px = s.noise.projector_baseline_m * k.fx / z_near;
    const PixelRect& r = views[j].rect;
    views[j].shadow = {std::max(0, r.u0 - static_cast<int>(shadow_px) - 1), r.v0,
                       std::min(w - 1, r.u1 + static_cast<int>(shadow_px) + 1), r.v1};
  }
  auto on_an_object = [&](int u, int v) {
    for (const ObjectView& view : views)
      if (view.rect.contains(u, v)) return true;
    return false;
  };
  const Pass pass{in, views, pose, s, seed, std::cos(s.noise.max_incidence_deg * std::numbers::pi / 180.0)};

  // Without walls, a pixel outside every object's rectangle can only see the floor, or nothing.
  // It has no depth when even the most downward ray its jitter can give meets the floor beyond
  // the working range (or there is no floor below the eye): such pixels (the sky, the far floor)
  // are skipped without drawing their noise. The output is the same: the draws are per pixel.
  const Eigen::Vector3d& eye = pose.translation();
  const double height = eye.z() - in.floor_z_m;
  const bool floor_below = in.floor && height > 0.0;
  const double reach_dir_z = -height / s.max_range_m * (1.0 - kRangeSlack);  // rays steeper than this can be in range
  const double r20 = pose.linear()(2, 0) / k.fx, r21 = pose.linear()(2, 1) / k.fy;
  const double jitter_px = s.noise.lateral ? kMaxJitterSigmas * s.noise.lateral_sigma_px : 0.0;
  const double max_dir_z_drop = jitter_px * std::hypot(r20, r21);
  auto floor_out_of_range = [&](int u, int v) {
    if (!floor_below) return true;
    const double dir_z = r20 * (u - k.cx) + r21 * (v - k.cy) + pose.linear()(2, 2);
    return dir_z - max_dir_z_drop > reach_dir_z;
  };

  AloneSink sink;
  if (alone != nullptr) {
    sink.background.resize(static_cast<std::size_t>(w) * h);
    for (const ObjectView& view : views)
      sink.own.emplace_back(area(view.rect));
  }
  std::vector<CleanPixel> clean(static_cast<std::size_t>(w) * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      if (in.walls.empty() && !on_an_object(u, v) && floor_out_of_range(u, v)) continue;
      clean[i] = cast_pixel(in, views, pose, s, u, v, seed, alone != nullptr ? &sink : nullptr);
    }
  RenderedFrame frame = finish(pass, clean, {0, 0, w - 1, h - 1}, 0, views.size());
  if (alone != nullptr) {
    alone->clear();
    for (std::size_t j = 0; j < views.size(); ++j) alone->push_back(alone_pixels(pass, sink, j));
  }
  return frame;
}

}  // namespace ironbag::sim::detail
