// ironbag scene --model MODEL FILE_OR_DIR... [--json] [--out DIR] [--config FILE] [--up X Y Z]:
// whole frames split into objects and each object classified (library: ironbag/segment/scene.hpp).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "ironbag/classify/model_file.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/eval/scene_picture.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/image.hpp"
#include "ironbag/segment/scene.hpp"

namespace ironbag::cli {
namespace {

namespace fs = std::filesystem;

struct SceneOptions {
  std::string model, config, out;
  std::vector<std::string> inputs;
  std::vector<double> up;
  bool json = false, no_reject = false, no_floor = false;
  double max_range_m = -1.0;  // < 0: the config's
  std::optional<double> acceptance;
};

std::string class_name(const Model& model, int label) {
  return label < 0 ? "unknown" : model.class_names[static_cast<std::size_t>(label)];
}

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

void print_text(const std::string& path, const Model& model, const SceneResult& r) {
  std::printf("%s: %zu object%s, floor %s, %zu points (%zu finite, %zu floor), %zu cells, %.2f ms\n", path.c_str(),
              r.objects.size(), r.objects.size() == 1 ? "" : "s", r.floor ? "found" : "not found", r.input_points,
              r.finite_points, r.floor_points, r.cells, 1e3 * r.total_seconds());
  for (const SceneObject& o : r.objects) {
    const Classification& c = o.classification;
    std::printf("  %d\t%s\t", o.id, class_name(model, c.label).c_str());
    for (std::size_t k = 0; k < c.weights.size(); ++k)
      std::printf("%s%s=%.3f", k ? "," : "", model.class_names[k].c_str(), c.weights[k]);
    if (!o.described) std::printf("no-descriptor");
    if (model.background && o.described) std::printf(",background=%.3f", c.background);
    std::printf("\td2=%.2f\tcentroid=%.3f,%.3f,%.3f\tbox=%.3f,%.3f,%.3f,%.3f,%.3f,%.3f", c.d2, o.centroid.x(),
                o.centroid.y(), o.centroid.z(), o.box_min.x(), o.box_min.y(), o.box_min.z(), o.box_max.x(),
                o.box_max.y(), o.box_max.z());
    if (o.height_above_floor_m) std::printf("\theight=%.3f..%.3f", (*o.height_above_floor_m)[0], (*o.height_above_floor_m)[1]);
    std::printf("\tcells=%d\tpoints=%zu\n", o.cells, o.points.size());
  }
}

void print_json(const std::string& path, const Model& model, const SceneResult& r) {
  nlohmann::json j;
  j["path"] = path;
  j["points"] = r.input_points;
  j["finite_points"] = r.finite_points;
  j["floor_points"] = r.floor_points;
  j["cells"] = r.cells;
  j["floor"] = r.floor ? nlohmann::json{{"normal", vec(r.floor->normal)}, {"offset", r.floor->offset}} : nlohmann::json();
  j["objects"] = nlohmann::json::array();
  for (const SceneObject& o : r.objects) {
    const Classification& c = o.classification;
    nlohmann::json w = nlohmann::json::object();
    for (std::size_t k = 0; k < c.weights.size(); ++k) w[model.class_names[k]] = c.weights[k];
    nlohmann::json object = {{"id", o.id},
                             {"label", class_name(model, c.label)},
                             {"nearest_class", o.described ? class_name(model, c.nearest_class) : "unknown"},
                             {"described", o.described},
                             {"weights", w},
                             {"d2", c.d2},
                             {"threshold", c.threshold},
                             {"rejected", c.rejected},
                             {"centroid", vec(o.centroid)},
                             {"box_min", vec(o.box_min)},
                             {"box_max", vec(o.box_max)},
                             {"cells", o.cells},
                             {"descriptors", c.descriptors},
                             {"points", o.points.size()}};
    if (model.background) object["background"] = c.background;  // the background class's probability
    object["height_above_floor_m"] =
        o.height_above_floor_m ? nlohmann::json{(*o.height_above_floor_m)[0], (*o.height_above_floor_m)[1]}
                               : nlohmann::json();
    j["objects"].push_back(object);
  }
  nlohmann::json seconds = nlohmann::json::object();
  for (int s = 0; s < static_cast<int>(SceneStage::Count); ++s)
    seconds[to_string(static_cast<SceneStage>(s))] = r.seconds[static_cast<std::size_t>(s)];
  j["seconds"] = seconds;
  j["total_seconds"] = r.total_seconds();
  std::cout << j.dump() << "\n";
}

struct FrameInput {
  std::string path;
  std::string stem;  // of its output files
};

// The cloud files directly inside `folder`, in natural name order (frame-2 before frame-10), as a
// recording is numbered.
std::vector<std::string> clouds_in(const fs::path& folder) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (entry.is_regular_file() && io::is_cloud_file(entry.path().string())) found.push_back(entry.path().string());
  if (ec) throw IoError(folder.string(), "cannot list the folder: " + ec.message());
  std::sort(found.begin(), found.end(), natural_less);
  return found;
}

// The frames to process, in order: files as given; the cloud files directly inside each folder;
// a folder without any but with folders that hold them (a root of `ironbag dataset scenes`, or
// of several recordings): those folders' files, folder by folder, named <folder>_<frame>.
std::vector<FrameInput> frames_of(const std::vector<std::string>& inputs) {
  std::vector<FrameInput> frames;
  for (const std::string& input : inputs) {
    std::error_code ec;
    if (!fs::is_directory(input, ec)) {
      frames.push_back({input, fs::path(input).stem().string()});
      continue;
    }
    std::vector<std::string> found = clouds_in(input);
    if (!found.empty()) {
      for (const std::string& f : found) frames.push_back({f, fs::path(f).stem().string()});
      continue;
    }
    std::vector<std::string> folders;
    for (const auto& entry : fs::directory_iterator(input, ec))
      if (entry.is_directory()) folders.push_back(entry.path().string());
    if (ec) throw IoError(input, "cannot list the folder: " + ec.message());
    std::sort(folders.begin(), folders.end(), natural_less);
    const std::size_t before = frames.size();
    for (const std::string& folder : folders)
      for (const std::string& f : clouds_in(folder))
        frames.push_back({f, fs::path(folder).filename().string() + "_" + fs::path(f).stem().string()});
    if (frames.size() == before)
      throw IoError(input, "the folder holds no point cloud or depth image, nor do its folders");
  }
  return frames;
}

// <out>/<stem>.scene.pcd (the frame with fields cluster and label) and <stem>.scene.png (its
// picture); a stem seen before gets -2, -3, ...
void write_outputs(const std::string& out, const FrameInput& input, const io::Frame& frame, const Model& model,
                   const SceneResult& r, std::map<std::string, int>& stems) {
  std::string stem = input.stem;
  if (const int seen = stems[stem]++; seen > 0) stem += "-" + std::to_string(seen + 1);
  const fs::path base = fs::path(out) / stem;
  io::write_pcd(base.string() + ".scene.pcd", frame,
                {{"cluster", &r.point_cluster}, {"label", &r.point_label}});
  io::write_png(base.string() + ".scene.png", eval::scene_picture(frame.points, frame.width, frame.height, r, model.class_names));
}

void run(const SceneOptions& o) {
  SceneConfig config = o.config.empty() ? SceneConfig{} : scene_config_from_json(read_text_file(o.config), o.config);
  if (!o.up.empty()) config.up = Eigen::Vector3d(o.up[0], o.up[1], o.up[2]);
  if (o.no_reject) config.reject = false;
  if (o.no_floor) config.remove_floor = false;
  if (o.max_range_m >= 0.0) config.max_range_m = o.max_range_m;
  if (o.acceptance) config.acceptance = o.acceptance;
  const Model model = load_model(o.model);
  ScenePipeline pipeline(model, config);
  const std::vector<FrameInput> frames = frames_of(o.inputs);
  if (!o.out.empty()) fs::create_directories(o.out);
  std::map<std::string, int> stems;
  int failures = 0;
  for (const FrameInput& input : frames) {
    const std::string& path = input.path;
    try {
      const io::Frame frame = io::read_frame(path);
      const SceneResult& r = pipeline.process(frame.points);
      if (o.json) print_json(path, model, r);
      else print_text(path, model, r);
      if (!o.out.empty()) write_outputs(o.out, input, frame, model, r, stems);
    } catch (const Error& e) {
      std::cerr << "ironbag: error: " << e.what() << "\n";
      ++failures;
    }
    std::fflush(stdout);
  }
  if (failures > 0) {
    std::cerr << "ironbag: " << failures << " of " << frames.size() << " frame(s) could not be processed\n";
    exit_status() = 1;
  }
}

}  // namespace

