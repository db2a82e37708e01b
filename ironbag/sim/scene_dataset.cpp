#include "ironbag/sim/scene_dataset.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "ironbag/core/error.hpp"
#include "ironbag/core/random.hpp"
#include "ironbag/sim/detail/json.hpp"
#include "ironbag/sim/scene_output.hpp"

namespace ironbag::sim {
namespace fs = std::filesystem;
namespace {
constexpr std::uint64_t kSceneStream = 0x7363656e6573ULL;  // "scenes": not the other data sets' seeds
constexpr std::uint64_t kDrawStream = 71, kPoseStream = 72, kFrameStream = 73;
constexpr int kRepeatDraws = 8;           // redraws of an instance already in the scene
constexpr double kOccludedBelow = 0.9;    // summary: a visible fraction below this is "occluded"
constexpr double kHalfVisible = 0.5;
constexpr int kJsonIndent = 1;

struct Model {
  const CatalogEntry* entry = nullptr;
  bool unknown = false;
  std::optional<Mesh> mesh;  // placed; freed once its ray caster is built
  Box box;
  std::string skip_reason;   // empty: it loaded
  bool used = false;
  std::unique_ptr<Raycaster> raycaster;
};

struct PlannedScene {
  std::string name;
  std::uint64_t seed = 0;
  std::vector<std::size_t> drawn;       // model of each drawn object
  SceneLayout layout;
  std::vector<Box> boxes;               // of the drawn objects
  std::vector<SceneObjectInfo> info;    // of the placed objects
  std::vector<std::string> left_out;    // instances of the drawn objects that found no place
  std::vector<std::vector<std::size_t>> visible, unoccluded;  // [frame][object]
};

template <typename T>
bool contains(const std::vector<T>& v, const T& x) { return std::find(v.begin(), v.end(), x) != v.end(); }

std::string numbered(const char* prefix, int n, int width) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%s%0*d", prefix, width, n);
  return buf;
}

std::vector<Model> select_models(const std::vector<CatalogEntry>& catalog, const SceneDatasetOptions& o) {
  for (const auto& c : o.classes)
    if (std::none_of(catalog.begin(), catalog.end(), [&](const CatalogEntry& e) { return e.class_name == c; }))
      throw InputError("class '" + c + "' is not in the catalog");
  std::vector<Model> models;
  for (const auto& e : catalog) {
    if (!o.classes.empty() && !contains(o.classes, e.class_name)) continue;
    models.emplace_back();
    models.back().entry = &e;
    models.back().unknown = contains(o.unknown_classes, e.class_name);
  }
  return models;
}

// The loaded models of each class, classes in catalog order.
std::vector<std::vector<std::size_t>> classes_of(const std::vector<Model>& models) {
  std::vector<std::string> names;
  std::vector<std::vector<std::size_t>> members;
  for (std::size_t i = 0; i < models.size(); ++i) {
    if (!models[i].mesh) continue;
    const std::string& c = models[i].entry->class_name;
    const auto it = std::find(names.begin(), names.end(), c);
    if (it == names.end()) {
      names.push_back(c);
      members.push_back({i});
    } else {
      members[static_cast<std::size_t>(it - names.begin())].push_back(i);
    }
  }
  return members;
}

// The objects of scene `s`: their number uniform in [min, max], each of a class drawn uniformly
// (so that a class with few models appears as often as one with many), then one of its models,
// redrawn a few times when the scene already has it.
std::vector<std::size_t> draw_objects(const std::vector<std::vector<std::size_t>>& classes, const SceneDatasetOptions& o,
                                      std::uint64_t seed) {
  std::uint64_t n = 0;
  auto pick = [&](std::size_t count) {
    return std::min(count - 1, static_cast<std::size_t>(uniform01(seed, n++, kDrawStream) * static_cast<double>(count)));
  };
  const std::size_t objects = static_cast<std::size_t>(o.min_objects) + pick(static_cast<std::size_t>(o.max_objects - o.min_objects + 1));
  std::vector<std::size_t> drawn;
  for (std::size_t i = 0; i < objects; ++i) {
    std::size_t model = 0;
    for (int attempt = 0; attempt < kRepeatDraws; ++attempt) {
      const auto& members = classes[pick(classes.size())];
      model = members[pick(members.size())];
      if (!contains(drawn, model)) break;
    }
    drawn.push_back(model);
  }
  return drawn;
}

PlannedScene plan_scene(int index, const std::vector<Model>& models, const std::vector<std::vector<std::size_t>>& classes,
                 const SceneDatasetOptions& o) {
  PlannedScene s;
  s.name = numbered("scene-", index, 4);
  s.seed = hash_combine(hash_combine(o.seed, kSceneStream), static_cast<std::uint64_t>(index));
  s.drawn = draw_objects(classes, o, s.seed);
  for (std::size_t m : s.drawn) s.boxes.push_back(models[m].box);
  s.layout = layout_scene(s.boxes, o.layout, s.seed);
  for (const LayoutObject& l : s.layout.objects) {
    const CatalogEntry& e = *models[s.drawn[l.item]].entry;
    s.info.push_back({e.class_name, !models[s.drawn[l.item]].unknown, e.instance, e.archive, e.model, l.kind, l.relative_to,
                      l.gap_m});
  }
  for (std::size_t item : s.layout.left_out) s.left_out.push_back(models[s.drawn[item]].entry->instance);
  return s;
}

nlohmann::json layout_json(const LayoutConfig& c) {
  return {{"min_near_m", c.min_near_m}, {"max_near_m", c.max_near_m}, {"max_far_m", c.max_far_m},
          {"half_angle_deg", c.half_angle_deg}, {"beside_share", c.beside_share}, {"behind_share", c.behind_share},
          {"max_beside_gap_m", c.max_beside_gap_m}, {"max_behind_gap_m", c.max_behind_gap_m},
          {"walls", c.walls}, {"corner_share", c.corner_share}, {"max_wall_gap_m", c.max_wall_gap_m},
          {"max_wall_turn_deg", c.max_wall_turn_deg}, {"wall_height_m", c.wall_height_m},
          {"camera_offset_m", c.camera_offset_m}, {"wall_clearance_m", c.wall_clearance_m},
          {"min_height_m", c.min_height_m}, {"max_height_m", c.max_height_m}, {"roll_sigma_deg", c.roll_sigma_deg},
          {"max_roll_deg", c.max_roll_deg}, {"aim_spread", c.aim_spread}};
}

void write_summary(const std::string& path, const std::vector<PlannedScene>& scenes, const SceneDatasetOptions& o,
                   const SceneDatasetSummary& s) {
  nlohmann::json list = nlohmann::json::array();
  for (const PlannedScene& sc : scenes) {
    nlohmann::json objects = nlohmann::json::array(), frames = nlohmann::json::array();
    for (std::size_t i = 0; i < sc.info.size(); ++i) {
      nlohmann::json visible = nlohmann::json::array(), unoccluded = nlohmann::json::array();
      for (std::size_t f = 0; f < sc.visible.size(); ++f) {
        visible.push_back(sc.visible[f][i]);
        unoccluded.push_back(sc.unoccluded[f][i]);
      }
      objects.push_back({{"index", i}, {"class", sc.info[i].class_name}, {"known", sc.info[i].known},
                         {"instance", sc.info[i].instance}, {"placement", to_string(sc.info[i].placement)},
                         {"visible_pixels", visible}, {"unoccluded_pixels", unoccluded}});
    }
    for (int f = 0; f < o.poses; ++f) frames.push_back(numbered("frame-", f, 2) + ".png");
    list.push_back({{"folder", sc.name}, {"seed", sc.seed}, {"walls", sc.layout.walls.size()}, {"objects", objects},
                    {"left_out", sc.left_out}, {"frames", frames}});
  }
  nlohmann::json classes = nlohmann::json::array();
  for (const auto& c : s.classes)
    classes.push_back({{"class", c.name}, {"known", !c.unknown}, {"objects", c.objects}, {"in_view", c.in_view},
                       {"half_visible", c.half_visible}});
  nlohmann::json skipped = nlohmann::json::array();
  for (const auto& k : s.skipped) skipped.push_back({{"class", k.class_name}, {"instance", k.instance}, {"reason", k.reason}});
  const nlohmann::json j = {
      {"format", "ironbag-scenes"}, {"version", 1}, {"seed", o.seed}, {"scenes", s.scenes}, {"poses", o.poses},
      {"objects_per_scene", {o.min_objects, o.max_objects}}, {"frames", s.frames}, {"objects", s.objects},
      {"left_out", s.left_out}, {"walls", s.walls}, {"occluded_object_frames", s.occluded},
      {"layout", {{"frames", {{"world", "z up, floor z = 0 [m]; the nominal camera at the origin looking along +y"},
                              {"camera", "x right, y down, z forward [m]"}}},
                  {"files", {{"frame", "scene-NNNN/frame-KK.png (16-bit depth, mm) + frame-KK.json (intrinsics)"},
                             {"truth", "scene-NNNN/truth/frame-KK.ids.png (labels) + truth/frame-KK.json"}}}}},
      {"sensor", detail::sensor_json(o.sensor)}, {"placement", layout_json(o.layout)},
      {"unknown_classes", o.unknown_classes}, {"classes", classes}, {"skipped_models", skipped}, {"scene_list", list}};
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << j.dump(kJsonIndent);
  if (!out.flush()) throw IoError(path, "cannot write");
}

void summarise(SceneDatasetSummary& s, const std::vector<PlannedScene>& scenes, const std::vector<Model>& models) {
  auto class_entry = [&](const std::string& name, bool unknown) -> SceneClassSummary& {
    for (auto& c : s.classes)
      if (c.name == name) return c;
    s.classes.push_back({name, unknown, 0, 0, 0});
    return s.classes.back();
  };
  for (const Model& m : models) {
    if (!m.skip_reason.empty()) s.skipped.push_back({m.entry->class_name, m.entry->instance, m.skip_reason});
    class_entry(m.entry->class_name, m.unknown);
  }
  for (const PlannedScene& sc : scenes) {
    s.objects += sc.info.size();
    s.left_out += sc.layout.left_out.size();
    s.walls += sc.layout.walls.size();
    for (std::size_t i = 0; i < sc.info.size(); ++i) {
      SceneClassSummary& c = class_entry(sc.info[i].class_name, !sc.info[i].known);
      ++c.objects;
      for (std::size_t f = 0; f < sc.visible.size(); ++f) {
        const std::size_t vis = sc.visible[f][i], all = sc.unoccluded[f][i];
        if (vis == 0) continue;
        ++c.in_view;
        const double fraction = static_cast<double>(vis) / static_cast<double>(all);
        c.half_visible += fraction >= kHalfVisible ? 1 : 0;
        s.occluded += fraction < kOccludedBelow ? 1 : 0;
      }
    }
  }
}
}  // namespace

