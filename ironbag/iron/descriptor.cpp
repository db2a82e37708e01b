#include "ironbag/iron/descriptor.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "ironbag/core/error.hpp"

namespace ironbag {

namespace {

// method.md §2: bins are floor(value * bins / (range + 1e-6)).
constexpr double kBinEpsilon = 1e-6;
// Neighbour buckets (edge r) of a dense grid over the surfels: 2^24 buckets at most (a 1 km box
// at r = 0.5 m would need more; such clouds are rejected, not silently mis-handled).
constexpr std::int64_t kMaxBuckets = std::int64_t{1} << 24;
constexpr int kMaxDistanceBins = 64;
constexpr std::size_t kLanes = 4;  // interleaved local histograms of the current cell

}  // namespace

bool cell_normal(const Eigen::Matrix3d& covariance, const IronConfig& config, Eigen::Vector3d& normal) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(covariance);
  const Eigen::Vector3d l = solver.eigenvalues().cwiseMax(0.0);  // ascending: l0 <= l1 <= l2
  if (!(l(2) > 0.0) || !(l(1) > 0.0)) return false;
  if (l(0) / l(1) > config.max_planarity_ratio) return false;   // nearly spherical
  if (l(1) / l(2) < config.min_linearity_ratio) return false;   // needle-like
  normal = solver.eigenvectors().col(0);
  return normal.allFinite();
}

IronExtractor::IronExtractor(IronConfig config) : config_(config) {
  if (config_.distance_bins < 1 || config_.angle_bins < 1) throw ConfigError("iron bins must be >= 1");
  if (config_.distance_bins > kMaxDistanceBins) throw ConfigError("iron.distance_bins must be <= 64");
  if (!(config_.radius_m > 0.0)) throw ConfigError("iron.radius_m must be > 0");
  const double width = (std::numbers::pi / 2 + kBinEpsilon) / config_.angle_bins;
  cos_edges_.clear();
  for (int b = 1; b < config_.angle_bins; ++b) cos_edges_.push_back(static_cast<float>(std::cos(b * width)));
}

Descriptors IronExtractor::compute(const NdtMap& map) {
  Descriptors out;
  compute(map, out);
  return out;
}

void IronExtractor::compute(const NdtMap& map, Descriptors& out) {
  collect_surfels(map);
  sort_into_buckets();
  accumulate_pairs();
  normalise(out);
}

// Cells with a well-defined normal (eigenvalue filter of method.md §2).
void IronExtractor::collect_surfels(const NdtMap& map) {
  for (auto* v : {&mx_, &my_, &mz_, &nx_, &ny_, &nz_}) v->clear();
  cell_.clear();
  for (std::size_t c = 0; c < map.cells.size(); ++c) {
    Eigen::Vector3d n;
    if (!cell_normal(map.cells[c].covariance, config_, n)) continue;
    const Eigen::Vector3d& m = map.cells[c].mean;
    mx_.push_back(static_cast<float>(m.x())), my_.push_back(static_cast<float>(m.y())), mz_.push_back(static_cast<float>(m.z()));
    nx_.push_back(static_cast<float>(n.x())), ny_.push_back(static_cast<float>(n.y())), nz_.push_back(static_cast<float>(n.z()));
    cell_.push_back(static_cast<int>(c));
  }
}

// Counting sort of the surfels into buckets of edge r: every neighbour within r of a surfel lies
// in the 27 buckets around its own. The surfel arrays are reordered bucket by bucket.
void IronExtractor::sort_into_buckets() {
  const std::size_t n = cell_.size();
  if (n == 0) return;
  const float inv_r = static_cast<float>(1.0 / config_.radius_m);
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max()), hi = -lo;
  bucket_of_.resize(n);
  std::vector<Eigen::Vector3i> b(n);  // small: one per surfel
  for (std::size_t i = 0; i < n; ++i) {
    b[i] = Eigen::Vector3i(static_cast<int>(std::floor(mx_[i] * inv_r)), static_cast<int>(std::floor(my_[i] * inv_r)),
                           static_cast<int>(std::floor(mz_[i] * inv_r)));
    lo = lo.cwiseMin(b[i]);
    hi = hi.cwiseMax(b[i]);
  }
  bucket_lo_ = lo;
  bucket_dims_ = hi - lo + Eigen::Vector3i::Ones();
  const std::int64_t buckets = std::int64_t{bucket_dims_.x()} * bucket_dims_.y() * bucket_dims_.z();
  if (buckets > kMaxBuckets) throw InputError("the cloud spans too large a volume for IRON neighbour buckets");
  bucket_start_.assign(static_cast<std::size_t>(buckets) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3i r = b[i] - lo;
    bucket_of_[i] = (r.x() * bucket_dims_.y() + r.y()) * bucket_dims_.z() + r.z();
    ++bucket_start_[static_cast<std::size_t>(bucket_of_[i]) + 1];
  }
  for (std::size_t k = 1; k < bucket_start_.size(); ++k) bucket_start_[k] += bucket_start_[k - 1];
  order_.resize(n);
  std::vector<int> fill(bucket_start_.begin(), bucket_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order_[static_cast<std::size_t>(fill[static_cast<std::size_t>(bucket_of_[i])]++)] = static_cast<int>(i);
  auto permute = [&](auto& v) {
    auto copy = v;
    for (std::size_t k = 0; k < n; ++k) v[k] = copy[static_cast<std::size_t>(order_[k])];
  };
  for (auto* v : {&mx_, &my_, &mz_, &nx_, &ny_, &nz_}) permute(*v);
  permute(cell_);
  permute(bucket_of_);
}