void add_scene(CLI::App& app) {
  auto opt = std::make_shared<SceneOptions>();
  auto* cmd = app.add_subcommand("scene", "Split whole depth frames into objects and classify each one "
                                          "(floor removal, DBSCAN over NDT cells)");
  cmd->add_option("--model", opt->model, "Model file from `ironbag train`")->required();
  cmd->add_option("inputs", opt->inputs, "Frames (.pcd .ply .xyz .txt, 16-bit depth .png), or folders of frames "
                                         "processed in file-name order (or a folder of such folders, "
                                         "e.g. `ironbag dataset scenes` output)")->required();
  cmd->add_flag("--json", opt->json, "One JSON object per frame, with the per-stage times");
  cmd->add_option("--out", opt->out, "Folder for <frame>.scene.pcd (the frame with fields cluster and label) and "
                                     "<frame>.scene.png (a picture coloured by class)");
  cmd->add_option("--config", opt->config, "JSON file with the scene settings (floor, level_max_angle_deg, "
                                           "walls, noise, dbscan, cluster_min_points_per_cell, stacking, "
                                           "fragments, min_object_cells, max_range_m, reject, acceptance, seed; "
                                           "docs/method.md §9)")->check(CLI::ExistingFile);
  cmd->add_option("--up", opt->up, "Up direction in the camera frame (x right, y down, z forward), e.g. 0 -1 0: "
                                   "the floor's normal stays near it")->expected(3)->allow_extra_args(false);
  cmd->add_option("--max-range", opt->max_range_m, "Drop points farther than this from the sensor [m] (0 = keep all)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--no-reject", opt->no_reject, "Turn outlier rejection off (never answer `unknown`)");
  add_acceptance_option(*cmd, opt->acceptance);
  cmd->add_flag("--no-floor", opt->no_floor, "Keep the floor (frames without one)");
  cmd->callback([opt] { run(*opt); });
}

}  // namespace ironbag::cli
