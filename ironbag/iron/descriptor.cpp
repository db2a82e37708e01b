// IRON descriptors (paper IV and V-B, docs/method.md §2): collect the surfels (cells with a
// normal), bucket them, accumulate both histograms over every pair within r, normalise. The hot
// loops are kernels chosen through detail/kernels.hpp.
#include "ironbag/iron/descriptor.hpp"

#include <cstdint>
#include <limits>
#include <string>

#include "ironbag/core/error.hpp"
#include "ironbag/iron/detail/histograms.hpp"
#include "ironbag/iron/detail/kernels.hpp"

namespace ironbag {

namespace {
constexpr int kMaxDistanceBins = 64;
}  // namespace

struct IronExtractor::Workspace {
  explicit Workspace(const IronConfig& c)
      : config(c), kernels(detail::iron_kernels()), cos_edges(detail::iron_cos_edges(c.angle_bins)), table(cos_edges) {
    pairs = table.valid && kernels.pairs_by_table != nullptr ? kernels.pairs_by_table : kernels.pairs_by_comparison;
  }
  void collect_surfels(const NdtMap& map);
  void sort_into_buckets();
  void accumulate_pairs();
  void normalise(Descriptors& out) const;

  IronConfig config;
  const detail::IronKernels& kernels;
  detail::PairKernel pairs;
  std::vector<float> cos_edges;
  detail::AngleTable table;
  // Every cell's covariance entries and normal, one column each, and whether it passes the filter.
  std::vector<double> cells, normal_ok;
  // The surfels: means, normals and map cell, in map order (in_map) and sorted by bucket with
  // detail::kBlock entries of room after the last.
  std::vector<float> in_map[6], x, y, z, nx, ny, nz;
  std::vector<int> cell_in_map, cell;
  detail::NeighbourBuckets buckets;
  detail::PairBufferStore pair_buffers;
  detail::PairHistograms histograms;
};

IronExtractor::IronExtractor(IronConfig config) : config_(config) {
  if (config_.distance_bins < 1 || config_.angle_bins < 1) throw ConfigError("iron bins must be >= 1");
  if (config_.distance_bins > kMaxDistanceBins) throw ConfigError("iron.distance_bins must be <= 64");
  if (static_cast<long long>(config_.distance_bins) * config_.angle_bins > kMaxIronHistogramBins)
    throw ConfigError("iron.distance_bins * iron.angle_bins must be <= " + std::to_string(kMaxIronHistogramBins));
  if (!(config_.radius_m > 0.0)) throw ConfigError("iron.radius_m must be > 0");
  work_ = std::make_unique<Workspace>(config_);
}
IronExtractor::IronExtractor(const IronExtractor& other) : IronExtractor(other.config_) {}
IronExtractor& IronExtractor::operator=(const IronExtractor& other) {
  if (this != &other) *this = IronExtractor(other.config_);
  return *this;
}
IronExtractor::IronExtractor(IronExtractor&&) noexcept = default;
IronExtractor& IronExtractor::operator=(IronExtractor&&) noexcept = default;
IronExtractor::~IronExtractor() = default;

Descriptors IronExtractor::compute(const NdtMap& map) {
  Descriptors out;
  compute(map, out);
  return out;
}

void IronExtractor::compute(const NdtMap& map, Descriptors& out) {
  if (!work_) work_ = std::make_unique<Workspace>(config_);  // moved from
  work_->collect_surfels(map);
  work_->sort_into_buckets();
  work_->accumulate_pairs();
  work_->normalise(out);
}

// The cells with a well-defined normal (the eigenvalue filter of docs/method.md §2): all cells
// in one kernel call.
void IronExtractor::Workspace::collect_surfels(const NdtMap& map) {
  const std::size_t n = map.cells.size();
  if (cells.size() < 9 * n) cells.resize(9 * n);
  if (normal_ok.size() < n) normal_ok.resize(n);
  double* col[9];
  for (std::size_t k = 0; k < 9; ++k) col[k] = cells.data() + k * n;
  for (std::size_t c = 0; c < n; ++c) {
    const Eigen::Matrix3d& v = map.cells[c].covariance;
    col[0][c] = v(0, 0), col[1][c] = v(0, 1), col[2][c] = v(0, 2);
    col[3][c] = v(1, 1), col[4][c] = v(1, 2), col[5][c] = v(2, 2);
  }
  kernels.cell_normals({n, col[0], col[1], col[2], col[3], col[4], col[5], col[6], col[7], col[8], normal_ok.data()},
                       config.max_planarity_ratio, config.min_linearity_ratio);
  for (auto& v : in_map) v.clear();
  cell_in_map.clear();
  for (std::size_t c = 0; c < n; ++c) {
    if (normal_ok[c] == 0.0) continue;
    const Eigen::Vector3d& m = map.cells[c].mean;
    in_map[0].push_back(static_cast<float>(m.x())), in_map[1].push_back(static_cast<float>(m.y()));
    in_map[2].push_back(static_cast<float>(m.z())), in_map[3].push_back(static_cast<float>(col[6][c]));
    in_map[4].push_back(static_cast<float>(col[7][c])), in_map[5].push_back(static_cast<float>(col[8][c]));
    cell_in_map.push_back(static_cast<int>(c));
  }
}

// The surfels in bucket order: the neighbours within r of each are then in at most nine runs of
// consecutive surfels (detail/buckets.hpp).
void IronExtractor::Workspace::sort_into_buckets() {
  const std::size_t n = cell_in_map.size();
  buckets.build(in_map[0].data(), in_map[1].data(), in_map[2].data(), n, config.radius_m);
  auto gather = [&](const auto& from, auto& to, std::size_t room) {
    to.assign(n + room, {});
    for (std::size_t k = 0; k < n; ++k) to[k] = from[static_cast<std::size_t>(buckets.order()[k])];
  };
  std::vector<float>* sorted[6] = {&x, &y, &z, &nx, &ny, &nz};
  for (int k = 0; k < 6; ++k) gather(in_map[k], *sorted[k], detail::kBlock);
  gather(cell_in_map, cell, 0);
}

// Every unordered pair within r once: each surfel with the candidates after it.
void IronExtractor::Workspace::accumulate_pairs() {
  const int D = config.distance_bins, A = config.angle_bins;
  const std::size_t n = cell.size();
  // Histogram entries are indexed by int (PairBuffers::near_row1): far beyond any depth image's.
  if (n * static_cast<std::size_t>(D * A) > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw InputError("the cloud has too many IRON surfels (" + std::to_string(n) + ")");
  const double r_sq = config.radius_m * config.radius_m;
  const detail::Binning binning{D, A, static_cast<float>(D / (r_sq + detail::kBinEpsilon)), static_cast<float>(r_sq),
                                cos_edges.data(), &table};
  const detail::PairBuffers out = pair_buffers.resize(n, pairs != kernels.pairs_by_table);
  const detail::Surfels surfels{x.data(), y.data(), z.data(), nx.data(), ny.data(), nz.data()};
  histograms.reset(n, D * A);
  for (std::size_t i = 0; i < n; ++i) {
    const detail::CandidateRuns runs = buckets.after(i);
    if (runs.count == 0) continue;
    const std::size_t near = pairs({x[i], y[i], z[i], nx[i], ny[i], nz[i]}, surfels, runs, binning, out);
    histograms.add_pairs(i, out.near_packed, out.near_row1, near);
  }
}

// Row d of both histograms divided by F * n_d, with n_d the neighbours in row d and F the rows
// that are not empty: each histogram sums to 1. Cells with fewer than min_neighbours neighbours
// get no descriptor.
void IronExtractor::Workspace::normalise(Descriptors& out) const {
  const int D = config.distance_bins, A = config.angle_bins, DA = D * A;
  const std::size_t n = cell.size();
  auto neighbours = [&](std::size_t i) {  // one H1 entry per neighbour
    std::int32_t total = 0;
    for (int b = 0; b < DA; ++b) total += histograms.h1(i)[b];
    return total;
  };
  std::size_t rows = 0;
  for (std::size_t i = 0; i < n; ++i) rows += neighbours(i) >= config.min_neighbours ? 1 : 0;
  out.values.resize(static_cast<Eigen::Index>(rows), 2 * DA);
  out.cell.resize(rows);
  std::size_t row = 0;
  float nd[kMaxDistanceBins];
  for (std::size_t i = 0; i < n; ++i) {
    if (neighbours(i) < config.min_neighbours) continue;
    const std::int32_t *h1 = histograms.h1(i), *h2 = histograms.h2(i);
    int filled = 0;
    for (int d = 0; d < D; ++d) {
      nd[d] = 0.0f;
      for (int a = 0; a < A; ++a) nd[d] += static_cast<float>(h1[d * A + a]);
      filled += nd[d] > 0.0f ? 1 : 0;
    }
    float* dst = out.values.row(static_cast<Eigen::Index>(row)).data();
    for (int d = 0; d < D; ++d) {
      const float scale = nd[d] > 0.0f ? 1.0f / (static_cast<float>(filled) * nd[d]) : 0.0f;
      for (int a = 0; a < A; ++a) {
        dst[d * A + a] = static_cast<float>(h1[d * A + a]) * scale;
        dst[DA + d * A + a] = static_cast<float>(h2[d * A + a]) * scale;
      }
    }
    out.cell[row++] = cell[i];
  }
}

}  // namespace ironbag
