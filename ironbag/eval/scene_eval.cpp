#include "ironbag/eval/scene_eval.hpp"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>

#include "ironbag/core/error.hpp"
#include "ironbag/core/parallel.hpp"
#include "ironbag/eval/scene_picture.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/image.hpp"
#include "ironbag/io/scene_truth.hpp"

namespace ironbag::eval {
namespace {

namespace fs = std::filesystem;
constexpr std::size_t kStages = static_cast<std::size_t>(SceneStage::Count);

// What one frame adds to the figures, keyed by class name (known and unknown alike).
struct FrameOutcome {
  std::map<std::string, SceneClassFigures> by_class;
  std::size_t objects_in_view = 0, split = 0, merged = 0, clusters = 0, false_clusters = 0, unmatched = 0;
  std::array<double, kStages> seconds{};
  double total_seconds = 0;
  std::size_t points = 0;
  std::vector<SceneObjectOutcome> objects;
  std::optional<ScenePicture> picture;
};

// Pixels shared by ground-truth object t and cluster p, and each cluster's background pixels.
struct Overlap {
  std::vector<std::vector<std::size_t>> shared;  // [object][cluster]
  std::vector<std::size_t> background;           // [cluster]
};

Overlap overlap(const io::SceneTruth& truth, const SceneResult& r) {
  Overlap o{std::vector<std::vector<std::size_t>>(truth.objects.size(), std::vector<std::size_t>(r.objects.size(), 0)),
            std::vector<std::size_t>(r.objects.size(), 0)};
  for (std::size_t i = 0; i < r.point_cluster.size(); ++i) {
    const int p = r.point_cluster[i];
    if (p < 0) continue;
    const std::uint16_t label = truth.labels[i];
    if (const io::TruthObject* t = truth.object_of(label)) ++o.shared[static_cast<std::size_t>(t->index)][static_cast<std::size_t>(p)];
    else ++o.background[static_cast<std::size_t>(p)];
  }
  return o;
}

// One-to-one matches at IoU >= min_iou, greedily by IoU: match[t] is a cluster or -1.
std::vector<int> match(const io::SceneTruth& truth, const SceneResult& r, const Overlap& o, double min_iou) {
  struct Candidate {
    double iou;
    std::size_t t, p;
  };
  std::vector<Candidate> candidates;
  for (std::size_t t = 0; t < truth.objects.size(); ++t)
    for (std::size_t p = 0; p < r.objects.size(); ++p) {
      const double inter = static_cast<double>(o.shared[t][p]);
      if (inter == 0) continue;
      const double uni = static_cast<double>(truth.objects[t].visible_pixels + r.objects[p].points.size()) - inter;
      if (inter / uni >= min_iou) candidates.push_back({inter / uni, t, p});
    }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.iou > b.iou || (a.iou == b.iou && (a.t < b.t || (a.t == b.t && a.p < b.p)));
  });
  std::vector<int> object_match(truth.objects.size(), -1);
  std::vector<bool> taken(r.objects.size(), false);
  for (const Candidate& c : candidates) {
    if (object_match[c.t] >= 0 || taken[c.p]) continue;
    object_match[c.t] = static_cast<int>(c.p);
    taken[c.p] = true;
  }
  return object_match;
}

std::string predicted_name(const Model& model, int label) {
  return label < 0 ? std::string("unknown") : model.class_names[static_cast<std::size_t>(label)];
}

ScenePicture pictures_of(const std::string& path, const io::Frame& frame, const io::SceneTruth& truth,
                         const SceneResult& r, const Model& model) {
  ScenePicture picture;
  picture.frame = path;
  picture.predicted_png =
      io::encode_png(scene_picture(frame.points, frame.width, frame.height, r, model.class_names, truth.intrinsics));
  std::vector<int> label(frame.points.size(), SceneResult::kBackground), object(frame.points.size(), -1);
  std::vector<PictureObject> objects;
  auto class_index = [&](const std::string& name) {
    const auto it = std::find(model.class_names.begin(), model.class_names.end(), name);
    return it == model.class_names.end() ? SceneResult::kUnknown : static_cast<int>(it - model.class_names.begin());
  };
  for (const io::TruthObject& t : truth.objects)
    if (t.visible_pixels > 0) objects.push_back({t.index, class_index(t.class_name), t.class_name + " " + std::to_string(t.index)});
  for (std::size_t i = 0; i < truth.labels.size() && i < frame.points.size(); ++i)
    if (const io::TruthObject* t = truth.object_of(truth.labels[i])) {
      label[i] = class_index(t->class_name);
      object[i] = t->index;
    }
  picture.truth_png =
      io::encode_png(label_picture(frame.points, frame.width, frame.height, label, object, objects, truth.intrinsics));
  return picture;
}

