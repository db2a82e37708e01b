#include "ironbag/bag/signature.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>

#include "ironbag/core/error.hpp"
#include "ironbag/core/simd.hpp"

namespace ironbag {

namespace {

// The word axis is padded to a multiple of this many lanes (one AVX2 register of floats).
constexpr int kLanes = 8;
// Offset of the padding words: far beyond any real squared distance, so they never set the minimum.
constexpr float kPadOffset = 1e30f;

int padded(int words) { return (words + kLanes - 1) / kLanes * kLanes; }

// exp(x) for x <= 0, written so that the vectoriser can use it (std::exp is a scalar libm call
// here: glibc's vector exp is only declared under -ffast-math, and Eigen's vector exp has its
// SIMD width fixed per translation unit, so it cannot follow IRONBAG_HOT_LOOP's runtime choice).
// exp(x) = 2^n exp(r) with n = round(x / ln 2), |r| <= ln 2 / 2, exp(r) from its Taylor series
// to r^7 (truncation below 2e-9 relative), 2^n put into the exponent bits. ln 2 is split in two
// (Cody-Waite) so that r is exact to float precision. Relative error: a few float ulps; inputs
// below -87 give exp(-87) (about 1.6e-38, still a normal float) instead of a denormal or zero,
// and so does NaN (a select, not std::max, which passes NaN on to the conversion to int below,
// undefined behaviour); a model whose distances could overflow is refused when loaded (model.cpp).
[[gnu::always_inline]] inline float exp_nonpositive(float x) {
  constexpr float kLog2e = 1.44269504088896341f;
  constexpr float kLn2Hi = 0.693145751953125f;  // 15 significant bits: n * kLn2Hi is exact for |n| < 2^9
  constexpr float kLn2Lo = 1.42860682030941723212e-6f;
  x = x > -87.0f ? x : -87.0f;
  const float t = x * kLog2e + 0.5f;
  const int t_trunc = static_cast<int>(t);
  const int n = t_trunc - (t < static_cast<float>(t_trunc) ? 1 : 0);  // floor(t) = round(x log2 e)
  const float fn = static_cast<float>(n);
  const float r = (x - fn * kLn2Hi) - fn * kLn2Lo;
  float p = 1.0f / 5040.0f;
  p = p * r + 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  return p * std::bit_cast<float>(static_cast<std::uint32_t>(n + 127) << 23);
}

// kLanes floats as one value (GCC/Clang vector extension): a variable of this type lives in
// registers (one AVX2 register, or two SSE ones in the baseline version), which a plain float
// array of partial sums does not: GCC keeps such an array in memory and stores it at every step.
using Lanes = float __attribute__((vector_size(kLanes * sizeof(float))));

// d[r][k] = offset_k - 2 x_r . P_k for `R` consecutive rows: the squared distance to word k up
// to a per-descriptor constant. The R partial sums of kLanes words stay in registers while the
// inner dimension runs (a register-blocked product); each one sums in the order of j.
template <int R>
[[gnu::always_inline]] inline void distance_rows(const float* __restrict x, std::size_t stride, std::size_t dim,
                                                 const float* __restrict projection,
                                                 const float* __restrict offset, std::size_t kp,
                                                 float* __restrict d) {
  for (std::size_t kb = 0; kb < kp; kb += kLanes) {
    Lanes acc[R] = {};
    for (std::size_t j = 0; j < dim; ++j) {
      Lanes p;
      std::memcpy(&p, projection + j * kp + kb, sizeof p);
      for (int i = 0; i < R; ++i) acc[i] += x[static_cast<std::size_t>(i) * stride + j] * p;
    }
    Lanes o;
    std::memcpy(&o, offset + kb, sizeof o);
    for (int i = 0; i < R; ++i) {
      const Lanes di = o - 2.0f * acc[i];
      std::memcpy(d + static_cast<std::size_t>(i) * kp + kb, &di, sizeof di);
    }
  }
}

// op over the k_end values of one row (k_end a multiple of kLanes) in a fixed order: kLanes
// partial results, one per lane, then a fixed pairwise tree, so every version gives the same bits.
template <typename Op>
[[gnu::always_inline]] inline float reduce_lanes(const float* __restrict v, std::size_t k_end, Op op) {
  float lane[kLanes];
  for (int l = 0; l < kLanes; ++l) lane[l] = v[l];
  for (std::size_t k = kLanes; k < k_end; k += kLanes)
    for (int l = 0; l < kLanes; ++l) lane[l] = op(lane[l], v[k + static_cast<std::size_t>(l)]);
  static_assert(kLanes == 8);
  return op(op(op(lane[0], lane[1]), op(lane[2], lane[3])), op(op(lane[4], lane[5]), op(lane[6], lane[7])));
}

// Adds one map's soft assignments to `sum` (padded length kp, K = `words` real words); row r of
// the descriptors starts at x + r * stride.
// t_k = exp(-gamma (d_k - min_j d_j)), L1-normalised per descriptor (paper V-E). Subtracting each
// row's smallest distance changes nothing after normalisation and keeps exp() from underflowing
// for descriptors far from every word. No loop reorders a sum (each runs element by element, or
// in kLanes fixed partial sums), so every version (AVX-512, AVX2, baseline) gives the same bits.
IRONBAG_HOT_LOOP
void add_soft_assignments(const float* __restrict x, std::size_t rows, std::size_t stride, std::size_t dim,
                          const float* __restrict projection, const float* __restrict offset, int words, int kp,
                          float gamma, float* __restrict d, float* __restrict sum) {
  const auto k_end = static_cast<std::size_t>(kp);
  // Eight rows at a time: eight independent sums hide the latency of the additions.
  std::size_t r = 0;
  for (; r + 8 <= rows; r += 8) distance_rows<8>(x + r * stride, stride, dim, projection, offset, k_end, d + r * k_end);
  for (; r + 4 <= rows; r += 4) distance_rows<4>(x + r * stride, stride, dim, projection, offset, k_end, d + r * k_end);
  for (; r < rows; ++r) distance_rows<1>(x + r * stride, stride, dim, projection, offset, k_end, d + r * k_end);
  for (r = 0; r < rows; ++r) {
    float* __restrict dr = d + r * k_end;
    const float lowest = reduce_lanes(dr, k_end, [](float a, float b) { return std::min(a, b); });
    for (std::size_t k = 0; k < k_end; ++k) dr[k] = exp_nonpositive(-(dr[k] - lowest) * gamma);
    for (std::size_t k = static_cast<std::size_t>(words); k < k_end; ++k) dr[k] = 0.0f;
    const float total = reduce_lanes(dr, k_end, [](float a, float b) { return a + b; });
    for (std::size_t k = 0; k < k_end; ++k) sum[k] += dr[k] / total;
  }
}

}  // namespace

// |x - mu_k|^2 = |x|^2 + |mu_k|^2 - 2 x.mu_k; |x|^2 is the same for every word of one
// descriptor, and soft assignment normalises per descriptor, so it is left out.
SignatureEncoder::SignatureEncoder(const RowMatrixf& codebook, SignatureConfig config)
    : words_(static_cast<int>(codebook.rows())), config_(config) {
  set_words(codebook.transpose(), codebook.rowwise().squaredNorm());
}

// With x' = (x - m)^T T (whitening.hpp): x'.mu_k = x^T (T mu_k) - m^T (T mu_k). So projecting the
// raw descriptor on P = T C^T (C: the code book, K rows) and adding 2 m^T P_k to the offset gives
// the same distances, up to the per-descriptor constant |x'|^2, with one product instead of two.
SignatureEncoder::SignatureEncoder(const Whitening& whitening, const RowMatrixf& codebook, SignatureConfig config)
    : words_(static_cast<int>(codebook.rows())), config_(config) {
  if (whitening.output_dim() != codebook.cols())
    throw InputError("the code book's dimension does not match the whitening's output");
  const RowMatrixf projection = whitening.transform * codebook.transpose();
  set_words(projection, codebook.rowwise().squaredNorm() + 2.0f * (whitening.mean.transpose() * projection).transpose());
}

void SignatureEncoder::set_words(const RowMatrixf& projection, const VectorXf& offset) {
  const int kp = padded(words_);
  projection_ = RowMatrixf::Zero(projection.rows(), kp);
  projection_.leftCols(words_) = projection;
  offset_ = VectorXf::Constant(kp, kPadOffset);
  offset_.head(words_) = offset;
}

VectorXf SignatureEncoder::encode(const Eigen::Ref<const RowMatrixf>& descriptors) {
  VectorXf s(words());
  encode(descriptors, s);
  return s;
}

void SignatureEncoder::encode(const Eigen::Ref<const RowMatrixf>& descriptors, Eigen::Ref<VectorXf> signature) {
  if (descriptors.rows() == 0) throw InputError("a signature needs at least one descriptor");
  if (descriptors.cols() != projection_.rows()) throw InputError("descriptor dimension does not match the code book");
  const int kp = static_cast<int>(offset_.size());
  const auto need = static_cast<std::size_t>(descriptors.rows() + 1) * static_cast<std::size_t>(kp);
  if (scratch_.size() < need) scratch_.resize(need);
  float* sum = scratch_.data();
  float* d = sum + kp;
  std::fill(sum, sum + kp, 0.0f);
  add_soft_assignments(descriptors.data(), static_cast<std::size_t>(descriptors.rows()),
                       static_cast<std::size_t>(descriptors.outerStride()), static_cast<std::size_t>(descriptors.cols()),
                       projection_.data(), offset_.data(), words_, kp, static_cast<float>(config_.gamma), d, sum);
  const float inv_rows = 1.0f / static_cast<float>(descriptors.rows());
  for (int k = 0; k < words_; ++k) signature(k) = sum[k] * inv_rows;
}

}  // namespace ironbag
