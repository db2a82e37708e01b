// The parts of the default method on their own, against hand-derived values: the shape features
// (bag/shape.hpp), the linear classifier (classify/linear.hpp) and the neighbour rejection
// (classify/novelty.hpp).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "ironbag/bag/shape.hpp"
#include "ironbag/classify/features.hpp"
#include "ironbag/classify/linear.hpp"
#include "ironbag/classify/novelty.hpp"
#include "ironbag/core/error.hpp"

namespace ironbag {
namespace {

NdtMap map_of(const std::vector<Eigen::Vector3d>& means, double cell = 0.05) {
  NdtMap map;
  map.cell_size_m = cell;
  for (const Eigen::Vector3d& m : means) {
    NdtCell c;
    c.mean = m;
    c.covariance.setZero();
    c.index.setZero();
    c.points = 10;
    map.cells.push_back(c);
  }
  return map;
}

// The corners of a 1 m x 0.5 m rectangle (in the order the cells were met).
const std::vector<Eigen::Vector3d> kRectangle{{0, 0, 0}, {1, 0, 0}, {0, 0.5, 0}, {1, 0.5, 0}};

TEST(Shape, FeaturesOfARectanglesCornersAreTheHandDerivedOnes) {
  const VectorXf f = shape_features(map_of(kRectangle), 3, ShapeConfig{});
  ASSERT_EQ(f.size(), ShapeFeatures::kInvariant + ShapeFeatures::kUpright + ShapeFeatures::kCellShapes);
  // Cell shapes: the cells have no spread (zero covariances), so none counts; all four share
  // index 0, so one cell of twice the edge holds the corners, with the covariance above: its
  // linearity (0.25 - 0.0625) / 0.25 = 0.75, planarity 0.0625 / 0.25 = 0.25, scattering 0.
  const VectorXf cells = f.tail(ShapeFeatures::kCellShapes);
  const int bins = ShapeFeatures::kShapeBins;
  EXPECT_EQ(cells.head(3 * bins), VectorXf::Zero(3 * bins));
  for (int b = 0; b < bins; ++b) {
    EXPECT_EQ(cells(3 * bins + b), b == 3 ? 1.0f : 0.0f) << b;
    EXPECT_EQ(cells(4 * bins + b), b == 1 ? 1.0f : 0.0f) << b;
    EXPECT_EQ(cells(5 * bins + b), b == 0 ? 1.0f : 0.0f) << b;
  }
  // Covariance of the corners: diag(0.25, 0.0625, 0), so the spreads are 0.5, 0.25, 0.
  EXPECT_NEAR(f(0), 0.5, 1e-6);
  EXPECT_NEAR(f(1), 0.25, 1e-6);
  EXPECT_NEAR(f(2), 0.0, 1e-6);
  EXPECT_NEAR(f(3), std::log(0.51), 1e-6);
  EXPECT_NEAR(f(5), std::log(0.01), 1e-5);  // the floor keeps a flat object finite
  // Extents along the axes, plus one cell.
  EXPECT_NEAR(f(6), 1.05, 1e-6);
  EXPECT_NEAR(f(7), 0.55, 1e-6);
  EXPECT_NEAR(f(8), 0.05, 1e-6);
  EXPECT_NEAR(f(9), std::log(1.05), 1e-6);
  EXPECT_NEAR(f(12), std::log(4.0), 1e-6);
  // Pairs: 0.5 (twice), 1 (twice), sqrt(1.25) (twice): bins [0.45, 0.6) and [1.0, 1.3).
  for (int b = 0; b < 11; ++b) EXPECT_NEAR(f(13 + b), b == 4 ? 2.0 / 6 : b == 7 ? 4.0 / 6 : 0.0, 1e-6) << b;
  // Relative to the largest, sqrt(1.25): 0.447, 0.894, 1 in the tenths 4, 8 and 9 (closed).
  for (int b = 0; b < 10; ++b) EXPECT_NEAR(f(24 + b), (b == 4 || b == 8 || b == 9) ? 2.0 / 6 : 0.0, 1e-6) << b;
  // Every corner is sqrt(0.3125) = 0.559 from the centre: bin [0.45, 0.6).
  for (int b = 0; b < 8; ++b) EXPECT_NEAR(f(34 + b), b == 4 ? 1.0 : 0.0, 1e-6) << b;
  EXPECT_NEAR(f(42), 0.75, 1e-6);  // 3 descriptors of 4 cells
  // Upright (camera -y up): heights +-0.25 about the centroid, so H = 0.5 + one cell; the
  // horizontal (x, z) spreads are 0.5 and 0.
  const int u = ShapeFeatures::kInvariant;
  EXPECT_NEAR(f(u + 0), 0.55, 1e-6);
  EXPECT_NEAR(f(u + 1), std::log(0.55), 1e-6);
  EXPECT_NEAR(f(u + 2), std::log(0.51), 1e-6);
  EXPECT_NEAR(f(u + 3), std::log(0.01), 1e-5);
  EXPECT_NEAR(f(u + 4), std::log(0.55 / 0.51), 1e-6);
  EXPECT_NEAR(f(u + 5), 0.25 / 0.55, 1e-6);
  // Two cells in the lowest band (y = 0.5), two in the highest; each pair 1 m wide in x, so
  // its RMS radius 0.5 equals the whole's.
  for (int b = 0; b < 5; ++b) {
    EXPECT_NEAR(f(u + 6 + b), (b == 0 || b == 4) ? 0.5 : 0.0, 1e-6) << b;
    EXPECT_NEAR(f(u + 11 + b), (b == 0 || b == 4) ? 1.0 : 0.0, 1e-6) << b;
  }
  ShapeConfig invariant_only;
  invariant_only.upright = false;
  invariant_only.cell_shapes = false;
  const VectorXf g = shape_features(map_of(kRectangle), 3, invariant_only);
  ASSERT_EQ(g.size(), ShapeFeatures::kInvariant);
  EXPECT_EQ(g, f.head(ShapeFeatures::kInvariant));
}

TEST(Shape, FeaturesDoNotDependOnTheFrame) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  std::vector<Eigen::Vector3d> cloud;
  for (int i = 0; i < 300; ++i) cloud.push_back({u(rng), 0.4 * u(rng), 1.5 * u(rng)});
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  std::vector<Eigen::Vector3d> moved;
  for (const auto& p : cloud) moved.push_back(r * p + Eigen::Vector3d(3.0, -1.0, 2.5));
  const VectorXf a = shape_features(map_of(cloud), 250, ShapeConfig{});
  const VectorXf b = shape_features(map_of(moved), 250, ShapeConfig{});
  // 256 cells of 300 are paired (every second one): the same ones in both frames.
  for (int i = 0; i < ShapeFeatures::kInvariant; ++i) EXPECT_NEAR(a(i), b(i), 2e-4) << i;
  // The upright part does not depend on a turn about the vertical (the camera's y) or a shift,
  // but does on a tilt.
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitX()).toRotationMatrix();
  std::vector<Eigen::Vector3d> turned, tilted;
  for (const auto& p : cloud) {
    turned.push_back(yaw * p + Eigen::Vector3d(-2.0, 0.3, 4.0));
    tilted.push_back(tilt * p);
  }
  const VectorXf c = shape_features(map_of(turned), 250, ShapeConfig{});
  const VectorXf d = shape_features(map_of(tilted), 250, ShapeConfig{});
  for (int i = ShapeFeatures::kInvariant; i < a.size(); ++i) EXPECT_NEAR(a(i), c(i), 2e-4) << i;
  EXPECT_GT(std::abs(a(ShapeFeatures::kInvariant) - d(ShapeFeatures::kInvariant)), 0.1) << "the height changes";
  // Given the tilted frame's up (the camera's -y tilted with it), the tilt changes nothing; the
  // camera's -y given explicitly is the default.
  const VectorXf e = shape_features(map_of(tilted), 250, ShapeConfig{}, tilt * Eigen::Vector3d(0, -2, 0));
  for (int i = ShapeFeatures::kInvariant; i < a.size(); ++i) EXPECT_NEAR(a(i), e(i), 2e-4) << i;
  EXPECT_EQ(shape_features(map_of(cloud), 250, ShapeConfig{}, Eigen::Vector3d(0, -1, 0)), a);
  EXPECT_THROW(shape_features(map_of(cloud), 250, ShapeConfig{}, Eigen::Vector3d::Zero()), InputError);
}

