// Classification stages (paper V-F, V-G; docs/method.md §7, §8): the exact neighbour index (k-d tree
// and scan against a brute-force sort), the weighted vote on hand-computed cases, the
// chi-squared outlier test against a direct inverse over K-1 coordinates, and the training
// copies of the linear classifier (docs/method.md §10).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <cstdlib>
#include <random>
#include <thread>
#include <vector>

#include "ironbag/bag/signature.hpp"
#include "ironbag/classify/copies.hpp"
#include "ironbag/classify/knn.hpp"
#include "ironbag/classify/neighbour_index.hpp"
#include "ironbag/classify/outlier.hpp"
#include "ironbag/core/error.hpp"
#include "support/reference.hpp"

namespace ironbag {
namespace {

/// `rows` random signatures of `words` values: positive, summing to one.
RowMatrixf random_signatures(Eigen::Index rows, Eigen::Index words, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::exponential_distribution<float> e(1.0f);
  RowMatrixf s(rows, words);
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < words; ++c) s(r, c) = e(rng);
    s.row(r) /= s.row(r).sum();
  }
  return s;
}

// ---- neighbour index (docs/method.md §7) ----------------------------------------------------------

TEST(NeighbourIndex, KdTreeAndScanEqualBruteForce) {
  constexpr int kRows = 2000, kWords = 50, kQueries = 100, kK = 18;
  const RowMatrixf points = random_signatures(kRows, kWords, 1);
  const RowMatrixf queries = random_signatures(kQueries, kWords, 2);
  const auto tree = make_index(points, IndexKind::KdTree);
  const auto scan = make_index(points, IndexKind::Scan);
  EXPECT_EQ(tree->kind(), IndexKind::KdTree);
  EXPECT_EQ(scan->kind(), IndexKind::Scan);
  Neighbours a, b;
  for (Eigen::Index q = 0; q < kQueries; ++q) {
    const VectorXf query = queries.row(q).transpose();
    tree->query(query, kK, a);
    scan->query(query, kK, b);
    ASSERT_EQ(a.index.size(), static_cast<std::size_t>(kK));
    EXPECT_EQ(a.index, b.index) << "query " << q;
    EXPECT_EQ(a.distance, b.distance) << "query " << q;
    const auto expected = test::brute_force_knn(points, query, kK);
    for (int i = 0; i < kK; ++i) {
      EXPECT_EQ(a.index[static_cast<std::size_t>(i)], expected[static_cast<std::size_t>(i)].index) << q << " " << i;
      EXPECT_NEAR(a.distance[static_cast<std::size_t>(i)], expected[static_cast<std::size_t>(i)].distance,
                  1e-5 * expected[static_cast<std::size_t>(i)].distance);
    }
  }
}

TEST(NeighbourIndex, FewerRowsThanKReturnsAllRows) {
  const RowMatrixf points = random_signatures(5, 50, 3);
  const VectorXf query = random_signatures(1, 50, 4).row(0).transpose();
  const auto expected = test::brute_force_knn(points, query, 18);
  ASSERT_EQ(expected.size(), 5u);
  for (IndexKind kind : {IndexKind::KdTree, IndexKind::Scan}) {
    Neighbours n;
    make_index(points, kind)->query(query, 18, n);
    ASSERT_EQ(n.index.size(), 5u);
    ASSERT_EQ(n.distance.size(), 5u);
    for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(n.index[i], expected[i].index);
  }
}

TEST(NeighbourIndex, DistancesAreL2NotSquared) {
  RowMatrixf points(3, 2);
  points << 0, 0, 3, 4, 6, 8;
  for (IndexKind kind : {IndexKind::KdTree, IndexKind::Scan}) {
    Neighbours n;
    make_index(points, kind)->query(Eigen::Vector2f(0, 0), 3, n);
    ASSERT_EQ(n.index, (std::vector<int>{0, 1, 2}));
    EXPECT_FLOAT_EQ(n.distance[0], 0.0f);
    EXPECT_FLOAT_EQ(n.distance[1], 5.0f);
    EXPECT_FLOAT_EQ(n.distance[2], 10.0f);
  }
}

