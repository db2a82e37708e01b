#pragma once
// Rejection by the distance to the training scans of the predicted class (outlier.method
// "neighbour", docs/method.md §10).
//   score(s, c) = the Hellinger distance |sqrt(s) - sqrt(t)| from signature s to its k-th
//                 nearest training signature t of class c (k = outlier.neighbour_rank).
// A scan is rejected when its score exceeds one threshold, which training calibrates leave
// object out: every training scan is scored against the training scans of its class that show
// other objects, and the threshold is the quantile at outlier.acceptance of these scores. So
// the test expects what a new object of a known class looks like, not a training frame again
// (the paper's class Gaussians are fitted to the training frames themselves and reject most
// new objects of a known class). The rank k makes the score a local density: one odd training
// frame close by does not accept a scan.
#include <optional>
#include <utility>
#include <vector>

#include "ironbag/core/types.hpp"

namespace ironbag {

/// The training signatures in the Hellinger map, grouped by class, for the score above.
/// Immutable after construction; distance() may be called from many threads, each with its own
/// scratch.
class NeighbourDistance {
 public:
  NeighbourDistance() = default;
  NeighbourDistance(const RowMatrixf& signatures, const std::vector<int>& labels, int classes);
  /// score(signature, c) with rank k (clamped to the class's scan count). `scratch` is reused.
  double distance(const Eigen::Ref<const VectorXf>& signature, int c, int rank, std::vector<float>& scratch) const;
  /// The nearest training signature of any class: its class and its distance (class -1 and
  /// infinity when there is none).
  std::pair<int, double> nearest(const Eigen::Ref<const VectorXf>& signature, std::vector<float>& scratch) const;
  /// nearest() when it is closer than `radius`, else nothing; the same class and distance, at a
  /// fraction of the cost: a projection onto the training signatures' kProjection principal
  /// directions can only shorten a distance, so only the signatures whose projection lies within
  /// the radius are measured in full (an exact pre-filter; classifier.recall).
  std::optional<std::pair<int, double>> nearest_within(const Eigen::Ref<const VectorXf>& signature, double radius,
                                                       std::vector<float>& scratch) const;
  static constexpr int kProjection = 8;

 private:
  int class_of(Eigen::Index column) const;
  RowMatrixf columns_;               ///< sqrt of every training signature, one per column, ordered by class
  RowMatrixf basis_;                 ///< kProjection x K: the principal directions of the columns (orthonormal rows)
  RowMatrixf projected_;             ///< kProjection x N: basis_ * columns_
  std::vector<Eigen::Index> start_;  ///< columns of class c: [start_[c], start_[c + 1])
};

/// The leave-object-out scores of every training signature: the distance to its k-th nearest
/// training signature of the same class among those of other objects (`objects` holds an id
/// per signature). NaN where the class holds no other object. Deterministic; parallel.
std::vector<double> leave_object_out_scores(const RowMatrixf& signatures, const std::vector<int>& labels,
                                            const std::vector<int>& objects, int classes, int rank);
/// The same at several ranks from one pass over the pairs: element r is the scores at ranks[r].
std::vector<std::vector<double>> leave_object_out_scores(const RowMatrixf& signatures, const std::vector<int>& labels,
                                                         const std::vector<int>& objects, int classes,
                                                         const std::vector<int>& ranks);

/// Quantile q in [0, 1] of the finite values (linear interpolation between order statistics,
/// as numpy's default). Throws InputError when there is none.
double quantile(std::vector<double> values, double q);

/// The quantiles at 0, 1/(points-1), ..., 1 of the finite values: the calibration curve a model
/// keeps so that other acceptance values can be read off without training again.
VectorXf quantile_table(const std::vector<double>& values, int points);

/// Quantile q read off a table of quantile_table (linear between its points).
double quantile_from_table(const VectorXf& table, double q);

}  // namespace ironbag
