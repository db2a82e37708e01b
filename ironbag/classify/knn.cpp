#include "ironbag/classify/knn.hpp"

#include <algorithm>
#include <cmath>

#include "ironbag/core/error.hpp"

namespace ironbag {

int weighted_vote(const Neighbours& neighbours, const std::vector<int>& labels, const KnnConfig& config,
                  std::vector<double>& class_weights) {
  std::fill(class_weights.begin(), class_weights.end(), 0.0);
  const std::size_t found = neighbours.index.size();
  if (found == 0 || class_weights.empty()) throw InputError("weighted vote without neighbours or classes");
  for (std::size_t k = 0; k < found; ++k) {
    const auto row = static_cast<std::size_t>(neighbours.index[k]);
    if (row >= labels.size() || labels[row] < 0 || static_cast<std::size_t>(labels[row]) >= class_weights.size())
      throw InputError("weighted vote: neighbour " + std::to_string(row) + " has no valid label");
  }
  // Paper V-F: the (K_neigh+1)-th neighbour normalises the distances of the first K_neigh.
  // With fewer training signatures, the last one found normalises the others; a lone
  // neighbour votes with weight exp(0) = 1.
  const std::size_t voters = found > static_cast<std::size_t>(config.neighbours)
                                 ? static_cast<std::size_t>(config.neighbours)
                                 : std::max<std::size_t>(1, found - 1);
  const double norm = neighbours.distance[std::min(found - 1, voters)];
  for (std::size_t k = 0; k < voters; ++k) {
    const double d = (found > 1 && norm > 0.0) ? neighbours.distance[k] / norm : 0.0;  // 0 <= d_k <= 1
    class_weights[static_cast<std::size_t>(labels[static_cast<std::size_t>(neighbours.index[k])])] +=
        std::exp(-config.gamma * d);
  }
  return static_cast<int>(std::max_element(class_weights.begin(), class_weights.end()) - class_weights.begin());
}

}  // namespace ironbag
