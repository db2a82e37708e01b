#pragma once
// Structural signature (paper V-E, method.md §6): soft assignment of every whitened descriptor
// of one map to the K code words with an RBF kernel, each assignment L1-normalised, averaged
// over the map's descriptors. A signature has K values summing to 1.
#include "ironbag/core/config.hpp"
#include "ironbag/core/types.hpp"

namespace ironbag {

/// Computes signatures against a fixed code book. Keeps buffers; one instance per thread.
/// The code book is referenced, not copied: it must outlive the encoder.
class SignatureEncoder {
 public:
  SignatureEncoder(const RowMatrixf& codebook, SignatureConfig config);
  /// `whitened` holds one map's whitened descriptors (at least one row).
  void encode(const RowMatrixf& whitened, Eigen::Ref<VectorXf> signature);
  VectorXf encode(const RowMatrixf& whitened);
  int words() const { return static_cast<int>(codebook_.rows()); }

 private:
  const RowMatrixf& codebook_;
  VectorXf codebook_sq_norms_;
  SignatureConfig config_;
  RowMatrixf dist_;
};

}  // namespace ironbag
