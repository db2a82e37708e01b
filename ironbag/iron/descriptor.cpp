// IRON descriptors (docs/method.md §2): collect the surfels (cells with a normal), bucket them,
// accumulate both histograms over every pair within r, normalise. The hot loops are kernels of
// detail/kernels.hpp.
#include "ironbag/iron/descriptor.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>

#include "ironbag/core/error.hpp"
#include "ironbag/iron/detail/kernels.hpp"

namespace ironbag {

namespace {
constexpr int kMaxDistanceBins = 64;
// Surfel i's own counts go to this many interleaved copies (see count_pairs).
constexpr std::size_t kLanes = 4;
}  // namespace

struct IronExtractor::Workspace {
  explicit Workspace(const IronConfig& c)
      : config(c), kernels(detail::iron_kernels()), cos_edges(detail::iron_cos_edges(c.angle_bins)), table(cos_edges) {
    pairs = table.valid && kernels.pairs_by_table != nullptr ? kernels.pairs_by_table : kernels.pairs_by_comparison;
  }
  void collect_surfels(const NdtMap& map);
  void sort_into_buckets();
  void accumulate_pairs();
  void count_pairs(std::size_t near);
  void normalise(Descriptors& out) const;

  IronConfig config;
  const detail::IronKernels& kernels;
  detail::PairKernel pairs;
  std::vector<float> cos_edges;
  detail::AngleTable table;
  std::vector<double> cov, normal_ok;      // every cell's covariance and normal, one column each; filter
  std::vector<float> ux, uy, uz, unx, uny, unz;  // the surfels in map order
  std::vector<int> ucell;
  // The surfels sorted by bucket, with detail::kBlock entries of room after the last, and the
  // map cell of each.
  std::vector<float> x, y, z, nx, ny, nz;
  std::vector<int> cell;
  detail::NeighbourBuckets buckets;
  detail::PairBufferStore pair_buffers;
  detail::PairBuffers near{};
  std::vector<std::int32_t> hist1, hist2;    // per surfel D * A counts
  std::vector<std::int32_t> local1, local2;  // surfel i's counts, kLanes interleaved copies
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

// The cells with a well-defined normal (the eigenvalue filter of docs/method.md §2), all cells
// in one kernel call.
void IronExtractor::Workspace::collect_surfels(const NdtMap& map) {
  for (auto* v : {&ux, &uy, &uz, &unx, &uny, &unz}) v->clear();
  ucell.clear();
  const std::size_t cells = map.cells.size();
  if (cov.size() < 9 * cells) cov.resize(9 * cells);
  if (normal_ok.size() < cells) normal_ok.resize(cells);
  double* col[9];
  for (std::size_t k = 0; k < 9; ++k) col[k] = cov.data() + k * cells;
  for (std::size_t c = 0; c < cells; ++c) {
    const Eigen::Matrix3d& v = map.cells[c].covariance;
    col[0][c] = v(0, 0), col[1][c] = v(0, 1), col[2][c] = v(0, 2);
    col[3][c] = v(1, 1), col[4][c] = v(1, 2), col[5][c] = v(2, 2);
  }
  kernels.cell_normals({cells, col[0], col[1], col[2], col[3], col[4], col[5], col[6], col[7], col[8], normal_ok.data()},
                       config.max_planarity_ratio, config.min_linearity_ratio);
  for (std::size_t c = 0; c < cells; ++c) {
    if (normal_ok[c] == 0.0) continue;
    const Eigen::Vector3d& m = map.cells[c].mean;
    ux.push_back(static_cast<float>(m.x())), uy.push_back(static_cast<float>(m.y())), uz.push_back(static_cast<float>(m.z()));
    unx.push_back(static_cast<float>(col[6][c])), uny.push_back(static_cast<float>(col[7][c])), unz.push_back(static_cast<float>(col[8][c]));
    ucell.push_back(static_cast<int>(c));
  }
}

// The surfels in bucket order: every neighbour within r of a surfel is then in at most nine
// runs of consecutive surfels (detail/buckets.hpp).
void IronExtractor::Workspace::sort_into_buckets() {
  const std::size_t n = ucell.size();
  buckets.build(ux.data(), uy.data(), uz.data(), n, config.radius_m);
  const std::vector<int>& order = buckets.order();
  auto gather = [&](const auto& from, auto& to, std::size_t room) {
    to.resize(n + room);
    for (std::size_t k = 0; k < n; ++k) to[k] = from[static_cast<std::size_t>(order[k])];
    std::fill(to.begin() + static_cast<std::ptrdiff_t>(n), to.end(), typename std::decay_t<decltype(to)>::value_type{});
  };
  gather(ux, x, detail::kBlock), gather(uy, y, detail::kBlock), gather(uz, z, detail::kBlock);
  gather(unx, nx, detail::kBlock), gather(uny, ny, detail::kBlock), gather(unz, nz, detail::kBlock);
  gather(ucell, cell, 0);
}

// Every unordered pair within r once (each surfel is paired with the candidates after it), both
// cells' histograms counting it (docs/method.md §2). Counts are integers: exact, and cheap to
// increment.
void IronExtractor::Workspace::accumulate_pairs() {
  const int D = config.distance_bins, A = config.angle_bins, DA = D * A;
  const std::size_t n = cell.size();
  // Histogram entries are indexed by int (PairBuffers::near_row1): far beyond any depth image's.
  if (n * static_cast<std::size_t>(DA) > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw InputError("the cloud has too many IRON surfels (" + std::to_string(n) + ")");
  const double r_sq = config.radius_m * config.radius_m;
  const detail::Binning binning{D, A, static_cast<float>(D / (r_sq + detail::kBinEpsilon)), static_cast<float>(r_sq),
                                cos_edges.data(), &table};
  hist1.assign(n * DA, 0);
  hist2.assign(n * DA, 0);
  local1.resize(kLanes * DA);
  local2.resize(kLanes * DA);
  near = pair_buffers.resize(n, pairs != kernels.pairs_by_table);
  const detail::Surfels surfels{x.data(), y.data(), z.data(), nx.data(), ny.data(), nz.data()};
  for (std::size_t i = 0; i < n; ++i) {
    const detail::Query q{x[i], y[i], z[i], nx[i], ny[i], nz[i]};
    std::fill(local1.begin(), local1.end(), 0);
    std::fill(local2.begin(), local2.end(), 0);
    const detail::CandidateRuns runs = buckets.after(i);
    if (runs.count > 0) count_pairs(pairs(q, surfels, runs, binning, near));
    for (std::size_t lane = 0; lane < kLanes; ++lane)
      for (int b = 0; b < DA; ++b) {
        hist1[i * DA + b] += local1[lane * DA + b];
        hist2[i * DA + b] += local2[lane * DA + b];
      }
  }
}

// The four histogram increments of each of the `near` pairs of surfel i: j's rows in hist1 and
// hist2, and i's, which are the same for every pair, in kLanes interleaved copies (pair t to copy
// t % kLanes) so the increments do not wait for each other's stores.
void IronExtractor::Workspace::count_pairs(std::size_t count) {
  const int DA = config.distance_bins * config.angle_bins;
  std::int32_t *h1 = hist1.data(), *h2 = hist2.data();
  const int *__restrict packed = near.near_packed, *__restrict row1 = near.near_row1;
  std::int32_t* lanes1[kLanes];
  std::int32_t* lanes2[kLanes];
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    lanes1[lane] = local1.data() + lane * static_cast<std::size_t>(DA);
    lanes2[lane] = local2.data() + lane * static_cast<std::size_t>(DA);
  }
  auto increment = [&](std::size_t t, std::size_t lane) {
    const int p = packed[t], a1 = p & detail::kPackMask, r1 = row1[t];
    ++lanes1[lane][a1];
    ++lanes2[lane][(p >> detail::kPackBits) & detail::kPackMask];
    ++h1[r1];
    ++h2[r1 - a1 + (p >> (2 * detail::kPackBits))];
  };
  std::size_t t = 0;
  for (; t + kLanes <= count; t += kLanes)
    for (std::size_t lane = 0; lane < kLanes; ++lane) increment(t + lane, lane);
  for (; t < count; ++t) increment(t, 0);
}

// Row d of both histograms divided by F * n_d (F = non-empty rows): each histogram sums to 1.
// Cells with fewer than min_neighbours neighbours get no descriptor.
void IronExtractor::Workspace::normalise(Descriptors& out) const {
  const int D = config.distance_bins, A = config.angle_bins, DA = D * A;
  const std::size_t n = cell.size();
  // A cell's neighbour count is the total of its first histogram (one entry per neighbour).
  auto neighbours = [&](std::size_t i) {
    std::int32_t total = 0;
    for (int b = 0; b < DA; ++b) total += hist1[i * DA + b];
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
    const std::int32_t* h1 = &hist1[i * DA];
    const std::int32_t* h2 = &hist2[i * DA];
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
    out.cell[row] = cell[i];
    ++row;
  }
}

}  // namespace ironbag
