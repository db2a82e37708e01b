#include "ironbag/sim/scene_output.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"

namespace ironbag::sim {
namespace fs = std::filesystem;
namespace {
std::uintmax_t file_size(const std::string& path) {
  std::error_code ec;
  const auto n = fs::file_size(path, ec);
  return ec ? 0 : n;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out.flush()) throw IoError(path, "cannot write");
}

// A plane n . p + d = 0 of the world (n unit, `point` on it) in the camera frame of `pose`,
// its normal turned towards the camera.
Plane camera_plane(const Eigen::Vector3d& normal_w, const Eigen::Vector3d& point_w, const Pose& pose) {
  Plane p{pose.linear().transpose() * normal_w, normal_w.dot(pose.translation() - point_w)};
  if (p.offset < 0.0) p = {-p.normal, -p.offset};
  return p;
}
}  // namespace

io::SceneTruth scene_truth(const SceneFrame& frame, const MultiScene& scene, const std::vector<SceneObjectInfo>& info,
                           const FrameInfo& where, const std::string& frame_file) {
  if (info.size() != scene.objects.size() || frame.visible_pixels.size() != scene.objects.size())
    throw InputError("scene truth: object descriptions do not match the scene");
  io::SceneTruth t;
  t.scene = where.scene;
  t.frame = frame_file;
  t.frame_index = where.index;
  t.seed = where.seed;
  t.intrinsics = where.intrinsics;
  t.camera_to_world = where.pose;
  t.floor_camera = camera_plane(Eigen::Vector3d::UnitZ(), Eigen::Vector3d(0.0, 0.0, scene.floor_z_m), where.pose);
  t.floor_pixels = frame.floor_pixels;
  t.wall_pixels = frame.wall_pixels;
  t.labels = frame.label;
  // Wall pixels per wall: the wall whose plane the pixel's point is nearest to.
  std::vector<std::size_t> per_wall(scene.walls.size(), 0);
  if (!scene.walls.empty()) {
    const auto& k = where.intrinsics;
    for (std::size_t i = 0; i < frame.label.size(); ++i) {
      if (frame.label[i] != io::kLabelWall) continue;
      const double z = frame.depth[i], u = static_cast<double>(i % static_cast<std::size_t>(frame.width)),
                   v = static_cast<double>(i / static_cast<std::size_t>(frame.width));
      const Eigen::Vector3d w = where.pose * Eigen::Vector3d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
      std::size_t best = 0;
      double best_d = 1e300;
      for (std::size_t j = 0; j < scene.walls.size(); ++j) {
        const double d = std::abs(scene.walls[j].signed_distance(w.head<2>()));
        if (d < best_d) best_d = d, best = j;
      }
      ++per_wall[best];
    }
  }
  for (std::size_t j = 0; j < scene.walls.size(); ++j) {
    const Wall& w = scene.walls[j];
    const Eigen::Vector2d n = w.inward_normal();
    t.walls.push_back({static_cast<int>(j), w.start, w.end, w.height_m,
                       camera_plane({n.x(), n.y(), 0.0}, {w.start.x(), w.start.y(), scene.floor_z_m}, where.pose),
                       per_wall[j]});
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    const SceneObjectInfo& d = info[i];
    io::TruthObject obj;
    obj.index = static_cast<int>(i);
    obj.class_name = d.class_name;
    obj.known = d.known;
    obj.instance = d.instance;
    obj.archive = d.archive;
    obj.model = d.model;
    obj.size_m = o.box.size();
    obj.position_m = Eigen::Vector3d(o.position.x(), o.position.y(), scene.floor_z_m);
    obj.yaw_rad = o.yaw_rad;
    obj.placement = to_string(d.placement);
    obj.placed_relative_to = d.relative_to;
    obj.gap_m = d.gap_m;
    obj.visible_pixels = frame.visible_pixels[i];
    obj.unoccluded_pixels = frame.unoccluded_pixels[i];
    t.objects.push_back(std::move(obj));
  }
  return t;
}

std::uintmax_t write_scene_frame(const std::string& frame_png, const SceneFrame& frame, const MultiScene& scene,
                                 const std::vector<SceneObjectInfo>& info, const FrameInfo& where) {
  const auto& k = where.intrinsics;
  io::DepthImage image{frame.width, frame.height, std::vector<std::uint16_t>(frame.depth.size(), 0)};
  for (std::size_t i = 0; i < frame.depth.size(); ++i)
    if (frame.depth[i] > 0.0F)
      image.depth[i] = static_cast<std::uint16_t>(std::clamp(std::round(frame.depth[i] / k.depth_scale_m), 1.0, 65535.0));
  io::write_depth_png(frame_png, image);
  const std::string sidecar = fs::path(frame_png).replace_extension(".json").string();
  write_text(sidecar, nlohmann::json{{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy},
                                     {"depth_scale_m", k.depth_scale_m}}.dump());
  io::write_scene_truth(frame_png, scene_truth(frame, scene, info, where, fs::path(frame_png).filename().string()));
  return file_size(frame_png) + file_size(sidecar) + file_size(io::scene_truth_json_path(frame_png)) +
         file_size(io::scene_truth_labels_path(frame_png));
}

}  // namespace ironbag::sim
