#include "ironbag/bag/signature.hpp"

#include "ironbag/core/error.hpp"

namespace ironbag {

SignatureEncoder::SignatureEncoder(const RowMatrixf& codebook, SignatureConfig config)
    : codebook_(codebook), codebook_sq_norms_(codebook.rowwise().squaredNorm()), config_(config) {}

VectorXf SignatureEncoder::encode(const RowMatrixf& whitened) {
  VectorXf s(codebook_.rows());
  encode(whitened, s);
  return s;
}

void SignatureEncoder::encode(const RowMatrixf& whitened, Eigen::Ref<VectorXf> signature) {
  if (whitened.rows() == 0) throw InputError("a signature needs at least one descriptor");
  // |x - mu_k|^2 = |x|^2 + |mu_k|^2 - 2 x.mu_k for all descriptors and words at once.
  dist_.noalias() = whitened * codebook_.transpose();
  dist_ *= -2.0f;
  dist_.rowwise() += codebook_sq_norms_.transpose();
  // t_k = exp(-gamma |x - mu_k|^2), L1-normalised per descriptor (paper V-E). Subtracting each
  // row's smallest distance first changes nothing after normalisation and keeps exp() from
  // underflowing to an all-zero row for descriptors far from every word (|x|^2 cancels too).
  const float gamma = static_cast<float>(config_.gamma);
  signature.setZero();
  for (Eigen::Index r = 0; r < dist_.rows(); ++r) {
    auto row = dist_.row(r).array();
    row = (-(row - row.minCoeff()) * gamma).exp();
    signature += (row / row.sum()).matrix().transpose();
  }
  signature /= static_cast<float>(whitened.rows());
}

}  // namespace ironbag
