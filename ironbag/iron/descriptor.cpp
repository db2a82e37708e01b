#include "ironbag/iron/descriptor.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "ironbag/core/error.hpp"
#include "ironbag/core/simd.hpp"

#if IRONBAG_HAVE_DISPATCH
#include <immintrin.h>
#endif

namespace ironbag {

namespace {

// method.md §2: bins are floor(value * bins / (range + 1e-6)).
constexpr double kBinEpsilon = 1e-6;
// Neighbour buckets (edge r) of a dense grid over the surfels: 2^24 buckets at most (a 1 km box
// at r = 0.5 m would need more; such clouds are rejected, not silently mis-handled).
constexpr std::int64_t kMaxBuckets = std::int64_t{1} << 24;
constexpr int kMaxDistanceBins = 64;
constexpr std::size_t kLanes = 4;  // interleaved local histograms of the current cell
// Candidates are binned in whole blocks of this many (the floats of one AVX-512 vector): a run
// (25 candidates on average) then has no scalar remainder loop, which took a third of the time.
// The surfel arrays have kBlock entries of room past their end; what is computed from them is
// marked beyond r (see Codes), so it never counts.
constexpr std::size_t kBlock = 16;

// std::max by value: std::max returns a reference, and references to temporaries kept GCC from
// vectorising the loop.
[[gnu::always_inline]] inline double max_of(double a, double b) { return a < b ? b : a; }
[[gnu::always_inline]] inline double min_of(double a, double b) { return b < a ? b : a; }

// The eigenvalue filter and the normal of n cells, in one branch-free loop that GCC vectorises
// (IRONBAG_HOT_LOOP). Eigen's closed form (SelfAdjointEigenSolver::computeDirect) costs an atan2
// and a sincos per cell, one cell at a time, and the normal's branches missed often: 112 ns a
// cell. This loop saves about 95 of them (IRON 15% faster on scans of 20,000-50,000 points), with
// the same descriptors to the bit on the 400 check scans. Written here because no packaged
// library solves many 3x3 eigenproblems at once.
//
// Eigenvalues: the covariance is scaled by its largest entry, shifted by m = trace / 3 and
// divided by p = sqrt(|C - m I|_F^2 / 6); the shifted eigenvalues t of B = (C - m I) / p are the
// roots of t^3 - 3 t - det(B) = 0, all in [-2, 2]. The smallest, t0 in [-2, -1], is found by
// Newton's method from g = -1 - sqrt((2 - det B) / 3): f(g) <= 0 and f is concave and rising
// left of t0, so the steps approach t0 from the left and never overshoot. Eight steps reach full
// precision whenever t0 is a simple root (every cell with l0 well below l1, that is every cell
// the filter keeps; four already pass the hard cases of test_iron's CellNormal.RotatedCells...);
// near the double root t0 = -1 (l0 = l1) convergence is linear, and such cells
// fail the filter (l0 / l1 > max_planarity_ratio) by a wide margin. The other two roots follow
// from the quadratic left after dividing out t0: t = (-t0 +- sqrt(12 - 3 t0^2)) / 2.
//
// The normal is the null vector of C - l0 I: the largest cross product of two of its rows. For
// the cells the filter keeps, l0 <= 0.9 l1, so the cross product is well conditioned.
//
// Raw restrict parameters: GCC honours restrict on parameters, not on local copies of struct
// fields (and without it the loop needs more run-time alias checks than GCC makes). ok[i] is a
// double (1 or 0) because GCC would not vectorise the select into a 64-bit integer.
IRONBAG_HOT_LOOP
void cell_normals(std::size_t n, const double* __restrict xx, const double* __restrict xy,
                  const double* __restrict xz, const double* __restrict yy, const double* __restrict yz,
                  const double* __restrict zz, double max_planarity_ratio, double min_linearity_ratio,
                  double* __restrict nx, double* __restrict ny, double* __restrict nz, double* __restrict ok) {
  constexpr double kHuge = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < n; ++i) {
    // Scaled by the largest entry, so no square below under- or overflows.
    const double scale = max_of(max_of(max_of(std::abs(xx[i]), std::abs(xy[i])), std::abs(xz[i])),
                                max_of(max_of(std::abs(yy[i]), std::abs(yz[i])), std::abs(zz[i])));
    const bool nonzero = (scale > 0.0) & (scale <= kHuge);
    const double inv_scale = 1.0 / (nonzero ? scale : 1.0);
    const double s00 = xx[i] * inv_scale, s01 = xy[i] * inv_scale, s02 = xz[i] * inv_scale,
                 s11 = yy[i] * inv_scale, s12 = yz[i] * inv_scale, s22 = zz[i] * inv_scale;
    const double m = (s00 + s11 + s22) / 3.0;
    const double a00 = s00 - m, a11 = s11 - m, a22 = s22 - m;
    const double p2 = (a00 * a00 + a11 * a11 + a22 * a22 + 2.0 * (s01 * s01 + s02 * s02 + s12 * s12)) / 6.0;
    const bool spread = p2 > 0.0;  // otherwise C = m I: l0 = l1, dropped
    const double p = std::sqrt(spread ? p2 : 1.0), inv_p = 1.0 / p;
    const double b00 = a00 * inv_p, b11 = a11 * inv_p, b22 = a22 * inv_p, b01 = s01 * inv_p, b02 = s02 * inv_p,
                 b12 = s12 * inv_p;
    const double det = b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02) + b02 * (b01 * b12 - b11 * b02);
    const double half_det = min_of(1.0, max_of(-1.0, 0.5 * det));
    double t = -1.0 - std::sqrt((2.0 / 3.0) * (1.0 - half_det));
    for (int step = 0; step < 8; ++step) {
      const double f = min_of(0.0, (t * t - 3.0) * t - 2.0 * half_det);
      const double slope = max_of(1e-300, 3.0 * (t * t - 1.0));
      t -= f / slope;
    }
    const double root = std::sqrt(max_of(0.0, 12.0 - 3.0 * t * t));
    const double e0 = m + p * t, e1 = m + p * ((-t - root) * 0.5), e2 = m + p * ((-t + root) * 0.5);
    const double l0 = max_of(0.0, e0), l1 = max_of(0.0, e1), l2 = max_of(0.0, e2);
    const bool positive = (l1 > 0.0) & (l2 > 0.0);
    const double planarity = l0 / (positive ? l1 : 1.0), linearity = l1 / (positive ? l2 : 1.0);
    // Rows of S - l0 I (S = C / scale: the same null vector).
    const double r00 = s00 - e0, r11 = s11 - e0, r22 = s22 - e0;
    // row0 x row1, row0 x row2, row1 x row2 of [[r00 s01 s02] [s01 r11 s12] [s02 s12 r22]].
    const double c01x = s01 * s12 - s02 * r11, c01y = s02 * s01 - r00 * s12, c01z = r00 * r11 - s01 * s01;
    const double c02x = s01 * r22 - s02 * s12, c02y = s02 * s02 - r00 * r22, c02z = r00 * s12 - s01 * s02;
    const double c12x = r11 * r22 - s12 * s12, c12y = s12 * s02 - s01 * r22, c12z = s01 * s12 - r11 * s02;
    const double n01 = c01x * c01x + c01y * c01y + c01z * c01z, n02 = c02x * c02x + c02y * c02y + c02z * c02z,
                 n12 = c12x * c12x + c12y * c12y + c12z * c12z;
    const bool first = (n01 >= n02) & (n01 >= n12), second = !(n01 >= n02) & (n02 >= n12);
    const double bx = first ? c01x : (second ? c02x : c12x), by = first ? c01y : (second ? c02y : c12y),
                 bz = first ? c01z : (second ? c02z : c12z);
    const double norm_sq = max_of(n01, max_of(n02, n12));
    const bool has_normal = norm_sq > 0.0;
    const double length = std::sqrt(has_normal ? norm_sq : 1.0);
    const double ux = bx / length, uy = by / length, uz = bz / length;
    const bool fx = std::abs(ux) <= kHuge, fy = std::abs(uy) <= kHuge, fz = std::abs(uz) <= kHuge;
    const bool finite = fx & fy & fz;
    nx[i] = ux, ny[i] = uy, nz[i] = uz;
    // & rather than &&: short-circuit branches would keep the loop from vectorising.
    const bool pass = nonzero & spread & positive & !(planarity > max_planarity_ratio) &
                      !(linearity < min_linearity_ratio) & has_normal & finite;
    ok[i] = pass ? 1.0 : 0.0;
  }
}

}  // namespace

