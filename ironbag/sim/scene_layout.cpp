#include "ironbag/sim/scene_layout.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "ironbag/core/error.hpp"
#include "ironbag/sim/depth_sensor_rng.hpp"

namespace ironbag::sim {
namespace {
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr std::uint64_t kLayoutStream = 61, kNormalStream = 62, kPoseStream = 63, kWallStream = 64;
constexpr double kFirstSlide = 0.25;   // [m] first step of the search along a slide
constexpr double kMaxSlide = 100.0;    // [m] no slide is longer
constexpr int kBisections = 50;        // halvings of the slide interval: far below a micrometre
constexpr int kPoseAttempts = 64;      // camera positions drawn before the nominal one is taken
constexpr double kEmptyAimM = 2.0;     // [m] a room without objects: the camera aims this far ahead
constexpr double kLateralShare = 0.95; // behind: lateral offset within this share of the overlap limit

// A sequence of draws from one seed: the n-th value depends on (seed, n) only.
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : seed_(seed) {}
  double uniform() { return uniform01(seed_, n_++, kLayoutStream); }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  std::size_t index(std::size_t n) { return std::min(n - 1, static_cast<std::size_t>(uniform() * static_cast<double>(n))); }
  double normal() { return standard_normal(seed_, n_++, kNormalStream); }

