#pragma once
// Classification of one cloud: NDT map -> IRON -> standardise -> whiten -> signature (-> shape
// features) -> kNN vote or linear classifier -> outlier check. A Classifier keeps every buffer between calls, so its hot path does not
// allocate per point.
//
// Threading contract: a Classifier is not thread-safe (its buffers change on every call); give
// each thread its own. Any number of Classifiers may share one const Model (model.hpp) and run at
// once; each gives exactly the results a single thread gets (bit for bit: no stage depends on
// the thread count), which tests/test_threads.cpp checks under ThreadSanitizer. The Python
// module's classify_many does the same with one Classifier per worker thread.
#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ironbag/bag/shape.hpp"
#include "ironbag/bag/signature.hpp"
#include "ironbag/classify/model.hpp"
#include "ironbag/classify/neighbour_index.hpp"
#include "ironbag/classify/novelty.hpp"
#include "ironbag/iron/descriptor.hpp"
#include "ironbag/ndt/ndt_map.hpp"

namespace ironbag {

/// Classifier: the kNN vote (paper) or the linear classifier (Config::classifier).
enum class Stage { Ndt, Descriptors, Standardise, Whiten, Signature, Shape, Classifier, Outlier, Count };
const char* to_string(Stage stage);

struct Classification {
  int label = -1;             ///< class index, or -1 (unknown) when rejected
  int nearest_class = -1;     ///< the classifier's answer, before rejection
  bool rejected = false;      ///< score > threshold or background_rejected (only when rejection is on)
  /// Model::background only: the linear classifier's probability of the background class (the
  /// known classes' `weights` are renormalised to sum to 1 without it), and whether it reaches
  /// classifier.background_probability, which rejects the scan with rejection on.
  double background = 0.0;
  bool background_rejected = false;
  /// Per class (indexed like Model::class_names): the kNN weight ("knn") or the probability
  /// ("linear").
  std::vector<double> weights;
  double d2 = 0.0;            ///< squared Mahalanobis distance to nearest_class's Gaussian (paper V-G)
  /// The statistic the rejection test compares with `threshold`: d2 ("chi_squared") or the
  /// neighbour distance ("neighbour", classify/novelty.hpp).
  double score = 0.0;
  double threshold = 0.0;     ///< the model's rejection threshold
  int cells = 0;              ///< NDT cells of the cloud
  int descriptors = 0;        ///< descriptors used for the signature
  VectorXf signature;         ///< the cloud's signature (K values, sum 1)
  VectorXf shape;             ///< the shape features (bag/shape.hpp), when the model uses them
  std::array<double, static_cast<int>(Stage::Count)> seconds{};  ///< per-stage time (when timed)
};

struct ClassifyOptions {
  bool reject = true;   ///< outlier rejection on
  bool timed = false;   ///< fill Classification::seconds
  /// Compare the score with this instead of the model's threshold (a deployment's own operating
  /// point, e.g. quantile_from_table(model.rejection_quantiles, acceptance): ScenePipeline).
  std::optional<double> threshold = std::nullopt;
  /// Up (gravity's opposite) in the cloud's frame, for the upright shape features
  /// (docs/method.md §10): the floor's normal, an IMU, the camera's pose. None: the camera's -y.
  /// Give the same kind of up as the model's training scans had (io::ScanEntry::up).
  std::optional<Eigen::Vector3d> up = std::nullopt;
};

class Classifier {
 public:
  /// `model` must outlive the classifier and must not change while it lives (it is only read).
  explicit Classifier(const Model& model, IndexKind index = IndexKind::Scan);
  /// Throws InputError when the cloud gives no descriptor (too few points or cells). A Cloud
  /// converts to the span; so do points held elsewhere, without a copy.
  Classification classify(std::span<const Point> cloud, const ClassifyOptions& options = {});
  /// The same from an NDT map built elsewhere with the model's NDT config (a cluster of a
  /// frame's map, docs/method.md §9); its time goes to the descriptor and later stages.
  Classification classify(const NdtMap& map, const ClassifyOptions& options = {});
  /// Classifies a signature computed elsewhere (no timing of the earlier stages). A model with
  /// shape features needs them too: `shape` (ShapeFeatures::size(config.shape) values); otherwise it is
  /// ignored.
  Classification classify_signature(const Eigen::Ref<const VectorXf>& signature, bool reject = true,
                                    const Eigen::Ref<const VectorXf>& shape = VectorXf());
  /// The signature of a cloud (NDT, IRON, standardise, whiten, signature); throws like classify.
  VectorXf signature(std::span<const Point> cloud);
  const Model& model() const { return model_; }

 private:
  void encode_cloud(std::span<const Point> cloud, const ClassifyOptions& options, Classification& result);
  void encode_map(const NdtMap& map, std::size_t points, const ClassifyOptions& options, Classification& result);
  bool uses_shape() const;
  void decide(bool reject, std::optional<double> threshold, Classification& result);
  const Model& model_;
  std::unique_ptr<NeighbourIndex> index_;  ///< "knn" only
  NeighbourDistance novelty_;              ///< outlier.method "neighbour" or classifier.recall only
  std::vector<float> novelty_scratch_;
  VectorXf features_;
  NdtBuilder ndt_;
  IronExtractor iron_;
  ShapeExtractor shape_;
  SignatureEncoder encoder_;
  NdtMap map_;
  Descriptors descriptors_;
  Neighbours neighbours_;
};


}  // namespace ironbag
