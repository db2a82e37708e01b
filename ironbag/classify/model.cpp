#include "ironbag/classify/model.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "ironbag/classify/features.hpp"

namespace ironbag {
namespace {

/// Chi-squared(K-1) needs K-1 >= 1 degrees of freedom (docs/method.md §8).
constexpr Eigen::Index kMinWords = 2;
/// Largest bound of a signature distance (bag/signature.cpp) a model may have: the encoder
/// computes it in float, and differences of two of them must not overflow (FLT_MAX is 3.4e38).
constexpr double kMaxDistanceBound = 1e37;

/// A bound of every squared distance the signature encoder computes in float for a standardised
/// descriptor (squared length F, so every |x_j| <= sqrt(F)): |offset_k| + 2 sqrt(F) |P_k|, with
/// P = T C^T and offset_k = |c_k|^2 + 2 m^T P_k (docs/method.md §4-6), in absolute values, so that it
/// also bounds every partial sum. Shapes are checked before.
double distance_bound(const Model& m) {
  const Eigen::MatrixXd t = m.whitening.transform.cast<double>().cwiseAbs();
  const Eigen::MatrixXd c = m.codebook.cast<double>().cwiseAbs();
  const Eigen::MatrixXd p = t * c.transpose();  // F x K
  const Eigen::VectorXd mean = m.whitening.mean.cast<double>().cwiseAbs();
  const double root_f = std::sqrt(static_cast<double>(mean.size()));
  double bound = 0.0;
  for (Eigen::Index k = 0; k < p.cols(); ++k)
    bound = std::max(bound, c.row(k).squaredNorm() + 2.0 * mean.dot(p.col(k)) + 2.0 * root_f * p.col(k).norm());
  return bound;
}

std::string check_shapes(const Model& m) {
  const auto classes = static_cast<int>(m.class_names.size());
  const Eigen::Index input = m.whitening.mean.size(), whitened = m.whitening.transform.cols();
  const Eigen::Index words = m.codebook.rows(), n = m.signatures.rows();
  if (input != m.config.iron.dimension())
    return "whitening input dimension " + std::to_string(input) + " differs from the IRON descriptor length " +
           std::to_string(m.config.iron.dimension());
  if (m.whitening.transform.rows() != input) return "whitening transform rows differ from the mean's length";
  if (whitened < 1 || whitened > input) return "whitened dimension must be in [1, input dimension]";
  if (words < kMinWords) return "the code book needs at least " + std::to_string(kMinWords) + " words";
  if (m.codebook.cols() != whitened) return "code book columns differ from the whitened dimension";
  if (n < 1 || m.signatures.cols() != words) return "signatures must be N >= 1 rows of one value per word";
  if (static_cast<Eigen::Index>(m.labels.size()) != n) return "there must be one label per training signature";
  for (const int label : m.labels)
    if (label < 0 || label >= classes) return "label " + std::to_string(label) + " is not a class index";
  if (static_cast<int>(m.gaussians.size()) != classes) return "there must be one gaussian per class";
  for (const ClassGaussian& g : m.gaussians)
    if (g.mean.size() != words || g.inverse_cov.rows() != words || g.inverse_cov.cols() != words)
      return "every class gaussian must have a mean of one value per word and a words x words inverse";
  if (m.config.uses_linear()) {
    const Eigen::Index f = linear_feature_count(m.config);
    if (m.scaler.mean.size() != f || m.scaler.scale.size() != f)
      return "the feature scaler must have " + std::to_string(f) + " values (config.codebook.words + shape features)";
    const Eigen::Index rows = classes + (m.background ? 1 : 0);
    if (m.linear.weights.rows() != rows || m.linear.weights.cols() != f || m.linear.bias.size() != rows)
      return m.background ? "the linear classifier must have one row of weights and one bias per class and one "
                            "for the background"
                          : "the linear classifier must have one row of weights and one bias per class";
  } else if (m.background) {
    return "a background class needs classifier.method \"linear\"";
  }
  if (m.config.uses_neighbour_rejection() && m.rejection_quantiles.size() < 2)
    return "the neighbour rejection needs its quantile table";
  return {};
}

std::string check_values(const Model& m) {
  if (m.class_names.empty()) return "there must be at least one class";
  std::set<std::string> unique;
  for (const std::string& name : m.class_names)
    if (name.empty() || !unique.insert(name).second) return "class names must be non-empty and distinct";
  if (!std::isfinite(m.threshold) || m.threshold < 0.0) return "the threshold must be finite and >= 0";
  if (!std::isfinite(m.recall_distance) || m.recall_distance < 0.0) return "the recall distance must be finite and >= 0";
  if (m.recall_distance > 0.0 && !(m.config.uses_linear() && m.config.classifier.recall > 0.0))
    return "a recall distance needs classifier.method \"linear\" and classifier.recall > 0";
  bool finite = m.whitening.mean.allFinite() && m.whitening.transform.allFinite() && m.codebook.allFinite() &&
                m.signatures.allFinite();
  for (const ClassGaussian& g : m.gaussians) finite = finite && g.mean.allFinite() && g.inverse_cov.allFinite();
  finite = finite && m.scaler.mean.allFinite() && m.scaler.scale.allFinite() && m.linear.weights.allFinite() &&
           m.linear.bias.allFinite() && m.rejection_quantiles.allFinite();
  if (!finite) return "a matrix holds a NaN or an infinity";
  return {};
}

}  // namespace

std::string find_inconsistency(const Model& m) {
  std::string problem = check_values(m);
  if (problem.empty()) problem = check_shapes(m);
  if (problem.empty() && !(distance_bound(m) <= kMaxDistanceBound))
    problem = "the whitening and code book values are so large that signature distances could overflow float";
  return problem;
}

}  // namespace ironbag