void SceneDatasetOptions::validate() const {
  if (out_dir.empty()) throw InputError("scene data set: no output folder");
  if (scenes < 1) throw InputError("scene data set: at least one scene");
  if (poses < 1) throw InputError("scene data set: at least one pose per scene");
  if (min_objects < 1 || max_objects < min_objects || static_cast<std::size_t>(max_objects) > io::kMaxLabelledObjects)
    throw InputError("scene data set: objects per scene must be 1 <= min <= max <= " + std::to_string(io::kMaxLabelledObjects));
  if (threads < 0) throw InputError("scene data set: negative thread count");
  layout.validate();
  sensor.validate();
}

SceneDatasetSummary build_scene_dataset(const std::vector<CatalogEntry>& catalog, const SceneDatasetOptions& o,
                                        const DatasetProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  o.validate();
  require_furniture(o.furniture_dir);
  std::vector<Model> models = select_models(catalog, o);
  std::mutex report;
  auto notify = [&](const DatasetProgress& p) {
    if (!progress) return;
    const std::lock_guard lock(report);
    progress(p);
  };
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
  std::atomic<std::size_t> loaded{0};
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, models.size(), [&](std::size_t i) {
      Model& m = models[i];
      try {
        m.mesh = load_catalog_model(*m.entry, o.furniture_dir);
        m.box = bounding_box(*m.mesh);
      } catch (const std::exception& e) {  // a broken model must not stop the data set
        m.mesh.reset();
        m.skip_reason = e.what();
      }
      notify({"load", ++loaded, models.size(), m.mesh ? "" : "skipping " + m.entry->instance + ": " + m.skip_reason});
    });
  });
  const std::vector<std::vector<std::size_t>> classes = classes_of(models);
  if (classes.empty()) throw InputError("scene data set: no model of the catalog could be read");

  // Plan every scene (objects and layout need the models' boxes only), then build the ray casters
  // of the models the scenes use and free the other meshes.
  std::vector<PlannedScene> scenes;
  for (int i = 0; i < o.scenes; ++i) scenes.push_back(plan_scene(i, models, classes, o));
  for (const PlannedScene& s : scenes)
    for (const LayoutObject& l : s.layout.objects) models[s.drawn[l.item]].used = true;
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, models.size(), [&](std::size_t i) {
      if (models[i].mesh && models[i].used) models[i].raycaster = std::make_unique<Raycaster>(*models[i].mesh);
      models[i].mesh.reset();
    });
  });
  for (const PlannedScene& s : scenes) {
    std::error_code ec;
    const fs::path truth = fs::path(o.out_dir) / s.name / "truth";
    fs::create_directories(truth, ec);
    if (ec) throw IoError(truth.string(), "cannot create the folder: " + ec.message());
  }

  const std::size_t poses = static_cast<std::size_t>(o.poses), frames = scenes.size() * poses;
  for (PlannedScene& s : scenes) {
    s.visible.assign(poses, {});
    s.unoccluded.assign(poses, {});
  }
  std::atomic<std::size_t> rendered{0};
  std::atomic<std::uintmax_t> bytes{0};
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, frames, [&](std::size_t task) {
      PlannedScene& s = scenes[task / poses];
      const int f = static_cast<int>(task % poses);
      std::vector<const Raycaster*> casters;
      for (std::size_t m : s.drawn) casters.push_back(models[m].raycaster.get());
      const MultiScene scene = make_scene(s.layout, s.boxes, casters);
      FrameInfo where{s.name, f, hash_combine(hash_combine(s.seed, kFrameStream), static_cast<std::uint64_t>(f)),
                      Pose::Identity(), o.sensor.intrinsics};
      where.pose = scene_pose(s.layout, s.boxes, o.layout,
                              hash_combine(hash_combine(s.seed, kPoseStream), static_cast<std::uint64_t>(f)));
      const SceneFrame frame = render_scene(scene, where.pose, o.sensor, where.seed);
      const std::string png = (fs::path(o.out_dir) / s.name / (numbered("frame-", f, 2) + ".png")).string();
      bytes += write_scene_frame(png, frame, scene, s.info, where);
      s.visible[static_cast<std::size_t>(f)] = frame.visible_pixels;
      s.unoccluded[static_cast<std::size_t>(f)] = frame.unoccluded_pixels;
      notify({"render", ++rendered, frames, ""});
    });
  });

  SceneDatasetSummary summary;
  summary.scenes = static_cast<int>(scenes.size());
  summary.frames = frames;
  summarise(summary, scenes, models);
  const std::string summary_path = (fs::path(o.out_dir) / "scenes.json").string();
  write_summary(summary_path, scenes, o, summary);
  std::error_code ec;
  summary.bytes = bytes + fs::file_size(summary_path, ec);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace ironbag::sim
