// NDT map (docs/method.md §1): cell geometry against a direct computation, the world-aligned cell
// index, the point-count limits, non-finite points, far-apart clusters and subsampling.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <vector>

#include "ironbag/core/error.hpp"
#include "ironbag/ndt/ndt_map.hpp"
#include "ironbag/ndt/voxel_table.hpp"
#include "support/reference.hpp"

namespace ironbag {
namespace {

constexpr double kCell = 0.05;  // paper's cell size [m]

using Key = std::array<int, 3>;

Key key_of(const NdtCell& c) { return {c.index.x(), c.index.y(), c.index.z()}; }

/// Uniform random points in the axis-aligned box [lo, hi).
Cloud random_box(std::size_t n, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Cloud cloud;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d t(u(rng), u(rng), u(rng));
    cloud.push_back((lo + t.cwiseProduct(hi - lo)).cast<float>());
  }
  return cloud;
}

/// Points p = centre + s*a + t*b, |s|, |t| < half_extent, on the plane through `centre` with
/// unit normal `normal`.
Cloud plane_points(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double half_extent, std::size_t n,
                   std::uint64_t seed) {
  const Eigen::Vector3d a = normal.unitOrthogonal();
  const Eigen::Vector3d b = normal.cross(a).normalized();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-half_extent, half_extent);
  Cloud cloud;
  for (std::size_t i = 0; i < n; ++i) cloud.push_back((centre + u(rng) * a + u(rng) * b).cast<float>());
  return cloud;
}

Eigen::Vector3d smallest_eigenvector(const Eigen::Matrix3d& covariance) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  return solver.eigenvectors().col(0);
}

NdtConfig config_with(int min_points, int max_points) {
  NdtConfig c;
  c.min_points_per_cell = min_points;
  c.max_points_per_cell = max_points;
  return c;
}

/// Every cell of `map` equals the direct grouping of `cloud` (and nothing is missing).
void expect_matches_reference(const NdtMap& map, const Cloud& cloud, const NdtConfig& config, double tol) {
  const auto expected = test::reference_ndt(cloud, config.cell_size_m, config.min_points_per_cell,
                                            config.max_points_per_cell);
  ASSERT_EQ(map.cells.size(), expected.size());
  std::size_t previous_first = 0;
  for (std::size_t c = 0; c < map.cells.size(); ++c) {
    const NdtCell& cell = map.cells[c];
    const auto it = expected.find(key_of(cell));
    ASSERT_NE(it, expected.end()) << "unexpected cell " << cell.index.transpose();
    EXPECT_EQ(cell.points, it->second.points);
    EXPECT_LT((cell.mean - it->second.mean).cwiseAbs().maxCoeff(), tol);
    EXPECT_LT((cell.covariance - it->second.covariance).cwiseAbs().maxCoeff(), tol);
    // Cells are ordered by the first point that fell into them.
    if (c > 0) {
      EXPECT_GT(it->second.first_point, previous_first);
    }
    previous_first = it->second.first_point;
  }
}

TEST(NdtMap, HorizontalPlaneInOneCellHasVerticalNormal) {
  // z = 0.32 m lies inside cell 6 (0.30 .. 0.35); x, y inside cell 2 (0.10 .. 0.15).
  const Cloud cloud = plane_points({0.125, 0.125, 0.32}, Eigen::Vector3d::UnitZ(), 0.02, 80, 1);
  const NdtMap map = NdtBuilder(config_with(5, 1000)).build(cloud);
  ASSERT_EQ(map.cells.size(), 1u);
  EXPECT_EQ(map.cells[0].index, Eigen::Vector3i(2, 2, 6));
  EXPECT_EQ(map.cells[0].points, 80);
  EXPECT_NEAR(map.cells[0].mean.z(), 0.32, 1e-7);
  EXPECT_GT(std::abs(smallest_eigenvector(map.cells[0].covariance).dot(Eigen::Vector3d::UnitZ())), 0.999);
}

TEST(NdtMap, TiltedPlaneNormalIsSmallestEigenvector) {
  const Eigen::Vector3d normal = Eigen::Vector3d(1.0, -2.0, 3.0).normalized();
  // Centre of voxel (-3, 4, 1); a 1.5 cm patch stays inside it whatever its orientation.
  const Eigen::Vector3d centre(-0.125, 0.225, 0.075);
  const Cloud cloud = plane_points(centre, normal, 0.015, 100, 2);
  const NdtMap map = NdtBuilder(config_with(5, 1000)).build(cloud);
  ASSERT_EQ(map.cells.size(), 1u);
  EXPECT_EQ(map.cells[0].index, Eigen::Vector3i(-3, 4, 1));
  EXPECT_GT(std::abs(smallest_eigenvector(map.cells[0].covariance).dot(normal)), 0.999);
}

