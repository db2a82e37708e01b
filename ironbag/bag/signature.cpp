#include "ironbag/bag/signature.hpp"

#include "ironbag/core/error.hpp"

namespace ironbag {

// |x - mu_k|^2 = |x|^2 + |mu_k|^2 - 2 x.mu_k; |x|^2 is the same for every word of one
// descriptor, and soft assignment normalises per descriptor (below), so it is left out.
SignatureEncoder::SignatureEncoder(const RowMatrixf& codebook, SignatureConfig config)
    : projection_(codebook.transpose()), offset_(codebook.rowwise().squaredNorm()), config_(config) {}

// With x' = (x - m)^T T (whitening.hpp): x'.mu_k = x^T (T mu_k) - m^T (T mu_k). So projecting the
// raw descriptor on P = T C^T (C: the code book, K rows) and adding 2 m^T P_k to the offset gives
// the same distances, up to the per-descriptor constant |x'|^2, with one product instead of two.
SignatureEncoder::SignatureEncoder(const Whitening& whitening, const RowMatrixf& codebook, SignatureConfig config)
    : projection_(whitening.transform * codebook.transpose()),
      offset_(codebook.rowwise().squaredNorm() + 2.0f * (whitening.mean.transpose() * projection_).transpose()),
      config_(config) {
  if (whitening.output_dim() != codebook.cols())
    throw InputError("the code book's dimension does not match the whitening's output");
}

VectorXf SignatureEncoder::encode(const RowMatrixf& descriptors) {
  VectorXf s(words());
  encode(descriptors, s);
  return s;
}

void SignatureEncoder::encode(const RowMatrixf& descriptors, Eigen::Ref<VectorXf> signature) {
  if (descriptors.rows() == 0) throw InputError("a signature needs at least one descriptor");
  if (descriptors.cols() != projection_.rows()) throw InputError("descriptor dimension does not match the code book");
  dist_.noalias() = descriptors * projection_;
  dist_ *= -2.0f;
  dist_.rowwise() += offset_.transpose();
  // t_k = exp(-gamma |x - mu_k|^2), L1-normalised per descriptor (paper V-E). Subtracting each
  // row's smallest distance first changes nothing after normalisation and keeps exp() from
  // underflowing to an all-zero row for descriptors far from every word.
  const float gamma = static_cast<float>(config_.gamma);
  signature.setZero();
  for (Eigen::Index r = 0; r < dist_.rows(); ++r) {
    auto row = dist_.row(r).array();
    row = (-(row - row.minCoeff()) * gamma).exp();
    signature += (row / row.sum()).matrix().transpose();
  }
  signature /= static_cast<float>(descriptors.rows());
}

}  // namespace ironbag