bool cell_normal(const Eigen::Matrix3d& covariance, const IronConfig& config, Eigen::Vector3d& normal) {
  const Eigen::Matrix3d& v = covariance;
  const double xx = v(0, 0), xy = v(0, 1), xz = v(0, 2), yy = v(1, 1), yz = v(1, 2), zz = v(2, 2);
  double ok = 0.0;
  cell_normals(1, &xx, &xy, &xz, &yy, &yz, &zz, config.max_planarity_ratio, config.min_linearity_ratio, &normal.x(),
               &normal.y(), &normal.z(), &ok);
  return ok != 0.0;
}

IronExtractor::IronExtractor(IronConfig config) : config_(config) {
  if (config_.distance_bins < 1 || config_.angle_bins < 1) throw ConfigError("iron bins must be >= 1");
  if (config_.distance_bins > kMaxDistanceBins) throw ConfigError("iron.distance_bins must be <= 64");
  if (static_cast<long long>(config_.distance_bins) * config_.angle_bins > kMaxIronHistogramBins)
    throw ConfigError("iron.distance_bins * iron.angle_bins must be <= " + std::to_string(kMaxIronHistogramBins));
  if (!(config_.radius_m > 0.0)) throw ConfigError("iron.radius_m must be > 0");
  cos_edges_ = detail::iron_cos_edges(config_.angle_bins);
  table_ = detail::AngleTable(cos_edges_);
}

namespace detail {

std::vector<float> iron_cos_edges(int angle_bins) {
  const double width = (std::numbers::pi / 2 + kBinEpsilon) / angle_bins;
  std::vector<float> edges;
  for (int b = 1; b < angle_bins; ++b) edges.push_back(static_cast<float>(std::cos(b * width)));
  return edges;
}

namespace {
int table_cell(float c) { return std::min(static_cast<int>(c * AngleTable::kCells), AngleTable::kCells - 1); }
}  // namespace

AngleTable::AngleTable(const std::vector<float>& descending_edges) {
  edge.fill(-1.0f);
  above.fill(0);
  valid = true;
  for (const float e : descending_edges) {
    const int cell = table_cell(e);
    valid = valid && edge[cell] < 0.0f;
    edge[cell] = e;
    for (int k = 0; k < cell; ++k) ++above[k];
  }
}

int AngleTable::bin(float c) const {
  const int cell = table_cell(c);
  return above[cell] + (c <= edge[cell] ? 1 : 0);
}

}  // namespace detail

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

// Cells with a well-defined normal (eigenvalue filter of method.md §2), all cells at once.
void IronExtractor::collect_surfels(const NdtMap& map) {
  for (auto* v : {&mx_, &my_, &mz_, &nx_, &ny_, &nz_}) v->clear();
  cell_.clear();
  const std::size_t cells = map.cells.size();
  if (cov_.size() < 9 * cells) cov_.resize(9 * cells);
  if (normal_ok_.size() < cells) normal_ok_.resize(cells);
  double* col[9];
  for (std::size_t k = 0; k < 9; ++k) col[k] = cov_.data() + k * cells;
  for (std::size_t c = 0; c < cells; ++c) {
    const Eigen::Matrix3d& v = map.cells[c].covariance;
    col[0][c] = v(0, 0), col[1][c] = v(0, 1), col[2][c] = v(0, 2);
    col[3][c] = v(1, 1), col[4][c] = v(1, 2), col[5][c] = v(2, 2);
  }
  cell_normals(cells, col[0], col[1], col[2], col[3], col[4], col[5], config_.max_planarity_ratio,
               config_.min_linearity_ratio, col[6], col[7], col[8], normal_ok_.data());
  for (std::size_t c = 0; c < cells; ++c) {
    if (normal_ok_[c] == 0.0) continue;
    const Eigen::Vector3d& m = map.cells[c].mean;
    mx_.push_back(static_cast<float>(m.x())), my_.push_back(static_cast<float>(m.y())), mz_.push_back(static_cast<float>(m.z()));
    nx_.push_back(static_cast<float>(col[6][c])), ny_.push_back(static_cast<float>(col[7][c])), nz_.push_back(static_cast<float>(col[8][c]));
    cell_.push_back(static_cast<int>(c));
  }
}

