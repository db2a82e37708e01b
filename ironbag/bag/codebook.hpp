#pragma once
// Code book (paper V-D, docs/method.md §5): K-means on whitened descriptors, seeded by drawing
// seed_factor*K random descriptors and repeatedly removing the seed closest to any other until
// K remain.
#include <cstdint>
#include <functional>
#include <vector>

#include "ironbag/core/config.hpp"
#include "ironbag/core/types.hpp"

namespace ironbag {

struct KMeansReport {
  int iterations = 0;
  bool converged = false;
  double inertia = 0.0;     ///< sum of squared distances to the nearest code word
  long long samples = 0;    ///< descriptors clustered
};

/// Called after each K-means iteration with (iteration, fraction of samples that changed word).
using KMeansProgress = std::function<void(int, double)>;

/// `count` distinct row indices of [0, n) drawn at random (partial Fisher-Yates), in draw order.
std::vector<Eigen::Index> sample_rows(Eigen::Index n, Eigen::Index count, std::uint64_t seed);

/// Seed of the K-means subsample drawn when there are more than max_descriptors rows (the
/// trainer draws the same subset before whitening, to whiten only what K-means uses).
std::uint64_t kmeans_sample_seed(std::uint64_t seed);

/// The paper's seeding: rows of `samples` drawn at random (seed_factor*words of them, or all
/// rows when fewer), thinned to `words`. Deterministic for a given seed.
RowMatrixf seed_codebook(const RowMatrixf& samples, int words, int seed_factor, std::uint64_t seed);

/// Full code book: seeding then Lloyd iterations until fewer than tolerance*N assignments
/// change, or max_iterations. Deterministic for a given seed, whatever the thread count.
RowMatrixf train_codebook(const RowMatrixf& samples, const CodebookConfig& config, std::uint64_t seed,
                          KMeansReport* report = nullptr, const KMeansProgress& progress = {});

}  // namespace ironbag
