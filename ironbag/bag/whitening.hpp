#pragma once
// PCA whitening (paper V-C, docs/method.md §4): x' = (L + eps)^(-1/2) U^T (x - mu) over the kept
// directions. Standardised descriptors sum to zero and each histogram sums to one, so the
// covariance is singular; the null directions (eigenvalue below relative_eigenvalue_floor *
// largest) are dropped. The kept ones are regularised by WhiteningConfig::epsilon as Coates et
// al. do: the whitened covariance is diag(L / (L + eps)), the identity for eps = 0.
#include "ironbag/core/config.hpp"
#include "ironbag/core/types.hpp"

namespace ironbag {

struct Whitening {
  VectorXf mean;        ///< input dimension
  RowMatrixf transform; ///< input_dim x output_dim: x' = (x - mean)^T * transform
  int input_dim() const { return static_cast<int>(mean.size()); }
  int output_dim() const { return static_cast<int>(transform.cols()); }

  /// Whitens every row of `in` into `out` (resized).
  void apply(const Eigen::Ref<const RowMatrixf>& in, RowMatrixf& out) const;
};

/// Fits the whitening to the rows of `samples` (at least two rows). Throws InputError when the
/// samples have no variance at all.
Whitening fit_whitening(const RowMatrixf& samples, const WhiteningConfig& config = {});

}  // namespace ironbag