TEST(NdtMap, MeanAndCovarianceEqualDirectComputation) {
  // A 0.3 m box across the origin: many cells, negative and positive indices.
  const Cloud cloud = random_box(3000, {-0.17, -0.08, -0.13}, {0.13, 0.11, 0.06}, 3);
  const NdtConfig config = config_with(5, 100000);
  const NdtMap map = NdtBuilder(config).build(cloud);
  EXPECT_DOUBLE_EQ(map.cell_size_m, kCell);
  EXPECT_GT(map.cells.size(), 50u);
  expect_matches_reference(map, cloud, config, 1e-10);
}

TEST(NdtMap, CovarianceIsDividedByN) {
  // Five points: two at x = 0.01, three at x = 0.03 (same y, z): mean 0.022, var 9.6e-5.
  Cloud cloud;
  for (float x : {0.01f, 0.01f, 0.03f, 0.03f, 0.03f}) cloud.push_back(Point(x, 0.02f, 0.02f));
  const NdtMap map = NdtBuilder(config_with(5, 100)).build(cloud);
  ASSERT_EQ(map.cells.size(), 1u);
  const double x1 = 0.01f, x2 = 0.03f;  // the float values actually stored
  const double mean = (2 * x1 + 3 * x2) / 5;
  EXPECT_NEAR(map.cells[0].mean.x(), mean, 1e-12);
  EXPECT_NEAR(map.cells[0].covariance(0, 0), (2 * (x1 - mean) * (x1 - mean) + 3 * (x2 - mean) * (x2 - mean)) / 5,
              1e-12);
  EXPECT_NEAR(map.cells[0].covariance(0, 0), 9.6e-5, 1e-9);
  EXPECT_NEAR(map.cells[0].covariance(1, 1), 0.0, 1e-12);
}

TEST(NdtMap, CellIndexIsFloorIncludingNegativeCoordinates) {
  // Five points around each x (y, z inside cell 0): floor(x / 0.05).
  const std::vector<std::pair<float, int>> cases = {
      {0.001f, 0}, {0.049f, 0}, {0.051f, 1}, {-0.001f, -1}, {-0.049f, -1}, {-0.051f, -2}, {-1.001f, -21}, {0.999f, 19}};
  for (const auto& [x, expected] : cases) {
    Cloud cloud(5, Point(x, 0.02f, 0.03f));
    const NdtMap map = NdtBuilder().build(cloud);
    ASSERT_EQ(map.cells.size(), 1u) << x;
    EXPECT_EQ(map.cells[0].index, Eigen::Vector3i(expected, 0, 0)) << "x = " << x;
  }
  // The same along y and z, all negative.
  Cloud cloud(5, Point(-0.26f, -0.01f, -0.149f));
  EXPECT_EQ(NdtBuilder().build(cloud).cells.at(0).index, Eigen::Vector3i(-6, -1, -3));
}

TEST(NdtMap, CellsWithFewerThanMinPointsAreDropped) {
  Cloud cloud;
  for (int i = 0; i < 4; ++i) cloud.push_back(Point(0.01f + 0.001f * i, 0.01f, 0.01f));   // cell (0,0,0): 4
  for (int i = 0; i < 5; ++i) cloud.push_back(Point(0.11f + 0.001f * i, 0.01f, 0.01f));   // cell (2,0,0): 5
  for (int i = 0; i < 6; ++i) cloud.push_back(Point(0.21f + 0.001f * i, 0.01f, 0.01f));   // cell (4,0,0): 6
  const NdtMap map = NdtBuilder(config_with(5, 100)).build(cloud);
  ASSERT_EQ(map.cells.size(), 2u);
  EXPECT_EQ(map.cells[0].index, Eigen::Vector3i(2, 0, 0));
  EXPECT_EQ(map.cells[0].points, 5);
  EXPECT_EQ(map.cells[1].index, Eigen::Vector3i(4, 0, 0));
  EXPECT_EQ(map.cells[1].points, 6);
  // With min 6 only the last survives.
  const NdtMap strict = NdtBuilder(config_with(6, 100)).build(cloud);
  ASSERT_EQ(strict.cells.size(), 1u);
  EXPECT_EQ(strict.cells[0].index, Eigen::Vector3i(4, 0, 0));
}

