// Bag of words (paper V-B..V-E, docs/method.md §3-§6): standardisation, PCA whitening, the code
// book (seeding and K-means) and the soft-assignment signature, each against direct
// computations on planted data.
#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "ironbag/bag/codebook.hpp"
#include "ironbag/bag/signature.hpp"
#include "ironbag/bag/standardise.hpp"
#include "ironbag/bag/whitening.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/iron/descriptor.hpp"
#include "ironbag/ndt/ndt_map.hpp"
#include "ironbag/sim/shapes.hpp"
#include "support/reference.hpp"

namespace ironbag {
namespace {

RowMatrixf gaussian_matrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  RowMatrixf m(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index c = 0; c < cols; ++c) m(r, c) = g(rng);
  return m;
}

/// Mean and covariance (divided by N) of the rows, in double.
void row_statistics(const RowMatrixf& x, Eigen::VectorXd& mean, Eigen::MatrixXd& cov) {
  const Eigen::MatrixXd d = x.cast<double>();
  mean = d.colwise().mean().transpose();
  const Eigen::MatrixXd centred = d.rowwise() - mean.transpose();
  cov = centred.transpose() * centred / static_cast<double>(x.rows());
}

/// Standardised IRON descriptors of a few generated scans of different shapes.
RowMatrixf standardised_shape_descriptors() {
  NdtBuilder ndt;
  IronExtractor iron;
  std::vector<RowMatrixf> parts;
  Eigen::Index rows = 0;
  int seed = 1;
  for (sim::Shape shape : {sim::Shape::Box, sim::Shape::Chair, sim::Shape::Table, sim::Shape::Sphere,
                           sim::Shape::Cylinder, sim::Shape::Torus}) {
    for (int k = 0; k < 2; ++k) {
      const Descriptors d = iron.compute(ndt.build(sim::scan_shape(shape, static_cast<std::uint64_t>(seed++))));
      parts.push_back(d.values);
      rows += d.rows();
    }
  }
  RowMatrixf all(rows, parts.front().cols());
  Eigen::Index at = 0;
  for (const RowMatrixf& p : parts) {
    all.middleRows(at, p.rows()) = p;
    at += p.rows();
  }
  standardise_rows(all);
  return all;
}

// ---- standardisation (paper V-B) ---------------------------------------------------------

TEST(Standardise, RowsHaveMeanZeroAndPopulationStdOne) {
  RowMatrixf x = gaussian_matrix(50, 48, 1);
  x.array() = x.array() * 0.3f + 2.0f;  // a non-trivial mean and scale
  x.row(7) *= 100.0f;
  const RowMatrixf original = x;
  standardise_rows(x);
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    const Eigen::VectorXd row = original.row(r).transpose().cast<double>();
    const double mean = row.mean();
    const double sd = std::sqrt((row.array() - mean).square().mean());  // population deviation
    const Eigen::VectorXd expected = (row.array() - mean) / sd;
    EXPECT_LT((x.row(r).transpose().cast<double>() - expected).cwiseAbs().maxCoeff(), 1e-5) << r;
    EXPECT_NEAR(x.row(r).cast<double>().mean(), 0.0, 1e-6);
    EXPECT_NEAR(std::sqrt(x.row(r).cast<double>().array().square().mean()), 1.0, 1e-5);
  }
}

