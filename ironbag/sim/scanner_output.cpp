#include "ironbag/sim/scanner_output.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/sim/detail/json.hpp"

namespace ironbag::sim {
namespace {
constexpr int kJsonIndent = 1;

std::uintmax_t file_size(const std::string& path) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(path, ec);
  return ec ? 0 : n;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out.flush()) throw IoError(path, "cannot write");
}

io::DepthImage to_depth_image(const Scan& scan, const CameraIntrinsics& k) {
  io::DepthImage image{k.width, k.height, std::vector<std::uint16_t>(static_cast<std::size_t>(k.width) * k.height, 0)};
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const double mm = std::round(scan.points[i].z() / k.depth_scale_m);
    image.depth[scan.pixels[i]] = static_cast<std::uint16_t>(std::clamp(mm, 1.0, 65535.0));
  }
  return image;
}

// Walk: the recording's rate, speed and drift periods (scanner.hpp ViewConfig); views: the mode only.
nlohmann::json capture_json(const ViewConfig& v) {
  nlohmann::json j = {{"mode", to_string(v.capture)}};
  if (v.capture != Capture::Walk) return j;
  j.update({{"frame_rate_hz", v.frame_rate_hz}, {"walk_speed_mps", v.walk_speed_mps},
            {"distance_period_s", v.distance_period_s}, {"height_period_s", v.height_period_s},
            {"aim_period_s", v.aim_period_s}, {"roll_period_s", v.roll_period_s}, {"cut_episode_s", v.cut_episode_s}});
  return j;
}

// The box kept around the object after the floor removal (scanner.hpp region_margin_m); null: none.
nlohmann::json region_json(const ScanConfig& c) {
  if (!c.region_margin_m) return nullptr;
  return {{"shape", "object bounding box grown by the margin, world frame"}, {"margin_m", *c.region_margin_m}};
}

nlohmann::json scan_json(const ScanRecord& r, Capture capture) {
  const Scan& s = r.scan;
  nlohmann::json j = {{"file", r.file}, {"seed", r.seed}, {"camera_to_world", detail::pose_json(s.view.pose)}, {"cut", s.view.cut},
                      {"attempts", s.attempts}, {"points", r.points}, {"floor_found", s.floor_found},
                      {"floor_removed", s.floor_removed}, {"outside_region_removed", s.outside_region},
                      {"object_pixels_rendered", s.object_rendered},
                      {"object_points_kept", s.object_kept}, {"floor_pixels_rendered", s.floor_rendered},
                      {"floor_points_left", s.floor_left}};
  if (capture == Capture::Walk) j["time_s"] = s.view.time_s;
  if (r.variant >= 0) j["variant"] = r.variant;
  // The world's z (up) in the camera frame, for the upright shape features (io/dataset.hpp).
  const Eigen::Vector3d up = s.view.pose.linear().transpose() * Eigen::Vector3d::UnitZ();
  j["up_camera"] = {up.x(), up.y(), up.z()};
  return j;
}
}  // namespace

ScanFormat scan_format_from_string(const std::string& name) {
  if (name == "pcd") return ScanFormat::Pcd;
  if (name == "png") return ScanFormat::Png;
  throw InputError("scan format must be pcd or png, not '" + name + "'");
}

std::string extension(ScanFormat format) { return format == ScanFormat::Pcd ? ".pcd" : ".png"; }

std::uintmax_t write_scan(const std::string& stem, const Scan& scan, const CameraIntrinsics& k, ScanFormat format) {
  const std::string path = stem + extension(format);
  if (format == ScanFormat::Pcd) {
    io::write_pcd(path, scan.points, io::PcdEncoding::Binary);
    return file_size(path);
  }
  io::write_depth_png(path, to_depth_image(scan, k));
  const nlohmann::json sidecar = {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}, {"depth_scale_m", k.depth_scale_m}};
  write_text(stem + ".json", sidecar.dump());
  return file_size(path) + file_size(stem + ".json");
}

void write_manifest(const std::string& path, const ObjectManifest& m) {
  nlohmann::json scans = nlohmann::json::array();
  for (const auto& r : m.scans) scans.push_back(scan_json(r, m.config.views.capture));
  nlohmann::json j = {
      {"class", m.class_name}, {"object", m.object}, {"source", m.source},
      {"size_m", {m.size_m.x(), m.size_m.y(), m.size_m.z()}}, {"seed", m.seed},
      {"format", extension(m.format).substr(1)}, {"capture", capture_json(m.config.views)},
      {"frames", {{"points", "camera: x right, y down, z forward [m]"},
                  {"world", "z up, floor z = 0, object centred on the z axis [m]"}}},
      {"sensor", detail::sensor_json(m.config.sensor)},
      {"floor_removal", {{"method", "RANSAC"}, {"iterations", m.config.floor.iterations},
                         {"noise_sigmas", m.config.floor.noise_sigmas}, {"min_threshold_m", m.config.floor.min_threshold_m},
                         {"gravity_prior", m.config.gravity_prior}}},
      {"region_of_interest", region_json(m.config)},
      {"scans", scans}};
  if (!m.variants.empty()) {
    nlohmann::json v = nlohmann::json::array();
    for (const auto& t : m.variants) v.push_back({{"scale", {t.scale.x(), t.scale.y(), t.scale.z()}}, {"mirrored", t.mirrored}});
    j["variants"] = {{"applied", "world frame, to the placed model: x negated when mirrored, then scaled per axis"},
                     {"transforms", v}};
  }
  write_text(path, j.dump(kJsonIndent));
}

}  // namespace ironbag::sim
