// ironbag classify --model MODEL FILE... [--json] [--no-reject] [--remove-floor] [--up X Y Z]
// `weights` are the kNN weights (classifier.method "knn") or the class probabilities ("linear").
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "ironbag/classify/classifier.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/dataset.hpp"
#include "ironbag/classify/model_file.hpp"
#include "ironbag/segment/scene_config.hpp"

namespace ironbag::cli {

namespace {

std::string label_name(const Model& model, const Classification& c) {
  return c.label < 0 ? "unknown" : model.class_names[static_cast<std::size_t>(c.label)];
}

void print_text(const std::string& path, const Model& model, const Classification& c) {
  std::printf("%s\t%s\t", path.c_str(), label_name(model, c).c_str());
  for (std::size_t k = 0; k < c.weights.size(); ++k)
    std::printf("%s%s=%.4f", k ? "," : "", model.class_names[k].c_str(), c.weights[k]);
  if (model.background) std::printf(",background=%.4f", c.background);
  if (model.config.uses_neighbour_rejection())
    std::printf("\tneighbour=%.4f\tthreshold=%.4f%s\n", c.score, c.threshold, c.rejected ? "\trejected" : "");
  else
    std::printf("\td2=%.3f\tthreshold=%.3f%s\n", c.d2, c.threshold, c.rejected ? "\trejected" : "");
}

void print_json(const std::string& path, const Model& model, const Classification& c) {
  nlohmann::json j;
  j["path"] = path;
  j["label"] = label_name(model, c);
  j["nearest_class"] = model.class_names[static_cast<std::size_t>(c.nearest_class)];
  nlohmann::json w = nlohmann::json::object();
  for (std::size_t k = 0; k < c.weights.size(); ++k) w[model.class_names[k]] = c.weights[k];
  j["weights"] = w;
  // The background class's probability; `weights` are the known classes' without it.
  if (model.background) {
    j["background"] = c.background;
    j["background_rejected"] = c.background_rejected;
  }
  j["d2"] = c.d2;
  // The paper's test compares d2 with the threshold; the neighbour test its own score.
  if (model.config.uses_neighbour_rejection()) j["score"] = c.score;
  j["threshold"] = c.threshold;
  j["rejected"] = c.rejected;
  j["cells"] = c.cells;
  j["descriptors"] = c.descriptors;
  std::cout << j.dump() << "\n";
}

}  // namespace

void add_classify(CLI::App& app) {
  struct Options {
    std::string model;
    std::vector<std::string> files;
    bool json = false, no_reject = false, remove_floor = false;
    std::vector<double> up;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("classify", "Classify point clouds (.pcd .ply .xyz .txt, 16-bit depth .png)");
  cmd->add_option("--model", opt->model, "Model file from `ironbag train`")->required();
  cmd->add_option("files", opt->files, "Clouds to classify")->required();
  cmd->add_flag("--json", opt->json, "One JSON object per line");
  cmd->add_flag("--no-reject", opt->no_reject, "Turn outlier rejection off (never answer `unknown`)");
  cmd->add_flag("--remove-floor", opt->remove_floor, "Find the floor with RANSAC and drop it first, as the "
                                                     "training scans were made (the `scene` command's floor removal)");
  cmd->add_option("--up", opt->up, "Up direction in the clouds' frame (x right, y down, z forward) for the upright "
                                   "shape features; default: the floor's normal with --remove-floor, else the "
                                   "up that a manifest.json beside the file gives, else 0 -1 0")
      ->expected(3)->allow_extra_args(false);
  cmd->callback([opt] {
    std::optional<Eigen::Vector3d> given_up;
    if (!opt->up.empty()) given_up = Eigen::Vector3d(opt->up[0], opt->up[1], opt->up[2]);
    if (given_up && !(given_up->norm() > 0.0)) throw CLI::ValidationError("--up", "must be a non-zero vector");
    io::ManifestUps manifest_ups;
    const Model model = load_model(opt->model);
    Classifier classifier(model);
    ClassifyOptions options;
    options.reject = !opt->no_reject;
    int failures = 0;
    for (const std::string& path : opt->files) {
      try {
        Cloud cloud = io::read_cloud(path);
        ClassifyOptions these = options;
        these.up = given_up;
        if (opt->remove_floor) {
          SceneConfig scene;  // the frame pipeline's floor settings and sensor noise
          scene.up = these.up;
          std::optional<Eigen::Vector3d> up;
          const FloorRemovalConfig search = floor_search(scene, up);
          const FloorRemoval floor = find_floor(cloud, search, &scene.noise, up, scene.seed);
          cloud = select(cloud, floor.kept);
          if (!these.up && floor.found) these.up = floor.plane.normal;
        }
        if (!these.up) these.up = manifest_ups.of(path);
        const Classification c = classifier.classify(cloud, these);
        if (opt->json) print_json(path, model, c); else print_text(path, model, c);
      } catch (const InputError& e) {
        std::cerr << "ironbag: error: " << path << ": " << e.what() << "\n";
        ++failures;
      } catch (const Error& e) {
        std::cerr << "ironbag: error: " << e.what() << "\n";
        ++failures;
      }
      std::fflush(stdout);
    }
    if (failures > 0) {
      std::cerr << "ironbag: " << failures << " of " << opt->files.size() << " file(s) could not be classified\n";
      exit_status() = 1;
    }
  });
}

}  // namespace ironbag::cli
