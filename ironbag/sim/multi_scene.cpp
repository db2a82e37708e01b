#include "ironbag/sim/multi_scene.hpp"

#include <cmath>
#include <span>
#include <string>

#include "ironbag/core/error.hpp"
#include "ironbag/sim/detail/render_core.hpp"

namespace ironbag::sim {
namespace {
constexpr double kMinWallLength = 1e-6;  // [m] shorter walls are refused

std::vector<detail::RenderWall> render_walls(const MultiScene& scene) {
  std::vector<detail::RenderWall> walls;
  for (std::size_t i = 0; i < scene.walls.size(); ++i) {
    const Wall& w = scene.walls[i];
    const Eigen::Vector2d d = w.end - w.start;
    if (!(d.norm() > kMinWallLength) || !(w.height_m > 0.0) || !d.allFinite() || !std::isfinite(w.height_m))
      throw InputError("scene: wall " + std::to_string(i) + " needs a length and a height > 0");
    const Eigen::Vector2d n = w.inward_normal();
    walls.push_back({Eigen::Vector3d(w.start.x(), w.start.y(), scene.floor_z_m), Eigen::Vector3d(d.x(), d.y(), 0.0) / d.norm(),
                     Eigen::Vector3d(n.x(), n.y(), 0.0), d.norm(), w.height_m});
  }
  return walls;
}

std::vector<detail::RenderObject> render_objects(const MultiScene& scene) {
  if (scene.objects.size() > io::kMaxLabelledObjects)
    throw InputError("scene: " + std::to_string(scene.objects.size()) + " objects, a label image holds " +
                     std::to_string(io::kMaxLabelledObjects));
  std::vector<detail::RenderObject> objects;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    if (o.raycaster == nullptr) throw InputError("scene: object " + std::to_string(i) + " has no ray caster");
    objects.push_back({o.raycaster, o.box, o.world_from_object(scene.floor_z_m), false});
  }
  return objects;
}

}  // namespace

Eigen::Vector2d Wall::inward_normal() const {
  const Eigen::Vector2d d = (end - start).normalized();
  return {-d.y(), d.x()};
}

double Wall::signed_distance(const Eigen::Vector2d& p) const { return inward_normal().dot(p - start); }

Pose SceneObject::world_from_object(double floor_z_m) const {
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(position.x(), position.y(), floor_z_m);
  return pose;
}

SceneFrame render_scene(const MultiScene& scene, const Pose& pose, const SensorConfig& s, std::uint64_t seed) {
  const std::vector<detail::RenderObject> objects = render_objects(scene);
  const std::vector<detail::RenderWall> walls = render_walls(scene);
  detail::RenderInput input{objects, walls, scene.floor, scene.floor_z_m};
  std::vector<detail::AlonePixels> alone;
  detail::RenderedFrame full = detail::render_frame(input, pose, s, seed, &alone);

  SceneFrame out;
  out.width = full.width;
  out.height = full.height;
  out.label.assign(full.depth.size(), io::kLabelNone);
  out.visible_pixels.assign(objects.size(), 0);
  out.unoccluded_pixels.assign(objects.size(), 0);
  for (std::size_t i = 0; i < full.depth.size(); ++i) {
    switch (full.source[i]) {
      case PixelSource::None: break;
      case PixelSource::Floor: out.label[i] = io::kLabelFloor; ++out.floor_pixels; break;
      case PixelSource::Wall: out.label[i] = io::kLabelWall; ++out.wall_pixels; break;
      case PixelSource::Object: {
        const auto j = static_cast<std::size_t>(full.object[i]);
        out.label[i] = static_cast<std::uint16_t>(io::kLabelFirstObject + j);
        ++out.visible_pixels[j];
        break;
      }
    }
  }
  out.depth = std::move(full.depth);

  // Unoccluded: the pixels an object has alone, and those of its silhouette that only the room
  // gives it, where a neighbour at a similar depth stands in for the depth jump that drops them
  // when it is alone (edge dropout, sensor.md). Every pixel it has in the room it has alone but
  // those (the same rays and noise draws; other objects only add shadows and edges).
  for (std::size_t j = 0; j < alone.size(); ++j) {
    const detail::AlonePixels& a = alone[j];
    const auto label = static_cast<std::uint16_t>(io::kLabelFirstObject + j);
    std::size_t n = 0;
    for (int v = 0; v < a.height; ++v)
      for (int u = 0; u < a.width; ++u) {
        const std::size_t image = static_cast<std::size_t>(v + a.v0) * static_cast<std::size_t>(out.width) +
                                  static_cast<std::size_t>(u + a.u0);
        n += (a.has_depth[static_cast<std::size_t>(v) * static_cast<std::size_t>(a.width) + static_cast<std::size_t>(u)] != 0 ||
              out.label[image] == label) ? 1 : 0;
      }
    out.unoccluded_pixels[j] = n;
  }
  return out;
}

}  // namespace ironbag::sim
