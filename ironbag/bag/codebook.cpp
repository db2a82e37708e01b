#include "ironbag/bag/codebook.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "ironbag/core/error.hpp"
#include "ironbag/core/parallel.hpp"

namespace ironbag {

namespace {

constexpr std::size_t kBlockRows = 4096;  // rows per block of the assignment step

RowMatrixf gather_rows(const RowMatrixf& m, const std::vector<Eigen::Index>& rows) {
  RowMatrixf out(static_cast<Eigen::Index>(rows.size()), m.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = m.row(rows[i]);
  return out;
}

// Per-block partial sums of the update step.
struct BlockSums {
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> sums;
  std::vector<long long> counts;
  long long changed = 0;
  double inertia = 0.0;
};

}  // namespace

std::uint64_t kmeans_sample_seed(std::uint64_t seed) { return mix64(seed ^ 0x5eedull); }

std::vector<Eigen::Index> sample_rows(Eigen::Index n, Eigen::Index count, std::uint64_t seed) {
  count = std::min(count, n);
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(n));
  std::iota(idx.begin(), idx.end(), Eigen::Index{0});
  std::mt19937_64 rng(seed);
  for (Eigen::Index i = 0; i < count; ++i) {
    std::uniform_int_distribution<Eigen::Index> pick(i, n - 1);
    std::swap(idx[static_cast<std::size_t>(i)], idx[static_cast<std::size_t>(pick(rng))]);
  }
  idx.resize(static_cast<std::size_t>(count));
  return idx;
}

RowMatrixf seed_codebook(const RowMatrixf& samples, int words, int seed_factor, std::uint64_t seed) {
  const Eigen::Index n = samples.rows();
  if (words < 1) throw ConfigError("codebook.words must be >= 1");
  if (n < words)
    throw InputError("K-means needs at least as many descriptors as code words (" + std::to_string(n) + " < " +
                     std::to_string(words) + ")");
  const Eigen::Index draws = std::min<Eigen::Index>(n, Eigen::Index{words} * seed_factor);
  RowMatrixf seeds = gather_rows(samples, sample_rows(n, draws, seed));

  // Pairwise squared distances of the drawn seeds.
  const Eigen::VectorXf sq = seeds.rowwise().squaredNorm();
  Eigen::MatrixXf dist = -2.0f * (seeds * seeds.transpose());
  dist.colwise() += sq;
  dist.rowwise() += sq.transpose();
  dist.diagonal().setConstant(std::numeric_limits<float>::infinity());

  // Paper V-D: repeatedly remove the seed closest to any other seed until K remain. Of the
  // closest pair, the seed drawn first (lower index) is removed.
  std::vector<char> alive(static_cast<std::size_t>(draws), 1);
  std::vector<Eigen::Index> nearest(static_cast<std::size_t>(draws));
  std::vector<float> nearest_dist(static_cast<std::size_t>(draws));
  auto refresh = [&](Eigen::Index i) {
    float best = std::numeric_limits<float>::infinity();
    Eigen::Index arg = -1;
    for (Eigen::Index j = 0; j < draws; ++j)
      if (alive[static_cast<std::size_t>(j)] && dist(i, j) < best) best = dist(i, j), arg = j;
    nearest[static_cast<std::size_t>(i)] = arg;
    nearest_dist[static_cast<std::size_t>(i)] = best;
  };
  for (Eigen::Index i = 0; i < draws; ++i) refresh(i);
  for (Eigen::Index remaining = draws; remaining > words; --remaining) {
    Eigen::Index victim = -1;
    float best = std::numeric_limits<float>::infinity();
    for (Eigen::Index i = 0; i < draws; ++i)
      if (alive[static_cast<std::size_t>(i)] && (victim < 0 || nearest_dist[static_cast<std::size_t>(i)] < best))
        best = nearest_dist[static_cast<std::size_t>(i)], victim = i;
    if (victim < 0) break;  // cannot happen while remaining > words >= 1
    alive[static_cast<std::size_t>(victim)] = 0;
    for (Eigen::Index i = 0; i < draws; ++i)
      if (alive[static_cast<std::size_t>(i)] && nearest[static_cast<std::size_t>(i)] == victim) refresh(i);
  }
  std::vector<Eigen::Index> kept;
  for (Eigen::Index i = 0; i < draws; ++i)
    if (alive[static_cast<std::size_t>(i)]) kept.push_back(i);
  return gather_rows(seeds, kept);
}

RowMatrixf train_codebook(const RowMatrixf& all_samples, const CodebookConfig& config, std::uint64_t seed,
                          KMeansReport* report, const KMeansProgress& progress) {
  // K-means may run on a random subset (config.max_descriptors) to bound training time.
  const RowMatrixf* data = &all_samples;
  RowMatrixf subset;
  if (config.max_descriptors > 0 && all_samples.rows() > config.max_descriptors) {
    subset = gather_rows(all_samples, sample_rows(all_samples.rows(), config.max_descriptors, kmeans_sample_seed(seed)));
    data = &subset;
  }
  const RowMatrixf& x = *data;
  const Eigen::Index n = x.rows(), dim = x.cols(), k = config.words;
  RowMatrixf centres = seed_codebook(x, config.words, config.seed_factor, seed);

  const Eigen::VectorXf x_sq = x.rowwise().squaredNorm();
  std::vector<int> assignment(static_cast<std::size_t>(n), -1);
  std::vector<float> best_dist(static_cast<std::size_t>(n), 0.0f);
  const std::size_t blocks = block_count(static_cast<std::size_t>(n), kBlockRows);
  std::vector<BlockSums> partial(blocks);

  KMeansReport rep;
  rep.samples = n;
  for (int it = 1; it <= std::max(1, config.max_iterations); ++it) {
    // Assignment step: nearest centre of every sample; partial sums per fixed block.
    const Eigen::VectorXf c_sq = centres.rowwise().squaredNorm();
    for_each_block(static_cast<std::size_t>(n), kBlockRows, [&](std::size_t b, std::size_t begin, std::size_t end) {
      BlockSums& p = partial[b];
      p.sums.setZero(k, dim);
      p.counts.assign(static_cast<std::size_t>(k), 0);
      p.changed = 0;
      p.inertia = 0.0;
      RowMatrixf d = -2.0f * (x.middleRows(begin, end - begin) * centres.transpose());
      d.rowwise() += c_sq.transpose();
      for (std::size_t i = begin; i < end; ++i) {
        Eigen::Index arg;
        const float m = d.row(static_cast<Eigen::Index>(i - begin)).minCoeff(&arg);
        const int a = static_cast<int>(arg);
        if (assignment[i] != a) ++p.changed;
        assignment[i] = a;
        best_dist[i] = std::max(0.0f, m + x_sq(static_cast<Eigen::Index>(i)));
        p.inertia += best_dist[i];
        p.sums.row(a) += x.row(static_cast<Eigen::Index>(i)).cast<double>();
        ++p.counts[static_cast<std::size_t>(a)];
      }
    });
    // Update step, combined in block order (independent of the thread count).
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> sums =
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>::Zero(k, dim);
    std::vector<long long> counts(static_cast<std::size_t>(k), 0);
    long long changed = 0;
    double inertia = 0.0;
    for (const BlockSums& p : partial) {
      sums += p.sums;
      for (Eigen::Index c = 0; c < k; ++c) counts[static_cast<std::size_t>(c)] += p.counts[static_cast<std::size_t>(c)];
      changed += p.changed;
      inertia += p.inertia;
    }
    for (Eigen::Index c = 0; c < k; ++c) {
      if (counts[static_cast<std::size_t>(c)] > 0) {
        centres.row(c) = (sums.row(c) / static_cast<double>(counts[static_cast<std::size_t>(c)])).cast<float>();
      } else {
        // An empty cluster restarts at the sample farthest from its centre (lowest index on ties).
        const auto far = std::max_element(best_dist.begin(), best_dist.end());
        const Eigen::Index i = far - best_dist.begin();
        centres.row(c) = x.row(i);
        *far = 0.0f;
      }
    }
    rep.iterations = it;
    rep.inertia = inertia;
    const double fraction = static_cast<double>(changed) / static_cast<double>(n);
    if (progress) progress(it, fraction);
    if (it > 1 && (changed == 0 || fraction < config.tolerance)) {
      rep.converged = true;
      break;
    }
  }
  if (report) *report = rep;
  return centres;
}

}  // namespace ironbag