namespace {

// Angle bins of a run of |cos| values with E = A - 1 edges known at compile time (the paper's
// A = 8 -> E = 7), so the compiler vectorises the comparisons; E < 0 means any A.
template <int E>
void angle_bins(const float* __restrict c, std::size_t len, const std::vector<float>& edges, int* __restrict bin) {
  const int count = E >= 0 ? E : static_cast<int>(edges.size());
  const float* __restrict edge = edges.data();
  for (std::size_t k = 0; k < len; ++k) {
    int b = 0;
    for (int e = 0; e < count; ++e) b += c[k] <= edge[e] ? 1 : 0;
    bin[k] = b;
  }
}

void angle_bins_any(const float* c, std::size_t len, const std::vector<float>& edges, int* bin) {
  if (edges.size() == 7) angle_bins<7>(c, len, edges, bin);
  else angle_bins<-1>(c, len, edges, bin);
}

}  // namespace

// Every unordered pair within r once; both cells' histograms get the pair (method.md §2).
// The geometry and bins of a run of candidates are computed in loops the compiler vectorises;
// the histogram increments follow without branches (pairs beyond r go to a scratch row n).
void IronExtractor::accumulate_pairs() {
  const int D = config_.distance_bins, A = config_.angle_bins, DA = D * A;
  const std::size_t n = cell_.size();
  const float r_sq = static_cast<float>(config_.radius_m * config_.radius_m);
  const float dist_scale = static_cast<float>(D / (config_.radius_m * config_.radius_m + kBinEpsilon));
  hist1_.assign((n + 1) * DA, 0.0f);
  hist2_.assign((n + 1) * DA, 0.0f);
  local1_.assign(kLanes * DA, 0.0f);
  local2_.assign(kLanes * DA, 0.0f);
  const int dy_stride = bucket_dims_.z(), dx_stride = bucket_dims_.y() * bucket_dims_.z();
  for (std::size_t i = 0; i < n; ++i) {
    const int bi = bucket_of_[i];
    const int bx = bi / dx_stride, by = (bi / dy_stride) % bucket_dims_.y(), bz = bi % bucket_dims_.z();
    const float xi = mx_[i], yi = my_[i], zi = mz_[i], ux = nx_[i], uy = ny_[i], uz = nz_[i];
    std::fill(local1_.begin(), local1_.end(), 0.0f);
    std::fill(local2_.begin(), local2_.end(), 0.0f);
    for (int ox = std::max(0, bx - 1); ox <= std::min(bucket_dims_.x() - 1, bx + 1); ++ox)
      for (int oy = std::max(0, by - 1); oy <= std::min(bucket_dims_.y() - 1, by + 1); ++oy) {
        // Buckets (ox, oy, bz-1..bz+1) are consecutive in memory: one run of candidates.
        const int row = ox * dx_stride + oy * dy_stride;
        const int z0 = std::max(0, bz - 1), z1 = std::min(bucket_dims_.z() - 1, bz + 1);
        const std::size_t begin = std::max<std::size_t>(i + 1, static_cast<std::size_t>(bucket_start_[static_cast<std::size_t>(row + z0)]));
        const std::size_t end = static_cast<std::size_t>(bucket_start_[static_cast<std::size_t>(row + z1) + 1]);
        if (begin >= end) continue;
        const std::size_t len = end - begin;
        if (c1_.size() < len) {
          for (auto* v : {&d_sq_, &c1_, &c2i_, &c2j_}) v->resize(len);
          for (auto* v : {&dbin_, &a1_, &a2i_, &a2j_}) v->resize(len);
        }
        // Local restrict pointers: the compiler may not assume the member vectors do not alias.
        const float* __restrict px = mx_.data() + begin;
        const float* __restrict py = my_.data() + begin;
        const float* __restrict pz = mz_.data() + begin;
        const float* __restrict qx = nx_.data() + begin;
        const float* __restrict qy = ny_.data() + begin;
        const float* __restrict qz = nz_.data() + begin;
        float* __restrict o_dsq = d_sq_.data();
        float* __restrict o_c1 = c1_.data();
        float* __restrict o_c2i = c2i_.data();
        float* __restrict o_c2j = c2j_.data();
        int* __restrict o_dbin = dbin_.data();
        for (std::size_t k = 0; k < len; ++k) {
          const float dx = xi - px[k], dy = yi - py[k], dz = zi - pz[k];
          const float d_sq = dx * dx + dy * dy + dz * dz;
          const float inv_d = 1.0f / std::sqrt(std::max(d_sq, 1e-30f));
          o_dsq[k] = d_sq;
          o_dbin[k] = std::min(D - 1, static_cast<int>(d_sq * dist_scale));
          o_c1[k] = std::abs(ux * qx[k] + uy * qy[k] + uz * qz[k]);
          o_c2i[k] = std::abs(ux * dx + uy * dy + uz * dz) * inv_d;
          o_c2j[k] = std::abs(qx[k] * dx + qy[k] * dy + qz[k] * dz) * inv_d;
        }
        angle_bins_any(c1_.data(), len, cos_edges_, a1_.data());
        angle_bins_any(c2i_.data(), len, cos_edges_, a2i_.data());
        angle_bins_any(c2j_.data(), len, cos_edges_, a2j_.data());
        // j's rows differ from pair to pair; i's row is the same for the whole run, so its counts
        // go to kLanes interleaved local copies, which breaks the store-to-load dependency chain.
        float* h1 = hist1_.data();
        float* h2 = hist2_.data();
        for (std::size_t k = 0; k < len; ++k) {
          const float near = (d_sq_[k] <= r_sq && d_sq_[k] > 0.0f) ? 1.0f : 0.0f;
          const std::size_t hj_row = near > 0.0f ? begin + k : n;
          const int base = dbin_[k] * A;
          float* lane1 = &local1_[(k % kLanes) * DA];
          float* lane2 = &local2_[(k % kLanes) * DA];
          lane1[base + a1_[k]] += near;
          lane2[base + a2i_[k]] += near;
          h1[hj_row * DA + base + a1_[k]] += 1.0f;
          h2[hj_row * DA + base + a2j_[k]] += 1.0f;
        }
      }
    for (std::size_t lane = 0; lane < kLanes; ++lane)
      for (int b = 0; b < DA; ++b) {
        hist1_[i * DA + b] += local1_[lane * DA + b];
        hist2_[i * DA + b] += local2_[lane * DA + b];
      }
  }
}