// Counting sort of the surfels into buckets of edge r: every neighbour within r of a surfel lies
// in the 27 buckets around its own. The surfel arrays are reordered bucket by bucket.
void IronExtractor::sort_into_buckets() {
  const std::size_t n = cell_.size();
  bucket_dims_.setZero();  // (a cloud without surfels leaves no dimensions of an earlier one behind)
  if (n == 0) return;
  const float inv_r = static_cast<float>(1.0 / config_.radius_m);
  // Bucket coordinates floor(m / r) must fit an int with room for the extent (2^30); a tiny radius
  // or far coordinates are refused here, before any conversion could overflow.
  constexpr float kMaxBucketCoordinate = 0x1p30f;
  const auto shortest = [](double value) {
    char text[32];
    return std::string(text, std::to_chars(text, text + sizeof text, value).ptr);
  };
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max()), hi = -lo;
  bucket_of_.resize(n);
  std::vector<Eigen::Vector3i> b(n);  // small: one per surfel
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f f(std::floor(mx_[i] * inv_r), std::floor(my_[i] * inv_r), std::floor(mz_[i] * inv_r));
    if (!(f.cwiseAbs().maxCoeff() < kMaxBucketCoordinate))
      throw InputError("a cell mean lies " + shortest(f.cwiseAbs().maxCoeff()) + " IRON radii (iron.radius_m = " +
                       shortest(config_.radius_m) + " m) from the origin, more than the limit of 2^30");
    b[i] = f.cast<int>();
    lo = lo.cwiseMin(b[i]);
    hi = hi.cwiseMax(b[i]);
  }
  const Eigen::Matrix<std::int64_t, 3, 1> dims = (hi.cast<std::int64_t>() - lo.cast<std::int64_t>()).array() + 1;
  if (dims.maxCoeff() > kMaxBuckets || dims.x() * dims.y() > kMaxBuckets || dims.prod() > kMaxBuckets)
    throw InputError("the cloud spans " + std::to_string(dims.x()) + " x " + std::to_string(dims.y()) + " x " +
                     std::to_string(dims.z()) + " IRON neighbour buckets of iron.radius_m = " +
                     shortest(config_.radius_m) + " m, more than the limit of " + std::to_string(kMaxBuckets));
  bucket_dims_ = dims.cast<int>();
  const std::int64_t buckets = dims.prod();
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
  for (auto* v : {&mx_, &my_, &mz_, &nx_, &ny_, &nz_}) v->resize(n + kBlock, 0.0f);  // see kBlock
}

namespace {

// The surfel arrays (structure of arrays, sorted by bucket).
struct Surfels {
  const float *x, *y, *z, *nx, *ny, *nz;
};
// The candidate neighbours j of surfel i: up to nine runs of consecutive surfels
// [begin[r], begin[r] + len[r]).
struct Runs {
  std::array<std::size_t, 9> begin, len;
  std::size_t count = 0;
};
struct Query {
  float x, y, z, nx, ny, nz;
};
// Per-candidate output of pair_codes(), the runs one after the other, each in whole blocks of
// kBlock (entries past a run's end get d_sq = infinity, so they never count): the three
// histogram bins d * A + a of the pair packed in one word (a1 | a2 seen from i << 10 | a2 seen
// from j << 20, see kMaxIronHistogramBins), and jrow = j * D * A, the first entry of j's
// histogram rows. Then, compacted to the front for the pairs within r only: the packed bins and
// row1 = jrow + a1 bin. (c1 ... code2j are scratch for more than kFusedAngleBins angle bins.)
struct Codes {
  float *d_sq, *c1, *c2i, *c2j;
  int *code1, *code2i, *code2j, *packed, *jrow;
  int *near_packed, *near_row1;
};
constexpr int kPackBits = 10;
constexpr int kPackMask = (1 << kPackBits) - 1;
static_assert(kMaxIronHistogramBins <= (1 << kPackBits));
[[gnu::always_inline]] inline int pack_bins(int a1, int a2i, int a2j) {
  return a1 | (a2i << kPackBits) | (a2j << (2 * kPackBits));
}
struct Binning;
// A pair kernel that bins by table and compacts as it goes (pair_near_table and its AVX2 version):
// one run of candidates appended to near_packed and near_row1 from `count`; returns the new count.
using NearKernel = std::size_t (*)(const float* px, const float* py, const float* pz, const float* qx,
                                   const float* qy, const float* qz, std::size_t len, const Query& q,
                                   const Binning& bin, int first_row, int DA, int* near_packed, int* near_row1,
                                   std::size_t count);
struct Binning {
  int distance_bins, angle_bins;
  float dist_scale, r_sq;
  const float* cos_edges;         // angle_bins - 1 descending cosines of the angle bin edges
  const detail::AngleTable* table;
  NearKernel near_kernel;         // bins by `table` when set; otherwise pair_codes compares
};

// The geometry of one run (see pair_codes). Raw restrict parameters: GCC honours restrict on
// parameters (also once inlined), not on local copies of struct fields.
[[gnu::always_inline]] inline void pair_geometry(const float* __restrict px, const float* __restrict py,
                                                 const float* __restrict pz, const float* __restrict qx,
                                                 const float* __restrict qy, const float* __restrict qz,
                                                 std::size_t len, Query q, float dist_scale, int last_row, int A,
                                                 float* __restrict o_dsq, float* __restrict o_c1,
                                                 float* __restrict o_c2i, float* __restrict o_c2j,
                                                 int* __restrict o_code1, int* __restrict o_code2i,
                                                 int* __restrict o_code2j) {
  for (std::size_t k = 0; k < len; ++k) {
    const float dx = q.x - px[k], dy = q.y - py[k], dz = q.z - pz[k];
    const float d_sq = dx * dx + dy * dy + dz * dz;
    const float inv_d = 1.0f / std::sqrt(std::max(d_sq, 1e-30f));
    o_dsq[k] = d_sq;
    const int base = std::min(last_row, static_cast<int>(d_sq * dist_scale)) * A;
    o_code1[k] = base, o_code2i[k] = base, o_code2j[k] = base;
    o_c1[k] = std::abs(q.nx * qx[k] + q.ny * qy[k] + q.nz * qz[k]);
    o_c2i[k] = std::abs(q.nx * dx + q.ny * dy + q.nz * dz) * inv_d;
    o_c2j[k] = std::abs(qx[k] * dx + qy[k] * dy + qz[k] * dz) * inv_d;
  }
}

// pair_geometry and angle_bins in one pass, for up to kFusedAngleBins angle bins: the edge
// cosines stay in registers (padded with -1, which no |cosine| is at or below) and the cosines
// are never stored. The two-pass form reloads and rewrites the three code arrays once per edge.
constexpr int kFusedAngleBins = 8;  // the paper's A
using FusedEdges = std::array<float, kFusedAngleBins - 1>;

[[gnu::always_inline]] inline void pair_geometry_binned(const float* __restrict px, const float* __restrict py,
                                                        const float* __restrict pz, const float* __restrict qx,
                                                        const float* __restrict qy, const float* __restrict qz,
                                                        std::size_t len, Query q, float dist_scale, int last_row,
                                                        int A, FusedEdges edges, float* __restrict o_dsq,
                                                        int* __restrict o_packed) {
  for (std::size_t k0 = 0; k0 < len; k0 += kBlock)  // whole blocks, see kBlock
    for (std::size_t k = k0; k < k0 + kBlock; ++k) {
      const float dx = q.x - px[k], dy = q.y - py[k], dz = q.z - pz[k];
      const float d_sq = dx * dx + dy * dy + dz * dz;
      const float inv_d = 1.0f / std::sqrt(std::max(d_sq, 1e-30f));
      o_dsq[k] = d_sq;
      const int base = std::min(last_row, static_cast<int>(d_sq * dist_scale)) * A;
      const float c1 = std::abs(q.nx * qx[k] + q.ny * qy[k] + q.nz * qz[k]);
      const float c2i = std::abs(q.nx * dx + q.ny * dy + q.nz * dz) * inv_d;
      const float c2j = std::abs(qx[k] * dx + qy[k] * dy + qz[k] * dz) * inv_d;
      int a1 = base, a2i = base, a2j = base;
      for (const float edge : edges) {
        a1 += c1 <= edge ? 1 : 0;
        a2i += c2i <= edge ? 1 : 0;
        a2j += c2j <= edge ? 1 : 0;
      }
      o_packed[k] = pack_bins(a1, a2i, a2j);
    }
}

#if IRONBAG_HAVE_DISPATCH
// For each 8-bit mask, the positions of its set bits packed from the low byte up.
constexpr std::array<std::uint64_t, 256> compaction_table() {
  std::array<std::uint64_t, 256> table{};
  for (unsigned mask = 0; mask < 256; ++mask) {
    std::uint64_t packed = 0;
    int out = 0;
    for (unsigned bit = 0; bit < 8; ++bit)
      if ((mask >> bit) & 1U) packed |= std::uint64_t{bit} << (8 * out++);
    table[mask] = packed;
  }
  return table;
}
constexpr std::array<std::uint64_t, 256> kCompaction = compaction_table();

// Stores the lanes of `packed` and `row1` that are set in the 8-bit `mask`, in lane order, at
// near_packed + count and near_row1 + count (eight entries are written; the arrays have room), and
// returns the new count. The AVX2 compaction of compact_within and pair_near_table_avx2.
__attribute__((target("avx2"), always_inline)) inline std::size_t store_within(unsigned mask, __m256i packed,
                                                                               __m256i row1, int* near_packed,
                                                                               int* near_row1, std::size_t count) {
  const __m256i order = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(static_cast<long long>(kCompaction[mask])));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(near_packed + count), _mm256_permutevar8x32_epi32(packed, order));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(near_row1 + count), _mm256_permutevar8x32_epi32(row1, order));
  return count + static_cast<std::size_t>(__builtin_popcount(mask));
}

