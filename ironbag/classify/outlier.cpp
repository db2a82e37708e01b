#include "ironbag/classify/outlier.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>

#include "ironbag/core/error.hpp"

namespace ironbag {

namespace {

// Projector onto the sum-zero subspace, where centred signatures live (they sum to one).
Eigen::MatrixXd sum_zero_projector(Eigen::Index k) {
  return Eigen::MatrixXd::Identity(k, k) - Eigen::MatrixXd::Constant(k, k, 1.0 / static_cast<double>(k));
}

// (1 - a) S + a mu P with mu = tr(S) / (K - 1): shrinks toward a sphere within the subspace.
Eigen::MatrixXd shrink(const Eigen::MatrixXd& cov, double alpha) {
  if (alpha <= 0.0) return cov;
  const Eigen::Index k = cov.rows();
  const double mu = cov.trace() / static_cast<double>(k - 1);
  return (1.0 - alpha) * cov + alpha * mu * sum_zero_projector(k);
}

// Ledoit & Wolf (2004) shrinkage intensity toward mu P, computed over the class's signatures:
// a = min(1, b^2 / d^2), b^2 = (1/n^2) sum_i |x_i x_i^T - S|_F^2, d^2 = |S - mu P|_F^2.
double ledoit_wolf_alpha(const RowMatrixf& signatures, const std::vector<int>& labels, std::size_t c,
                         const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov) {
  const Eigen::Index k = cov.rows();
  const double mu = cov.trace() / static_cast<double>(k - 1);
  const double s_norm_sq = cov.squaredNorm();
  const double d_sq = s_norm_sq - mu * mu * static_cast<double>(k - 1);
  if (!(d_sq > 0.0)) return 1.0;
  double b_sum = 0.0;
  long long n = 0;
  for (Eigen::Index i = 0; i < signatures.rows(); ++i) {
    if (static_cast<std::size_t>(labels[static_cast<std::size_t>(i)]) != c) continue;
    const Eigen::VectorXd x = signatures.row(i).transpose().cast<double>() - mean;
    const double xx = x.squaredNorm();
    b_sum += xx * xx - 2.0 * x.dot(cov * x) + s_norm_sq;
    ++n;
  }
  const double b_sq = b_sum / (static_cast<double>(n) * static_cast<double>(n));
  return std::clamp(b_sq / d_sq, 0.0, 1.0);
}

ClassGaussian pseudo_inverse_gaussian(const Eigen::MatrixXd& cov, const Eigen::VectorXd& mean, const OutlierConfig& config) {
  // Signatures sum to one, so Sigma lives on the sum-zero subspace (rank <= K-1, docs/method.md §8).
  // Invert it there: B is an orthonormal basis of that subspace (the Householder reflection of
  // the all-ones direction), Sigma^+ = B (B^T Sigma B)^+ B^T. This drops the all-ones direction
  // exactly, even where rounding leaves it a tiny positive variance.
  const Eigen::Index k = cov.rows();
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(Eigen::MatrixXd::Ones(k, 1));
  const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(k, k);
  const Eigen::MatrixXd b = q.rightCols(k - 1);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(b.transpose() * cov * b);
  const Eigen::VectorXd& l = solver.eigenvalues();
  const double cut = config.relative_eigenvalue_floor * l.maxCoeff();
  Eigen::VectorXd inv_l = Eigen::VectorXd::Zero(k - 1);
  for (Eigen::Index j = 0; j < k - 1; ++j)
    if (l(j) > cut && l(j) > 0.0) inv_l(j) = 1.0 / l(j);
  const Eigen::MatrixXd u = b * solver.eigenvectors();
  ClassGaussian g;
  g.mean = mean.cast<float>();
  g.inverse_cov = (u * inv_l.asDiagonal() * u.transpose()).cast<float>();
  return g;
}

}  // namespace

double chi_squared_quantile(int dof, double p) {
  if (dof < 1) throw ConfigError("chi-squared needs at least one degree of freedom");
  if (!(p > 0.0 && p < 1.0)) throw ConfigError("outlier.p must lie in (0, 1)");
  return boost::math::quantile(boost::math::chi_squared_distribution<double>(dof), p);
}

double rejection_threshold(int words, double p) { return chi_squared_quantile(words - 1, p); }

std::vector<ClassGaussian> fit_class_gaussians(const RowMatrixf& signatures, const std::vector<int>& labels,
                                               int classes, const OutlierConfig& config) {
  const Eigen::Index k = signatures.cols();
  std::vector<Eigen::VectorXd> sum(static_cast<std::size_t>(classes), Eigen::VectorXd::Zero(k));
  std::vector<Eigen::MatrixXd> outer(static_cast<std::size_t>(classes), Eigen::MatrixXd::Zero(k, k));
  std::vector<long long> count(static_cast<std::size_t>(classes), 0);
  if (labels.size() != static_cast<std::size_t>(signatures.rows()))
    throw InputError("fit_class_gaussians: " + std::to_string(labels.size()) + " labels for " +
                     std::to_string(signatures.rows()) + " signatures");
  if (k < 2) throw InputError("fit_class_gaussians: signatures need at least 2 values");
  for (Eigen::Index i = 0; i < signatures.rows(); ++i) {
    const int label = labels[static_cast<std::size_t>(i)];
    if (label < 0 || label >= classes)
      throw InputError("fit_class_gaussians: label " + std::to_string(label) + " is not a class");
    const std::size_t c = static_cast<std::size_t>(label);
    const Eigen::VectorXd s = signatures.row(i).transpose().cast<double>();
    sum[c] += s;
    ++count[c];
  }
  std::vector<ClassGaussian> out(static_cast<std::size_t>(classes));
  std::vector<Eigen::VectorXd> mean(static_cast<std::size_t>(classes));
  for (std::size_t c = 0; c < out.size(); ++c) {
    if (count[c] < 2)
      throw InputError("class " + std::to_string(c) + " has " + std::to_string(count[c]) +
                       " training signature(s); outlier rejection needs at least 2");
    mean[c] = sum[c] / static_cast<double>(count[c]);
  }
  for (Eigen::Index i = 0; i < signatures.rows(); ++i) {  // centred second pass: no cancellation
    const std::size_t c = static_cast<std::size_t>(labels[static_cast<std::size_t>(i)]);
    const Eigen::VectorXd d = signatures.row(i).transpose().cast<double>() - mean[c];
    outer[c].selfadjointView<Eigen::Lower>().rankUpdate(d);
  }
  for (std::size_t c = 0; c < out.size(); ++c) {
    const Eigen::MatrixXd cov = outer[c].selfadjointView<Eigen::Lower>().toDenseMatrix() / static_cast<double>(count[c]);
    const double alpha = config.shrinkage >= 0.0 ? config.shrinkage : ledoit_wolf_alpha(signatures, labels, c, mean[c], cov);
    out[c] = pseudo_inverse_gaussian(shrink(cov, alpha), mean[c], config);
    out[c].shrinkage = alpha;
  }
  return out;
}

double mahalanobis_sq(const ClassGaussian& g, const Eigen::Ref<const VectorXf>& s) {
  // Explicit loops in double: no temporaries on the classification hot path, and no loss of
  // precision when the pseudo-inverse is badly conditioned.
  const Eigen::Index k = g.mean.size();
  double total = 0.0;
  for (Eigen::Index i = 0; i < k; ++i) {
    const double di = static_cast<double>(s(i)) - g.mean(i);
    double row = 0.0;
    for (Eigen::Index j = 0; j < k; ++j) row += static_cast<double>(g.inverse_cov(i, j)) * (static_cast<double>(s(j)) - g.mean(j));
    total += di * row;
  }
  return total;
}

}  // namespace ironbag
