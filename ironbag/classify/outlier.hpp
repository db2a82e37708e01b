#pragma once
// Outlier rejection (paper V-G, docs/method.md §8): a Gaussian per class over its training
// signatures; a signature is rejected when its squared Mahalanobis distance to the predicted
// class exceeds the chi-squared(K-1) quantile at p.
// Signatures sum to one, so the class covariance has rank at most K-1: it is inverted with a
// pseudo-inverse (eigenvalues below relative_eigenvalue_floor * largest count as zero), which
// on the sum-zero subspace equals the inverse over K-1 free coordinates. The covariance may be
// shrunk first (OutlierConfig::shrinkage, off by default as in the paper).
#include <vector>

#include "ironbag/core/config.hpp"
#include "ironbag/core/types.hpp"

namespace ironbag {

struct ClassGaussian {
  VectorXf mean;            ///< K
  RowMatrixf inverse_cov;   ///< K x K pseudo-inverse of the (shrunk) covariance
  double shrinkage = 0.0;   ///< the shrinkage intensity used (see OutlierConfig::shrinkage)
};

/// Chi-squared quantile with `dof` degrees of freedom at probability p (Boost.Math).
double chi_squared_quantile(int dof, double p);

/// The rejection threshold of a model with `words` code words at p (docs/method.md §8): signatures
/// sum to one, so d^2 has words - 1 degrees of freedom. Training and eval's curve over p use it.
double rejection_threshold(int words, double p);

/// One Gaussian per class from the rows of `signatures` whose label is that class. Throws
/// InputError when a class has fewer than two signatures.
std::vector<ClassGaussian> fit_class_gaussians(const RowMatrixf& signatures, const std::vector<int>& labels,
                                               int classes, const OutlierConfig& config);

/// (s - mu)^T Sigma^+ (s - mu).
double mahalanobis_sq(const ClassGaussian& gaussian, const Eigen::Ref<const VectorXf>& signature);

}  // namespace ironbag
