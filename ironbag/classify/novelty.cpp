#include "ironbag/classify/novelty.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "ironbag/core/error.hpp"
#include "ironbag/core/parallel.hpp"
#include "ironbag/core/simd.hpp"

namespace ironbag {

namespace {

constexpr std::size_t kScoresPerBlock = 64;

// Squared distances from `q` to the points [begin, end) of `columns` (one point per column,
// one dimension per row) into out[0, end - begin). Vectorised across points: each point's sum
// runs over the dimensions in order, as the scalar loop would, so every instruction set gives
// the same bits.
IRONBAG_HOT_LOOP void squared_distances(const RowMatrixf& columns, Eigen::Index begin, Eigen::Index end, const float* q,
                                        float* out) {
  const auto n = static_cast<std::size_t>(end - begin);
  std::fill(out, out + n, 0.0f);
  for (Eigen::Index j = 0; j < columns.rows(); ++j) {
    const float* r = columns.row(j).data() + begin;
    const float qj = q[j];
    for (std::size_t i = 0; i < n; ++i) {
      const float d = r[i] - qj;
      out[i] += d * d;
    }
  }
}

// The rank-th smallest (1-based, clamped to the count) of values[0, n), reordering them.
float kth_smallest(float* values, std::size_t n, int rank) {
  const std::size_t k = std::min(n, static_cast<std::size_t>(std::max(rank, 1))) - 1;
  std::nth_element(values, values + k, values + n);
  return values[k];
}

RowMatrixf hellinger(const RowMatrixf& signatures) { return signatures.cwiseMax(0.0f).cwiseSqrt(); }

}  // namespace

NeighbourDistance::NeighbourDistance(const RowMatrixf& signatures, const std::vector<int>& labels, int classes) {
  if (static_cast<Eigen::Index>(labels.size()) != signatures.rows())
    throw InputError("NeighbourDistance: one label per signature needed");
  start_.assign(static_cast<std::size_t>(classes) + 1, 0);
  for (const int y : labels) {
    if (y < 0 || y >= classes) throw InputError("NeighbourDistance: label " + std::to_string(y) + " is not a class");
    ++start_[static_cast<std::size_t>(y) + 1];
  }
  for (int c = 0; c < classes; ++c) start_[static_cast<std::size_t>(c) + 1] += start_[static_cast<std::size_t>(c)];
  std::vector<Eigen::Index> next(start_.begin(), start_.end() - 1);
  const RowMatrixf root = hellinger(signatures);
  columns_.resize(signatures.cols(), signatures.rows());
  for (Eigen::Index i = 0; i < signatures.rows(); ++i)
    columns_.col(next[static_cast<std::size_t>(labels[static_cast<std::size_t>(i)])]++) = root.row(i).transpose();
  // nearest_within's pre-filter: the leading principal directions of the columns.
  const Eigen::Index k = columns_.rows(), p = std::min<Eigen::Index>(kProjection, k);
  basis_.resize(p, k);
  if (columns_.cols() > 0 && p > 0) {
    const Eigen::MatrixXd x = columns_.cast<double>();
    const Eigen::MatrixXd centred = x.colwise() - x.rowwise().mean();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(centred * centred.transpose());  // ascending
    basis_ = eig.eigenvectors().rightCols(p).transpose().cast<float>();
  }
  projected_ = basis_ * columns_;
}

double NeighbourDistance::distance(const Eigen::Ref<const VectorXf>& signature, int c, int rank,
                                   std::vector<float>& scratch) const {
  if (c < 0 || static_cast<std::size_t>(c) + 1 >= start_.size()) throw InputError("NeighbourDistance: no such class");
  const Eigen::Index begin = start_[static_cast<std::size_t>(c)], end = start_[static_cast<std::size_t>(c) + 1];
  if (end == begin) return std::numeric_limits<double>::infinity();
  if (signature.size() != columns_.rows()) throw InputError("NeighbourDistance: wrong signature length");
  const auto count = static_cast<std::size_t>(end - begin);
  scratch.resize(count + static_cast<std::size_t>(columns_.rows()));  // the distances, then the query's root
  float* q = scratch.data() + count;
  for (Eigen::Index j = 0; j < signature.size(); ++j) q[j] = std::sqrt(std::max(signature(j), 0.0f));
  squared_distances(columns_, begin, end, q, scratch.data());
  return std::sqrt(static_cast<double>(kth_smallest(scratch.data(), count, rank)));
}

std::pair<int, double> NeighbourDistance::nearest(const Eigen::Ref<const VectorXf>& signature,
                                                 std::vector<float>& scratch) const {
  const Eigen::Index n = columns_.cols();
  if (n == 0) return {-1, std::numeric_limits<double>::infinity()};
  if (signature.size() != columns_.rows()) throw InputError("NeighbourDistance: wrong signature length");
  const auto count = static_cast<std::size_t>(n);
  scratch.resize(count + static_cast<std::size_t>(columns_.rows()));
  float* q = scratch.data() + count;
  for (Eigen::Index j = 0; j < signature.size(); ++j) q[j] = std::sqrt(std::max(signature(j), 0.0f));
  squared_distances(columns_, 0, n, q, scratch.data());
  const auto best = static_cast<Eigen::Index>(std::min_element(scratch.data(), scratch.data() + count) - scratch.data());
  return {class_of(best), std::sqrt(static_cast<double>(scratch[static_cast<std::size_t>(best)]))};
}

int NeighbourDistance::class_of(Eigen::Index column) const {
  return static_cast<int>(std::upper_bound(start_.begin(), start_.end(), column) - start_.begin()) - 1;
}

std::optional<std::pair<int, double>> NeighbourDistance::nearest_within(const Eigen::Ref<const VectorXf>& signature,
                                                                        double radius,
                                                                        std::vector<float>& scratch) const {
  const Eigen::Index n = columns_.cols(), k = columns_.rows(), p = projected_.rows();
  if (n == 0 || !(radius > 0)) return std::nullopt;
  if (signature.size() != k) throw InputError("NeighbourDistance: wrong signature length");
  const auto count = static_cast<std::size_t>(n);
  scratch.resize(count + static_cast<std::size_t>(k + p) + 1);  // projected distances, root, projection, one
  float* q = scratch.data() + count;
  float* qp = q + k;
  for (Eigen::Index j = 0; j < k; ++j) q[j] = std::sqrt(std::max(signature(j), 0.0f));
  Eigen::Map<VectorXf>(qp, p) = basis_ * Eigen::Map<const VectorXf>(q, k);
  squared_distances(projected_, 0, n, qp, scratch.data());
  // The projection shortens every distance; the margin covers float rounding in both sums.
  const auto limit = static_cast<float>(radius * radius * (1.0 + 1e-3) + 1e-6);
  float best = INFINITY;
  Eigen::Index best_column = -1;
  float* exact = qp + p;
  for (std::size_t i = 0; i < count; ++i) {
    if (!(scratch[i] < limit)) continue;
    const auto column = static_cast<Eigen::Index>(i);
    squared_distances(columns_, column, column + 1, q, exact);  // as nearest() computes it
    if (*exact < best) best = *exact, best_column = column;
  }
  if (best_column < 0 || !(std::sqrt(static_cast<double>(best)) < radius)) return std::nullopt;
  return std::pair<int, double>{class_of(best_column), std::sqrt(static_cast<double>(best))};
}

std::vector<double> leave_object_out_scores(const RowMatrixf& signatures, const std::vector<int>& labels,
                                            const std::vector<int>& objects, int classes, int rank) {
  return leave_object_out_scores(signatures, labels, objects, classes, std::vector<int>{rank}).front();
}

std::vector<std::vector<double>> leave_object_out_scores(const RowMatrixf& signatures, const std::vector<int>& labels,
                                                         const std::vector<int>& objects, int classes,
                                                         const std::vector<int>& ranks) {
  const auto n = static_cast<std::size_t>(signatures.rows());
  if (labels.size() != n || objects.size() != n) throw InputError("leave_object_out_scores: one label and object per signature");
  // Columns ordered by class (as NeighbourDistance keeps them), with each column's object.
  std::vector<Eigen::Index> start(static_cast<std::size_t>(classes) + 1, 0);
  for (const int y : labels) {
    if (y < 0 || y >= classes) throw InputError("leave_object_out_scores: label out of range");
    ++start[static_cast<std::size_t>(y) + 1];
  }
  for (int c = 0; c < classes; ++c) start[static_cast<std::size_t>(c) + 1] += start[static_cast<std::size_t>(c)];
  std::vector<Eigen::Index> next(start.begin(), start.end() - 1);
  const RowMatrixf root = hellinger(signatures);
  RowMatrixf columns(signatures.cols(), signatures.rows());
  std::vector<int> column_object(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Index col = next[static_cast<std::size_t>(labels[i])]++;
    columns.col(col) = root.row(static_cast<Eigen::Index>(i)).transpose();
    column_object[static_cast<std::size_t>(col)] = objects[i];
  }
  std::vector<std::vector<double>> scores(ranks.size(), std::vector<double>(n, std::numeric_limits<double>::quiet_NaN()));
  for_each_block(n, kScoresPerBlock, [&](std::size_t, std::size_t b, std::size_t e) {
    std::vector<float> d, kept;
    for (std::size_t i = b; i < e; ++i) {
      const auto c = static_cast<std::size_t>(labels[i]);
      const Eigen::Index begin = start[c], end = start[c + 1];
      d.resize(static_cast<std::size_t>(end - begin));
      squared_distances(columns, begin, end, root.row(static_cast<Eigen::Index>(i)).data(), d.data());
      kept.clear();
      for (Eigen::Index j = begin; j < end; ++j)
        if (column_object[static_cast<std::size_t>(j)] != objects[i]) kept.push_back(d[static_cast<std::size_t>(j - begin)]);
      if (kept.empty()) continue;
      for (std::size_t r = 0; r < ranks.size(); ++r)  // nth_element works on any order of kept
        scores[r][i] = std::sqrt(static_cast<double>(kth_smallest(kept.data(), kept.size(), ranks[r])));
    }
  });
  return scores;
}

double quantile(std::vector<double> values, double q) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }), values.end());
  if (values.empty()) throw InputError("quantile of no finite value");
  std::sort(values.begin(), values.end());
  const double h = std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

VectorXf quantile_table(const std::vector<double>& values, int points) {
  if (points < 2) throw InputError("quantile_table needs at least two points");
  VectorXf table(points);
  for (int i = 0; i < points; ++i)
    table(i) = static_cast<float>(quantile(values, static_cast<double>(i) / static_cast<double>(points - 1)));
  return table;
}

double quantile_from_table(const VectorXf& table, double q) {
  if (table.size() < 2) throw InputError("quantile table of fewer than two points");
  const double h = std::clamp(q, 0.0, 1.0) * static_cast<double>(table.size() - 1);
  const auto lo = static_cast<Eigen::Index>(std::floor(h));
  const Eigen::Index hi = std::min<Eigen::Index>(lo + 1, table.size() - 1);
  return table(lo) + (h - static_cast<double>(lo)) * (table(hi) - table(lo));
}

}  // namespace ironbag