TEST(Standardise, ConstantRowBecomesZeros) {
  RowMatrixf x(3, 48);
  x.row(0).setConstant(0.5f);
  x.row(1).setZero();
  x.row(2).setLinSpaced(48, 0.0f, 1.0f);
  standardise_rows(x);
  EXPECT_EQ(x.row(0).cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_EQ(x.row(1).cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_TRUE(x.allFinite());
  EXPECT_NEAR(x.row(2).cast<double>().array().square().mean(), 1.0, 1e-5);
  RowMatrixf none(0, 48);
  standardise_rows(none);  // no rows: nothing to do
  EXPECT_EQ(none.rows(), 0);
}

// ---- PCA whitening (paper V-C) -------------------------------------------------------------

/// The default whitening with another epsilon (the default floor for the null directions).
WhiteningConfig with_epsilon(double epsilon) {
  WhiteningConfig c;
  c.epsilon = epsilon;
  return c;
}

/// The paper's formula, L^(-1/2) exactly: the whitened covariance is the identity.
const WhiteningConfig kExact = with_epsilon(0.0);

/// The whitened set has zero mean and identity covariance.
void expect_white(const RowMatrixf& whitened, double tol) {
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;
  row_statistics(whitened, mean, cov);
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((cov - Eigen::MatrixXd::Identity(cov.rows(), cov.cols())).cwiseAbs().maxCoeff(), tol);
}

TEST(Whitening, CorrelatedGaussianBecomesWhite) {
  const RowMatrixf z = gaussian_matrix(5000, 6, 2);
  RowMatrixf mix = gaussian_matrix(6, 6, 3);
  mix.diagonal().array() += 3.0f;  // well conditioned, strongly correlated
  RowMatrixf x = z * mix;
  x.rowwise() += Eigen::RowVectorXf::LinSpaced(6, -5.0f, 5.0f);
  const Whitening w = fit_whitening(x, kExact);
  EXPECT_EQ(w.input_dim(), 6);
  EXPECT_EQ(w.output_dim(), 6);
  RowMatrixf out;
  w.apply(x, out);
  ASSERT_EQ(out.rows(), x.rows());
  expect_white(out, 1e-3);
  // The fitted mean is the sample mean.
  EXPECT_LT((w.mean.cast<double>() - x.cast<double>().colwise().mean().transpose()).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(Whitening, NullDirectionsAreDropped) {
  // 8 dimensions spanned by 5 latent ones: three null directions.
  const RowMatrixf x = gaussian_matrix(4000, 5, 4) * gaussian_matrix(5, 8, 5);
  const Whitening w = fit_whitening(x, kExact);
  EXPECT_EQ(w.output_dim(), 5);
  RowMatrixf out;
  w.apply(x, out);
  expect_white(out, 1e-3);
}

TEST(Whitening, StandardisedIronDescriptorsLoseTheirNullDirections) {
  const RowMatrixf x = standardised_shape_descriptors();
  ASSERT_EQ(x.cols(), 48);
  ASSERT_GT(x.rows(), 1000);
  const Whitening w = fit_whitening(x, kExact);
  // Each standardised descriptor sums to zero on each of its two histograms (docs/method.md §4).
  EXPECT_LE(w.output_dim(), 46);
  EXPECT_GE(w.output_dim(), 30);
  Eigen::VectorXf first = Eigen::VectorXf::Zero(48), second = Eigen::VectorXf::Zero(48);
  first.head(24).setOnes();
  second.tail(24).setOnes();
  // The kept directions carry nothing of the two null directions.
  const Eigen::MatrixXd t = w.transform.cast<double>();
  for (Eigen::Index c = 0; c < t.cols(); ++c) {
    const Eigen::VectorXd u = t.col(c).normalized();
    EXPECT_LT(std::abs(u.dot(first.cast<double>().normalized())), 1e-3) << c;
    EXPECT_LT(std::abs(u.dot(second.cast<double>().normalized())), 1e-3) << c;
  }
  RowMatrixf out;
  w.apply(x, out);
  expect_white(out, 1e-3);
}

TEST(Whitening, EpsilonShrinksEachDirectionToLOverLPlusEpsilon) {
  // Independent coordinates of variances 4, 1, 0.25 and 1/64 along a rotated basis: with
  // epsilon e the whitened covariance has the eigenvalues L / (L + e) of the sample covariance,
  // in the same (largest first) order, and the directions are those of exact whitening.
  RowMatrixf z = gaussian_matrix(20000, 4, 7);
  const Eigen::Vector4f sd(2.0f, 1.0f, 0.5f, 0.125f);
  z = z * sd.asDiagonal();
  const RowMatrixf rotation = Eigen::Quaternionf(0.5f, 0.5f, -0.5f, 0.5f).toRotationMatrix();
  RowMatrixf x(z.rows(), 4);
  x.leftCols(3) = z.leftCols(3) * rotation;
  x.col(3) = z.col(3);
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;
  row_statistics(x, mean, cov);
  const Eigen::VectorXd l = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(cov).eigenvalues().reverse();
  const Whitening exact = fit_whitening(x, kExact);
  for (const double e : {0.1, 0.3, 1.0}) {
    const Whitening w = fit_whitening(x, with_epsilon(e));
    ASSERT_EQ(w.output_dim(), 4);
    RowMatrixf out;
    w.apply(x, out);
    Eigen::VectorXd out_mean;
    Eigen::MatrixXd out_cov;
    row_statistics(out, out_mean, out_cov);
    for (Eigen::Index k = 0; k < 4; ++k) {
      EXPECT_NEAR(out_cov(k, k), l(k) / (l(k) + e), 1e-4) << "e " << e << " direction " << k;
      for (Eigen::Index j = 0; j < k; ++j) EXPECT_NEAR(out_cov(k, j), 0.0, 1e-4);
    }
    // Column k is exact whitening's column k scaled by sqrt(L / (L + e)).
    for (Eigen::Index k = 0; k < 4; ++k)
      EXPECT_LT((w.transform.col(k) - exact.transform.col(k) * std::sqrt(l(k) / (l(k) + e))).norm(),
                1e-4 * exact.transform.col(k).norm());
  }
  // Hand values for the smallest direction (variance 1/64): 0.0156 / 0.3156 with the default.
  const Whitening w = fit_whitening(x);
  EXPECT_EQ(WhiteningConfig{}.epsilon, 0.3);
  RowMatrixf out;
  w.apply(x, out);
  Eigen::VectorXd out_mean;
  Eigen::MatrixXd out_cov;
  row_statistics(out, out_mean, out_cov);
  EXPECT_NEAR(out_cov(3, 3), (1.0 / 64) / (1.0 / 64 + 0.3), 2e-3);
  EXPECT_NEAR(out_cov(0, 0), 4.0 / 4.3, 2e-2);
}

TEST(Whitening, DegenerateInputThrowsInputError) {
  EXPECT_THROW(fit_whitening(RowMatrixf::Ones(1, 4)), InputError);
  EXPECT_THROW(fit_whitening(RowMatrixf::Ones(10, 4)), InputError);  // no variance at all
}

// ---- code book (paper V-D) -------------------------------------------------------------------

struct Blobs {
  RowMatrixf samples;
  std::vector<int> label;
  RowMatrixf centres;  ///< planted centres
};

/// `per_blob` samples around each of five well-separated centres (20 apart, sigma 0.5), in a
/// shuffled order.
Blobs planted_blobs(int per_blob, std::uint64_t seed) {
  constexpr int kBlobs = 5, kDim = 4;
  Blobs b;
  b.centres.resize(kBlobs, kDim);
  b.centres << 20, 0, 0, 0,  //
      0, 20, 0, 0,           //
      0, 0, 20, 0,           //
      0, 0, 0, 20,           //
      20, 20, 0, 0;          // at least 20 from every other centre
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> g(0.0f, 0.5f);
  std::vector<int> order(static_cast<std::size_t>(kBlobs * per_blob));
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i % kBlobs);
  std::shuffle(order.begin(), order.end(), rng);
  b.samples.resize(static_cast<Eigen::Index>(order.size()), kDim);
  for (std::size_t i = 0; i < order.size(); ++i) {
    for (int c = 0; c < kDim; ++c) b.samples(static_cast<Eigen::Index>(i), c) = b.centres(order[i], c) + g(rng);
    b.label.push_back(order[i]);
  }
  return b;
}

/// The planted blob nearest to `x`.
int nearest_blob(const Blobs& b, const Eigen::RowVectorXf& x) {
  Eigen::Index arg;
  (b.centres.rowwise() - x).rowwise().squaredNorm().minCoeff(&arg);
  return static_cast<int>(arg);
}

TEST(Codebook, SeedingKeepsOneSeedPerPlantedBlob) {
  const Blobs b = planted_blobs(400, 6);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const RowMatrixf seeds = seed_codebook(b.samples, 5, 100, seed);
    ASSERT_EQ(seeds.rows(), 5);
    std::set<int> blobs;
    for (Eigen::Index r = 0; r < seeds.rows(); ++r) {
      const int k = nearest_blob(b, seeds.row(r));
      EXPECT_LT((seeds.row(r) - b.centres.row(k)).norm(), 3.0f);  // a sample of that blob
      blobs.insert(k);
    }
    EXPECT_EQ(blobs.size(), 5u) << "seed " << seed;
  }
}

TEST(Codebook, SeedingRemovesTheSeedClosestToAnother) {
  // 1-D: the pairs (10, 10.1) and (30, 30.5) are the closest; one of each pair goes.
  RowMatrixf x(6, 1);
  x << 0.0f, 10.0f, 10.1f, 20.0f, 30.0f, 30.5f;
  const RowMatrixf seeds = seed_codebook(x, 4, 100, 9);
  ASSERT_EQ(seeds.rows(), 4);
  std::multiset<int> groups;  // 0, 10, 20, 30
  for (Eigen::Index r = 0; r < 4; ++r) groups.insert(static_cast<int>(std::lround(seeds(r, 0) / 10.0f)) * 10);
  EXPECT_EQ(groups, (std::multiset<int>{0, 10, 20, 30}));
}

TEST(Codebook, TrainingRecoversPlantedCentres) {
  const Blobs b = planted_blobs(400, 7);
  CodebookConfig config;
  config.words = 5;
  config.seed_factor = 100;
  KMeansReport report;
  const RowMatrixf centres = train_codebook(b.samples, config, 11, &report);
  ASSERT_EQ(centres.rows(), 5);
  EXPECT_TRUE(report.converged);
  EXPECT_EQ(report.samples, 2000);
  EXPECT_GE(report.iterations, 2);
  // Each code word is the mean of its blob's samples (K-means fixed point), near the planted centre.
  RowMatrixf blob_mean = RowMatrixf::Zero(5, 4);
  std::vector<int> count(5, 0);
  for (Eigen::Index i = 0; i < b.samples.rows(); ++i) {
    blob_mean.row(b.label[static_cast<std::size_t>(i)]) += b.samples.row(i);
    ++count[static_cast<std::size_t>(b.label[static_cast<std::size_t>(i)])];
  }
  double inertia = 0.0;
  std::set<int> found;
  for (Eigen::Index r = 0; r < 5; ++r) {
    const int k = nearest_blob(b, centres.row(r));
    found.insert(k);
    const Eigen::RowVectorXf mean = blob_mean.row(k) / static_cast<float>(count[static_cast<std::size_t>(k)]);
    EXPECT_LT((centres.row(r) - mean).cwiseAbs().maxCoeff(), 1e-4f);
    EXPECT_LT((centres.row(r) - b.centres.row(k)).norm(), 0.1f);
  }
  EXPECT_EQ(found.size(), 5u);
  for (Eigen::Index i = 0; i < b.samples.rows(); ++i)
    inertia += (centres.rowwise() - b.samples.row(i)).rowwise().squaredNorm().minCoeff();
  EXPECT_NEAR(report.inertia, inertia, 1e-3 * inertia);  // about 2000 * 4 * 0.25
}

TEST(Codebook, DeterministicForASeed) {
  const Blobs b = planted_blobs(300, 8);
  CodebookConfig config;
  config.words = 8;  // more words than blobs: seeding and K-means matter
  const RowMatrixf a = train_codebook(b.samples, config, 5);
  const RowMatrixf again = train_codebook(b.samples, config, 5);
  EXPECT_EQ(a, again);
  EXPECT_EQ(seed_codebook(b.samples, 8, 100, 5), seed_codebook(b.samples, 8, 100, 5));
  EXPECT_NE(seed_codebook(b.samples, 8, 3, 5), seed_codebook(b.samples, 8, 3, 6));
}

TEST(Codebook, SameResultWithOneAndTwoThreads) {
  // More rows than one block of the assignment step, so that blocks run in parallel.
  const Blobs b = planted_blobs(2400, 9);
  CodebookConfig config;
  config.words = 12;
  config.seed_factor = 20;
  KMeansReport r1, r2;
  RowMatrixf one, two;
  tbb::task_arena(1).execute([&] { one = train_codebook(b.samples, config, 3, &r1); });
  tbb::task_arena(2).execute([&] { two = train_codebook(b.samples, config, 3, &r2); });
  EXPECT_EQ(one, two);
  EXPECT_EQ(r1.iterations, r2.iterations);
  EXPECT_EQ(r1.inertia, r2.inertia);
}

TEST(Codebook, SubsetOfMaxDescriptors) {
  const Blobs b = planted_blobs(400, 10);
  CodebookConfig config;
  config.words = 5;
  config.max_descriptors = 500;
  KMeansReport report;
  const RowMatrixf centres = train_codebook(b.samples, config, 4, &report);
  EXPECT_EQ(report.samples, 500);
  std::set<int> found;
  for (Eigen::Index r = 0; r < centres.rows(); ++r) found.insert(nearest_blob(b, centres.row(r)));
  EXPECT_EQ(found.size(), 5u);
}

TEST(Codebook, FewerSamplesThanWordsThrowsInputError) {
  const RowMatrixf x = gaussian_matrix(4, 3, 11);
  CodebookConfig config;
  config.words = 5;
  EXPECT_THROW(train_codebook(x, config, 1), InputError);
  EXPECT_THROW(seed_codebook(x, 5, 100, 1), InputError);
  EXPECT_NO_THROW(seed_codebook(x, 4, 100, 1));
}

TEST(Codebook, SampleRowsAreDistinctAndDeterministic) {
  const std::vector<Eigen::Index> rows = sample_rows(100, 30, 7);
  ASSERT_EQ(rows.size(), 30u);
  EXPECT_EQ(std::set<Eigen::Index>(rows.begin(), rows.end()).size(), 30u);
  for (Eigen::Index r : rows) EXPECT_TRUE(r >= 0 && r < 100);
  EXPECT_EQ(rows, sample_rows(100, 30, 7));
  EXPECT_EQ(sample_rows(10, 30, 7).size(), 10u);  // capped at n
}

// ---- signature (paper V-E) -------------------------------------------------------------------

TEST(Signature, EqualsDirectEvaluationAndSumsToOne) {
  const RowMatrixf codebook = gaussian_matrix(8, 5, 12) * 2.0f;
  const RowMatrixf x = gaussian_matrix(30, 5, 13) * 2.0f;
  for (double gamma : {0.01, 0.3}) {
    SignatureEncoder encoder(codebook, SignatureConfig{gamma});
    EXPECT_EQ(encoder.words(), 8);
    const VectorXf s = encoder.encode(x);
    const Eigen::VectorXd expected = test::reference_signature(x, codebook, gamma);
    ASSERT_EQ(s.size(), 8);
    EXPECT_LT((s.cast<double>() - expected).cwiseAbs().maxCoeff(), 1e-5) << "gamma " << gamma;
    EXPECT_NEAR(s.cast<double>().sum(), 1.0, 1e-5);
  }
}

TEST(Signature, PaperSizesMatchDirectEvaluationWordByWord) {
  // K = 50 words (not a multiple of the 8 vector lanes: padded), 48 dimensions, 37 rows (not a
  // multiple of the 4-row block), and distances that put the soft weights across many decades:
  // every word's value against the double-precision evaluation with std::exp. The tolerance is
  // the float distances' own: squared distances near 200 carry about 1e-4 of rounding, times
  // gamma in the exponent.
  const RowMatrixf codebook = gaussian_matrix(50, 48, 21) * 1.5f;
  const RowMatrixf x = gaussian_matrix(37, 48, 22) * 1.5f;
  for (double gamma : {0.01, 0.05, 0.2}) {
    SignatureEncoder encoder(codebook, SignatureConfig{gamma});
    const VectorXf s = encoder.encode(x);
    const Eigen::VectorXd expected = test::reference_signature(x, codebook, gamma, /*stable=*/true);
    ASSERT_EQ(s.size(), 50);
    for (Eigen::Index k = 0; k < 50; ++k)
      EXPECT_NEAR(s(k), expected(k), 2e-5 * expected(k) + 1e-9) << "gamma " << gamma << " word " << k;
    // One row alone goes through the single-row path.
    const VectorXf one = encoder.encode(x.middleRows(36, 1));
    const Eigen::VectorXd one_expected = test::reference_signature(x.middleRows(36, 1), codebook, gamma, true);
    EXPECT_LT((one.cast<double>() - one_expected).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(Signature, DescriptorOnACodeWordWithLargeGamma) {
  RowMatrixf codebook(4, 2);
  codebook << 0, 0, 1, 0, 0, 1, 2, 2;
  const RowMatrixf x = codebook.row(2);
  SignatureEncoder encoder(codebook, SignatureConfig{20.0});
  const VectorXf s = encoder.encode(x);
  // The other words at squared distances 1, 2, 5: weights exp(-20), exp(-40), exp(-100).
  const double z = 1 + std::exp(-20.0) + std::exp(-40.0) + std::exp(-100.0);
  EXPECT_GT(s(2), 1.0f - 1e-6f);
  EXPECT_NEAR(s(0), std::exp(-20.0) / z, 1e-10);
  EXPECT_NEAR(s(1), std::exp(-40.0) / z, 1e-10);
  EXPECT_NEAR(s.cast<double>().sum(), 1.0, 1e-6);
}

TEST(Signature, FarDescriptorsGiveAFiniteSignature) {
  const RowMatrixf codebook = gaussian_matrix(6, 4, 14);
  RowMatrixf x = gaussian_matrix(3, 4, 15);
  x.rowwise().normalize();
  x *= 1e4f;  // exp(-0.01 * 1e8) underflows for every word
  SignatureEncoder encoder(codebook, SignatureConfig{0.01});
  const VectorXf s = encoder.encode(x);
  ASSERT_TRUE(s.allFinite());
  EXPECT_NEAR(s.cast<double>().sum(), 1.0, 1e-5);
  EXPECT_TRUE((s.array() >= 0.0f).all());
  // Each far descriptor goes (almost) entirely to its nearest word: the stable evaluation.
  const Eigen::VectorXd expected = test::reference_signature(x, codebook, 0.01, /*stable=*/true);
  EXPECT_LT((s.cast<double>() - expected).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(Signature, WhiteningFoldedIntoTheCodeBookGivesTheSameSignature) {
  // Raw descriptors with a mean and correlated coordinates, their whitening, a code book in the
  // whitened space: encoding raw rows with the folded encoder equals encoding whitened rows.
  RowMatrixf raw = gaussian_matrix(400, 6, 17) * gaussian_matrix(6, 6, 18);
  raw.rowwise() += Eigen::RowVectorXf::LinSpaced(6, -2.0f, 3.0f);
  const Whitening w = fit_whitening(raw);
  RowMatrixf white;
  w.apply(raw, white);
  const RowMatrixf codebook = gaussian_matrix(7, w.output_dim(), 19);
  for (double gamma : {0.01, 0.5}) {
    SignatureEncoder plain(codebook, SignatureConfig{gamma});
    SignatureEncoder folded(w, codebook, SignatureConfig{gamma});
    for (Eigen::Index first : {0, 100, 390}) {
      const RowMatrixf rows = raw.middleRows(first, 10), white_rows = white.middleRows(first, 10);
      EXPECT_LT((folded.encode(rows) - plain.encode(white_rows)).cwiseAbs().maxCoeff(), 2e-6) << "gamma " << gamma;
    }
  }
  EXPECT_THROW(SignatureEncoder(w, gaussian_matrix(7, w.output_dim() + 1, 20), SignatureConfig{}), InputError);
}

TEST(Signature, EmptyInputThrowsInputError) {
  const RowMatrixf codebook = gaussian_matrix(3, 2, 16);
  SignatureEncoder encoder(codebook, SignatureConfig{});
  EXPECT_THROW(encoder.encode(RowMatrixf(0, 2)), InputError);
}

}  // namespace
}  // namespace ironbag