TEST(NeighbourIndex, TiesAreBrokenByLowerRowInBothIndexes) {
  // Twelve exact copies of one signature spread over the rows: every copy is at distance 0
  // from the query, and the contract ranks them by row index.
  RowMatrixf points = random_signatures(600, 50, 5);
  std::mt19937_64 rng(6);
  std::vector<int> copies;
  for (int c = 0; c < 12; ++c) copies.push_back(static_cast<int>(rng() % 600));
  std::sort(copies.begin(), copies.end());
  copies.erase(std::unique(copies.begin(), copies.end()), copies.end());
  for (int c : copies) points.row(c) = points.row(copies.front());
  const VectorXf query = points.row(copies.front()).transpose();
  const std::vector<int> lowest(copies.begin(), copies.begin() + 5);
  for (IndexKind kind : {IndexKind::Scan, IndexKind::KdTree}) {
    Neighbours n;
    make_index(points, kind)->query(query, 5, n);
    EXPECT_EQ(n.index, lowest) << (kind == IndexKind::KdTree ? "k-d tree" : "scan");
  }
}

TEST(NeighbourIndex, ZeroNeighboursReturnsNothing) {
  // k = 0 must give an empty answer, not undefined behaviour. Run in a child process (and a
  // fresh thread, with fresh thread-local buffers) so that a crash fails only this test.
  const RowMatrixf points = random_signatures(50, 8, 7);
  for (IndexKind kind : {IndexKind::KdTree, IndexKind::Scan}) {
    EXPECT_EXIT(
        {
          bool empty = false;
          std::thread worker([&] {
            Neighbours n;
            make_index(points, kind)->query(points.row(0).transpose(), 0, n);
            empty = n.index.empty() && n.distance.empty();
          });
          worker.join();
          std::_Exit(empty ? 0 : 1);
        },
        ::testing::ExitedWithCode(0), "")
        << (kind == IndexKind::KdTree ? "k-d tree" : "scan");
  }
}

TEST(NeighbourIndex, EmptyTrainingSetThrowsInputError) {
  const RowMatrixf none(0, 50);
  EXPECT_THROW(make_index(none, IndexKind::KdTree), InputError);
  EXPECT_THROW(make_index(none, IndexKind::Scan), InputError);
}

// ---- weighted vote (paper V-F) -------------------------------------------------------------

Neighbours neighbours_of(const std::vector<float>& distances) {
  Neighbours n;
  for (std::size_t i = 0; i < distances.size(); ++i) n.index.push_back(static_cast<int>(i));
  n.distance = distances;
  return n;
}

KnnConfig knn(int neighbours, double gamma = 2.0) {
  KnnConfig c;
  c.neighbours = neighbours;
  c.gamma = gamma;
  return c;
}

TEST(WeightedVote, HandComputedExample) {
  // K_neigh = 3: the 4th neighbour (0.5) normalises d = 0.2, 0.4, 0.8.
  const Neighbours n = neighbours_of({0.1f, 0.2f, 0.4f, 0.5f});
  const std::vector<int> labels = {0, 1, 0, 1};
  std::vector<double> w(2, 123.0);
  EXPECT_EQ(weighted_vote(n, labels, knn(3), w), 0);
  EXPECT_NEAR(w[0], std::exp(-2 * 0.2) + std::exp(-2 * 0.8), 1e-6);
  EXPECT_NEAR(w[1], std::exp(-2 * 0.4), 1e-6);
}

TEST(WeightedVote, NearerNeighboursOutweighMore) {
  // Class 1 has one near neighbour, class 0 two far ones: 2 exp(-1.6) = 0.40 < exp(-0.2) = 0.82.
  const Neighbours n = neighbours_of({0.1f, 0.8f, 0.8f, 1.0f});
  std::vector<double> w(3, 0.0);
  EXPECT_EQ(weighted_vote(n, {1, 0, 0, 2}, knn(3), w), 1);
  EXPECT_NEAR(w[0], 2 * std::exp(-1.6), 1e-6);
  EXPECT_NEAR(w[1], std::exp(-0.2), 1e-6);
  EXPECT_EQ(w[2], 0.0);  // the normaliser does not vote
}

TEST(WeightedVote, ZeroNormaliserDistance) {
  // All neighbours coincide with the query: d_k = 0, every weight exp(0) = 1, no NaN.
  const Neighbours n = neighbours_of({0.0f, 0.0f, 0.0f, 0.0f});
  std::vector<double> w(2, 0.0);
  EXPECT_EQ(weighted_vote(n, {1, 0, 1, 0}, knn(3), w), 1);
  EXPECT_DOUBLE_EQ(w[0], 1.0);
  EXPECT_DOUBLE_EQ(w[1], 2.0);
}

