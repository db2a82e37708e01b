#pragma once
// Everything training produces.
//
// Threading contract: a Model is a plain value with no hidden state (no caches, no lazy
// members), so any number of threads may read one Model at once, e.g. through one Classifier or
// ScenePipeline each (classifier.hpp, segment/scene.hpp), as long as no thread modifies or
// destroys it meanwhile. tests/test_threads.cpp checks this under ThreadSanitizer
// (docs/reliability.md).
#include <string>
#include <vector>

#include "ironbag/bag/whitening.hpp"
#include "ironbag/classify/linear.hpp"
#include "ironbag/classify/outlier.hpp"
#include "ironbag/core/config.hpp"
#include "ironbag/core/types.hpp"

namespace ironbag {

struct Model {
  Config config;                        ///< the parameters the model was trained with
  std::vector<std::string> class_names;
  Whitening whitening;
  RowMatrixf codebook;                  ///< K x whitened dim
  RowMatrixf signatures;                ///< N x K training signatures
  std::vector<int> labels;              ///< N class indices
  std::vector<ClassGaussian> gaussians; ///< one per class
  /// The rejection threshold: the chi-squared(K-1) quantile at config.outlier.p
  /// ("chi_squared"), or the neighbour distance that accepts config.outlier.acceptance of the
  /// held-out training objects' scans ("neighbour").
  double threshold = 0.0;
  // classifier.method "linear" (classify/linear.hpp); empty otherwise.
  FeatureScaler scaler;                 ///< K Hellinger values, then the shape features (if on)
  LinearModel linear;
  /// The linear classifier has one more class after the known ones: the background, things of
  /// no class it was trained on (train()'s `background`); a scan it finds likely enough is
  /// rejected as unknown (ClassifierConfig::background_probability).
  bool background = false;
  /// outlier.method "neighbour": the quantiles at 0, 0.01, ..., 1 of the training scans'
  /// leave-object-out scores (classify/novelty.hpp), so that eval can read the threshold at
  /// other acceptance values off the model. Empty otherwise.
  VectorXf rejection_quantiles;
  /// classifier.recall > 0: the recall distance (ClassifierConfig::recall); 0: no recall.
  double recall_distance = 0.0;
};

/// Empty when the parts of `model` fit together (dimensions, labels, one Gaussian per class,
/// finite values, distinct class names), else what is wrong. Saving and loading check it.
std::string find_inconsistency(const Model& model);

}  // namespace ironbag