FrameOutcome evaluate_frame(ScenePipeline& pipeline, const std::string& path, const SceneEvalOptions& options,
                            bool keep_picture) {
  const io::Frame frame = io::read_frame(path);
  const io::SceneTruth truth = io::read_scene_truth(path);
  if (truth.labels.size() != frame.points.size())
    throw FormatError(io::scene_truth_labels_path(path), "the labels do not match the frame's " +
                                                             std::to_string(frame.points.size()) + " pixels");
  const SceneResult& r = pipeline.process(frame.points);
  const Model& model = pipeline.model();
  FrameOutcome out;
  out.seconds = r.seconds;
  out.total_seconds = r.total_seconds();
  out.points = r.input_points;
  out.clusters = r.objects.size();
  const Overlap o = overlap(truth, r);
  const std::vector<int> object_match = match(truth, r, o, options.min_iou);
  std::vector<int> cluster_match(r.objects.size(), -1);
  for (std::size_t t = 0; t < object_match.size(); ++t)
    if (object_match[t] >= 0) cluster_match[static_cast<std::size_t>(object_match[t])] = static_cast<int>(t);

  auto part = [&](std::size_t t, std::size_t p) {
    const double pixels = static_cast<double>(o.shared[t][p]);
    return pixels >= static_cast<double>(options.min_part_pixels) &&
           pixels >= options.min_part * static_cast<double>(truth.objects[t].visible_pixels);
  };
  std::vector<bool> merged(truth.objects.size(), false);
  for (std::size_t p = 0; p < r.objects.size(); ++p) {
    std::vector<std::size_t> parts;
    for (std::size_t t = 0; t < truth.objects.size(); ++t)
      if (part(t, p)) parts.push_back(t);
    if (parts.size() >= 2)
      for (std::size_t t : parts) merged[t] = true;
    if (2 * o.background[p] > r.objects[p].points.size()) ++out.false_clusters;
    if (cluster_match[p] < 0) ++out.unmatched;
    // Precision: every cluster of a known class.
    const int label = r.objects[p].classification.label;
    if (label < 0) continue;
    const std::string& name = model.class_names[static_cast<std::size_t>(label)];
    SceneClassFigures& f = out.by_class[name];
    f.name = name;
    ++f.clusters;
    if (cluster_match[p] < 0) continue;
    ++f.clusters_matched;
    if (truth.objects[static_cast<std::size_t>(cluster_match[p])].class_name == name) ++f.clusters_matched_right;
  }
  for (std::size_t t = 0; t < truth.objects.size(); ++t) {
    const io::TruthObject& object = truth.objects[t];
    if (object.visible_pixels == 0) continue;
    ++out.objects_in_view;
    std::size_t parts = 0;
    for (std::size_t p = 0; p < r.objects.size(); ++p) parts += part(t, p) ? 1 : 0;
    if (parts >= 2) ++out.split;
    if (merged[t]) ++out.merged;
    SceneObjectOutcome outcome{path, object.class_name, object.instance, object.visible_fraction(),
                               object.visible_pixels, static_cast<int>(parts), merged[t], 0.0, {}};
    if (object_match[t] >= 0) {
      const auto p = static_cast<std::size_t>(object_match[t]);
      const double inter = static_cast<double>(o.shared[t][p]);
      outcome.iou = inter / (static_cast<double>(object.visible_pixels + r.objects[p].points.size()) - inter);
      outcome.called = predicted_name(model, r.objects[p].classification.label);
    }
    out.objects.push_back(outcome);
    if (object.visible_fraction() < options.min_visible_fraction) continue;
    SceneClassFigures& f = out.by_class[object.class_name];
    f.name = object.class_name;
    f.known = object.known;
    ++f.objects;
    if (object_match[t] < 0) continue;
    ++f.found;
    const int label = r.objects[static_cast<std::size_t>(object_match[t])].classification.label;
    if (predicted_name(model, label) == (object.known ? object.class_name : std::string("unknown"))) ++f.found_right;
  }
  if (keep_picture) out.picture = pictures_of(path, frame, truth, r, model);
  return out;
}

}  // namespace

