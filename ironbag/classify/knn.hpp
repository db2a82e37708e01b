#pragma once
// Weighted nearest-neighbour vote (paper V-F, docs/method.md §7): with the K_neigh+1 nearest
// training signatures, d_k = dist_k / dist_{K_neigh+1}, w_k = exp(-gamma_neigh d_k), summed per
// class; the largest weight wins.
#include <vector>

#include "ironbag/core/config.hpp"
#include "ironbag/classify/neighbour_index.hpp"

namespace ironbag {

/// Adds the neighbours' weights into `class_weights` (zeroed first, sized to the class count)
/// and returns the winning class (lowest index on a tie). `neighbours` holds up to K_neigh+1
/// neighbours, nearest first; with fewer, the last one found is the normaliser.
int weighted_vote(const Neighbours& neighbours, const std::vector<int>& labels, const KnnConfig& config,
                  std::vector<double>& class_weights);

}  // namespace ironbag
