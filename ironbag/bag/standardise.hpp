#pragma once
// Per-descriptor standardisation (paper V-B, docs/method.md §3): subtract the mean of a
// descriptor's own values and divide by their standard deviation.
#include "ironbag/core/types.hpp"

namespace ironbag {

/// Standardises every row of `descriptors` in place. A row with zero deviation becomes all
/// zeros (its mean is still removed).
void standardise_rows(RowMatrixf& descriptors);

}  // namespace ironbag