std::vector<std::string> scene_frames(const std::string& dir) {
  std::vector<std::string> frames;
  std::error_code ec;
  for (const auto& scene : fs::directory_iterator(dir, ec)) {
    if (!scene.is_directory() || scene.path().filename().string().rfind("scene-", 0) != 0) continue;
    for (const auto& file : fs::directory_iterator(scene.path(), ec))
      if (file.is_regular_file() && file.path().extension() == ".png") frames.push_back(file.path().string());
  }
  if (ec) throw IoError(dir, "cannot list the scenes: " + ec.message());
  if (frames.empty()) throw IoError(dir, "holds no scene-*/frame-*.png (render some with `ironbag dataset scenes`)");
  std::sort(frames.begin(), frames.end());
  return frames;
}

SceneEvalResult evaluate_scenes(const Model& model, const SceneConfig& config, const std::vector<std::string>& frames,
                                const SceneEvalOptions& options, const SceneEvalProgress& progress) {
  std::vector<FrameOutcome> outcomes(frames.size());
  tbb::enumerable_thread_specific<std::unique_ptr<ScenePipeline>> pipelines;
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  with_threads(options.threads, [&] {
    for_each_block(frames.size(), 1, [&](std::size_t, std::size_t begin, std::size_t end) {
      std::unique_ptr<ScenePipeline>& pipeline = pipelines.local();
      if (!pipeline) pipeline = std::make_unique<ScenePipeline>(model, config);
      for (std::size_t i = begin; i < end; ++i)
        outcomes[i] = evaluate_frame(*pipeline, frames[i], options, i < options.pictures);
      const std::size_t n = done += end - begin;
      if (progress) {
        const std::lock_guard lock(progress_mutex);
        progress(n, frames.size());
      }
    });
  });
  // Summed in frame order, so the figures never depend on the thread count.
  SceneEvalResult result;
  result.frames = frames.size();
  std::map<std::string, SceneClassFigures> by_class;
  std::vector<double> totals;
  for (FrameOutcome& o : outcomes) {
    for (const auto& [name, f] : o.by_class) {
      SceneClassFigures& sum = by_class[name];
      sum.name = name;
      sum.known = f.known && std::find(model.class_names.begin(), model.class_names.end(), name) != model.class_names.end();
      sum.objects += f.objects, sum.found += f.found, sum.found_right += f.found_right;
      sum.clusters += f.clusters, sum.clusters_matched += f.clusters_matched;
      sum.clusters_matched_right += f.clusters_matched_right;
    }
    result.objects_in_view += o.objects_in_view, result.split += o.split, result.merged += o.merged;
    result.clusters += o.clusters, result.false_clusters += o.false_clusters, result.unmatched_clusters += o.unmatched;
    for (std::size_t s = 0; s < kStages; ++s) result.mean_stage_seconds[s] += o.seconds[s];
    totals.push_back(o.total_seconds);
    result.mean_points += static_cast<double>(o.points);
    result.objects.insert(result.objects.end(), o.objects.begin(), o.objects.end());
    if (o.picture) result.pictures.push_back(std::move(*o.picture));
  }
  for (const std::string& name : model.class_names) {  // known classes first, in the model's order
    SceneClassFigures f = by_class.count(name) ? by_class[name] : SceneClassFigures{};
    f.name = name;
    f.known = true;
    result.classes.push_back(f);
    by_class.erase(name);
  }
  for (auto& [name, f] : by_class) {
    f.known = false;
    result.classes.push_back(f);
  }
  if (!totals.empty()) {
    const double n = static_cast<double>(totals.size());
    for (double& s : result.mean_stage_seconds) s /= n;
    result.mean_points /= n;
    for (double t : totals) result.mean_seconds += t / n;
    std::sort(totals.begin(), totals.end());
    result.median_seconds = totals[totals.size() / 2];
    result.max_seconds = totals.back();
  }
  return result;
}

}  // namespace ironbag::eval
