#pragma once
// Confusion matrix of an evaluation (paper Tables I and II): rows are true classes (known
// classes first, then unknown classes), columns are predicted known classes plus, when
// rejection is on, `unknown`. Scans that gave no descriptor at all are counted per row as
// `failed`: they are in the row totals, so they lower accuracy instead of vanishing.
#include <cstddef>
#include <string>
#include <vector>

namespace ironbag::eval {

/// Prediction code of a rejected scan (Classification::label == -1).
inline constexpr int kRejected = -1;
/// Prediction code of a scan that could not be classified (no descriptor).
inline constexpr int kFailed = -2;

class ConfusionMatrix {
 public:
  ConfusionMatrix() = default;
  /// `known` classes are rows 0..k-1 and columns 0..k-1; `unknown` classes are rows k.. and
  /// need `unknown_column` (they can only be right by being rejected).
  ConfusionMatrix(std::vector<std::string> known, std::vector<std::string> unknown, bool unknown_column);

  /// Counts one classification of a scan of row `true_row` as `predicted` (a known class,
  /// kRejected or kFailed). Throws InputError for an index out of range, or kRejected
  /// without an unknown column.
  void add(int true_row, int predicted);
  /// Adds the counts of a matrix of the same layout (throws InputError otherwise).
  void merge(const ConfusionMatrix& other);

  std::size_t rows() const { return row_names_.size(); }
  std::size_t columns() const { return column_names_.size(); }
  std::size_t known_classes() const { return known_; }
  bool has_unknown_column() const { return unknown_column_; }
  /// Column of `unknown` (== known_classes()) when there is one.
  std::size_t unknown_column() const { return known_; }
  const std::vector<std::string>& row_names() const { return row_names_; }
  const std::vector<std::string>& column_names() const { return column_names_; }

  std::size_t count(std::size_t row, std::size_t column) const { return counts_[row][column]; }
  std::size_t failed(std::size_t row) const { return failed_[row]; }
  /// Classifications of the row, failed ones included.
  std::size_t row_total(std::size_t row) const;
  /// Every classification counted (sum of every row total).
  std::size_t total() const;
  /// count / row_total in percent (0 for an empty row).
  double row_percent(std::size_t row, std::size_t column) const;

 private:
  std::vector<std::string> row_names_, column_names_;
  std::size_t known_ = 0;
  bool unknown_column_ = false;
  std::vector<std::vector<std::size_t>> counts_;
  std::vector<std::size_t> failed_;
};

/// The figures a user compares (fractions in [0, 1]; NaN when there is nothing to count).
struct ConfusionSummary {
  std::vector<double> class_accuracy;  ///< per known class: correct / row total
  double mean_accuracy = 0;            ///< mean of class_accuracy over non-empty rows
  double overall_accuracy = 0;         ///< correct / all known-class classifications
  std::vector<double> unknown_class_rejection;  ///< per unknown class: rejected / row total
  double unknown_rejection = 0;        ///< rejected unknown scans / all unknown scans
  double known_rejection = 0;          ///< rejected known scans / all known scans
  /// Unknown scans given no known label: rejected, or failed (no descriptor, so no answer).
  double unknown_refusal = 0;
  /// Per known class c, the accuracy of "c or not c" over the known scans: scans of c called c
  /// plus scans of other classes not called c (rejected or failed ones count as "not c"), over
  /// all known scans. For human: how well people are told from everything else.
  std::vector<double> one_vs_rest_accuracy;
  std::size_t known_scans = 0, unknown_scans = 0, failed = 0;
};

ConfusionSummary summarise(const ConfusionMatrix& matrix);

}  // namespace ironbag::eval
