#include "ironbag/classify/classifier.hpp"

#include <chrono>

#include "ironbag/bag/shape.hpp"
#include "ironbag/bag/standardise.hpp"
#include "ironbag/classify/features.hpp"
#include "ironbag/classify/knn.hpp"
#include "ironbag/core/error.hpp"

namespace ironbag {

namespace {

using Clock = std::chrono::steady_clock;

// Stage timer: adds the time since the last mark to the stage's slot, when timing is on.
class StageClock {
 public:
  StageClock(bool on, Classification& result) : on_(on), result_(result), last_(on ? Clock::now() : Clock::time_point{}) {}
  void mark(Stage stage) {
    if (!on_) return;
    const auto now = Clock::now();
    result_.seconds[static_cast<std::size_t>(stage)] += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

 private:
  bool on_;
  Classification& result_;
  Clock::time_point last_;
};

}  // namespace

const char* to_string(Stage stage) {
  switch (stage) {
    case Stage::Ndt: return "ndt_map";
    case Stage::Descriptors: return "descriptors";
    case Stage::Standardise: return "standardise";
    case Stage::Whiten: return "whiten";
    case Stage::Signature: return "signature";
    case Stage::Shape: return "shape";
    case Stage::Classifier: return "classifier";
    case Stage::Outlier: return "outlier_check";
    case Stage::Count: break;
  }
  return "?";
}

Classifier::Classifier(const Model& model, IndexKind index)
    : model_(model),
      index_(model.config.uses_linear() ? nullptr : make_index(model.signatures, index)),
      ndt_(model.config.ndt),
      iron_(model.config.iron),
      shape_(model.config.shape),
      encoder_(model.whitening, model.codebook, model.config.signature) {
  if (model.config.uses_neighbour_rejection() || model.recall_distance > 0)
    novelty_ = NeighbourDistance(model.signatures, model.labels, static_cast<int>(model.class_names.size()));
}

bool Classifier::uses_shape() const { return model_.config.uses_linear() && model_.config.shape.enabled; }

// NDT map, IRON, standardise, whiten + signature (paper V-A..V-E) into result; times each stage
// when `timed`. Throws InputError when the cloud gives no descriptor.
void Classifier::encode_cloud(std::span<const Point> cloud, const ClassifyOptions& options, Classification& result) {
  StageClock clock(options.timed, result);
  ndt_.build(cloud, map_);
  clock.mark(Stage::Ndt);
  encode_map(map_, cloud.size(), options, result);
}

// IRON, standardise, whiten + signature (paper V-B..V-E) of a map, and its shape features
// (docs/method.md §10) when the model uses them.
void Classifier::encode_map(const NdtMap& map, std::size_t points, const ClassifyOptions& options,
                            Classification& result) {
  StageClock clock(options.timed, result);
  iron_.compute(map, descriptors_);
  clock.mark(Stage::Descriptors);
  result.cells = static_cast<int>(map.cells.size());
  result.descriptors = descriptors_.rows();
  if (descriptors_.rows() == 0)
    throw InputError("the cloud gives no IRON descriptor (" + std::to_string(points) + " points, " +
                     std::to_string(map.cells.size()) + " NDT cells): too few points or too small an object");
  standardise_rows(descriptors_.values);
  clock.mark(Stage::Standardise);
  // The whitening is folded into the encoder's code book (bag/signature.cpp): no product of
  // its own, so the whiten stage is empty and its time is part of the signature's.
  clock.mark(Stage::Whiten);
  result.signature.resize(encoder_.words());
  encoder_.encode(descriptors_.values, result.signature);
  clock.mark(Stage::Signature);
  if (uses_shape()) {
    result.shape.resize(ShapeFeatures::size(model_.config.shape));
    shape_.compute(map, descriptors_.rows(), result.shape, options.up);
  }
  clock.mark(Stage::Shape);
}

Classification Classifier::classify(std::span<const Point> cloud, const ClassifyOptions& options) {
  Classification result;
  encode_cloud(cloud, options, result);
  decide(options.reject, options.threshold, result);
  return result;
}

Classification Classifier::classify(const NdtMap& map, const ClassifyOptions& options) {
  if (map.cell_size_m != model_.config.ndt.cell_size_m)
    throw InputError("the NDT map has cells of " + std::to_string(map.cell_size_m) + " m, the model " +
                     std::to_string(model_.config.ndt.cell_size_m) + " m");
  Classification result;
  std::size_t points = 0;
  for (const NdtCell& cell : map.cells) points += static_cast<std::size_t>(cell.points);
  encode_map(map, points, options, result);
  decide(options.reject, options.threshold, result);
  return result;
}

Classification Classifier::classify_signature(const Eigen::Ref<const VectorXf>& signature, bool reject,
                                              const Eigen::Ref<const VectorXf>& shape) {
  Classification result;
  result.signature = signature;
  if (uses_shape()) {
    if (shape.size() != ShapeFeatures::size(model_.config.shape))
      throw InputError("this model classifies with shape features: classify_signature needs them");
    result.shape = shape;
  }
  decide(reject, std::nullopt, result);
  return result;
}

// kNN vote (paper V-F) or the linear classifier, then the outlier check (paper V-G, or the
// neighbour distance of classify/novelty.hpp); times both stages.
void Classifier::decide(bool reject, std::optional<double> threshold, Classification& result) {
  const VectorXf& signature = result.signature;
  const auto t0 = Clock::now();
  if (model_.config.uses_linear()) {
    features_.resize(linear_feature_count(model_.config));
    assemble_features(signature, result.shape, model_.config, features_);
    features_ = (features_ - model_.scaler.mean).cwiseProduct(model_.scaler.scale);
    result.nearest_class = linear_predict(model_.linear, features_, result.weights);
    if (model_.background) {  // the last class: the most probable known one answers, weights renormalised
      result.background = result.weights.back();
      result.weights.pop_back();
      const double known = 1.0 - result.background;
      result.nearest_class = 0;
      for (std::size_t c = 0; c < result.weights.size(); ++c) {
        result.weights[c] = known > 0.0 ? result.weights[c] / known : 1.0 / static_cast<double>(result.weights.size());
        if (result.weights[c] > result.weights[static_cast<std::size_t>(result.nearest_class)])
          result.nearest_class = static_cast<int>(c);
      }
    }
  } else {
    index_->query(signature, model_.config.knn.neighbours + 1, neighbours_);
    result.weights.assign(model_.class_names.size(), 0.0);
    result.nearest_class = weighted_vote(neighbours_, model_.labels, model_.config.knn, result.weights);
  }
  if (model_.recall_distance > 0)  // a training object seen again (docs/method.md §10)
    if (const auto seen = novelty_.nearest_within(signature, model_.recall_distance, novelty_scratch_))
      result.nearest_class = seen->first;
  const auto t1 = Clock::now();
  result.d2 = mahalanobis_sq(model_.gaussians[static_cast<std::size_t>(result.nearest_class)], signature);
  result.score = model_.config.uses_neighbour_rejection()
                     ? novelty_.distance(signature, result.nearest_class, model_.config.outlier.neighbour_rank,
                                         novelty_scratch_)
                     : result.d2;
  result.threshold = threshold.value_or(model_.threshold);
  result.background_rejected = model_.background && result.background >= model_.config.classifier.background_probability;
  result.rejected = reject && (result.score > result.threshold || result.background_rejected);
  result.label = result.rejected ? -1 : result.nearest_class;
  const auto t2 = Clock::now();
  result.seconds[static_cast<std::size_t>(Stage::Classifier)] = std::chrono::duration<double>(t1 - t0).count();
  result.seconds[static_cast<std::size_t>(Stage::Outlier)] = std::chrono::duration<double>(t2 - t1).count();
}

VectorXf Classifier::signature(std::span<const Point> cloud) {
  Classification result;
  encode_cloud(cloud, ClassifyOptions{}, result);
  return result.signature;
}

}  // namespace ironbag