/// 150 points in one cell: the first 100 on the plane z = 0.01, the last 50 at z = 0.04.
Cloud capped_cloud(const Eigen::Vector3d& offset) {
  Cloud first = plane_points(Eigen::Vector3d(0.025, 0.025, 0.01) + offset, Eigen::Vector3d::UnitZ(), 0.02, 100, 4);
  const Cloud later = plane_points(Eigen::Vector3d(0.025, 0.025, 0.04) + offset, Eigen::Vector3d::UnitZ(), 0.02, 50, 5);
  first.insert(first.end(), later.begin(), later.end());
  return first;
}

TEST(NdtMap, MaxPointsPerCellKeepsTheFirstPoints) {
  const Cloud cloud = capped_cloud(Eigen::Vector3d::Zero());
  const NdtMap map = NdtBuilder(config_with(5, 100)).build(cloud);
  ASSERT_EQ(map.cells.size(), 1u);
  EXPECT_EQ(map.cells[0].points, 100);
  std::vector<Eigen::Vector3d> used;
  for (int i = 0; i < 100; ++i) used.push_back(cloud[static_cast<std::size_t>(i)].cast<double>());
  Eigen::Vector3d mean;
  Eigen::Matrix3d cov;
  test::mean_covariance(used, mean, cov);
  EXPECT_LT((map.cells[0].mean - mean).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((map.cells[0].covariance - cov).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_NEAR(map.cells[0].mean.z(), 0.01, 1e-7);  // none of the later points at z = 0.04
}

TEST(NdtMap, ByDefaultEveryPointOfACellCounts) {
  // No cap by default (the paper): all 150 points, so the mean height is
  // (100 * 0.01 + 50 * 0.04) / 150 = 0.02 and the z variance (100 * 0.01^2 + 50 * 0.02^2) / 150 = 2e-4.
  const Cloud cloud = capped_cloud(Eigen::Vector3d::Zero());
  const NdtConfig config;
  ASSERT_EQ(config.max_points_per_cell, 0);
  const NdtMap map = NdtBuilder(config).build(cloud);
  ASSERT_EQ(map.cells.size(), 1u);
  EXPECT_EQ(map.cells[0].points, 150);
  EXPECT_NEAR(map.cells[0].mean.z(), 0.02, 1e-7);
  EXPECT_NEAR(map.cells[0].covariance(2, 2), 2e-4, 1e-9);
  expect_matches_reference(map, cloud, config, 1e-10);
}

TEST(NdtMap, NonFinitePointsAreSkipped) {
  const Cloud clean = random_box(500, {0.0, 0.0, 0.0}, {0.1, 0.1, 0.1}, 6);
  Cloud dirty;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const std::vector<Point> bad = {Point(nan, nan, nan), Point(0.01f, nan, 0.01f), Point(inf, 0.0f, 0.0f),
                                  Point(0.0f, -inf, 0.0f), Point(0.02f, 0.02f, nan)};
  for (std::size_t i = 0; i < clean.size(); ++i) {
    dirty.push_back(bad[i % bad.size()]);
    dirty.push_back(clean[i]);
  }
  const NdtConfig config = config_with(5, 100);
  const NdtMap expected = NdtBuilder(config).build(clean);
  const NdtMap map = NdtBuilder(config).build(dirty);
  ASSERT_EQ(map.cells.size(), expected.cells.size());
  for (std::size_t c = 0; c < map.cells.size(); ++c) {
    EXPECT_EQ(map.cells[c].index, expected.cells[c].index);
    EXPECT_EQ(map.cells[c].points, expected.cells[c].points);
    EXPECT_TRUE(map.cells[c].mean.allFinite());
    EXPECT_LT((map.cells[c].mean - expected.cells[c].mean).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((map.cells[c].covariance - expected.cells[c].covariance).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(NdtMap, EmptyAndAllInvalidCloudsGiveEmptyMaps) {
  NdtBuilder builder;
  const NdtMap empty = builder.build(Cloud{});
  EXPECT_TRUE(empty.cells.empty());
  EXPECT_DOUBLE_EQ(empty.cell_size_m, kCell);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(builder.build(Cloud(20, Point(nan, nan, nan))).cells.empty());
  // A map reused for an empty cloud is cleared.
  NdtMap reused = builder.build(random_box(200, {0, 0, 0}, {0.1, 0.1, 0.1}, 7));
  ASSERT_FALSE(reused.cells.empty());
  builder.build(Cloud{}, reused);
  EXPECT_TRUE(reused.cells.empty());
}

TEST(NdtMap, InvalidCellSizeThrowsConfigError) {
  NdtConfig config;
  config.cell_size_m = 0.0;
  EXPECT_THROW(NdtBuilder{config}, ConfigError);
  config.cell_size_m = -0.05;
  EXPECT_THROW(NdtBuilder{config}, ConfigError);
}

TEST(NdtMap, MaxRangeDropsFarPoints) {
  NdtConfig config = config_with(5, 1000);
  config.max_range_m = 1.0;
  Cloud cloud = random_box(300, {0.5, 0.0, 0.0}, {0.6, 0.05, 0.05}, 8);       // within 1 m
  const Cloud far = random_box(300, {1.2, 0.0, 0.0}, {1.3, 0.05, 0.05}, 9);    // beyond
  cloud.insert(cloud.end(), far.begin(), far.end());
  const NdtMap map = NdtBuilder(config).build(cloud);
  int points = 0;
  for (const NdtCell& c : map.cells) {
    EXPECT_LT(c.mean.norm(), 1.0);
    points += c.points;
  }
  EXPECT_EQ(points, 300);
}

/// Two clusters about 200 m apart: their voxel bounding box (2400 x 3200 x 100 and more) is far
/// larger than any grid over the box could be; the voxel table holds only the cells used.
struct FarClusters {
  Cloud a, b, both;
};

FarClusters far_clusters() {
  FarClusters f;
  f.a = random_box(2000, {-0.11, -0.07, -0.04}, {0.12, 0.09, 0.08}, 10);
  const Cloud b_plane = capped_cloud(Eigen::Vector3d(-120.0, 160.0, 5.0));  // a capped cell too
  f.b = random_box(1500, {-120.1, 159.9, 4.9}, {-119.9, 160.05, 5.05}, 11);
  f.b.insert(f.b.begin(), b_plane.begin(), b_plane.end());
  // Interleave the clusters, so that the input order mixes them.
  for (std::size_t i = 0; i < std::max(f.a.size(), f.b.size()); ++i) {
    if (i < f.a.size()) f.both.push_back(f.a[i]);
    if (i < f.b.size()) f.both.push_back(f.b[i]);
  }
  return f;
}

TEST(NdtMap, FarApartClustersGiveTheCellsOfEachClusterAlone) {
  const FarClusters f = far_clusters();
  // The combined bounding box spans more than 2^23 voxels (precondition of this test).
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  Eigen::Vector3i hi = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
  for (const Point& p : f.both) {
    lo = lo.cwiseMin(test::voxel_index(p, kCell));
    hi = hi.cwiseMax(test::voxel_index(p, kCell));
  }
  const Eigen::Vector3d extent = (hi - lo + Eigen::Vector3i::Ones()).cast<double>();
  ASSERT_GT(extent.prod(), std::pow(2.0, 23));

  const NdtConfig config = config_with(5, 100);
  NdtBuilder builder(config);
  const NdtMap both = builder.build(f.both);
  const NdtMap a = builder.build(f.a);  // small bounding box, same builder reused
  const NdtMap b = builder.build(f.b);
  std::map<Key, const NdtCell*> dense;
  for (const NdtCell& c : a.cells) dense[key_of(c)] = &c;
  for (const NdtCell& c : b.cells) dense[key_of(c)] = &c;
  ASSERT_EQ(dense.size(), a.cells.size() + b.cells.size());
  ASSERT_EQ(both.cells.size(), dense.size());
  for (const NdtCell& c : both.cells) {
    const auto it = dense.find(key_of(c));
    ASSERT_NE(it, dense.end());
    EXPECT_EQ(c.points, it->second->points);
    // Each cell sums the same points in the same (input) order; only their split into the
    // builder's even and odd banks differs (interleaving moves points between positions), so
    // values agree to rounding: moments are taken from the cell corner, so even 200 m from the
    // origin the covariance keeps about 14 digits.
    EXPECT_TRUE(c.mean.isApprox(it->second->mean, 1e-14));
    EXPECT_TRUE(c.covariance.isApprox(it->second->covariance, 1e-12));
  }
  // And against the direct computation, including order by first point and the cap.
  expect_matches_reference(both, f.both, config, 1e-8);
}

TEST(NdtMap, BuilderReuseAfterAHugeBoxMatchesFreshBuilder) {
  const FarClusters f = far_clusters();
  NdtBuilder reused;
  reused.build(f.both);
  const NdtMap again = reused.build(f.a);
  const NdtMap fresh = NdtBuilder().build(f.a);
  ASSERT_EQ(again.cells.size(), fresh.cells.size());
  for (std::size_t c = 0; c < fresh.cells.size(); ++c) {
    EXPECT_EQ(again.cells[c].index, fresh.cells[c].index);
    EXPECT_EQ(again.cells[c].mean, fresh.cells[c].mean);
    EXPECT_EQ(again.cells[c].covariance, fresh.cells[c].covariance);
  }
}

int total_points(const NdtMap& map) {
  int n = 0;
  for (const NdtCell& c : map.cells) n += c.points;
  return n;
}

TEST(NdtMap, SubsamplingKeepsAboutTheFractionAndIsDeterministic) {
  const Cloud cloud = random_box(20000, {0.0, 0.0, 0.0}, {0.5, 0.5, 0.5}, 12);
  NdtConfig config = config_with(1, 100000);  // keep every cell: count every kept point
  config.subsample_fraction = 0.5;
  NdtBuilder builder(config);
  const NdtMap first = builder.build(cloud, 42);
  const NdtMap second = NdtBuilder(config).build(cloud, 42);
  const NdtMap other_seed = builder.build(cloud, 43);
  // Binomial(20000, 0.5): sd 71; allow 5 sd.
  EXPECT_NEAR(total_points(first), 10000, 355);
  EXPECT_NEAR(total_points(other_seed), 10000, 355);
  ASSERT_EQ(first.cells.size(), second.cells.size());
  for (std::size_t c = 0; c < first.cells.size(); ++c) {
    EXPECT_EQ(first.cells[c].index, second.cells[c].index);
    EXPECT_EQ(first.cells[c].points, second.cells[c].points);
    EXPECT_EQ(first.cells[c].mean, second.cells[c].mean);
  }
  // Another seed keeps another subset.
  bool differs = first.cells.size() != other_seed.cells.size();
  for (std::size_t c = 0; !differs && c < first.cells.size(); ++c)
    differs = first.cells[c].points != other_seed.cells[c].points || first.cells[c].mean != other_seed.cells[c].mean;
  EXPECT_TRUE(differs);
  // Fraction 1 keeps everything whatever the seed.
  config.subsample_fraction = 1.0;
  EXPECT_EQ(total_points(NdtBuilder(config).build(cloud, 7)), 20000);
}

}  // namespace
}  // namespace ironbag

TEST(VoxelTable, FindsEveryKeyAfterGrowingAndNoOther) {
  ironbag::detail::VoxelTable table;
  table.reset(4);  // the minimum capacity; 5000 keys make it grow several times
  constexpr int kKeys = 5000;
  auto key = [](int i) { return std::int64_t{i} * 7919 * 1048576 + i; };  // spread, never negative
  for (int i = 0; i < kKeys; ++i) {
    ASSERT_EQ(table.find(key(i)), -1);
    table.insert(key(i), i);
  }
  EXPECT_EQ(table.size(), static_cast<std::size_t>(kKeys));
  for (int i = 0; i < kKeys; ++i) EXPECT_EQ(table.find(key(i)), i);
  EXPECT_EQ(table.find(key(kKeys)), -1);
  table.reset(4);
  EXPECT_EQ(table.size(), 0u);
  EXPECT_EQ(table.find(key(1)), -1);
}

TEST(VoxelTable, ResetToTheSameCapacityForgetsEveryKey) {
  // The second reset keeps the capacity and empties only the used entries: nothing of the first
  // fill may remain, including keys that collided and were placed away from their home.
  ironbag::detail::VoxelTable table;
  auto key = [](int i, int round) { return std::int64_t{i} * 2097152 + round; };  // x-like stride
  for (int round = 0; round < 3; ++round) {
    table.reset(400);  // the same capacity every round; 400 keys do not make it grow
    for (int i = 0; i < 400; ++i) {
      ASSERT_EQ(table.find(key(i, round)), -1) << "round " << round;
      if (round > 0) {
        ASSERT_EQ(table.find(key(i, round - 1)), -1) << "round " << round;
      }
      table.insert(key(i, round), i);
    }
    for (int i = 0; i < 400; ++i) ASSERT_EQ(table.find(key(i, round)), i);
  }
}