// A cell of the given covariance, index and 10 points at `mean`.
NdtCell cell(const Eigen::Vector3d& mean, const Eigen::Vector3d& variances, const Eigen::Vector3i& index) {
  NdtCell c;
  c.mean = mean;
  c.covariance = variances.asDiagonal();
  c.index = index;
  c.points = 10;
  return c;
}

TEST(Shape, CellShapesAreTheHandDerivedHistograms) {
  const double v = 1e-4;
  NdtMap map;
  map.cell_size_m = 0.05;
  // A linear, a planar and a scattered cell, each alone in its cell of twice the edge (indices
  // 0, 2 and -2 halve to 0, 1 and -1).
  map.cells = {cell({0.025, 0, 0}, {v, 0, 0}, {0, 0, 0}), cell({0.125, 0, 0}, {v, v, 0}, {2, 0, 0}),
               cell({-0.075, 0, 0}, {v, v, v}, {-2, 0, 0})};
  const int c = ShapeFeatures::kInvariant + ShapeFeatures::kUpright, bins = ShapeFeatures::kShapeBins;
  VectorXf f = shape_features(map, 3, ShapeConfig{});
  // Linearity (l1 - l2) / l1 = 1, 0, 0; planarity (l2 - l3) / l1 = 0, 1, 0; scattering
  // l3 / l1 = 0, 0, 1: each histogram has 2/3 in its first bin and 1/3 in its last, at both
  // sizes.
  for (int h = 0; h < 6; ++h)
    for (int b = 0; b < bins; ++b)
      EXPECT_NEAR(f(c + h * bins + b), b == 0 ? 2.0 / 3 : b == bins - 1 ? 1.0 / 3 : 0.0, 1e-6) << h << " " << b;
  // Two cells without spread 5 cm apart along x in one cell of twice the edge (indices 0 and
  // 1): the fine cells count in no bin; the coarse cell holds their 20 points, spread along x
  // only (variance 0.025^2), so it is linear.
  map.cells = {cell({0.025, 0, 0}, {0, 0, 0}, {0, 0, 0}), cell({0.075, 0, 0}, {0, 0, 0}, {1, 0, 0})};
  f = shape_features(map, 0, ShapeConfig{});
  const VectorXf coarse = f.tail(3 * bins);
  EXPECT_EQ(f.segment(c, 3 * bins), VectorXf::Zero(3 * bins));
  for (int b = 0; b < bins; ++b) {
    EXPECT_NEAR(coarse(b), b == bins - 1 ? 1.0 : 0.0, 1e-6) << b;         // linearity 1
    EXPECT_NEAR(coarse(bins + b), b == 0 ? 1.0 : 0.0, 1e-6) << b;         // planarity 0
    EXPECT_NEAR(coarse(2 * bins + b), b == 0 ? 1.0 : 0.0, 1e-6) << b;     // scattering 0
  }
  // Indices -1 and 0 lie in two cells of twice the edge (floor(-1 / 2) = -1): neither spreads.
  map.cells = {cell({-0.025, 0, 0}, {0, 0, 0}, {-1, 0, 0}), cell({0.025, 0, 0}, {0, 0, 0}, {0, 0, 0})};
  EXPECT_EQ(shape_features(map, 0, ShapeConfig{}).tail(3 * bins), VectorXf::Zero(3 * bins));
}