TEST(WeightedVote, FewerNeighboursThanKPlusOne) {
  // Three found with K_neigh = 17: the last normalises the first two.
  const Neighbours n = neighbours_of({0.1f, 0.3f, 0.6f});
  std::vector<double> w(2, 0.0);
  EXPECT_EQ(weighted_vote(n, {0, 1, 1}, knn(17), w), 0);
  EXPECT_NEAR(w[0], std::exp(-2 * 0.1 / 0.6), 1e-6);
  EXPECT_NEAR(w[1], std::exp(-2 * 0.3 / 0.6), 1e-6);
}

TEST(WeightedVote, LoneNeighbourVotesWithWeightOne) {
  // knn.cpp: "a lone neighbour votes with weight exp(0) = 1".
  const Neighbours n = neighbours_of({0.25f});
  std::vector<double> w(2, 0.0);
  EXPECT_EQ(weighted_vote(n, {1}, knn(17), w), 1);
  EXPECT_DOUBLE_EQ(w[1], 1.0);
  EXPECT_DOUBLE_EQ(w[0], 0.0);
}

TEST(WeightedVote, TieGoesToTheLowerClass) {
  const Neighbours n = neighbours_of({0.2f, 0.2f, 0.4f});
  std::vector<double> w(3, 0.0);
  EXPECT_EQ(weighted_vote(n, {2, 1, 0}, knn(2), w), 1);
  EXPECT_DOUBLE_EQ(w[1], w[2]);
}

TEST(WeightedVote, NoNeighboursThrowsInputError) {
  std::vector<double> w(2, 0.0);
  EXPECT_THROW(weighted_vote(Neighbours{}, {0}, knn(3), w), InputError);
}

// ---- outlier rejection (paper V-G) --------------------------------------------------------------

TEST(Outlier, ChiSquaredQuantile) {
  const double q = chi_squared_quantile(49, 0.999);
  EXPECT_DOUBLE_EQ(q, boost::math::quantile(boost::math::chi_squared_distribution<double>(49), 0.999));
  EXPECT_NEAR(q, 85.351, 0.005);                          // table value
  EXPECT_NEAR(chi_squared_quantile(1, 0.95), 3.841459, 1e-6);
  EXPECT_NEAR(chi_squared_quantile(4, 0.999), 18.4668, 1e-4);
  EXPECT_THROW(chi_squared_quantile(0, 0.999), ConfigError);
  EXPECT_THROW(chi_squared_quantile(49, 1.0), ConfigError);
  EXPECT_THROW(chi_squared_quantile(49, 0.0), ConfigError);
}

/// Gaussian signatures of K = 5 words: the first four coordinates are N(mean, A A^T), the fifth
/// makes each signature sum to one.
RowMatrixf sum_one_gaussian(Eigen::Index rows, const Eigen::Vector4d& mean, const Eigen::Matrix4d& a,
                            std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  RowMatrixf s(rows, 5);
  for (Eigen::Index r = 0; r < rows; ++r) {
    const Eigen::Vector4d y = mean + a * Eigen::Vector4d(g(rng), g(rng), g(rng), g(rng));
    s.row(r).head(4) = y.transpose().cast<float>();
    s(r, 4) = static_cast<float>(1.0 - y.sum());
  }
  return s;
}

/// d^2 with the inverse covariance over the first K-1 coordinates (the last one dropped).
double direct_mahalanobis_sq(const RowMatrixf& training, const Eigen::VectorXf& s) {
  const Eigen::MatrixXd y = training.leftCols(4).cast<double>();
  const Eigen::VectorXd mean = y.colwise().mean().transpose();
  const Eigen::MatrixXd centred = y.rowwise() - mean.transpose();
  const Eigen::MatrixXd cov = centred.transpose() * centred / static_cast<double>(y.rows());
  const Eigen::VectorXd d = s.head(4).cast<double>() - mean;
  return d.dot(cov.ldlt().solve(d));
}