// The pair kernel for AVX-512: pair_geometry_binned and compact_within in one pass, with the
// angle bins looked up in a detail::AngleTable. The table gives two permutations from one register
// and one comparison per cosine instead of seven comparisons and seven adds; compacting the pairs
// within r in registers (vpcompressd) saves storing and reloading every candidate's distance,
// bins and row. IRON is about 20% faster for both, on scans of 20,000-50,000 points. The table
// gives the outcome of the same comparisons as counting edge by edge, and the geometry is
// pair_geometry_binned's operation for operation in the same order, so the bins and their order
// are the same. Written with intrinsics because GCC's vectoriser does not turn table lookups into
// permutations; used when the CPU has AVX-512 (pair_near_table_avx2 below when it has AVX2) and
// no table cell holds two edges (up to 8 angle bins). The maskz forms with every lane set are the plain instructions: the plain intrinsics
// start from an "undefined" register, which GCC 12 reports as maybe uninitialised once inlined
// (GCC bug 105593).
constexpr __mmask16 kAll = 0xFFFF;
__attribute__((target("avx512f"), always_inline)) inline __m512i table_bins(__m512 c, __m512 edge, __m512i above) {
  const __m512 cells = _mm512_set1_ps(static_cast<float>(detail::AngleTable::kCells));
  const __m512i cell = _mm512_maskz_min_epi32(kAll, _mm512_maskz_cvttps_epi32(kAll, _mm512_mul_ps(c, cells)),
                                              _mm512_set1_epi32(detail::AngleTable::kCells - 1));
  const __m512i count = _mm512_maskz_permutexvar_epi32(kAll, cell, above);
  const __mmask16 at_or_below = _mm512_cmp_ps_mask(c, _mm512_maskz_permutexvar_ps(kAll, cell, edge), _CMP_LE_OQ);
  return _mm512_mask_add_epi32(count, at_or_below, count, _mm512_set1_epi32(1));
}

// a0 b0 + a1 b1 + a2 b2, summed left to right as the scalar expression is.
__attribute__((target("avx512f"), always_inline)) inline __m512 dot3(__m512 a0, __m512 b0, __m512 a1, __m512 b1,
                                                                     __m512 a2, __m512 b2) {
  return _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(a0, b0), _mm512_mul_ps(a1, b1)), _mm512_mul_ps(a2, b2));
}

