#include "ironbag/bag/whitening.hpp"

#include <Eigen/Eigenvalues>
#include <vector>

#include "ironbag/core/error.hpp"
#include "ironbag/core/parallel.hpp"

namespace ironbag {

namespace {
constexpr std::size_t kBlockRows = 8192;  // rows per block of the covariance reduction
}

void Whitening::apply(const Eigen::Ref<const RowMatrixf>& in, RowMatrixf& out) const {
  out.noalias() = (in.rowwise() - mean.transpose()) * transform;
}

Whitening fit_whitening(const RowMatrixf& samples, const WhiteningConfig& config) {
  const Eigen::Index n = samples.rows(), d = samples.cols();
  if (n < 2) throw InputError("whitening needs at least two descriptors (got " + std::to_string(n) + ")");

  // Mean and covariance, reduced over fixed blocks so the result does not depend on threads.
  const std::size_t blocks = block_count(static_cast<std::size_t>(n), kBlockRows);
  std::vector<Eigen::VectorXd> sums(blocks, Eigen::VectorXd::Zero(d));
  for_each_block(static_cast<std::size_t>(n), kBlockRows, [&](std::size_t b, std::size_t begin, std::size_t end) {
    sums[b] = samples.middleRows(begin, end - begin).colwise().sum().cast<double>().transpose();
  });
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(d);
  for (const auto& s : sums) mean += s;
  mean /= static_cast<double>(n);

  const Eigen::VectorXf mean_f = mean.cast<float>();
  std::vector<Eigen::MatrixXd> grams(blocks);
  for_each_block(static_cast<std::size_t>(n), kBlockRows, [&](std::size_t b, std::size_t begin, std::size_t end) {
    const RowMatrixf centred = samples.middleRows(begin, end - begin).rowwise() - mean_f.transpose();
    grams[b] = (centred.transpose() * centred).cast<double>();
  });
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(d, d);
  for (const auto& g : grams) cov += g;
  cov /= static_cast<double>(n);

  // Sigma_s = U L U^T (paper V-C); keep directions above the floor (docs/method.md §4).
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(cov);
  const Eigen::VectorXd& l = solver.eigenvalues();  // ascending
  const double largest = l(d - 1);
  if (!(largest > 0.0)) throw InputError("whitening: the descriptors have no variance");
  const double floor = config.relative_eigenvalue_floor * largest;
  std::vector<Eigen::Index> kept;
  for (Eigen::Index k = d - 1; k >= 0; --k)
    if (l(k) > floor) kept.push_back(k);  // largest variance first

  Whitening w;
  w.mean = mean_f;
  w.transform.resize(d, static_cast<Eigen::Index>(kept.size()));
  for (std::size_t c = 0; c < kept.size(); ++c)
    w.transform.col(static_cast<Eigen::Index>(c)) =
        (solver.eigenvectors().col(kept[c]) / std::sqrt(l(kept[c]) + config.epsilon)).cast<float>();
  return w;
}

}  // namespace ironbag