/// d^2 on the sum-zero subspace by construction: an orthonormal basis B of {x : sum x = 0}
/// (K x K-1), the inverse of B^T Sigma B, and B^T (s - mu). This is what the pseudo-inverse
/// claims to equal (outlier.hpp), whatever rounding leaves along the ones direction.
double subspace_mahalanobis_sq(const RowMatrixf& training, const Eigen::VectorXf& s) {
  const Eigen::Index k = training.cols();
  const Eigen::MatrixXd x = training.cast<double>();
  const Eigen::VectorXd mean = x.colwise().mean().transpose();
  const Eigen::MatrixXd centred = x.rowwise() - mean.transpose();
  const Eigen::MatrixXd cov = centred.transpose() * centred / static_cast<double>(x.rows());
  // Householder: Q e_0 = ones / sqrt(K); the other K-1 columns span the sum-zero subspace.
  const Eigen::MatrixXd q = Eigen::VectorXd::Ones(k).householderQr().householderQ();
  const Eigen::MatrixXd b = q.rightCols(k - 1);
  const Eigen::VectorXd d = b.transpose() * (s.cast<double>() - mean);
  return d.dot((b.transpose() * cov * b).ldlt().solve(d));
}

struct TwoClasses {
  RowMatrixf signatures;
  std::vector<int> labels;
  RowMatrixf per_class[2];
};

TwoClasses two_gaussian_classes() {
  Eigen::Matrix4d a0, a1;
  a0 << 0.10, 0, 0, 0, 0.03, 0.08, 0, 0, -0.02, 0.01, 0.09, 0, 0.01, -0.03, 0.02, 0.07;
  a1 << 0.05, 0, 0, 0, -0.02, 0.12, 0, 0, 0.0, 0.04, 0.06, 0, 0.03, 0.0, -0.01, 0.09;
  TwoClasses t;
  t.per_class[0] = sum_one_gaussian(300, {0.2, 0.3, 0.1, 0.2}, a0, 8);
  t.per_class[1] = sum_one_gaussian(200, {0.1, 0.1, 0.4, 0.3}, a1, 9);
  t.signatures.resize(500, 5);
  // Interleave the classes.
  Eigen::Index i0 = 0, i1 = 0;
  for (Eigen::Index r = 0; r < 500; ++r) {
    const int c = (r % 5 < 3 && i0 < 300) || i1 >= 200 ? 0 : 1;
    t.signatures.row(r) = c == 0 ? t.per_class[0].row(i0++) : t.per_class[1].row(i1++);
    t.labels.push_back(c);
  }
  return t;
}

TEST(Outlier, PseudoInverseEqualsInverseOverKMinusOneCoordinates) {
  const TwoClasses t = two_gaussian_classes();
  const std::vector<ClassGaussian> g = fit_class_gaussians(t.signatures, t.labels, 2, OutlierConfig{});
  ASSERT_EQ(g.size(), 2u);
  Eigen::Matrix4d a;
  a.setIdentity();
  a *= 0.1;
  const RowMatrixf probes = sum_one_gaussian(20, {0.2, 0.2, 0.2, 0.2}, a, 10);
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(g[static_cast<std::size_t>(c)].mean.size(), 5);
    EXPECT_EQ(g[static_cast<std::size_t>(c)].shrinkage, 0.0);
    for (Eigen::Index p = 0; p < probes.rows(); ++p) {
      const VectorXf s = probes.row(p).transpose();
      const double expected = direct_mahalanobis_sq(t.per_class[c], s);
      // The two references agree on exact sum-one data.
      EXPECT_NEAR(subspace_mahalanobis_sq(t.per_class[c], s), expected, 1e-6 * expected);
      EXPECT_NEAR(mahalanobis_sq(g[static_cast<std::size_t>(c)], s), expected, 1e-6 * expected)
          << "class " << c << " probe " << p;
    }
  }
}

TEST(Outlier, ClassMeanHasDistanceZero) {
  const TwoClasses t = two_gaussian_classes();
  const std::vector<ClassGaussian> g = fit_class_gaussians(t.signatures, t.labels, 2, OutlierConfig{});
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(mahalanobis_sq(g[static_cast<std::size_t>(c)], g[static_cast<std::size_t>(c)].mean), 0.0);
    // The stored mean is the class's sample mean.
    const Eigen::VectorXd mean = t.per_class[c].cast<double>().colwise().mean().transpose();
    EXPECT_LT((g[static_cast<std::size_t>(c)].mean.cast<double>() - mean).cwiseAbs().maxCoeff(), 1e-7);
  }
}