// One run of candidates, in whole blocks of 16 (see kBlock), appended to near_packed and near_row1
// from position `count` for the pairs within r (as compact_within keeps them, in the same order;
// entries past len are left out here, since d_sq is not stored). Returns the new count.
__attribute__((target("avx512f"))) std::size_t pair_near_table(const float* px, const float* py, const float* pz,
                                                               const float* qx, const float* qy, const float* qz,
                                                               std::size_t len, const Query& q, const Binning& bin,
                                                               int first_row, int DA, int* near_packed,
                                                               int* near_row1, std::size_t count) {
  static_assert(detail::AngleTable::kCells == 16 && kBlock % 16 == 0);
  const detail::AngleTable& t = *bin.table;
  const __m512 edge = _mm512_loadu_ps(t.edge.data());
  const __m512i above = _mm512_loadu_si512(t.above.data());
  const __m512 x = _mm512_set1_ps(q.x), y = _mm512_set1_ps(q.y), z = _mm512_set1_ps(q.z);
  const __m512 nx = _mm512_set1_ps(q.nx), ny = _mm512_set1_ps(q.ny), nz = _mm512_set1_ps(q.nz);
  const __m512 tiny = _mm512_set1_ps(1e-30f), one = _mm512_set1_ps(1.0f), scale = _mm512_set1_ps(bin.dist_scale);
  const __m512 r_sq = _mm512_set1_ps(bin.r_sq), zero = _mm512_setzero_ps();
  const __m512i rows = _mm512_set1_epi32(bin.distance_bins - 1), bins = _mm512_set1_epi32(bin.angle_bins);
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i lane_rows = _mm512_mullo_epi32(lane, _mm512_set1_epi32(DA));
  const __m512i mask_a1 = _mm512_set1_epi32(kPackMask);
  for (std::size_t k = 0; k < len; k += 16) {
    const __m512 jx = _mm512_loadu_ps(qx + k), jy = _mm512_loadu_ps(qy + k), jz = _mm512_loadu_ps(qz + k);
    const __m512 dx = _mm512_sub_ps(x, _mm512_loadu_ps(px + k)), dy = _mm512_sub_ps(y, _mm512_loadu_ps(py + k)),
                 dz = _mm512_sub_ps(z, _mm512_loadu_ps(pz + k));
    const __m512 d_sq = dot3(dx, dx, dy, dy, dz, dz);
    const __m512 inv_d = _mm512_div_ps(one, _mm512_maskz_sqrt_ps(kAll, _mm512_maskz_max_ps(kAll, d_sq, tiny)));
    const __m512i row = _mm512_maskz_cvttps_epi32(kAll, _mm512_mul_ps(d_sq, scale));
    const __m512i base = _mm512_mullo_epi32(_mm512_maskz_min_epi32(kAll, rows, row), bins);
    const __m512 c1 = _mm512_abs_ps(dot3(nx, jx, ny, jy, nz, jz));
    const __m512 c2i = _mm512_mul_ps(_mm512_abs_ps(dot3(nx, dx, ny, dy, nz, dz)), inv_d);
    const __m512 c2j = _mm512_mul_ps(_mm512_abs_ps(dot3(jx, dx, jy, dy, jz, dz)), inv_d);
    const __m512i a1 = _mm512_add_epi32(base, table_bins(c1, edge, above));
    const __m512i a2i = _mm512_add_epi32(base, table_bins(c2i, edge, above));
    const __m512i a2j = _mm512_add_epi32(base, table_bins(c2j, edge, above));
    const __m512i packed = _mm512_or_si512(_mm512_or_si512(a1, _mm512_maskz_slli_epi32(kAll, a2i, kPackBits)),
                                           _mm512_maskz_slli_epi32(kAll, a2j, 2 * kPackBits));  // pack_bins
    // Within r, not coincident, and not past the run's end.
    const __mmask16 near = _mm512_cmp_ps_mask(d_sq, r_sq, _CMP_LE_OQ) & _mm512_cmp_ps_mask(d_sq, zero, _CMP_GT_OQ) &
                           _mm512_cmplt_epi32_mask(_mm512_add_epi32(lane, _mm512_set1_epi32(static_cast<int>(k))),
                                                   _mm512_set1_epi32(static_cast<int>(len)));
    const __m512i jrow = _mm512_add_epi32(_mm512_set1_epi32(first_row + static_cast<int>(k) * DA), lane_rows);
    const __m512i row1 = _mm512_add_epi32(jrow, _mm512_and_si512(packed, mask_a1));
    _mm512_storeu_si512(near_packed + count, _mm512_maskz_compress_epi32(near, packed));
    _mm512_storeu_si512(near_row1 + count, _mm512_maskz_compress_epi32(near, row1));
    count += static_cast<std::size_t>(__builtin_popcount(near));
  }
  return count;
}

// pair_near_table for AVX2 (8 lanes): the 16-cell table is two registers of 8, so each lookup is
// two permutations and a blend; the pairs within r are compacted with the permutation that
// compact_within uses. The same operations in the same order, so the same bins and pairs.
__attribute__((target("avx2"), always_inline)) inline __m256i table_bins(__m256 c, const __m256 edge[2],
                                                                         const __m256i above[2]) {
  const __m256 cells = _mm256_set1_ps(static_cast<float>(detail::AngleTable::kCells));
  const __m256i cell = _mm256_min_epi32(_mm256_cvttps_epi32(_mm256_mul_ps(c, cells)),
                                        _mm256_set1_epi32(detail::AngleTable::kCells - 1));
  const __m256i upper = _mm256_cmpgt_epi32(cell, _mm256_set1_epi32(7));  // cells 8-15: the second register
  const __m256 e = _mm256_blendv_ps(_mm256_permutevar8x32_ps(edge[0], cell), _mm256_permutevar8x32_ps(edge[1], cell),
                                    _mm256_castsi256_ps(upper));
  const __m256i count = _mm256_blendv_epi8(_mm256_permutevar8x32_epi32(above[0], cell),
                                           _mm256_permutevar8x32_epi32(above[1], cell), upper);
  // at or below the edge: all ones, which is -1
  return _mm256_sub_epi32(count, _mm256_castps_si256(_mm256_cmp_ps(c, e, _CMP_LE_OQ)));
}

__attribute__((target("avx2"), always_inline)) inline __m256 dot3(__m256 a0, __m256 b0, __m256 a1, __m256 b1, __m256 a2,
                                                                  __m256 b2) {
  return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(a0, b0), _mm256_mul_ps(a1, b1)), _mm256_mul_ps(a2, b2));
}

