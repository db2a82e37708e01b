#include "ironbag/eval/confusion.hpp"

#include <limits>
#include <numeric>

#include "ironbag/core/error.hpp"

namespace ironbag::eval {
namespace {

constexpr double kPercent = 100.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double ratio(std::size_t a, std::size_t b) { return b == 0 ? kNaN : static_cast<double>(a) / static_cast<double>(b); }

}  // namespace

ConfusionMatrix::ConfusionMatrix(std::vector<std::string> known, std::vector<std::string> unknown, bool unknown_column)
    : known_(known.size()), unknown_column_(unknown_column) {
  if (!unknown.empty() && !unknown_column)
    throw InputError("unknown classes need the 'unknown' column (outlier rejection on)");
  column_names_ = known;
  if (unknown_column) column_names_.push_back("unknown");
  row_names_ = std::move(known);
  row_names_.insert(row_names_.end(), unknown.begin(), unknown.end());
  counts_.assign(row_names_.size(), std::vector<std::size_t>(column_names_.size(), 0));
  failed_.assign(row_names_.size(), 0);
}

void ConfusionMatrix::add(int true_row, int predicted) {
  if (true_row < 0 || static_cast<std::size_t>(true_row) >= rows())
    throw InputError("confusion matrix: true row " + std::to_string(true_row) + " out of range");
  const auto row = static_cast<std::size_t>(true_row);
  if (predicted == kFailed) {
    ++failed_[row];
    return;
  }
  if (predicted == kRejected) {
    if (!unknown_column_) throw InputError("confusion matrix: a rejection counted without an 'unknown' column");
    ++counts_[row][unknown_column()];
    return;
  }
  if (predicted < 0 || static_cast<std::size_t>(predicted) >= known_)
    throw InputError("confusion matrix: predicted class " + std::to_string(predicted) + " out of range");
  ++counts_[row][static_cast<std::size_t>(predicted)];
}

void ConfusionMatrix::merge(const ConfusionMatrix& other) {
  if (other.row_names_ != row_names_ || other.column_names_ != column_names_)
    throw InputError("confusion matrix: merging matrices of different layouts");
  for (std::size_t r = 0; r < rows(); ++r) {
    for (std::size_t c = 0; c < columns(); ++c) counts_[r][c] += other.counts_[r][c];
    failed_[r] += other.failed_[r];
  }
}

std::size_t ConfusionMatrix::row_total(std::size_t row) const {
  return std::accumulate(counts_[row].begin(), counts_[row].end(), failed_[row]);
}

std::size_t ConfusionMatrix::total() const {
  std::size_t sum = 0;
  for (std::size_t r = 0; r < rows(); ++r) sum += row_total(r);
  return sum;
}

double ConfusionMatrix::row_percent(std::size_t row, std::size_t column) const {
  const std::size_t n = row_total(row);
  return n == 0 ? 0.0 : kPercent * static_cast<double>(count(row, column)) / static_cast<double>(n);
}

ConfusionSummary summarise(const ConfusionMatrix& m) {
  ConfusionSummary s;
  std::size_t correct = 0, known_rejected = 0, unknown_rejected = 0;
  double accuracy_sum = 0.0;
  std::size_t non_empty = 0;
  for (std::size_t r = 0; r < m.rows(); ++r) {
    const std::size_t n = m.row_total(r);
    const std::size_t rejected = m.has_unknown_column() ? m.count(r, m.unknown_column()) : 0;
    s.failed += m.failed(r);
    if (r < m.known_classes()) {
      s.class_accuracy.push_back(ratio(m.count(r, r), n));
      if (n > 0) accuracy_sum += s.class_accuracy.back(), ++non_empty;
      correct += m.count(r, r);
      known_rejected += rejected;
      s.known_scans += n;
    } else {
      s.unknown_class_rejection.push_back(ratio(rejected, n));
      unknown_rejected += rejected;
      s.unknown_scans += n;
    }
  }
  s.mean_accuracy = non_empty == 0 ? kNaN : accuracy_sum / static_cast<double>(non_empty);
  s.overall_accuracy = ratio(correct, s.known_scans);
  s.known_rejection = ratio(known_rejected, s.known_scans);
  s.unknown_rejection = ratio(unknown_rejected, s.unknown_scans);
  std::size_t unknown_failed = 0;
  for (std::size_t r = m.known_classes(); r < m.rows(); ++r) unknown_failed += m.failed(r);
  s.unknown_refusal = ratio(unknown_rejected + unknown_failed, s.unknown_scans);
  for (std::size_t c = 0; c < m.known_classes(); ++c) {
    std::size_t right = 0;
    for (std::size_t r = 0; r < m.known_classes(); ++r)
      right += r == c ? m.count(r, c) : m.row_total(r) - m.count(r, c);
    s.one_vs_rest_accuracy.push_back(ratio(right, s.known_scans));
  }
  return s;
}

}  // namespace ironbag::eval