 private:
  std::uint64_t seed_;
  std::uint64_t n_ = 0;
};

void require(bool ok, const char* field) {
  if (!ok) throw ConfigError(std::string("layout config: ") + field + " out of range");
}

Eigen::Vector2d centre_of(const Footprint& f) { return 0.25 * (f[0] + f[1] + f[2] + f[3]); }

// The radius of the largest disc about the box's axis inside its base.
double inscribed_radius(const Box& box) {
  const Eigen::Vector3d s = box.size();
  return 0.5 * std::min(s.x(), s.y());
}

// Where the footprint of `box` (yawed) must stand along start + t dir, t >= 0, to be `gap_m` from
// `other`. The gap is 0 at t = 0 (the footprints overlap there) and a convex function of t (the
// distance between two convex sets under a translation), so it grows from there on: bisection.
std::optional<Eigen::Vector2d> slide(const Box& box, double yaw, const Eigen::Vector2d& start, const Eigen::Vector2d& dir,
                                     const Footprint& other, double gap_m) {
  auto gap_at = [&](double t) { return gap(footprint(box, yaw, start + t * dir), other); };
  double lo = 0.0, hi = kFirstSlide;
  while (gap_at(hi) < gap_m) {
    lo = hi;
    hi *= 2.0;
    if (hi > kMaxSlide) return std::nullopt;
  }
  for (int i = 0; i < kBisections; ++i) {
    const double mid = 0.5 * (lo + hi);
    (gap_at(mid) < gap_m ? lo : hi) = mid;
  }
  return start + hi * dir;  // the gap there is at least gap_m
}

// Range, sector and gaps (LayoutConfig) of a footprint against those placed.
bool fits(const Footprint& f, PlacementKind kind, const std::vector<LayoutObject>& placed, const LayoutConfig& c) {
  const Eigen::Vector2d camera = Eigen::Vector2d::Zero();
  const double near = nearest_distance(f, camera);
  if (near < c.min_near_m || farthest_distance(f, camera) > c.max_far_m) return false;
  if (kind == PlacementKind::Free && near > c.max_near_m) return false;
  const Eigen::Vector2d centre = centre_of(f);
  if (std::abs(std::atan2(centre.x(), centre.y())) > c.half_angle_deg * kDegToRad) return false;
  return std::all_of(placed.begin(), placed.end(), [&](const LayoutObject& o) { return gap(f, o.footprint) >= c.min_gap_m; });
}

// One attempt at placing `box`: a kind, a yaw and a position drawn; nullopt when the slide fails.
std::optional<LayoutObject> draw_placement(const Box& box, const std::vector<LayoutObject>& placed,
                                           const std::vector<Box>& boxes, const LayoutConfig& c, Draws& d) {
  LayoutObject o;
  const double kind = d.uniform();
  o.yaw_rad = d.uniform(-std::numbers::pi, std::numbers::pi);
  if (placed.empty() || kind >= c.beside_share + c.behind_share) {
    const double r = d.uniform(c.min_near_m, c.max_far_m), a = d.uniform(-c.half_angle_deg, c.half_angle_deg) * kDegToRad;
    o.position = {r * std::sin(a), r * std::cos(a)};
    return o;
  }
  o.relative_to = static_cast<int>(d.index(placed.size()));
  const LayoutObject& other = placed[static_cast<std::size_t>(o.relative_to)];
  std::optional<Eigen::Vector2d> at;
  if (kind < c.beside_share) {  // beside: any direction from the other's centre
    o.kind = PlacementKind::Beside;
    o.gap_m = d.uniform(c.min_gap_m, std::max(c.min_gap_m, c.max_beside_gap_m));
    const double phi = d.uniform(0.0, kTwoPi);
    at = slide(box, o.yaw_rad, other.position, {std::cos(phi), std::sin(phi)}, other.footprint, o.gap_m);
  } else {  // behind: along the nominal line of sight through the other, offset sideways
    o.kind = PlacementKind::Behind;
    o.gap_m = d.uniform(c.min_gap_m, std::max(c.min_gap_m, c.max_behind_gap_m));
    const Eigen::Vector2d dir = centre_of(other.footprint).normalized(), side(-dir.y(), dir.x());
    // Within this offset the two inscribed discs overlap, so the footprints do at t = 0.
    const double limit = kLateralShare * (inscribed_radius(boxes[other.item]) + inscribed_radius(box));
    at = slide(box, o.yaw_rad, other.position + d.uniform(-limit, limit) * side, dir, other.footprint, o.gap_m);
  }
  if (!at) return std::nullopt;
  o.position = *at;
  return o;
}

// One wall behind every footprint (turned by up to max_wall_turn_deg) and, in corner_share of
// the rooms, one at a right angle on the left or the right, clear of the camera's positions.
std::vector<Wall> place_walls(const std::vector<LayoutObject>& objects, const LayoutConfig& c, std::uint64_t seed) {
  Draws d(hash_combine(seed, kWallStream));
  const double turn = d.uniform(-c.max_wall_turn_deg, c.max_wall_turn_deg) * kDegToRad;
  const Eigen::Vector2d u(std::cos(turn), std::sin(turn)), v(-std::sin(turn), std::cos(turn));  // v: away from the camera
  double v_max = 0.0, u_min = 0.0, u_max = 0.0;
  for (const LayoutObject& o : objects)
    for (const auto& p : o.footprint) {
      v_max = std::max(v_max, p.dot(v));
      u_min = std::min(u_min, p.dot(u));
      u_max = std::max(u_max, p.dot(u));
    }
  const double L = c.wall_length_m, camera_clear = c.camera_offset_m + c.wall_clearance_m;
  const double back = std::max(v_max + d.uniform(0.0, c.max_wall_gap_m), camera_clear);
  const bool corner = d.uniform() < c.corner_share;
  const bool left = d.uniform() < 0.5;
  const double side_gap = d.uniform(0.0, c.max_wall_gap_m);
  // Walls run so that their room side (Wall::inward_normal, on the left) faces the camera.
  if (!corner) return {{back * v + 0.5 * L * u, back * v - 0.5 * L * u, c.wall_height_m}};
  if (left) {
    const double s = std::min(u_min - side_gap, -camera_clear);
    const Eigen::Vector2d at = s * u + back * v;
    return {{at + L * u, at, c.wall_height_m}, {at, at - L * v, c.wall_height_m}};
  }
  const double s = std::max(u_max + side_gap, camera_clear);
  const Eigen::Vector2d at = s * u + back * v;
  return {{at, at - L * u, c.wall_height_m}, {at - L * v, at, c.wall_height_m}};
}
}  // namespace

void LayoutConfig::validate() const {
  require(std::isfinite(min_near_m) && min_near_m > 0.0, "min_near_m");
  require(std::isfinite(max_near_m) && max_near_m >= min_near_m, "max_near_m");
  require(std::isfinite(max_far_m) && max_far_m > min_near_m, "max_far_m");
  require(half_angle_deg > 0.0 && half_angle_deg < 90.0, "half_angle_deg");
  require(beside_share >= 0.0 && behind_share >= 0.0 && beside_share + behind_share <= 1.0, "beside_share/behind_share");
  require(std::isfinite(min_gap_m) && min_gap_m > 0.0, "min_gap_m");
  require(std::isfinite(max_beside_gap_m) && max_beside_gap_m >= 0.0, "max_beside_gap_m");
  require(std::isfinite(max_behind_gap_m) && max_behind_gap_m >= 0.0, "max_behind_gap_m");
  require(max_attempts >= 1, "max_attempts");
  require(corner_share >= 0.0 && corner_share <= 1.0, "corner_share");
  require(std::isfinite(max_wall_gap_m) && max_wall_gap_m >= 0.0, "max_wall_gap_m");
  require(max_wall_turn_deg >= 0.0 && max_wall_turn_deg < 90.0, "max_wall_turn_deg");
  require(std::isfinite(wall_height_m) && wall_height_m > 0.0, "wall_height_m");
  require(std::isfinite(wall_length_m) && wall_length_m > 0.0, "wall_length_m");
  require(camera_offset_m >= 0.0 && camera_offset_m < min_near_m, "camera_offset_m");
  require(std::isfinite(wall_clearance_m) && wall_clearance_m >= 0.0, "wall_clearance_m");
  require(min_height_m > 0.0 && max_height_m >= min_height_m && std::isfinite(max_height_m), "min_height_m/max_height_m");
  require(roll_sigma_deg >= 0.0 && max_roll_deg >= 0.0 && max_roll_deg < 90.0, "roll_sigma_deg/max_roll_deg");
  require(aim_spread >= 0.0 && aim_spread <= 1.0, "aim_spread");
}