TEST(Shape, PairsUseEveryKthCellAndTinyMapsGiveZeros) {
  ShapeConfig two;
  two.max_pair_cells = 2;  // 4 cells, stride 2: cells 0 and 2, 0.5 apart
  const VectorXf f = shape_features(map_of(kRectangle), 0, two);
  for (int b = 0; b < 11; ++b) EXPECT_NEAR(f(13 + b), b == 4 ? 1.0 : 0.0, 1e-6) << b;
  EXPECT_NEAR(f(24 + 9), 1.0, 1e-6);  // its only distance is the largest
  EXPECT_EQ(shape_features(map_of({{1, 2, 3}}), 1, ShapeConfig{}), VectorXf::Zero(ShapeFeatures::size(ShapeConfig{})));
}

TEST(Features, AreTheHellingerSignatureThenTheShape) {
  Config config;
  config.codebook.words = 3;
  const VectorXf sig = (VectorXf(3) << 0.25f, 0.0f, 0.75f).finished();
  const VectorXf shape = VectorXf::LinSpaced(ShapeFeatures::size(config.shape), 1.0f, 2.0f);
  VectorXf out(linear_feature_count(config));
  assemble_features(sig, shape, config, out);
  EXPECT_EQ(out(0), 0.5f);
  EXPECT_EQ(out(1), 0.0f);
  EXPECT_FLOAT_EQ(out(2), std::sqrt(0.75f));
  EXPECT_EQ(out.tail(shape.size()), shape);
  EXPECT_EQ(linear_feature_count(config),
            3 + ShapeFeatures::kInvariant + ShapeFeatures::kUpright + ShapeFeatures::kCellShapes);
  config.shape.upright = false;
  EXPECT_EQ(linear_feature_count(config), 3 + ShapeFeatures::kInvariant + ShapeFeatures::kCellShapes);
  config.shape.cell_shapes = false;
  EXPECT_EQ(linear_feature_count(config), 3 + ShapeFeatures::kInvariant);
  config.shape.enabled = false;
  EXPECT_EQ(linear_feature_count(config), 3);
}

