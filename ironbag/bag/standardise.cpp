#include "ironbag/bag/standardise.hpp"

#include <cmath>

namespace ironbag {

void standardise_rows(RowMatrixf& descriptors) {
  const Eigen::Index cols = descriptors.cols();
  if (cols == 0) return;
  for (Eigen::Index r = 0; r < descriptors.rows(); ++r) {
    auto row = descriptors.row(r);
    const float mean = row.sum() / static_cast<float>(cols);
    row.array() -= mean;
    const float sd = std::sqrt(row.squaredNorm() / static_cast<float>(cols));  // population deviation
    if (sd > 0.0f) row /= sd;  // a constant descriptor stays all zeros
  }
}

}  // namespace ironbag
