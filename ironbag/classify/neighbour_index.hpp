#pragma once
// Exact nearest-neighbour search over the training signatures (rows of a matrix). Two
// implementations with identical results: a k-d tree (nanoflann, as in the paper) and a
// vectorised exact scan. Signatures have K = 50 dimensions, where k-d trees often lose to a
// scan; `bench` measures both and the faster is the default.
// Threading: an index is immutable after construction; query() may be called from many threads
// at once, each with its own `Neighbours`.
#include <memory>
#include <vector>

#include "ironbag/core/types.hpp"

namespace ironbag {

struct Neighbours {
  std::vector<int> index;        ///< rows of the signature matrix, nearest first
  std::vector<float> distance;   ///< L2 distance (not squared), same order
  std::vector<float> scratch;    ///< workspace of the scan
};

enum class IndexKind { KdTree, Scan };

class NeighbourIndex {
 public:
  virtual ~NeighbourIndex() = default;
  /// Fills `out` with the k nearest rows to `query` (fewer when there are fewer rows). Ties in
  /// distance are broken by the lower row index, in both implementations.
  virtual void query(const Eigen::Ref<const VectorXf>& query, int k, Neighbours& out) const = 0;
  virtual IndexKind kind() const = 0;
};

/// `points` must outlive the index (the k-d tree is a view of it; the scan keeps a re-ordered
/// copy).
std::unique_ptr<NeighbourIndex> make_index(const RowMatrixf& points, IndexKind kind);

}  // namespace ironbag