TEST(Linear, ScalerStandardisesEveryColumn) {
  RowMatrixf x(2, 2);
  x << 1, 5, 3, 5;
  const FeatureScaler s = fit_feature_scaler(x);
  EXPECT_FLOAT_EQ(s.mean(0), 2.0f);
  EXPECT_FLOAT_EQ(s.scale(0), 1.0f);  // standard deviation 1
  EXPECT_FLOAT_EQ(s.scale(1), 1.0f);  // constant: left as it is
  apply_feature_scaler(s, x);
  EXPECT_FLOAT_EQ(x(0, 0), -1.0f);
  EXPECT_FLOAT_EQ(x(1, 0), 1.0f);
  EXPECT_FLOAT_EQ(x(1, 1), 0.0f);
}

TEST(Linear, SymmetricTwoClassProblemMatchesItsClosedForm) {
  // x = -1 is class 0 and x = +1 class 1. By symmetry b = 0 and W = (-w, w); the objective's
  // gradient in w is sigma(2w) - 1 + l2 w, zero at the w solved for by bisection here.
  RowMatrixf x(2, 1);
  x << -1, 1;
  ClassifierConfig config;
  config.l2 = 0.1;
  config.tolerance = 1e-9;
  LinearFitReport report;
  const LinearModel m = fit_logistic(x, {0, 1}, 2, config, &report);
  EXPECT_TRUE(report.converged);
  double lo = 0.0, hi = 100.0;
  for (int i = 0; i < 200; ++i) {
    const double w = 0.5 * (lo + hi);
    (1.0 / (1.0 + std::exp(-2.0 * w)) - 1.0 + config.l2 * w < 0.0 ? lo : hi) = w;
  }
  EXPECT_NEAR(m.weights(1, 0), lo, 1e-5);
  EXPECT_NEAR(m.weights(0, 0), -lo, 1e-5);
  EXPECT_NEAR(m.bias(0) - m.bias(1), 0.0, 1e-5);
  std::vector<double> p;
  EXPECT_EQ(linear_predict(m, (VectorXf(1) << 0.3f).finished(), p), 1);
  EXPECT_NEAR(p[0] + p[1], 1.0, 1e-12);
}

TEST(Linear, FitIsAStationaryPointAndSeparatesSeparableClasses) {
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.0f, 1.0f);
  const int per = 40, classes = 3;
  RowMatrixf x(per * classes, 4);
  std::vector<int> y;
  for (int c = 0; c < classes; ++c)
    for (int i = 0; i < per; ++i) {
      for (int j = 0; j < 4; ++j) x(c * per + i, j) = n(rng) + (j == c ? 6.0f : 0.0f);
      y.push_back(c);
    }
  ClassifierConfig config;
  config.tolerance = 1e-8;
  const LinearModel m = fit_logistic(x, y, classes, config);
  // Gradient of the objective at the fit, computed here on its own: (P - Y)^T X / N + l2 W.
  Eigen::MatrixXd grad = config.l2 * m.weights.cast<double>();
  int right = 0;
  std::vector<double> p;
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    right += linear_predict(m, x.row(i).transpose(), p) == y[static_cast<std::size_t>(i)] ? 1 : 0;
    for (int c = 0; c < classes; ++c)
      grad.row(c) += (p[static_cast<std::size_t>(c)] - (y[static_cast<std::size_t>(i)] == c ? 1.0 : 0.0)) *
                     x.row(i).cast<double>() / static_cast<double>(x.rows());
  }
  EXPECT_LT(grad.cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_EQ(right, per * classes);
  EXPECT_THROW(fit_logistic(x, std::vector<int>(3, 0), classes, config), InputError);
  EXPECT_THROW(fit_logistic(x, std::vector<int>(static_cast<std::size_t>(x.rows()), 5), classes, config), InputError);
}