TEST(Outlier, TrainingDistancesFollowChiSquared) {
  // Over its own training signatures the mean d^2 is exactly K - 1 (trace identity).
  const TwoClasses t = two_gaussian_classes();
  const std::vector<ClassGaussian> g = fit_class_gaussians(t.signatures, t.labels, 2, OutlierConfig{});
  for (int c = 0; c < 2; ++c) {
    double sum = 0.0;
    for (Eigen::Index r = 0; r < t.per_class[c].rows(); ++r)
      sum += mahalanobis_sq(g[static_cast<std::size_t>(c)], t.per_class[c].row(r).transpose());
    EXPECT_NEAR(sum / static_cast<double>(t.per_class[c].rows()), 4.0, 1e-4);
  }
}

TEST(Outlier, FullShrinkageGivesScaledEuclideanDistance) {
  // a = 1: Sigma' = mu P with mu = tr(Sigma) / (K - 1), so d^2 = |P (s - m)|^2 / mu.
  const TwoClasses t = two_gaussian_classes();
  OutlierConfig config;
  config.shrinkage = 1.0;
  const std::vector<ClassGaussian> g = fit_class_gaussians(t.signatures, t.labels, 2, config);
  const Eigen::MatrixXd y = t.per_class[0].cast<double>();
  const Eigen::VectorXd mean = y.colwise().mean().transpose();
  const Eigen::MatrixXd centred = y.rowwise() - mean.transpose();
  const double mu = (centred.transpose() * centred / static_cast<double>(y.rows())).trace() / 4.0;
  const VectorXf s = t.per_class[1].row(0).transpose();
  const Eigen::VectorXd d = s.cast<double>() - mean;
  const Eigen::VectorXd pd = d.array() - d.mean();
  EXPECT_NEAR(mahalanobis_sq(g[0], s), pd.squaredNorm() / mu, 1e-5 * pd.squaredNorm() / mu);
  EXPECT_DOUBLE_EQ(g[0].shrinkage, 1.0);
}

TEST(Outlier, EncoderSignaturesKeepToTheSumZeroSubspace) {
  // Realistic signatures: the encoder's output (K = 50, gamma_sig = 0.01, 1000 descriptors a
  // map) sums to one only to ~1e-7, and a class of similar maps has a small covariance
  // (largest eigenvalue ~2e-8). The rounding along the ones direction must not count as a
  // direction of the class: d^2 must equal the sum-zero-subspace value.
  constexpr int kWords = 50, kDim = 20, kPerMap = 1000, kTrain = 200, kProbes = 5;
  std::mt19937_64 rng(12);
  std::normal_distribution<float> g(0.0f, 1.0f);
  RowMatrixf codebook(kWords, kDim);
  for (Eigen::Index i = 0; i < codebook.size(); ++i) codebook.data()[i] = g(rng);
  SignatureEncoder encoder(codebook, SignatureConfig{0.01});
  RowMatrixf signatures(kTrain + kProbes, kWords);
  RowMatrixf descriptors(kPerMap, kDim);
  for (Eigen::Index r = 0; r < signatures.rows(); ++r) {
    for (Eigen::Index i = 0; i < descriptors.size(); ++i) descriptors.data()[i] = g(rng);
    signatures.row(r) = encoder.encode(descriptors).transpose();
  }
  const RowMatrixf training = signatures.topRows(kTrain);
  const std::vector<ClassGaussian> gaussian =
      fit_class_gaussians(training, std::vector<int>(kTrain, 0), 1, OutlierConfig{});
  for (Eigen::Index p = kTrain; p < signatures.rows(); ++p) {
    const VectorXf s = signatures.row(p).transpose();
    const double expected = subspace_mahalanobis_sq(training, s);
    EXPECT_NEAR(mahalanobis_sq(gaussian[0], s), expected, 1e-3 * expected) << "probe " << p - kTrain;
  }
}

