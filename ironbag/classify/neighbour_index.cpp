#include "ironbag/classify/neighbour_index.hpp"

#include <algorithm>
#include <nanoflann.hpp>

#include "ironbag/core/error.hpp"
#include "ironbag/core/simd.hpp"

namespace ironbag {

namespace {

// The k-d tree fetches a few more candidates than asked, so that rows tied (to float rounding)
// with the k-th are ranked by the same exact rule as the scan.
constexpr int kTieMargin = 4;
constexpr std::size_t kLeafSize = 16;

// The one distance both implementations rank by: the squared L2 distance summed over the
// dimensions in order (a plain loop, so that the scan's column-wise sums below give the same
// float result for every row, and ties stay ties in both implementations).
inline float sq_distance(const RowMatrixf& points, Eigen::Index row, const Eigen::Ref<const VectorXf>& q) {
  const float* p = points.row(row).data();
  float sum = 0.0f;
  for (Eigen::Index d = 0; d < q.size(); ++d) {
    const float diff = p[d] - q(d);
    sum += diff * diff;
  }
  return sum;
}

// Rows per block of the scan's layout: the block's running sums stay in L1 while its K
// dimension slices stream by.
constexpr std::size_t kScanBlock = 64;

// Squared distances of one block of rows: block holds K slices of kScanBlock values (dimension
// d of every row of the block), sum receives kScanBlock distances. Rows are independent, so the
// loop vectorises across rows (AVX2 through IRONBAG_HOT_LOOP) without reordering any row's own
// sum, which stays the dimension-ordered sum of sq_distance.
IRONBAG_HOT_LOOP
void block_distances(const float* __restrict block, const float* __restrict q, std::size_t dims, float* __restrict sum) {
  for (std::size_t i = 0; i < kScanBlock; ++i) sum[i] = 0.0f;
  for (std::size_t d = 0; d < dims; ++d) {
    const float* __restrict slice = block + d * kScanBlock;
    const float qd = q[d];
    for (std::size_t i = 0; i < kScanBlock; ++i) {
      const float diff = slice[i] - qd;
      sum[i] += diff * diff;
    }
  }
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

// The sorted array of the best `keep` (distance, row) pairs so far takes `item` if it is better
// than the worst of them; most rows of a scan fail that first comparison.
inline void offer(std::vector<std::pair<float, int>>& best, std::size_t keep, const std::pair<float, int>& item) {
  if (best.size() == keep && !(item < best.back())) return;
  auto pos = std::upper_bound(best.begin(), best.end(), item);
  if (best.size() == keep) best.pop_back();
  best.insert(pos, item);
}

std::vector<std::pair<float, int>>& thread_best() {
  thread_local std::vector<std::pair<float, int>> best;
  return best;
}

// The exact scan straight over the row-major signatures: the k-d tree's fallback for queries
// with more ties than its margin. Same distances and selection as ScanIndex, so the same result,
// without ScanIndex's re-ordered copy of every signature.
void scan_rows(const RowMatrixf& points, const Eigen::Ref<const VectorXf>& q, int k, Neighbours& out) {
  const std::size_t keep = std::min<std::size_t>(static_cast<std::size_t>(std::max(k, 0)), static_cast<std::size_t>(points.rows()));
  auto& best = thread_best();
  best.clear();
  if (keep > 0)
    for (Eigen::Index i = 0; i < points.rows(); ++i) offer(best, keep, {sq_distance(points, i, q), static_cast<int>(i)});
  keep_smallest(best, static_cast<int>(keep), out);
}

// Exact scan over all rows. The signatures are kept in blocks of kScanBlock rows, each block
// stored dimension by dimension (one contiguous chunk), so the distances are summed in
// vectorised, streaming passes; the k best are then picked in one pass over the distances.
class ScanIndex final : public NeighbourIndex {
 public:
  explicit ScanIndex(const RowMatrixf& points)
      : rows_(static_cast<std::size_t>(points.rows())), dims_(static_cast<std::size_t>(points.cols())),
        blocks_((rows_ + kScanBlock - 1) / kScanBlock * kScanBlock * dims_, 0.0f) {
    for (std::size_t r = 0; r < rows_; ++r)
      for (std::size_t d = 0; d < dims_; ++d)
        blocks_[(r / kScanBlock) * kScanBlock * dims_ + d * kScanBlock + r % kScanBlock] =
            points(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(d));
  }
  void query(const Eigen::Ref<const VectorXf>& q, int k, Neighbours& out) const override {
    const std::size_t keep = std::min<std::size_t>(static_cast<std::size_t>(std::max(k, 0)), rows_);
    auto& best = thread_best();
    best.clear();
    if (keep == 0) {
      keep_smallest(best, 0, out);
      return;
    }
    std::vector<float>& sum = out.scratch;
    sum.resize(kScanBlock);
    for (std::size_t b = 0; b * kScanBlock < rows_; ++b) {
      // Ref<const VectorXf> has inner stride 1: q.data() is contiguous.
      block_distances(&blocks_[b * kScanBlock * dims_], q.data(), dims_, sum.data());
      const std::size_t first = b * kScanBlock, count = std::min(kScanBlock, rows_ - first);
      for (std::size_t i = 0; i < count; ++i) offer(best, keep, {sum[i], static_cast<int>(first + i)});
    }
    keep_smallest(best, static_cast<int>(keep), out);
  }
  IndexKind kind() const override { return IndexKind::Scan; }

 private:
  std::size_t rows_, dims_;
  std::vector<float> blocks_;  // block b, dimension d, row i of the block: [(b * dims + d) * kScanBlock + i]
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
      scan_rows(points_, q, k, out);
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