// Sample weights: a weight of 2 counts a sample twice, weights of 1 are no weights at all, and
// a weight of 0 drops the sample.
TEST(Linear, WeightsCountSamplesAsOftenAsTheirWeight) {
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0.0f, 1.0f);
  RowMatrixf x(30, 3);
  std::vector<int> y;
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    y.push_back(static_cast<int>(i % 3));
    for (Eigen::Index j = 0; j < 3; ++j) x(i, j) = n(rng) + (j == i % 3 ? 1.5f : 0.0f);
  }
  ClassifierConfig config;
  config.tolerance = 1e-10;
  // Rows 0-4 twice, as copies and as weights of 2; row 5 dropped, by weight 0 and by leaving it out.
  RowMatrixf doubled(x.rows() + 4, 3);
  doubled << x.topRows(5), x.middleRows(6, x.rows() - 6), x.topRows(5);
  std::vector<int> y_doubled(y.begin(), y.begin() + 5);
  y_doubled.insert(y_doubled.end(), y.begin() + 6, y.end());
  y_doubled.insert(y_doubled.end(), y.begin(), y.begin() + 5);
  std::vector<double> w(static_cast<std::size_t>(x.rows()), 1.0);
  std::fill(w.begin(), w.begin() + 5, 2.0);
  w[5] = 0.0;
  const LinearModel a = fit_logistic(doubled, y_doubled, 3, config);
  const LinearModel b = fit_logistic(x, y, 3, config, nullptr, w);
  EXPECT_LT((a.weights - b.weights).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((a.bias - b.bias).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_GT(a.weights.cwiseAbs().maxCoeff(), 0.1f);
  // Weights of 1: bit for bit the unweighted fit.
  const LinearModel plain = fit_logistic(x, y, 3, config);
  const LinearModel ones = fit_logistic(x, y, 3, config, nullptr, std::vector<double>(y.size(), 1.0));
  EXPECT_EQ(plain.weights, ones.weights);
  EXPECT_EQ(plain.bias, ones.bias);
  EXPECT_THROW(fit_logistic(x, y, 3, config, nullptr, std::vector<double>(3, 1.0)), InputError);
  EXPECT_THROW(fit_logistic(x, y, 3, config, nullptr, std::vector<double>(y.size(), -1.0)), InputError);
  EXPECT_THROW(fit_logistic(x, y, 3, config, nullptr, std::vector<double>(y.size(), 0.0)), InputError);
}

// The pre-filter of nearest_within never loses the nearest signature: on random signatures of
// K = 50 words, at radii from none to all of them within, it equals the full scan's answer.
TEST(Novelty, NearestWithinARadiusEqualsTheFullScan) {
  std::mt19937 rng(17);
  std::gamma_distribution<float> g(0.3f, 1.0f);
  auto draw = [&](int rows) {
    RowMatrixf s(rows, 50);
    for (Eigen::Index i = 0; i < s.rows(); ++i) {
      for (Eigen::Index j = 0; j < s.cols(); ++j) s(i, j) = g(rng);
      s.row(i) /= s.row(i).sum();
    }
    return s;
  };
  const RowMatrixf train = draw(600);
  std::vector<int> labels;
  for (int i = 0; i < 600; ++i) labels.push_back(i % 4);
  const NeighbourDistance d(train, labels, 4);
  RowMatrixf queries = draw(100);
  queries.topRows(20) = train.topRows(20);  // training signatures seen again
  for (Eigen::Index r = 20; r < 40; ++r)    // and near ones
    queries.row(r) = (0.97f * train.row(r) + 0.03f * queries.row(r)).eval();
  std::vector<float> scratch;
  int within = 0, outside = 0;
  for (Eigen::Index r = 0; r < queries.rows(); ++r) {
    const VectorXf q = queries.row(r).transpose();
    const auto [c, best] = d.nearest(q, scratch);
    for (double radius : {0.01, 0.1, 0.2, 0.3, 0.5, 2.0}) {
      const auto got = d.nearest_within(q, radius, scratch);
      if (best < radius) {
        ++within;
        ASSERT_TRUE(got.has_value()) << r << " " << radius;
        EXPECT_EQ(got->first, c);
        EXPECT_EQ(got->second, best);
      } else {
        ++outside;
        EXPECT_FALSE(got.has_value()) << r << " " << radius;
      }
    }
  }
  EXPECT_GT(within, 100);
  EXPECT_GT(outside, 100);
}

TEST(Novelty, QuantilesInterpolateLikeNumpy) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_DOUBLE_EQ(quantile({4, 1, nan, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.8), 3.4);
  EXPECT_THROW(quantile({nan}, 0.5), InputError);
  const VectorXf table = quantile_table({0, 10}, 11);
  EXPECT_FLOAT_EQ(table(3), 3.0f);
  EXPECT_NEAR(quantile_from_table(table, 0.35), 3.5, 1e-6);
}

TEST(Novelty, LeaveObjectOutScoresAndDistancesAreHellinger) {
  // Class 0: object 0 twice at (1, 0), object 1 at (0.25, 0.75); class 1: one object.
  RowMatrixf s(5, 2);
  s << 1, 0, 1, 0, 0.25, 0.75, 0.5, 0.5, 0.5, 0.5;
  const std::vector<int> labels{0, 0, 0, 1, 1}, objects{0, 0, 1, 2, 2};
  // |sqrt(1, 0) - sqrt(0.25, 0.75)| = |(1, 0) - (0.5, 0.866)| = 1.
  const std::vector<double> scores = leave_object_out_scores(s, labels, objects, 2, 1);
  EXPECT_NEAR(scores[0], 1.0, 1e-6);
  EXPECT_NEAR(scores[1], 1.0, 1e-6);
  EXPECT_NEAR(scores[2], 1.0, 1e-6);
  EXPECT_TRUE(std::isnan(scores[3]));  // no other object of its class
  const NeighbourDistance d(s, labels, 2);
  std::vector<float> scratch;
  const VectorXf q = s.row(0).transpose();
  EXPECT_NEAR(d.distance(q, 0, 1, scratch), 0.0, 1e-7);
  EXPECT_NEAR(d.distance(q, 0, 2, scratch), 0.0, 1e-7);
  EXPECT_NEAR(d.distance(q, 0, 3, scratch), 1.0, 1e-6);
  EXPECT_NEAR(d.distance(q, 0, 10, scratch), 1.0, 1e-6);  // clamped to the class's three
  // sqrt(1, 0) - sqrt(0.5, 0.5): (0.293, -0.707), length sqrt(2 - sqrt 2) = 0.765.
  EXPECT_NEAR(d.distance(q, 1, 1, scratch), std::sqrt(2.0 - std::sqrt(2.0)), 1e-6);
  // The nearest of any class (the recall of classifier.recall): (0.5, 0.5) is 0 from class 1's
  // scans; (0.3, 0.7) is nearest to (0.25, 0.75) of class 0, at
  // |sqrt(0.3, 0.7) - sqrt(0.25, 0.75)| = |(0.5477, 0.8367) - (0.5, 0.8660)| = 0.0560.
  const auto [c1, d1] = d.nearest(VectorXf(s.row(3).transpose()), scratch);
  EXPECT_EQ(c1, 1);
  EXPECT_NEAR(d1, 0.0, 1e-7);
  VectorXf near_third(2);
  near_third << 0.3f, 0.7f;
  const auto [c2, d2] = d.nearest(near_third, scratch);
  EXPECT_EQ(c2, 0);
  EXPECT_NEAR(d2, std::hypot(std::sqrt(0.3) - 0.5, std::sqrt(0.7) - std::sqrt(0.75)), 1e-6);
  EXPECT_EQ(NeighbourDistance().nearest(near_third, scratch).first, -1);
  // Within a radius: the nearest when it is closer, else nothing.
  ASSERT_TRUE(d.nearest_within(near_third, 0.06, scratch).has_value());
  EXPECT_EQ(d.nearest_within(near_third, 0.06, scratch)->first, 0);
  EXPECT_EQ(d.nearest_within(near_third, 0.06, scratch)->second, d2);
  EXPECT_FALSE(d.nearest_within(near_third, 0.05, scratch).has_value());
}

}  // namespace
}  // namespace ironbag