TEST(Outlier, ClassWithOneSignatureThrowsInputError) {
  const RowMatrixf s = random_signatures(4, 5, 11);
  EXPECT_THROW(fit_class_gaussians(s, {0, 0, 0, 1}, 2, OutlierConfig{}), InputError);  // class 1: one
  EXPECT_THROW(fit_class_gaussians(s, {0, 0, 0, 0}, 2, OutlierConfig{}), InputError);  // class 1: none
  EXPECT_NO_THROW(fit_class_gaussians(s, {0, 1, 0, 1}, 2, OutlierConfig{}));
}

// ---- training copies (docs/method.md §10) --------------------------------------------------------

TEST(TrainingCopies, GridCopiesShiftByTheirFractionOfACell) {
  const Cloud cloud{Point(0.0f, 1.0f, 2.0f), Point(-1.0f, 0.5f, 3.0f)};
  Cloud out;
  grid_copy(cloud, 1, 0.05, out);  // half of 5 cm along every axis
  ASSERT_EQ(out.size(), cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_FLOAT_EQ(out[i].x(), cloud[i].x() + 0.025f);
    EXPECT_FLOAT_EQ(out[i].y(), cloud[i].y() + 0.025f);
    EXPECT_FLOAT_EQ(out[i].z(), cloud[i].z() + 0.025f);
  }
  grid_copy(cloud, 2, 0.1, out);  // (1/4, 3/4, 1/2) of 10 cm
  EXPECT_FLOAT_EQ(out[0].x(), 0.025f);
  EXPECT_FLOAT_EQ(out[0].y(), 1.075f);
  EXPECT_FLOAT_EQ(out[0].z(), 2.05f);
  EXPECT_THROW(grid_copy(cloud, 0, 0.05, out), InputError);  // copy 0 is the cloud itself
  EXPECT_THROW(grid_copy(cloud, kMaxGridCopies, 0.05, out), InputError);
}

// Points at x = 0, 1, ..., 10: a cut keeps 30-95% of the extent from one end, so the points from
// that end up to floor(10 * share), 4 to 10 of them, in their order.
TEST(TrainingCopies, CutCopiesKeepOneEndOfTheXExtent) {
  Cloud cloud;
  for (int k = 10; k >= 0; --k) cloud.emplace_back(static_cast<float>(k), 0.1f * static_cast<float>(k % 3), 2.0f);
  int lower = 0, upper = 0;
  std::vector<int> kept_counts(12, 0);
  Cloud out, again;
  for (std::size_t index = 0; index < 400; ++index) {
    cut_copy(cloud, 7, index, 0, out);
    ASSERT_GE(out.size(), 4u) << index;
    ASSERT_LE(out.size(), 10u) << index;
    ++kept_counts[out.size()];
    // One end: every kept x is a run of consecutive values from 0 up or from 10 down, kept in
    // the cloud's (descending) order.
    const bool from_lower = out.back().x() == 0.0f;
    (from_lower ? lower : upper) += 1;
    for (std::size_t p = 0; p < out.size(); ++p) {
      const float expected = from_lower ? static_cast<float>(out.size() - 1 - p) : static_cast<float>(10 - p);
      ASSERT_EQ(out[p].x(), expected) << index << " point " << p;
      ASSERT_EQ(out[p].y(), 0.1f * static_cast<float>(static_cast<int>(expected) % 3));
    }
    cut_copy(cloud, 7, index, 0, again);
    ASSERT_EQ(again, out) << "the same copy every time";
  }
  // Both ends, and every count from 4 to 10 as often as its share of [0.3, 0.95]: 4 to 9 points
  // for a tenth of the share each (400 * 0.1 / 0.65 = 62 expected), 10 for [0.9, 0.95] (31).
  EXPECT_GT(lower, 150);
  EXPECT_GT(upper, 150);
  for (int k = 4; k <= 9; ++k) {
    EXPECT_GT(kept_counts[static_cast<std::size_t>(k)], 35) << k;
    EXPECT_LT(kept_counts[static_cast<std::size_t>(k)], 90) << k;
  }
  EXPECT_GT(kept_counts[10], 12);
  EXPECT_LT(kept_counts[10], 52);
  // Another copy number draws anew.
  int differ = 0;
  for (std::size_t index = 0; index < 50; ++index) {
    cut_copy(cloud, 7, index, 0, out);
    cut_copy(cloud, 7, index, 1, again);
    differ += out != again ? 1 : 0;
  }
  EXPECT_GT(differ, 25);
  cut_copy(Cloud{}, 7, 0, 0, out);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace ironbag
