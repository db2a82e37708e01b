#include "ironbag/classify/neighbour_index.hpp"

#include <algorithm>
#include <nanoflann.hpp>

#include "ironbag/core/error.hpp"

namespace ironbag {

namespace {

// The k-d tree fetches a few more candidates than asked, so that rows tied (to float rounding)
// with the k-th are ranked by the same exact rule as the scan.
constexpr int kTieMargin = 4;
constexpr std::size_t kLeafSize = 16;

// The one distance both implementations rank by: L2 of the difference, summed by Eigen.
inline float sq_distance(const RowMatrixf& points, Eigen::Index row, const Eigen::Ref<const VectorXf>& q) {
  return (points.row(row).transpose() - q).squaredNorm();
}

// Keeps the k smallest (distance, index) pairs, ordered; ties by lower index.
void keep_smallest(std::vector<std::pair<float, int>>& candidates, int k, Neighbours& out) {
  const std::size_t keep = std::min<std::size_t>(static_cast<std::size_t>(k), candidates.size());
  std::partial_sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(keep), candidates.end());
  out.index.resize(keep);
  out.distance.resize(keep);
  for (std::size_t i = 0; i < keep; ++i) {
    out.index[i] = candidates[i].second;
    out.distance[i] = std::sqrt(candidates[i].first);
  }
}

// Vectorised exact scan over all rows.
class ScanIndex final : public NeighbourIndex {
 public:
  explicit ScanIndex(const RowMatrixf& points) : points_(points) {}
  void query(const Eigen::Ref<const VectorXf>& q, int k, Neighbours& out) const override {
    const Eigen::Index n = points_.rows();
    const std::size_t keep = std::min<std::size_t>(static_cast<std::size_t>(std::max(k, 0)), static_cast<std::size_t>(n));
    auto& best = thread_best();
    best.clear();
    if (keep == 0) {
      keep_smallest(best, 0, out);
      return;
    }
    // A sorted array of the best `keep` so far; most rows fail the first comparison.
    for (Eigen::Index i = 0; i < n; ++i) {
      const float d = sq_distance(points_, i, q);
      if (best.size() == keep && !(std::pair<float, int>(d, static_cast<int>(i)) < best.back())) continue;
      const std::pair<float, int> item(d, static_cast<int>(i));
      auto pos = std::upper_bound(best.begin(), best.end(), item);
      if (best.size() == keep) best.pop_back();
      best.insert(pos, item);
    }
    keep_smallest(best, static_cast<int>(keep), out);
  }
  IndexKind kind() const override { return IndexKind::Scan; }

 private:
  static std::vector<std::pair<float, int>>& thread_best() {
    thread_local std::vector<std::pair<float, int>> best;
    return best;
  }
  const RowMatrixf& points_;
};

// nanoflann adaptor: a view over the contiguous row-major signature matrix (style habit 12).
struct MatrixAdaptor {
  const RowMatrixf& m;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(m.rows()); }
  float kdtree_get_pt(std::size_t idx, std::size_t dim) const {
    return m(static_cast<Eigen::Index>(idx), static_cast<Eigen::Index>(dim));
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
};

class KdTreeIndex final : public NeighbourIndex {
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, MatrixAdaptor>, MatrixAdaptor,
                                                   -1, std::uint32_t>;

 public:
  explicit KdTreeIndex(const RowMatrixf& points)
      : points_(points), adaptor_{points}, tree_(static_cast<int>(points.cols()), adaptor_,
                                                 nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize)) {}
  void query(const Eigen::Ref<const VectorXf>& q, int k, Neighbours& out) const override {
    const std::size_t n = static_cast<std::size_t>(points_.rows());
    const std::size_t fetch = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(k, 0) + kTieMargin));
    thread_local std::vector<std::uint32_t> idx;
    thread_local std::vector<float> dist;
    thread_local std::vector<std::pair<float, int>> candidates;
    idx.resize(fetch);
    dist.resize(fetch);
    candidates.clear();
    if (fetch > 0) {
      const VectorXf qc = q;  // nanoflann wants a contiguous pointer
      nanoflann::KNNResultSet<float, std::uint32_t> result(fetch);
      result.init(idx.data(), dist.data());
      tree_.findNeighbors(result, qc.data(), nanoflann::SearchParams());
      for (std::size_t i = 0; i < result.size(); ++i)
        candidates.emplace_back(sq_distance(points_, idx[i], q), static_cast<int>(idx[i]));
    }
    // More rows tied with the k-th than the margin covers: which of them nanoflann returned
    // depends on the tree walk, so rank this query by the exact scan instead.
    std::sort(candidates.begin(), candidates.end());
    const std::size_t kk = std::min<std::size_t>(static_cast<std::size_t>(std::max(k, 0)), candidates.size());
    if (kk > 0 && candidates.size() == fetch && fetch < n && candidates.back().first == candidates[kk - 1].first) {
      ScanIndex(points_).query(q, k, out);
      return;
    }
    keep_smallest(candidates, k, out);
  }
  IndexKind kind() const override { return IndexKind::KdTree; }

 private:
  const RowMatrixf& points_;
  MatrixAdaptor adaptor_;
  Tree tree_;
};

}  // namespace

std::unique_ptr<NeighbourIndex> make_index(const RowMatrixf& points, IndexKind kind) {
  if (points.rows() == 0) throw InputError("a neighbour index needs at least one training signature");
  if (kind == IndexKind::KdTree) return std::make_unique<KdTreeIndex>(points);
  return std::make_unique<ScanIndex>(points);
}

}  // namespace ironbag