__attribute__((target("avx2"))) std::size_t pair_near_table_avx2(const float* px, const float* py, const float* pz,
                                                                 const float* qx, const float* qy, const float* qz,
                                                                 std::size_t len, const Query& q, const Binning& bin,
                                                                 int first_row, int DA, int* near_packed,
                                                                 int* near_row1, std::size_t count) {
  static_assert(detail::AngleTable::kCells == 16 && kBlock % 8 == 0);
  const detail::AngleTable& t = *bin.table;
  const __m256 edge[2] = {_mm256_loadu_ps(t.edge.data()), _mm256_loadu_ps(t.edge.data() + 8)};
  const __m256i above[2] = {_mm256_loadu_si256(reinterpret_cast<const __m256i*>(t.above.data())),
                            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(t.above.data() + 8))};
  const __m256 x = _mm256_set1_ps(q.x), y = _mm256_set1_ps(q.y), z = _mm256_set1_ps(q.z);
  const __m256 nx = _mm256_set1_ps(q.nx), ny = _mm256_set1_ps(q.ny), nz = _mm256_set1_ps(q.nz);
  const __m256 tiny = _mm256_set1_ps(1e-30f), one = _mm256_set1_ps(1.0f), scale = _mm256_set1_ps(bin.dist_scale);
  const __m256 r_sq = _mm256_set1_ps(bin.r_sq), zero = _mm256_setzero_ps();
  const __m256i rows = _mm256_set1_epi32(bin.distance_bins - 1), bins = _mm256_set1_epi32(bin.angle_bins);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i lane_rows = _mm256_mullo_epi32(lane, _mm256_set1_epi32(DA));
  const __m256i mask_a1 = _mm256_set1_epi32(kPackMask);
  for (std::size_t k = 0; k < len; k += 8) {
    const __m256 jx = _mm256_loadu_ps(qx + k), jy = _mm256_loadu_ps(qy + k), jz = _mm256_loadu_ps(qz + k);
    const __m256 dx = _mm256_sub_ps(x, _mm256_loadu_ps(px + k)), dy = _mm256_sub_ps(y, _mm256_loadu_ps(py + k)),
                 dz = _mm256_sub_ps(z, _mm256_loadu_ps(pz + k));
    const __m256 d_sq = dot3(dx, dx, dy, dy, dz, dz);
    const __m256 inv_d = _mm256_div_ps(one, _mm256_sqrt_ps(_mm256_max_ps(d_sq, tiny)));
    const __m256i row = _mm256_cvttps_epi32(_mm256_mul_ps(d_sq, scale));
    const __m256i base = _mm256_mullo_epi32(_mm256_min_epi32(rows, row), bins);
    const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
    const __m256 c1 = _mm256_and_ps(dot3(nx, jx, ny, jy, nz, jz), abs_mask);
    const __m256 c2i = _mm256_mul_ps(_mm256_and_ps(dot3(nx, dx, ny, dy, nz, dz), abs_mask), inv_d);
    const __m256 c2j = _mm256_mul_ps(_mm256_and_ps(dot3(jx, dx, jy, dy, jz, dz), abs_mask), inv_d);
    const __m256i a1 = _mm256_add_epi32(base, table_bins(c1, edge, above));
    const __m256i a2i = _mm256_add_epi32(base, table_bins(c2i, edge, above));
    const __m256i a2j = _mm256_add_epi32(base, table_bins(c2j, edge, above));
    const __m256i packed = _mm256_or_si256(_mm256_or_si256(a1, _mm256_slli_epi32(a2i, kPackBits)),
                                           _mm256_slli_epi32(a2j, 2 * kPackBits));  // pack_bins
    // Within r, not coincident, and not past the run's end.
    const __m256 within = _mm256_and_ps(_mm256_cmp_ps(d_sq, r_sq, _CMP_LE_OQ), _mm256_cmp_ps(d_sq, zero, _CMP_GT_OQ));
    const __m256i inside = _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(len - k)), lane);
    const auto mask = static_cast<unsigned>(_mm256_movemask_ps(_mm256_and_ps(within, _mm256_castsi256_ps(inside))));
    const __m256i jrow = _mm256_add_epi32(_mm256_set1_epi32(first_row + static_cast<int>(k) * DA), lane_rows);
    const __m256i row1 = _mm256_add_epi32(jrow, _mm256_and_si256(packed, mask_a1));
    count = store_within(mask, packed, row1, near_packed, near_row1, count);
  }
  return count;
}
#endif

// An angle in [0, pi/2] falls in bin b when its |cosine| is at most b of the edge cosines.
[[gnu::always_inline]] inline void angle_bins(const float* __restrict c1, const float* __restrict c2i,
                                              const float* __restrict c2j, std::size_t len,
                                              const float* __restrict edges, int count, int* __restrict code1,
                                              int* __restrict code2i, int* __restrict code2j) {
  for (int e = 0; e < count; ++e) {
    const float edge = edges[e];
    for (std::size_t k = 0; k < len; ++k) {
      code1[k] += c1[k] <= edge ? 1 : 0;
      code2i[k] += c2i[k] <= edge ? 1 : 0;
      code2j[k] += c2j[k] <= edge ? 1 : 0;
    }
  }
}

// The pairs k < len with 0 < d_sq[k] <= r_sq, in order, into out.near_packed and near_row1
// [0..count) (see Codes); returns count. About half of the candidates of the 27 buckets lie
// beyond r. The scalar version is branch-free; the AVX2 version compacts eight pairs at a time
// with a permutation looked up by their mask (this needs intrinsics, so it is a function of its
// own per instruction set, chosen at load time like IRONBAG_HOT_LOOP). len is a multiple of
// kBlock; the output arrays have room for len + 8 entries.
[[gnu::always_inline]] inline std::size_t compact_within_scalar(const Codes& c, std::size_t len, float r_sq) {
  const float* __restrict d_sq = c.d_sq;
  const int *__restrict packed = c.packed, *__restrict jrow = c.jrow;
  int *__restrict near_packed = c.near_packed, *__restrict near_row1 = c.near_row1;
  std::size_t count = 0;
  for (std::size_t k = 0; k < len; ++k) {
    near_packed[count] = packed[k];
    near_row1[count] = jrow[k] + (packed[k] & kPackMask);
    count += (d_sq[k] <= r_sq && d_sq[k] > 0.0f) ? 1 : 0;
  }
  return count;
}

#if IRONBAG_HAVE_DISPATCH

