#include "ironbag/io/scene_truth.hpp"

#include <filesystem>
#include <optional>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/detail/bytes.hpp"

namespace ironbag::io {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr int kJsonIndent = 1;
constexpr const char* kTruthFolder = "truth";

json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
json vec(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }
json plane_json(const Plane& p) { return {{"normal", vec(p.normal)}, {"offset_m", p.offset}}; }

// Pixels of every label, checked against the objects: each label is none, floor, wall or a
// listed object's. Returns false (with the offending label) for another one.
struct LabelCounts {
  std::size_t floor = 0, wall = 0;
  std::vector<std::size_t> objects;
  std::optional<std::uint16_t> stray;
};
LabelCounts count_labels(const std::vector<std::uint16_t>& labels, std::size_t objects) {
  LabelCounts c;
  c.objects.assign(objects, 0);
  for (std::uint16_t l : labels) {
    if (l == kLabelNone) continue;
    if (l == kLabelFloor) ++c.floor;
    else if (l == kLabelWall) ++c.wall;
    else if (l >= kLabelFirstObject && static_cast<std::size_t>(l - kLabelFirstObject) < objects) ++c.objects[l - kLabelFirstObject];
    else if (!c.stray) c.stray = l;
  }
  return c;
}

// The first disagreement between the label image and the counts of `t`; empty when none.
std::string check_counts(const SceneTruth& t) {
  const std::size_t pixels = static_cast<std::size_t>(t.intrinsics.width) * static_cast<std::size_t>(t.intrinsics.height);
  if (t.labels.size() != pixels)
    return "the label image has " + std::to_string(t.labels.size()) + " pixels, the camera " + std::to_string(pixels);
  const LabelCounts c = count_labels(t.labels, t.objects.size());
  if (c.stray) return "label " + std::to_string(*c.stray) + " is none, floor, wall or a listed object's";
  if (c.floor != t.floor_pixels) return "floor_pixels is " + std::to_string(t.floor_pixels) + ", the labels have " + std::to_string(c.floor);
  if (c.wall != t.wall_pixels) return "wall_pixels is " + std::to_string(t.wall_pixels) + ", the labels have " + std::to_string(c.wall);
  for (std::size_t i = 0; i < t.objects.size(); ++i) {
    const TruthObject& o = t.objects[i];
    if (o.index != static_cast<int>(i)) return "object " + std::to_string(i) + " has index " + std::to_string(o.index);
    if (c.objects[i] != o.visible_pixels)
      return "object " + std::to_string(i) + ": visible_pixels is " + std::to_string(o.visible_pixels) +
             ", the labels have " + std::to_string(c.objects[i]);
    if (o.unoccluded_pixels < o.visible_pixels)
      return "object " + std::to_string(i) + ": unoccluded_pixels below visible_pixels";
  }
  return {};
}

json object_json(const TruthObject& o) {
  json relative = o.placed_relative_to >= 0 ? json(o.placed_relative_to) : json(nullptr);
  return {{"index", o.index}, {"label", o.label()}, {"class", o.class_name}, {"known", o.known},
          {"instance", o.instance}, {"archive", o.archive}, {"model", o.model}, {"size_m", vec(o.size_m)},
          {"position_m", vec(o.position_m)}, {"yaw_rad", o.yaw_rad},
          {"placement", {{"kind", o.placement}, {"relative_to", relative}, {"gap_m", o.gap_m}}},
          {"visible_pixels", o.visible_pixels}, {"unoccluded_pixels", o.unoccluded_pixels},
          {"visible_fraction", o.visible_fraction()}};
}

json truth_json(const SceneTruth& t, const std::string& labels_file) {
  const auto& k = t.intrinsics;
  const Eigen::Quaterniond q(t.camera_to_world.linear());
  json walls = json::array(), objects = json::array();
  for (const TruthWall& w : t.walls)
    walls.push_back({{"index", w.index}, {"start_m", vec(w.start_m)}, {"end_m", vec(w.end_m)}, {"height_m", w.height_m},
                     {"plane_camera", plane_json(w.plane_camera)}, {"pixels", w.pixels}});
  for (const TruthObject& o : t.objects) objects.push_back(object_json(o));
  return {{"format", kSceneTruthFormat}, {"version", kSceneTruthVersion}, {"scene", t.scene}, {"frame", t.frame},
          {"frame_index", t.frame_index}, {"labels", labels_file}, {"seed", t.seed},
          {"frames", {{"camera", "x right, y down, z forward [m]; planes n . p + d = 0"},
                      {"world", "z up, floor z = 0 [m]; yaw about z from the x axis [rad]"}}},
          {"label_values", {{"none", kLabelNone}, {"floor", kLabelFloor}, {"wall", kLabelWall},
                            {"first_object", kLabelFirstObject}}},
          {"camera", {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy},
                      {"depth_scale_m", k.depth_scale_m},
                      {"camera_to_world", {{"position_m", vec(Eigen::Vector3d(t.camera_to_world.translation()))},
                                           {"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}}}}}},
          {"floor", {{"plane_camera", plane_json(t.floor_camera)}, {"pixels", t.floor_pixels}}},
          {"wall_pixels", t.wall_pixels}, {"walls", walls}, {"objects", objects}};
}

// Field access that names the file and the field in every error.
class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}
  const json& at(const json& j, const char* key) const {
    if (!j.is_object() || !j.contains(key)) fail(std::string("missing field '") + key + "'");
    return j.at(key);
  }
  double number(const json& j, const char* key) const {
    const json& v = at(j, key);
    if (!v.is_number()) fail(std::string("field '") + key + "' must be a number");
    return v.get<double>();
  }
  template <typename T>
  T integer(const json& j, const char* key) const {
    const json& v = at(j, key);
    if (!v.is_number_integer() || (v.is_number_unsigned() ? false : v.get<std::int64_t>() < 0))
      fail(std::string("field '") + key + "' must be a non-negative integer");
    return v.get<T>();
  }
  std::string text(const json& j, const char* key) const {
    const json& v = at(j, key);
    if (!v.is_string()) fail(std::string("field '") + key + "' must be a string");
    return v.get<std::string>();
  }
  bool flag(const json& j, const char* key) const {
    const json& v = at(j, key);
    if (!v.is_boolean()) fail(std::string("field '") + key + "' must be true or false");
    return v.get<bool>();
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vector(const json& j, const char* key) const {
    const json& v = at(j, key);
    if (!v.is_array() || v.size() != N) fail(std::string("field '") + key + "' must be " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) {
      if (!v[static_cast<std::size_t>(i)].is_number()) fail(std::string("field '") + key + "' must hold numbers");
      out[i] = v[static_cast<std::size_t>(i)].get<double>();
    }
    return out;
  }
  Plane plane(const json& j, const char* key) const {
    const json& p = at(j, key);
    return {vector<3>(p, "normal"), number(p, "offset_m")};
  }
  const json& array(const json& j, const char* key) const {
    const json& v = at(j, key);
    if (!v.is_array()) fail(std::string("field '") + key + "' must be an array");
    return v;
  }
  [[noreturn]] void fail(const std::string& problem) const { throw FormatError(path_, problem); }

 private:
  std::string path_;
};

TruthObject read_object(const Reader& r, const json& j) {
  TruthObject o;
  o.index = r.integer<int>(j, "index");
  o.class_name = r.text(j, "class");
  o.known = r.flag(j, "known");
  o.instance = r.text(j, "instance");
  o.archive = r.text(j, "archive");
  o.model = r.text(j, "model");
  o.size_m = r.vector<3>(j, "size_m");
  o.position_m = r.vector<3>(j, "position_m");
  o.yaw_rad = r.number(j, "yaw_rad");
  const json& p = r.at(j, "placement");
  o.placement = r.text(p, "kind");
  o.placed_relative_to = r.at(p, "relative_to").is_null() ? -1 : r.integer<int>(p, "relative_to");
  o.gap_m = r.number(p, "gap_m");
  o.visible_pixels = r.integer<std::size_t>(j, "visible_pixels");
  o.unoccluded_pixels = r.integer<std::size_t>(j, "unoccluded_pixels");
  return o;
}

SceneTruth parse_truth(const Reader& r, const json& j) {
  if (r.text(j, "format") != kSceneTruthFormat) r.fail(std::string("not a scene truth file (format is not ") + kSceneTruthFormat + ")");
  const int version = r.integer<int>(j, "version");
  if (version > kSceneTruthVersion)
    r.fail("version " + std::to_string(version) + " is newer than this reader's " + std::to_string(kSceneTruthVersion));
  SceneTruth t;
  t.scene = r.text(j, "scene");
  t.frame = r.text(j, "frame");
  t.frame_index = r.integer<int>(j, "frame_index");
  t.seed = r.integer<std::uint64_t>(j, "seed");
  const json& cam = r.at(j, "camera");
  t.intrinsics = {r.integer<int>(cam, "width"), r.integer<int>(cam, "height"), r.number(cam, "fx"), r.number(cam, "fy"),
                  r.number(cam, "cx"), r.number(cam, "cy"), r.number(cam, "depth_scale_m")};
  const json& pose = r.at(cam, "camera_to_world");
  const Eigen::Vector4d q = r.vector<4>(pose, "rotation_wxyz");
  t.camera_to_world.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  t.camera_to_world.translation() = r.vector<3>(pose, "position_m");
  const json& floor = r.at(j, "floor");
  t.floor_camera = r.plane(floor, "plane_camera");
  t.floor_pixels = r.integer<std::size_t>(floor, "pixels");
  t.wall_pixels = r.integer<std::size_t>(j, "wall_pixels");
  for (const json& w : r.array(j, "walls"))
    t.walls.push_back({r.integer<int>(w, "index"), r.vector<2>(w, "start_m"), r.vector<2>(w, "end_m"),
                       r.number(w, "height_m"), r.plane(w, "plane_camera"), r.integer<std::size_t>(w, "pixels")});
  for (const json& o : r.array(j, "objects")) t.objects.push_back(read_object(r, o));
  return t;
}
}  // namespace

double TruthObject::visible_fraction() const {
  return unoccluded_pixels == 0 ? 0.0 : static_cast<double>(visible_pixels) / static_cast<double>(unoccluded_pixels);
}

const TruthObject* SceneTruth::object_of(std::uint16_t label) const {
  if (label < kLabelFirstObject || static_cast<std::size_t>(label - kLabelFirstObject) >= objects.size()) return nullptr;
  return &objects[label - kLabelFirstObject];
}

std::string scene_truth_json_path(const std::string& frame_png) {
  const fs::path p(frame_png);
  return (p.parent_path() / kTruthFolder / p.filename().replace_extension(".json")).string();
}

std::string scene_truth_labels_path(const std::string& frame_png) {
  const fs::path p(frame_png);
  return (p.parent_path() / kTruthFolder / p.filename().replace_extension(".ids.png")).string();
}

SceneTruth read_scene_truth(const std::string& frame_png) {
  const std::string json_path = scene_truth_json_path(frame_png);
  const std::string labels_path = scene_truth_labels_path(frame_png);
  const std::string text = detail::read_whole_file(json_path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw FormatError(json_path, std::string("invalid JSON: ") + e.what());
  }
  const Reader reader(json_path);
  SceneTruth t = parse_truth(reader, j);
  const DepthImage labels = read_depth_png(labels_path);
  if (labels.width != t.intrinsics.width || labels.height != t.intrinsics.height)
    throw FormatError(labels_path, "label image of " + std::to_string(labels.width) + " x " + std::to_string(labels.height) +
                                       " pixels, the camera has " + std::to_string(t.intrinsics.width) + " x " +
                                       std::to_string(t.intrinsics.height));
  t.labels = labels.depth;
  if (const std::string problem = check_counts(t); !problem.empty()) throw FormatError(json_path, problem);
  return t;
}

void write_scene_truth(const std::string& frame_png, const SceneTruth& t) {
  if (t.objects.size() > kMaxLabelledObjects) throw InputError("scene truth: more objects than a label image holds");
  if (const std::string problem = check_counts(t); !problem.empty()) throw InputError("scene truth: " + problem);
  const std::string json_path = scene_truth_json_path(frame_png);
  const std::string labels_path = scene_truth_labels_path(frame_png);
  std::error_code ec;
  fs::create_directories(fs::path(json_path).parent_path(), ec);
  if (ec) throw IoError(fs::path(json_path).parent_path().string(), "cannot create the folder: " + ec.message());
  write_depth_png(labels_path, DepthImage{t.intrinsics.width, t.intrinsics.height, t.labels});
  detail::write_whole_file(json_path, truth_json(t, fs::path(labels_path).filename().string()).dump(kJsonIndent));
}

}  // namespace ironbag::io