// Row d of both histograms divided by F * n_d (F = non-empty rows): each histogram sums to 1.
void IronExtractor::normalise(Descriptors& out) const {
  const int D = config_.distance_bins, A = config_.angle_bins, DA = D * A;
  const std::size_t n = cell_.size();
  // A cell's neighbour count is the total of its first histogram (one entry per neighbour).
  auto neighbours = [&](std::size_t i) {
    float total = 0.0f;
    for (int b = 0; b < DA; ++b) total += hist1_[i * DA + b];
    return static_cast<int>(total);
  };
  std::size_t rows = 0;
  for (std::size_t i = 0; i < n; ++i) rows += neighbours(i) >= config_.min_neighbours ? 1 : 0;
  out.values.resize(static_cast<Eigen::Index>(rows), 2 * DA);
  out.cell.resize(rows);
  std::size_t row = 0;
  float nd[kMaxDistanceBins];
  for (std::size_t i = 0; i < n; ++i) {
    if (neighbours(i) < config_.min_neighbours) continue;
    const float* h1 = &hist1_[i * DA];
    const float* h2 = &hist2_[i * DA];
    int filled = 0;
    for (int d = 0; d < D; ++d) {
      nd[d] = 0.0f;
      for (int a = 0; a < A; ++a) nd[d] += h1[d * A + a];
      filled += nd[d] > 0.0f ? 1 : 0;
    }
    float* dst = out.values.row(static_cast<Eigen::Index>(row)).data();
    for (int d = 0; d < D; ++d) {
      const float scale = nd[d] > 0.0f ? 1.0f / (static_cast<float>(filled) * nd[d]) : 0.0f;
      for (int a = 0; a < A; ++a) {
        dst[d * A + a] = h1[d * A + a] * scale;
        dst[DA + d * A + a] = h2[d * A + a] * scale;
      }
    }
    out.cell[row] = cell_[i];
    ++row;
  }
}

}  // namespace ironbag