__attribute__((target("default"))) std::size_t compact_within(const Codes& c, std::size_t len, float r_sq) {
  return compact_within_scalar(c, len, r_sq);
}

// Clang 14 takes the avx2 version of a target-multiversioned function for unused (it is
// called through the dispatcher below).
#if defined(__clang__)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wunused-function"
#endif
__attribute__((target("avx2"))) std::size_t compact_within(const Codes& c, std::size_t len, float r_sq) {
  static_assert(kBlock % 8 == 0);
  const __m256 limit = _mm256_set1_ps(r_sq), zero = _mm256_setzero_ps();
  std::size_t count = 0;
  for (std::size_t k = 0; k < len; k += 8) {
    const __m256 d = _mm256_loadu_ps(c.d_sq + k);
    const __m256 in = _mm256_and_ps(_mm256_cmp_ps(d, limit, _CMP_LE_OQ), _mm256_cmp_ps(d, zero, _CMP_GT_OQ));
    const auto mask = static_cast<unsigned>(_mm256_movemask_ps(in));
    const __m256i packed = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(c.packed + k));
    const __m256i jrow = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(c.jrow + k));
    const __m256i row1 = _mm256_add_epi32(jrow, _mm256_and_si256(packed, _mm256_set1_epi32(kPackMask)));
    count = store_within(mask, packed, row1, c.near_packed, c.near_row1, count);
  }
  return count;
}
#if defined(__clang__)
#pragma clang diagnostic pop
#endif
#else
std::size_t compact_within(const Codes& c, std::size_t len, float r_sq) { return compact_within_scalar(c, len, r_sq); }
#endif

// method.md §2 for the candidates of one surfel: squared distance bin (linear in
// |mu_i - mu_j|^2), and the folded angles between the normals (a1) and between each normal and
// the line joining the means (a2 seen from i and from j), binned by cosine so no acos is needed.
// The loops are written for the vectoriser (no branches, no aliasing) and compiled for AVX2 and
// AVX-512 too (IRONBAG_HOT_LOOP). All runs go through one call: a call per run cost as much as a
// run's work (25 candidates on average). Returns how many pairs lie within r (excluding
// coincident means); their bins are out.near_packed, near_row1 [0..count).
IRONBAG_HOT_LOOP
std::size_t pair_codes(const Query& q, const Surfels& s, const Runs& runs, const Binning& bin, const Codes& out) {
  const int DA = bin.distance_bins * bin.angle_bins;
  if (bin.near_kernel != nullptr) {  // the table kernels, which compact as they go
    std::size_t near = 0;
    for (std::size_t r = 0; r < runs.count; ++r) {
      const std::size_t b = runs.begin[r];
      near = bin.near_kernel(s.x + b, s.y + b, s.z + b, s.nx + b, s.ny + b, s.nz + b, runs.len[r], q, bin,
                             static_cast<int>(b) * DA, DA, out.near_packed, out.near_row1, near);
    }
    return near;
  }
  FusedEdges edges;
  edges.fill(-1.0f);
  if (bin.angle_bins <= kFusedAngleBins) std::copy(bin.cos_edges, bin.cos_edges + (bin.angle_bins - 1), edges.begin());
  std::size_t at = 0;
  for (std::size_t r = 0; r < runs.count; ++r) {
    const std::size_t b = runs.begin[r], len = runs.len[r], padded = (len + kBlock - 1) / kBlock * kBlock;
    if (bin.angle_bins <= kFusedAngleBins) {
      pair_geometry_binned(s.x + b, s.y + b, s.z + b, s.nx + b, s.ny + b, s.nz + b, len, q, bin.dist_scale,
                           bin.distance_bins - 1, bin.angle_bins, edges, out.d_sq + at, out.packed + at);
    } else {
      pair_geometry(s.x + b, s.y + b, s.z + b, s.nx + b, s.ny + b, s.nz + b, padded, q, bin.dist_scale,
                    bin.distance_bins - 1, bin.angle_bins, out.d_sq + at, out.c1 + at, out.c2i + at, out.c2j + at,
                    out.code1 + at, out.code2i + at, out.code2j + at);
      angle_bins(out.c1 + at, out.c2i + at, out.c2j + at, padded, bin.cos_edges, bin.angle_bins - 1,
                 out.code1 + at, out.code2i + at, out.code2j + at);
      for (std::size_t k = at; k < at + padded; ++k) out.packed[k] = pack_bins(out.code1[k], out.code2i[k], out.code2j[k]);
    }
    const int first = static_cast<int>(b) * DA;
    for (std::size_t k = 0; k < padded; ++k) out.jrow[at + k] = first + static_cast<int>(k) * DA;
    for (std::size_t k = len; k < padded; ++k) out.d_sq[at + k] = std::numeric_limits<float>::infinity();
    at += padded;
  }
  return compact_within(out, at, bin.r_sq);
}

// The table kernel for this CPU, or none (pair_codes then compares edge by edge): AVX-512 first,
// then AVX2, and only when `table` is valid. Asking the CPU is a read of what the loader stored.
NearKernel near_kernel_for([[maybe_unused]] const detail::AngleTable& table) {
#if IRONBAG_HAVE_DISPATCH
  if (table.valid && IRONBAG_HAVE_AVX512 && __builtin_cpu_supports("avx512f")) return pair_near_table;
  if (table.valid && __builtin_cpu_supports("avx2")) return pair_near_table_avx2;
#endif
  return nullptr;
}

}  // namespace

