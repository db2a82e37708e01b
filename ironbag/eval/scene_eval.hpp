#pragma once
// Evaluation of the frame pipeline (segment/scene.hpp) on rendered scenes with ground truth
// (io/scene_truth.hpp, docs/sim.md "Scenes"): every frame is processed as `ironbag scene` does,
// its objects are matched to the ground-truth objects by shared pixels, and the matches give per
// class how often an object was found, and found and classified right; objects split into
// several clusters or merged with another; clusters of floor, wall or nothing; time per stage.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "ironbag/classify/model.hpp"
#include "ironbag/segment/scene.hpp"

namespace ironbag::eval {

struct SceneEvalOptions {
  double min_iou = 0.5;           ///< a cluster and an object match at this intersection over union
  /// Recall counts the objects at least this visible (visible / unoccluded pixels): "people at
  /// least half visible". Precision counts every cluster.
  double min_visible_fraction = 0.5;
  /// A cluster holding at least this share of an object's pixels takes part of it: two such
  /// clusters split the object, one such cluster of two objects merges them.
  double min_part = 0.1;
  int min_part_pixels = 50;       ///< ... and at least this many pixels
  int threads = 1;                ///< frames in parallel (each on one core; 0 = all cores)
  std::size_t pictures = 6;       ///< frames kept as pictures (the first ones)
};

/// The figures of one class (a known class of the model, or an unknown class of the scenes).
struct SceneClassFigures {
  std::string name;
  bool known = true;
  std::size_t objects = 0;        ///< ground-truth objects in view at least min_visible_fraction
  std::size_t found = 0;          ///< ... matched by a cluster
  std::size_t found_right = 0;    ///< ... matched by a cluster of this class (unknown classes: "unknown")
  std::size_t clusters = 0;       ///< clusters called this class (known classes)
  std::size_t clusters_matched = 0;        ///< ... that matched an object of any class
  std::size_t clusters_matched_right = 0;  ///< ... that matched an object of this class
  double recall_found() const { return objects ? static_cast<double>(found) / objects : 0.0; }
  double recall_right() const { return objects ? static_cast<double>(found_right) / objects : 0.0; }
  double precision_found() const { return clusters ? static_cast<double>(clusters_matched) / clusters : 0.0; }
  double precision_right() const { return clusters ? static_cast<double>(clusters_matched_right) / clusters : 0.0; }
};

/// What became of one ground-truth object in view.
struct SceneObjectOutcome {
  std::string frame, class_name, instance;
  double visible_fraction = 0;
  std::size_t visible_pixels = 0;
  int parts = 0;                  ///< clusters holding a part of it (see SceneEvalOptions::min_part)
  bool merged = false;
  double iou = 0;                 ///< with its matched cluster; 0 when none matched
  std::string called;             ///< the matched cluster's class ("unknown"), empty when none
};

/// One frame's picture pair: clusters coloured by predicted class, objects by true class.
struct ScenePicture {
  std::string frame;
  std::string predicted_png, truth_png;  ///< PNG file bytes
};

struct SceneEvalResult {
  std::vector<SceneClassFigures> classes;  ///< the model's classes, then the unknown classes seen
  std::size_t frames = 0;
  std::size_t objects_in_view = 0;  ///< ground-truth objects with a visible pixel
  std::size_t split = 0;            ///< objects whose pixels two or more clusters take part of
  std::size_t merged = 0;           ///< objects that share a cluster with another object
  std::size_t clusters = 0;         ///< objects the pipeline found
  std::size_t false_clusters = 0;   ///< clusters mostly of floor, wall or pixels of no object
  std::size_t unmatched_clusters = 0;  ///< clusters that match no object
  /// Per stage: the mean time per frame [s]; total: mean, median and largest.
  std::array<double, static_cast<int>(SceneStage::Count)> mean_stage_seconds{};
  double mean_seconds = 0, median_seconds = 0, max_seconds = 0;
  double mean_points = 0;           ///< input points (pixels) per frame
  std::vector<SceneObjectOutcome> objects;  ///< every object in view, by frame
  std::vector<ScenePicture> pictures;
};

/// Progress: frames done of total.
using SceneEvalProgress = std::function<void(std::size_t done, std::size_t total)>;

/// The frames of a scenes folder (DIR/scene-*/frame-*.png, in name order). Throws IoError when
/// `dir` holds none.
std::vector<std::string> scene_frames(const std::string& dir);

/// Processes every frame with a pipeline of `config` over `model` and compares with its truth.
/// Throws IoError/FormatError naming a frame or truth file that cannot be read.
SceneEvalResult evaluate_scenes(const Model& model, const SceneConfig& config, const std::vector<std::string>& frames,
                                const SceneEvalOptions& options = {}, const SceneEvalProgress& progress = {});

/// The figures as JSON text, and as a self-contained HTML page (pictures embedded).
std::string scene_eval_json(const SceneEvalResult& result, const SceneEvalOptions& options);
std::string scene_eval_html(const SceneEvalResult& result, const SceneEvalOptions& options, const std::string& title);

}  // namespace ironbag::eval
