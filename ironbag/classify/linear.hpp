#pragma once
// A linear classifier on the scan's features (classifier.method "linear", docs/evaluation.md
// "Objects never seen in training"): multinomial logistic regression with an L2 penalty,
//   minimise (1/N) sum_i -log softmax(W x_i + b)_{y_i} + (l2 / 2) |W|^2   (b unpenalised),
// fitted by L-BFGS. The features are the Hellinger map of the signature (sqrt of each value,
// under which the Euclidean distance is the Hellinger distance between histograms) and the
// shape features (bag/shape.hpp), each standardised over the training scans.
// Why not the paper's kNN: the kNN answers with the training scans most like the query, and
// thousands of near-identical frames of one object then speak for the class; a linear model
// has to find directions shared by the class's objects, which is what a new object needs.
#include <vector>

#include "ironbag/core/config.hpp"
#include "ironbag/core/types.hpp"

namespace ironbag {

/// Per-feature standardisation: x' = (x - mean) * scale, scale = 1 / standard deviation (1
/// where a feature does not vary).
struct FeatureScaler {
  VectorXf mean;
  VectorXf scale;
  int size() const { return static_cast<int>(mean.size()); }
};

/// Mean and 1 / standard deviation of every column of `samples` (at least one row).
FeatureScaler fit_feature_scaler(const RowMatrixf& samples);

/// Standardises every row of `samples` in place.
void apply_feature_scaler(const FeatureScaler& scaler, RowMatrixf& samples);

struct LinearModel {
  RowMatrixf weights;  ///< classes x features
  VectorXf bias;       ///< classes
  int classes() const { return static_cast<int>(weights.rows()); }
  int features() const { return static_cast<int>(weights.cols()); }
};

struct LinearFitReport {
  int iterations = 0;
  bool converged = false;
  double loss = 0.0;  ///< the objective at the end
};

/// Fits the model to the rows of `samples` (already standardised) with labels in [0, classes).
/// `weights` (one per sample, empty: 1 each) make the loss their weighted mean: a weight of 2
/// counts a sample twice. Deterministic. Throws InputError for mismatched sizes, labels out of
/// range, or negative weights.
LinearModel fit_logistic(const RowMatrixf& samples, const std::vector<int>& labels, int classes,
                         const ClassifierConfig& config, LinearFitReport* report = nullptr,
                         const std::vector<double>& weights = {});

/// Class probabilities softmax(W x + b) of one standardised feature vector into `probabilities`
/// (resized); returns the most probable class (the lowest index on a tie).
int linear_predict(const LinearModel& model, const Eigen::Ref<const VectorXf>& features,
                   std::vector<double>& probabilities);

}  // namespace ironbag