std::string to_string(PlacementKind kind) {
  switch (kind) {
    case PlacementKind::Beside: return "beside";
    case PlacementKind::Behind: return "behind";
    case PlacementKind::Free: break;
  }
  return "free";
}

SceneLayout layout_scene(const std::vector<Box>& boxes, const LayoutConfig& c, std::uint64_t seed) {
  c.validate();
  SceneLayout layout;
  Draws d(hash_combine(seed, kLayoutStream));
  for (std::size_t item = 0; item < boxes.size(); ++item) {
    bool placed = false;
    for (int attempt = 0; attempt < c.max_attempts && !placed; ++attempt) {
      std::optional<LayoutObject> o = draw_placement(boxes[item], layout.objects, boxes, c, d);
      if (!o) continue;
      o->item = item;
      o->footprint = footprint(boxes[item], o->yaw_rad, o->position);
      if (!fits(o->footprint, o->kind, layout.objects, c)) continue;
      layout.objects.push_back(*o);
      placed = true;
    }
    if (!placed) layout.left_out.push_back(item);
  }
  if (c.walls && !layout.objects.empty()) layout.walls = place_walls(layout.objects, c, seed);
  return layout;
}

Pose scene_pose(const SceneLayout& layout, const std::vector<Box>& boxes, const LayoutConfig& c, std::uint64_t seed) {
  Draws d(hash_combine(seed, kPoseStream));
  Eigen::Vector2d eye = Eigen::Vector2d::Zero();
  for (int attempt = 0; attempt < kPoseAttempts; ++attempt) {
    const double r = c.camera_offset_m * std::sqrt(d.uniform()), phi = d.uniform(0.0, kTwoPi);
    const Eigen::Vector2d p(r * std::cos(phi), r * std::sin(phi));
    const bool clear = std::all_of(layout.walls.begin(), layout.walls.end(),
                                   [&](const Wall& w) { return w.signed_distance(p) >= c.wall_clearance_m; });
    if (clear) {
      eye = p;
      break;
    }
  }
  const double height = d.uniform(c.min_height_m, c.max_height_m);
  Eigen::Vector3d lo(1e300, 1e300, 0.0), hi(-1e300, -1e300, 0.0);
  for (const LayoutObject& o : layout.objects) {
    for (const auto& p : o.footprint) {
      lo.head<2>() = lo.head<2>().cwiseMin(p);
      hi.head<2>() = hi.head<2>().cwiseMax(p);
    }
    hi.z() = std::max(hi.z(), boxes[o.item].size().z());
  }
  if (layout.objects.empty()) lo = hi = Eigen::Vector3d(0.0, kEmptyAimM, 0.0);
  const Eigen::Vector3d centre = 0.5 * (lo + hi), half = 0.5 * c.aim_spread * (hi - lo);
  const Eigen::Vector3d aim = centre + Eigen::Vector3d(d.uniform(-1, 1) * half.x(), d.uniform(-1, 1) * half.y(),
                                                       d.uniform(-1, 1) * half.z());
  const double roll = std::clamp(d.normal() * c.roll_sigma_deg, -c.max_roll_deg, c.max_roll_deg);
  return look_at({eye.x(), eye.y(), height}, aim, Eigen::Vector3d::UnitZ(), roll * kDegToRad);
}

MultiScene make_scene(const SceneLayout& layout, const std::vector<Box>& boxes,
                      const std::vector<const Raycaster*>& raycasters) {
  MultiScene scene;
  for (const LayoutObject& o : layout.objects) {
    if (o.item >= boxes.size() || o.item >= raycasters.size()) throw InputError("scene: layout item out of range");
    scene.objects.push_back({raycasters[o.item], boxes[o.item], o.position, o.yaw_rad});
  }
  scene.walls = layout.walls;
  return scene;
}

}  // namespace ironbag::sim
