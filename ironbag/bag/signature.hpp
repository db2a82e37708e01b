#pragma once
// Structural signature (paper V-E, docs/method.md §6): soft assignment of every whitened descriptor
// of one map to the K code words with an RBF kernel, each assignment L1-normalised, averaged
// over the map's descriptors. A signature has K values summing to 1.
#include "ironbag/core/config.hpp"
#include "ironbag/bag/whitening.hpp"
#include "ironbag/core/types.hpp"

#include <vector>

namespace ironbag {

/// Computes signatures against a fixed code book. Keeps buffers; one instance per thread.
class SignatureEncoder {
 public:
  /// Encodes whitened descriptors.
  SignatureEncoder(const RowMatrixf& codebook, SignatureConfig config);
  /// Encodes standardised descriptors that are not whitened yet: the whitening is folded into
  /// the code book (see signature.cpp), so classification skips the whitening product.
  SignatureEncoder(const Whitening& whitening, const RowMatrixf& codebook, SignatureConfig config);
  /// `descriptors` holds one map's descriptors (at least one row), whitened or not as the
  /// constructor chose.
  void encode(const Eigen::Ref<const RowMatrixf>& descriptors, Eigen::Ref<VectorXf> signature);
  VectorXf encode(const Eigen::Ref<const RowMatrixf>& descriptors);
  int words() const { return words_; }
 private:
  void set_words(const RowMatrixf& projection, const VectorXf& offset);
  // Squared distance to word k, up to a per-descriptor constant: offset_k - 2 x . projection_k.
  // The word axis is padded to a multiple of 8 (zero columns, huge offsets) for the vector loops.
  int words_;
  SignatureConfig config_;
  RowMatrixf projection_;       ///< input dimension x padded K
  VectorXf offset_;             ///< padded K
  std::vector<float> scratch_;  ///< the running sum, then every descriptor's distances (padded K each)
};
}  // namespace ironbag