// Every unordered pair within r once; both cells' histograms get the pair (method.md §2).
// For each surfel i, the candidates in the 3 x 3 x 3 buckets around its own come as nine runs of
// consecutive surfels (the three z buckets of one (x, y) column are adjacent in memory); only
// surfels after i are taken, so each pair is seen once. Counts are integers: exact, and cheap
// to increment.
void IronExtractor::accumulate_pairs() {
  const int D = config_.distance_bins, A = config_.angle_bins, DA = D * A;
  const std::size_t n = cell_.size();
  // Histogram entries are indexed by int (Codes::jrow): far beyond any depth image's surfels.
  if (n * static_cast<std::size_t>(DA) > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw InputError("the cloud has too many IRON surfels (" + std::to_string(n) + ")");
  const NearKernel near_kernel = near_kernel_for(table_);
  const Binning binning{D, A, static_cast<float>(D / (config_.radius_m * config_.radius_m + kBinEpsilon)),
                        static_cast<float>(config_.radius_m * config_.radius_m), cos_edges_.data(), &table_,
                        near_kernel};
  hist1_.assign(n * DA, 0);
  hist2_.assign(n * DA, 0);
  local1_.resize(kLanes * DA);
  local2_.resize(kLanes * DA);
  // A surfel's runs hold at most all surfels, each run rounded up to whole blocks (see Codes). The
  // per-candidate scratch is only for the comparing path; the table kernels write near_* only.
  const std::size_t room = n + 9 * kBlock;
  if (near_kernel == nullptr && d_sq_.size() < room) {
    for (auto* v : {&d_sq_, &c1_, &c2i_, &c2j_}) v->resize(room);
    for (auto* v : {&code1_, &code2i_, &code2j_, &packed_, &jrow_}) v->resize(room);
  }
  // Compaction stores eight (AVX2) or sixteen (AVX-512) entries at a time: room + 8 covers both
  // (a kernel stores its sixteen from at most room - 16, the whole blocks before it).
  if (near_packed_.size() < room + 8)
    for (auto* v : {&near_packed_, &near_row1_}) v->resize(room + 8);
  const Codes codes{d_sq_.data(),   c1_.data(),     c2i_.data(),   c2j_.data(),
                    code1_.data(),  code2i_.data(), code2j_.data(), packed_.data(),
                    jrow_.data(),   near_packed_.data(), near_row1_.data()};
  const Surfels surfels{mx_.data(), my_.data(), mz_.data(), nx_.data(), ny_.data(), nz_.data()};
  const int dy_stride = bucket_dims_.z(), dx_stride = bucket_dims_.y() * bucket_dims_.z();
  for (std::size_t i = 0; i < n; ++i) {
    const int bi = bucket_of_[i];
    const int bx = bi / dx_stride, by = (bi / dy_stride) % bucket_dims_.y(), bz = bi % bucket_dims_.z();
    const Query q{mx_[i], my_[i], mz_[i], nx_[i], ny_[i], nz_[i]};
    std::fill(local1_.begin(), local1_.end(), 0);
    std::fill(local2_.begin(), local2_.end(), 0);
    Runs runs;
    for (int ox = std::max(0, bx - 1); ox <= std::min(bucket_dims_.x() - 1, bx + 1); ++ox)
      for (int oy = std::max(0, by - 1); oy <= std::min(bucket_dims_.y() - 1, by + 1); ++oy) {
        const int row = ox * dx_stride + oy * dy_stride;
        const int z0 = std::max(0, bz - 1), z1 = std::min(bucket_dims_.z() - 1, bz + 1);
        const std::size_t begin = std::max<std::size_t>(i + 1, static_cast<std::size_t>(bucket_start_[static_cast<std::size_t>(row + z0)]));
        const std::size_t end = static_cast<std::size_t>(bucket_start_[static_cast<std::size_t>(row + z1) + 1]);
        if (begin >= end) continue;
        runs.begin[runs.count] = begin;
        runs.len[runs.count] = end - begin;
        ++runs.count;
      }
    // j's rows differ from pair to pair; i's row is the same for all, so its counts go to kLanes
    // interleaved copies, which breaks the store-to-load dependency chain.
    if (runs.count > 0) count_pairs(pair_codes(q, surfels, runs, binning, codes));
    for (std::size_t lane = 0; lane < kLanes; ++lane)
      for (int b = 0; b < DA; ++b) {
        hist1_[i * DA + b] += local1_[lane * DA + b];
        hist2_[i * DA + b] += local2_[lane * DA + b];
      }
  }
}

// The four histogram increments of the `near` pairs of one surfel (near_packed_, near_row1_; see
// Codes): j's rows in hist1_, hist2_ and surfel i's kLanes interleaved local copies, pair t going
// to copy t % kLanes. Unrolled by kLanes so each copy is a fixed pointer.
void IronExtractor::count_pairs(std::size_t near) {
  const int DA = config_.distance_bins * config_.angle_bins;
  std::int32_t *h1 = hist1_.data(), *h2 = hist2_.data();
  const int *__restrict packed = near_packed_.data(), *__restrict row1 = near_row1_.data();
  std::int32_t* lanes1[kLanes];
  std::int32_t* lanes2[kLanes];
  for (std::size_t lane = 0; lane < kLanes; ++lane) {
    lanes1[lane] = local1_.data() + lane * static_cast<std::size_t>(DA);
    lanes2[lane] = local2_.data() + lane * static_cast<std::size_t>(DA);
  }
  auto count = [&](std::size_t t, std::size_t lane) {
    const int p = packed[t], a1 = p & kPackMask, r1 = row1[t];
    ++lanes1[lane][a1];
    ++lanes2[lane][(p >> kPackBits) & kPackMask];
    ++h1[r1];
    ++h2[r1 - a1 + (p >> (2 * kPackBits))];
  };
  std::size_t t = 0;
  for (; t + kLanes <= near; t += kLanes)
    for (std::size_t lane = 0; lane < kLanes; ++lane) count(t + lane, lane);
  for (; t < near; ++t) count(t, 0);
}

// Row d of both histograms divided by F * n_d (F = non-empty rows): each histogram sums to 1.
void IronExtractor::normalise(Descriptors& out) const {
  const int D = config_.distance_bins, A = config_.angle_bins, DA = D * A;
  const std::size_t n = cell_.size();
  // A cell's neighbour count is the total of its first histogram (one entry per neighbour).
  auto neighbours = [&](std::size_t i) {
    std::int32_t total = 0;
    for (int b = 0; b < DA; ++b) total += hist1_[i * DA + b];
    return total;
  };
  std::size_t rows = 0;
  for (std::size_t i = 0; i < n; ++i) rows += neighbours(i) >= config_.min_neighbours ? 1 : 0;
  out.values.resize(static_cast<Eigen::Index>(rows), 2 * DA);
  out.cell.resize(rows);
  std::size_t row = 0;
  float nd[kMaxDistanceBins];
  for (std::size_t i = 0; i < n; ++i) {
    if (neighbours(i) < config_.min_neighbours) continue;
    const std::int32_t* h1 = &hist1_[i * DA];
    const std::int32_t* h2 = &hist2_[i * DA];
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
    out.cell[row] = cell_[i];
    ++row;
  }
}

}  // namespace ironbag
