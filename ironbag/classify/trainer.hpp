#pragma once
// One-call training (two-level API: the stages are usable alone too, see ndt/, iron/, bag/).
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ironbag/bag/codebook.hpp"
#include "ironbag/classify/linear.hpp"
#include "ironbag/classify/model.hpp"

namespace ironbag {

/// Where training clouds come from. cloud(i) may be called from several threads at once and
/// must be thread-safe; each index is asked for once, or twice when the linear classifier also
/// learns translated or cut copies (ClassifierConfig::grid_copies > 1 or cut_copies > 0: they are
/// read again, not kept).
class TrainingSource {
 public:
  virtual ~TrainingSource() = default;
  virtual std::size_t size() const = 0;
  virtual int label(std::size_t i) const = 0;
  virtual Cloud cloud(std::size_t i) const = 0;
  /// Name of sample i for error messages (a path, say).
  virtual std::string name(std::size_t i) const { return "sample " + std::to_string(i); }
  /// The physical object sample i shows (scans of one object share it). The "neighbour"
  /// rejection calibrates on held-out objects (classify/novelty.hpp); empty (the default) makes
  /// every sample its own object, which calibrates on held-out scans instead and so expects
  /// new objects to look like the training ones.
  virtual std::string object(std::size_t) const { return {}; }
  /// Up (gravity's opposite) in sample i's frame, for the upright shape features; none (the
  /// default): the camera's -y (ClassifyOptions::up).
  virtual std::optional<Eigen::Vector3d> up(std::size_t) const { return std::nullopt; }
};

/// A source over clouds held in memory; `objects` (one name per cloud) is optional.
class InMemorySource : public TrainingSource {
 public:
  InMemorySource(const std::vector<Cloud>& clouds, const std::vector<int>& labels,
                 const std::vector<std::string>* objects = nullptr);
  std::size_t size() const override { return clouds_.size(); }
  int label(std::size_t i) const override { return labels_[i]; }
  Cloud cloud(std::size_t i) const override { return clouds_[i]; }
  std::string object(std::size_t i) const override { return objects_ ? (*objects_)[i] : std::string(); }

 private:
  const std::vector<Cloud>& clouds_;
  const std::vector<int>& labels_;
  const std::vector<std::string>* objects_;
};

/// Copies: the translated and cut copies of ClassifierConfig::grid_copies and cut_copies (done and
/// total in clouds).
/// Background: the background clouds, then their copies, described (done and total over both passes).
enum class TrainStage { Read, Descriptors, Whitening, KMeans, Signatures, Copies, Background, Classifier, Outliers };
const char* to_string(TrainStage stage);

/// A progress event: stage, work done so far and total (for KMeans: iteration and max).
struct TrainProgress {
  TrainStage stage;
  std::size_t done = 0, total = 0;
  double changed_fraction = 0.0;  ///< KMeans only: share of descriptors that changed word
};

struct TrainOptions {
  int threads = 0;  ///< 0 = all cores
  std::function<void(const TrainProgress&)> progress;  ///< called from the calling thread only
};

struct TrainReport {
  std::size_t clouds = 0;
  std::size_t skipped_clouds = 0;            ///< clouds that gave no descriptor at all
  std::vector<std::string> skipped_names;
  std::size_t descriptors = 0;
  std::vector<std::size_t> clouds_per_class;
  int whitened_dim = 0;
  KMeansReport kmeans;
  LinearFitReport linear;             ///< classifier.method "linear" only
  std::size_t objects = 0;            ///< distinct objects among the used clouds
  std::size_t grid_copy_clouds = 0;   ///< translated copies the linear fit learned too (classifier.grid_copies)
  std::size_t cut_copy_clouds = 0;    ///< copies with one side cut away it learned too (classifier.cut_copies)
  std::size_t background_clouds = 0;  ///< background clouds the linear fit learned (train()'s `background`)
  std::size_t skipped_background = 0; ///< background clouds that gave no descriptor
  /// Wall time per stage in seconds: descriptors (read + NDT + IRON + shape), whitening, kmeans,
  /// signatures, classifier (the linear fit), outliers (Gaussians and the rejection threshold);
  /// and the total.
  double seconds_descriptors = 0, seconds_whitening = 0, seconds_kmeans = 0, seconds_signatures = 0,
         seconds_classifier = 0, seconds_outliers = 0, seconds_total = 0;
};

/// Trains a model on every cloud of `source`. `class_names[label]` names each label. Throws
/// InputError (naming the sample) when a cloud cannot be used at all for lack of points, and
/// when a class ends with fewer than two usable clouds; ConfigError for a bad config.
///
/// `background` (optional, classifier.method "linear" only): clouds of things that belong to
/// no class (their labels are ignored). The linear fit learns them as one more class, weighted
/// by classifier.background_weight, and the model rejects a scan it finds likely enough to be
/// one of them (Model::background, docs/method.md §10). They stay out of everything else: the
/// whitening, the code book, the stored signatures, the rejection's calibration and the recall,
/// so the known classes' model is the one trained without them, but for the linear fit.
Model train(const TrainingSource& source, const std::vector<std::string>& class_names, const Config& config,
            const TrainOptions& options = {}, TrainReport* report = nullptr,
            const TrainingSource* background = nullptr);

}  // namespace ironbag
