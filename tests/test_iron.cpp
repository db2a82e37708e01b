// IRON descriptor (docs/method.md §2): the eigenvalue filter, a hand-computed descriptor, a slow
// all-pairs reference (acos + floor, double), normalisation, the neighbour rules and the
// invariances (rotation, normal sign); every kernel against the scalar one, and descriptors
// pinned bit for bit.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "ironbag/core/error.hpp"
#include "ironbag/iron/descriptor.hpp"
#include "ironbag/iron/detail/bins.hpp"
#include "ironbag/iron/detail/kernels.hpp"
#include "ironbag/ndt/ndt_map.hpp"
#include "ironbag/sim/shapes.hpp"
#include "support/reference.hpp"

namespace ironbag {
namespace {

constexpr double kCell = 0.05;      // NDT cell size [m] of the hand-built maps
constexpr double kValueTol = 1e-6;  // descriptor values are float
constexpr int kD = 3, kA = 8, kDA = kD * kA;

/// A planar NDT cell at `mean` with unit normal `normal`: variance 1e-8 m^2 across the plane,
/// 2e-4 and 1e-4 m^2 along two in-plane directions.
NdtCell plane_cell(const Eigen::Vector3d& mean, const Eigen::Vector3d& normal) {
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Vector3d a = n.unitOrthogonal();
  const Eigen::Vector3d b = n.cross(a);
  NdtCell c;
  c.mean = mean;
  c.covariance = 1e-8 * n * n.transpose() + 2e-4 * a * a.transpose() + 1e-4 * b * b.transpose();
  c.index = (mean / kCell).array().floor().cast<int>();
  c.points = 20;
  return c;
}

struct Planar {
  Eigen::Vector3d mean, normal;
};

NdtMap make_map(const std::vector<Planar>& cells) {
  NdtMap map;
  map.cell_size_m = kCell;
  for (const Planar& p : cells) map.cells.push_back(plane_cell(p.mean, p.normal));
  return map;
}

std::vector<test::ReferenceSurfel> surfels_of(const std::vector<Planar>& cells) {
  std::vector<test::ReferenceSurfel> s;
  for (const Planar& p : cells) s.push_back({p.mean, p.normal});
  return s;
}

/// The row of `d` that belongs to map cell `cell`, or -1.
int row_of(const Descriptors& d, int cell) {
  for (int r = 0; r < d.rows(); ++r)
    if (d.cell[static_cast<std::size_t>(r)] == cell) return r;
  return -1;
}

/// A floor patch (8 x 8 cells, normal z) and a wall patch (8 x 5 cells, normal x) on 5 cm
/// grids. The wall is offset from the floor's grid (x = 0.38, z from 0.04) so that no pair lies
/// on a bin edge: on a common grid some floor-wall lines are at exactly 45 degrees.
std::vector<Planar> floor_and_wall() {
  std::vector<Planar> cells;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) cells.push_back({{0.05 * i, 0.05 * j, 0.0}, Eigen::Vector3d::UnitZ()});
  for (int j = 0; j < 8; ++j)
    for (int k = 0; k < 5; ++k) cells.push_back({{0.38, 0.05 * j, 0.04 + 0.05 * k}, Eigen::Vector3d::UnitX()});
  return cells;
}

/// Every descriptor equals the reference, value by value, and the same cells have one.
void expect_equals_reference(const Descriptors& d, const test::ReferenceIron& ref) {
  ASSERT_EQ(static_cast<std::size_t>(d.rows()), ref.descriptors.size());
  for (int r = 0; r < d.rows(); ++r) {
    const auto it = ref.descriptors.find(d.cell[static_cast<std::size_t>(r)]);
    ASSERT_NE(it, ref.descriptors.end()) << "row " << r;
    ASSERT_EQ(static_cast<std::size_t>(d.values.cols()), it->second.size());
    for (std::size_t k = 0; k < it->second.size(); ++k)
      EXPECT_NEAR(d.values(r, static_cast<Eigen::Index>(k)), it->second[k], kValueTol)
          << "cell " << it->first << " value " << k;
  }
}

/// Sum of values [begin, begin + count) of row r.
double block_sum(const Descriptors& d, int r, int begin, int count) {
  return d.values.row(r).segment(begin, count).cast<double>().sum();
}

// ---- eigenvalue filter ------------------------------------------------------------------------

TEST(CellNormal, SphericalAndNeedleCellsAreDropped) {
  const IronConfig config;
  Eigen::Vector3d n;
  EXPECT_FALSE(cell_normal(Eigen::Vector3d(1, 1, 1).asDiagonal().toDenseMatrix(), config, n));  // l0/l1 = 1
  EXPECT_FALSE(cell_normal(Eigen::Vector3d(1e-6, 1e-6, 1).asDiagonal().toDenseMatrix(), config, n));
  // A needle that passes the first rule (l0/l1 = 0.1) and fails the second (l1/l2 = 1e-6).
  EXPECT_FALSE(cell_normal(Eigen::Vector3d(1e-7, 1e-6, 1).asDiagonal().toDenseMatrix(), config, n));
  EXPECT_FALSE(cell_normal(Eigen::Matrix3d::Zero(), config, n));
}

TEST(CellNormal, PlaneIsKeptWithItsNormal) {
  const IronConfig config;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  ASSERT_TRUE(cell_normal(Eigen::Vector3d(1e-6, 1, 1).asDiagonal().toDenseMatrix(), config, n));
  EXPECT_NEAR(std::abs(n.x()), 1.0, 1e-12);
  EXPECT_NEAR(n.norm(), 1.0, 1e-12);
  // A rotated plane: the normal is the rotated x axis (either sign).
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -1).normalized()).toRotationMatrix();
  const Eigen::Matrix3d cov = r * Eigen::Vector3d(1e-4, 1, 2).asDiagonal() * r.transpose();
  ASSERT_TRUE(cell_normal(cov, config, n));
  EXPECT_GT(std::abs(n.dot(r.col(0))), 1.0 - 1e-9);
}

TEST(CellNormal, ThresholdsAreInclusiveAsSpecified) {
  const IronConfig config;  // drop when l0/l1 > 0.9 or l1/l2 < 0.1
  Eigen::Vector3d n;
  EXPECT_TRUE(cell_normal(Eigen::Vector3d(0.89, 1, 1).asDiagonal().toDenseMatrix(), config, n));
  EXPECT_FALSE(cell_normal(Eigen::Vector3d(0.91, 1, 1).asDiagonal().toDenseMatrix(), config, n));
  EXPECT_TRUE(cell_normal(Eigen::Vector3d(0.01, 0.11, 1).asDiagonal().toDenseMatrix(), config, n));
  EXPECT_FALSE(cell_normal(Eigen::Vector3d(0.005, 0.09, 1).asDiagonal().toDenseMatrix(), config, n));
  // The ratios come from the config.
  IronConfig strict;
  strict.max_planarity_ratio = 0.5;
  EXPECT_FALSE(cell_normal(Eigen::Vector3d(0.6, 1, 1).asDiagonal().toDenseMatrix(), strict, n));
  EXPECT_TRUE(cell_normal(Eigen::Vector3d(0.4, 1, 1).asDiagonal().toDenseMatrix(), strict, n));
}

// The eigenvalues come from Newton steps on the characteristic cubic (cell_normals.cpp). Its hard
// cases: l0 close to l1 (a near double root) with l2 far above them, two equal large eigenvalues
// (a flat disc), and very small or large scales. Each case is rotated off the axes, so every
// entry of the covariance is used, and the normal must be the rotated axis of l0.
TEST(CellNormal, RotatedCellsKeepTheirNormalAndTheThresholdsHold) {
  const IronConfig config;  // drop when l0/l1 > 0.9 or l1/l2 < 0.1
  struct Case {
    double l0, l1, l2;
    bool kept;
  };
  const Case cases[] = {
      {0.899, 1.0, 9.9, true},    {0.901, 1.0, 9.9, false},    // l0 near l1, l2 ten times above
      {0.895, 1.0, 1e4, false},   {0.895e-4, 1e-4, 1.0, false}, // l1/l2 = 1e-4: needle
      {0.899, 1.0, 1.0, true},    {1e-9, 1.0, 1.0, true},       // discs: l1 = l2
      {0.01, 0.101, 1.0, true},   {0.01, 0.099, 1.0, false},    // l1/l2 near 0.1
      {2e-16, 1e-12, 2e-12, true}, {3e5, 1e6, 2e6, true},       // tiny and huge scales
  };
  const Eigen::Matrix3d r = Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -2, 1).normalized()).toRotationMatrix();
  for (const Case& c : cases) {
    SCOPED_TRACE(testing::Message() << c.l0 << " " << c.l1 << " " << c.l2);
    const Eigen::Matrix3d cov = r * Eigen::Vector3d(c.l0, c.l1, c.l2).asDiagonal() * r.transpose();
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    ASSERT_EQ(cell_normal(cov, config, n), c.kept);
    if (!c.kept) continue;
    EXPECT_NEAR(n.norm(), 1.0, 1e-12);
    EXPECT_LT(n.cross(r.col(0)).norm(), 1e-10);  // the sine of the angle to the true normal
  }
}

// ---- descriptors ------------------------------------------------------------------------------

/// Cell 0 at the origin (normal z) with five neighbours whose bins are worked out by hand, one
/// cell just outside the radius, nothing on a bin edge.
std::vector<Planar> hand_example() {
  const double s30 = std::sin(std::numbers::pi / 6), c30 = std::cos(std::numbers::pi / 6);
  return {
      {{0.0, 0.0, 0.0}, Eigen::Vector3d::UnitZ()},
      // d^2 = 0.0104 -> dbin 0; a1 = 0 -> 0; a2 = 90 deg -> 7
      {{0.1, 0.02, 0.0}, Eigen::Vector3d::UnitZ()},
      // d^2 = 0.09 -> floor(0.27 / 0.250001) = 1; a1 0; a2 7
      {{0.0, 0.3, 0.0}, Eigen::Vector3d::UnitZ()},
      // wall: d^2 = 0.05 -> 0; a1 = 90 -> 7; a2 = acos(0.1 / sqrt(0.05)) = 63.43 deg -> 5
      {{0.2, 0.0, 0.1}, Eigen::Vector3d::UnitX()},
      // tilted by 30 deg: d^2 = 0.1521 -> 1; a1 = 30 deg -> 2; a2 = 0 -> 0
      {{0.0, 0.0, 0.39}, Eigen::Vector3d(0.0, s30, c30)},
      // tilted by 60 deg: d^2 = 0.185 -> 2; a1 = 60 deg -> 5; a2 = acos(0.25 / 0.4301) = 54.46 deg -> 4
      {{-0.35, 0.0, 0.25}, Eigen::Vector3d(c30, 0.0, s30)},
      // d^2 = 0.2601 > 0.25: not a neighbour of cell 0
      {{0.51, 0.0, 0.0}, Eigen::Vector3d::UnitZ()},
  };
}

TEST(IronDescriptor, HandComputedExample) {
  const Descriptors d = IronExtractor().compute(make_map(hand_example()));
  ASSERT_EQ(d.values.cols(), 2 * kDA);
  const int r = row_of(d, 0);
  ASSERT_GE(r, 0);
  // Rows: n_0 = 2 (cells 1, 3), n_1 = 2 (cells 2, 4), n_2 = 1 (cell 5); F = 3.
  std::vector<double> expected(2 * kDA, 0.0);
  auto h1 = [&](int dbin, int abin) -> double& { return expected[static_cast<std::size_t>(dbin * kA + abin)]; };
  auto h2 = [&](int dbin, int abin) -> double& { return expected[static_cast<std::size_t>(kDA + dbin * kA + abin)]; };
  h1(0, 0) = 1.0 / 6;  // cell 1
  h1(0, 7) = 1.0 / 6;  // cell 3
  h1(1, 0) = 1.0 / 6;  // cell 2
  h1(1, 2) = 1.0 / 6;  // cell 4
  h1(2, 5) = 1.0 / 3;  // cell 5
  h2(0, 7) = 1.0 / 6;  // cell 1
  h2(0, 5) = 1.0 / 6;  // cell 3
  h2(1, 7) = 1.0 / 6;  // cell 2
  h2(1, 0) = 1.0 / 6;  // cell 4
  h2(2, 4) = 1.0 / 3;  // cell 5
  for (int k = 0; k < 2 * kDA; ++k) EXPECT_NEAR(d.values(r, k), expected[static_cast<std::size_t>(k)], kValueTol) << k;
  // The independent reference agrees with the hand computation.
  const test::ReferenceIron ref = test::reference_iron(surfels_of(hand_example()), IronConfig{});
  ASSERT_TRUE(ref.descriptors.count(0));
  for (int k = 0; k < 2 * kDA; ++k)
    EXPECT_NEAR(ref.descriptors.at(0)[static_cast<std::size_t>(k)], expected[static_cast<std::size_t>(k)], 1e-12);
}

TEST(IronDescriptor, CellsWithFewerThanMinNeighboursGetNone) {
  // Cell 6 has two neighbours (cells 1 and 3): no descriptor with the default minimum of 5.
  const NdtMap map = make_map(hand_example());
  const Descriptors d = IronExtractor().compute(map);
  EXPECT_EQ(row_of(d, 6), -1);
  const test::ReferenceIron ref = test::reference_iron(surfels_of(hand_example()), IronConfig{});
  EXPECT_EQ(static_cast<std::size_t>(d.rows()), ref.descriptors.size());
  EXPECT_FALSE(ref.descriptors.count(6));
  // With min_neighbours = 2 it gets one, equal to the reference.
  IronConfig relaxed;
  relaxed.min_neighbours = 2;
  const Descriptors d2 = IronExtractor(relaxed).compute(map);
  EXPECT_GE(row_of(d2, 6), 0);
  expect_equals_reference(d2, test::reference_iron(surfels_of(hand_example()), relaxed));
  // Fewer than six cells: nobody can have five neighbours.
  const std::vector<Planar> all = hand_example();
  const std::vector<Planar> five(all.begin(), all.begin() + 5);
  EXPECT_EQ(IronExtractor().compute(make_map(five)).rows(), 0);
}

TEST(IronDescriptor, EmptyMapGivesNoDescriptors) {
  const Descriptors d = IronExtractor().compute(NdtMap{});
  EXPECT_EQ(d.rows(), 0);
  EXPECT_EQ(d.values.cols(), 2 * kDA);
  EXPECT_TRUE(d.cell.empty());
}

// The floor-and-wall arrangement under `config` against the slow double-precision reference.
// The geometry has no pair near a bin edge or the radius (asserted), so float and double must
// agree; most cells have a descriptor.
void expect_floor_and_wall_equal_reference(const IronConfig& config, Descriptors& d) {
  const std::vector<Planar> cells = floor_and_wall();
  const test::ReferenceIron ref = test::reference_iron(surfels_of(cells), config);
  ASSERT_GT(ref.min_distance_margin, 5e-5);
  ASSERT_GT(ref.min_angle_margin, 5e-5);
  d = IronExtractor(config).compute(make_map(cells));
  EXPECT_EQ(d.values.cols(), config.dimension());
  EXPECT_GT(d.rows(), 80);
  expect_equals_reference(d, ref);
}

TEST(IronDescriptor, FloorAndWallEqualSlowReference) {
  Descriptors d;
  ASSERT_NO_FATAL_FAILURE(expect_floor_and_wall_equal_reference(IronConfig{}, d));
  for (int r = 0; r < d.rows(); ++r) {
    EXPECT_NEAR(block_sum(d, r, 0, kDA), 1.0, 1e-5) << r;
    EXPECT_NEAR(block_sum(d, r, kDA, kDA), 1.0, 1e-5) << r;
  }
}

TEST(IronDescriptor, OtherBinCountsAndRadiusEqualSlowReference) {
  IronConfig config;
  config.distance_bins = 2;
  config.angle_bins = 5;
  config.radius_m = 0.32;  // 0.3 would put pairs six cells apart exactly on the radius
  ASSERT_EQ(config.dimension(), 20);
  Descriptors d;
  expect_floor_and_wall_equal_reference(config, d);
}

// More than eight angle bins are binned by comparison, two-pass (detail/pair_binning.hpp); eight
// or fewer by the angle table, or fused comparisons in the scalar kernel.
TEST(IronDescriptor, ManyAngleBinsEqualSlowReference) {
  IronConfig config;
  config.angle_bins = 12;
  ASSERT_EQ(config.dimension(), 72);
  Descriptors d;
  expect_floor_and_wall_equal_reference(config, d);
}

// The angle table of the pair kernels (detail/bins.hpp) must bin every |cosine| as counting the
// edges one by one does: checked at every edge, every cell boundary, one float step to either
// side of them, and at 0, 1 and just above 1 (rounding can give that), for every bin count the
// table accepts. Up to the paper's 8 bins it is valid; from 9 on two edges share a cell near
// cosine 1 and IRON counts edge by edge instead.
TEST(IronAngleTable, BinsEveryCosineAsCountingTheEdges) {
  for (int bins = 1; bins <= 12; ++bins) {
    SCOPED_TRACE(bins);
    const std::vector<float> edges = detail::iron_cos_edges(bins);
    ASSERT_EQ(edges.size(), static_cast<std::size_t>(bins - 1));
    const detail::AngleTable table(edges);
    ASSERT_EQ(table.valid, bins <= 8);
    if (!table.valid) continue;
    std::vector<float> probes = {0.0f, 1.0f, 1.0001f, 1.5f};
    for (const float e : edges) probes.push_back(e);
    for (int k = 1; k < detail::AngleTable::kCells; ++k)
      probes.push_back(static_cast<float>(k) / detail::AngleTable::kCells);
    for (std::size_t p = 0, n = probes.size(); p < n; ++p)
      for (const float to : {0.0f, 2.0f}) probes.push_back(std::nextafter(probes[p], to));
    for (const float c : probes) {
      int counted = 0;
      for (const float e : edges) counted += c <= e ? 1 : 0;
      EXPECT_EQ(table.bin(c), counted) << "cosine " << c;
    }
  }
}

// A pair whose |cosine| is exactly a bin edge (as a float) is counted at or below that edge:
// bin b for edge b; one float step above the edge is bin b - 1, one below stays b. Cell 0 has
// normal z; cell 1, 0.1 m away, has its normal tilted so that |n0 . n1| is the probe; four more
// neighbours with normal z (bin 0) give cell 0 its five neighbours. All five pairs are in distance
// row 0, so cell 0's H1 has 1/5 in the probe's angle bin.
TEST(IronDescriptor, CosinesOnAnEdgeCountAsAtOrBelowIt) {
  const std::vector<float> edges = detail::iron_cos_edges(kA);
  const IronConfig config;
  Eigen::Vector3d n;
  ASSERT_TRUE(cell_normal(plane_cell(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()).covariance, config, n));
  ASSERT_EQ(n.cast<float>().cwiseAbs(), Eigen::Vector3f::UnitZ());  // so n0 . n1 is n1's z exactly
  for (int b = 1; b < kA; ++b)
    for (const float to : {0.0f, -1.0f, 2.0f}) {  // -1: the edge itself
      const float e = edges[static_cast<std::size_t>(b - 1)];
      const float probe = to < 0.0f ? e : std::nextafter(e, to);
      SCOPED_TRACE(testing::Message() << "edge " << b << " probe " << probe);
      const double z = probe;
      const Eigen::Vector3d tilted(std::sqrt(1.0 - z * z), 0.0, z);
      ASSERT_TRUE(cell_normal(plane_cell(Eigen::Vector3d::Zero(), tilted).covariance, config, n));
      ASSERT_EQ(static_cast<float>(std::abs(n.z())), probe);
      const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
      const std::vector<Planar> cells = {{{0, 0, 0}, up},  {{0.1, 0, 0}, tilted}, {{-0.1, 0, 0}, up},
                                         {{0, 0.1, 0}, up}, {{0, -0.1, 0}, up},   {{0.06, 0.06, 0}, up}};
      const Descriptors d = IronExtractor(config).compute(make_map(cells));
      const int r = row_of(d, 0);
      ASSERT_GE(r, 0);
      const int bin = probe > e ? b - 1 : b;
      EXPECT_NEAR(d.values(r, bin), bin == 0 ? 1.0 : 0.2, kValueTol);
      EXPECT_NEAR(d.values(r, 0), bin == 0 ? 1.0 : 0.8, kValueTol);
    }
}

// A cell at exactly the same mean as another has no direction to it: the pair is not counted
// (as in the reference), so a coincident cell changes nothing in cell 0's descriptor.
TEST(IronDescriptor, CoincidentCellsAreNotNeighbours) {
  std::vector<Planar> cells = {{{0, 0, 0}, Eigen::Vector3d::UnitZ()}};
  for (int k = 0; k < 5; ++k) {
    const double a = 2 * std::numbers::pi * k / 5;
    cells.push_back({{0.1 * std::cos(a), 0.1 * std::sin(a), 0.02 * k}, Eigen::Vector3d::UnitZ()});
  }
  const Descriptors alone = IronExtractor().compute(make_map(cells));
  cells.push_back({{0, 0, 0}, Eigen::Vector3d(1, 1, 0).normalized()});
  const Descriptors with_twin = IronExtractor().compute(make_map(cells));
  const int r0 = row_of(alone, 0), r1 = row_of(with_twin, 0);
  ASSERT_GE(r0, 0);
  ASSERT_GE(r1, 0);
  for (Eigen::Index k = 0; k < alone.values.cols(); ++k)
    EXPECT_EQ(with_twin.values(r1, k), alone.values(r0, k)) << "value " << k;
  expect_equals_reference(with_twin, test::reference_iron(surfels_of(cells), IronConfig{}));
}

TEST(IronDescriptor, RadiusIsRespected) {
  // Cell 0 with five floor neighbours at 0.1 m and one more at 0.51 m (outside) or 0.49 m.
  auto map_with_extra = [](double extra) {
    std::vector<Planar> cells = {{{0, 0, 0}, Eigen::Vector3d::UnitZ()}};
    for (int k = 0; k < 5; ++k) {
      const double a = 2 * std::numbers::pi * k / 5;
      cells.push_back({{0.1 * std::cos(a), 0.1 * std::sin(a), 0.0}, Eigen::Vector3d::UnitZ()});
    }
    cells.push_back({{0.0, extra, 0.0}, Eigen::Vector3d::UnitZ()});
    return make_map(cells);
  };
  const Descriptors outside = IronExtractor().compute(map_with_extra(0.51));
  const int r = row_of(outside, 0);
  ASSERT_GE(r, 0);
  // Only the five near neighbours: one row, H1[0][0] = H2[0][7] = 1.
  EXPECT_NEAR(outside.values(r, 0), 1.0, kValueTol);
  EXPECT_NEAR(outside.values(r, kDA + 7), 1.0, kValueTol);
  EXPECT_NEAR(block_sum(outside, r, 2 * kA, kA), 0.0, kValueTol);  // distance row 2 empty
  // At 0.49 m the sixth is counted, in distance row 2: F = 2, H1[0][0] = 5/10, H1[2][0] = 1/2.
  const Descriptors inside = IronExtractor().compute(map_with_extra(0.49));
  const int q = row_of(inside, 0);
  ASSERT_GE(q, 0);
  EXPECT_NEAR(inside.values(q, 0), 0.5, kValueTol);
  EXPECT_NEAR(inside.values(q, 2 * kA), 0.5, kValueTol);
}

/// The floor-and-wall map moved by a rigid motion (means and covariances).
NdtMap transformed(const NdtMap& map, const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  NdtMap out = map;
  for (NdtCell& c : out.cells) {
    c.mean = r * c.mean + t;
    c.covariance = r * c.covariance * r.transpose();
    c.index = (c.mean / kCell).array().floor().cast<int>();
  }
  return out;
}

/// Same cells with a descriptor, and equal descriptors cell by cell (row order is not part of
/// the contract: `Descriptors::cell` names each row's cell).
void expect_same_descriptors(const Descriptors& a, const Descriptors& b, double tol) {
  ASSERT_GT(a.rows(), 0);
  ASSERT_EQ(a.rows(), b.rows());
  for (int r = 0; r < a.rows(); ++r) {
    const int q = row_of(b, a.cell[static_cast<std::size_t>(r)]);
    ASSERT_GE(q, 0) << "cell " << a.cell[static_cast<std::size_t>(r)] << " lost its descriptor";
    EXPECT_LE((a.values.row(r) - b.values.row(q)).cwiseAbs().maxCoeff(), tol) << "cell " << a.cell[static_cast<std::size_t>(r)];
  }
}

TEST(IronDescriptor, InvariantToRotationOfTheWholeMap) {
  const NdtMap map = make_map(floor_and_wall());
  const Descriptors base = IronExtractor().compute(map);
  std::mt19937_64 rng(21);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3d t(3.0 * g(rng), 3.0 * g(rng), 3.0 * g(rng));  // negative coordinates too
    expect_same_descriptors(base, IronExtractor().compute(transformed(map, q.toRotationMatrix(), t)), kValueTol);
  }
}

TEST(IronDescriptor, InvariantToNormalSigns) {
  // A point reflection mu -> -mu keeps every covariance, hence every computed normal, while
  // reversing each line between cells: n.(mu_i - mu_j) changes sign for every pair.
  const NdtMap map = make_map(floor_and_wall());
  const Descriptors base = IronExtractor().compute(map);
  expect_same_descriptors(base, IronExtractor().compute(transformed(map, -Eigen::Matrix3d::Identity(), {0, 0, 0})),
                          kValueTol);
  // A mirror x -> -x flips the wall's normals relative to the floor's.
  expect_same_descriptors(
      base, IronExtractor().compute(transformed(map, Eigen::Vector3d(-1, 1, 1).asDiagonal(), {0.2, 0, 0})), kValueTol);
  // The reference with random normal signs gives the same values as the code.
  std::vector<test::ReferenceSurfel> s = surfels_of(floor_and_wall());
  std::mt19937_64 rng(22);
  for (auto& surfel : s)
    if (rng() & 1) surfel.normal = -surfel.normal;
  expect_equals_reference(base, test::reference_iron(s, IronConfig{}));
}

TEST(IronDescriptor, ScannedShapeEqualsSlowReference) {
  // A real-looking map: NDT of a generated chair scan, with noise and curved parts.
  const Cloud cloud = sim::scan_shape(sim::Shape::Chair, 5);
  const NdtMap map = NdtBuilder().build(cloud);
  const IronConfig config;
  std::vector<test::ReferenceSurfel> surfels;
  std::vector<int> cell_of;
  for (std::size_t c = 0; c < map.cells.size(); ++c) {
    Eigen::Vector3d n;
    if (!cell_normal(map.cells[c].covariance, config, n)) continue;
    surfels.push_back({map.cells[c].mean, n});
    cell_of.push_back(static_cast<int>(c));
  }
  ASSERT_GT(surfels.size(), 100u);
  const test::ReferenceIron ref = test::reference_iron(surfels, config);
  const Descriptors d = IronExtractor(config).compute(map);
  ASSERT_EQ(static_cast<std::size_t>(d.rows()), ref.descriptors.size());
  int compared = 0;
  for (const auto& [s, expected] : ref.descriptors) {
    const int r = row_of(d, cell_of[static_cast<std::size_t>(s)]);
    ASSERT_GE(r, 0);
    EXPECT_NEAR(block_sum(d, r, 0, kDA), 1.0, 1e-5);
    EXPECT_NEAR(block_sum(d, r, kDA, kDA), 1.0, 1e-5);
    if (ref.near_tie[static_cast<std::size_t>(s)]) continue;  // float may bin an edge case otherwise
    ++compared;
    for (std::size_t k = 0; k < expected.size(); ++k)
      EXPECT_NEAR(d.values(r, static_cast<Eigen::Index>(k)), expected[k], kValueTol) << "surfel " << s << " value " << k;
  }
  EXPECT_GT(compared, static_cast<int>(0.9 * static_cast<double>(ref.descriptors.size())));
}

TEST(IronDescriptor, FarApartClustersAreIndependent) {
  // Two copies of the floor-and-wall map, the second about 200 m away: the combined map's
  // descriptors are those of each copy alone (no pair spans the gap).
  const NdtMap a = make_map(floor_and_wall());
  const NdtMap b = transformed(a, Eigen::Matrix3d::Identity(), {-120.0, 160.0, 5.0});
  NdtMap both = a;
  both.cells.insert(both.cells.end(), b.cells.begin(), b.cells.end());
  IronExtractor iron;
  const Descriptors da = iron.compute(a), db = iron.compute(b), dboth = iron.compute(both);
  ASSERT_EQ(dboth.rows(), da.rows() + db.rows());
  const int offset = static_cast<int>(a.cells.size());
  for (int r = 0; r < dboth.rows(); ++r) {
    const int cell = dboth.cell[static_cast<std::size_t>(r)];
    const Descriptors& alone = cell < offset ? da : db;
    const int q = row_of(alone, cell < offset ? cell : cell - offset);
    ASSERT_GE(q, 0);
    EXPECT_EQ(dboth.values.row(r), alone.values.row(q)) << "cell " << cell;
  }
}

TEST(IronDescriptor, ExtractorReuseGivesFreshResults) {
  IronExtractor reused;
  const NdtMap big = make_map(floor_and_wall());
  reused.compute(big);
  const NdtMap small = make_map(hand_example());
  expect_same_descriptors(reused.compute(small), IronExtractor().compute(small), 0.0);
}

// ---- kernels ----------------------------------------------------------------------------------

/// IronExtractors constructed while this lives run kernel set `k` (detail/kernels.hpp).
class ForcedKernels {
 public:
  explicit ForcedKernels(const detail::IronKernels* k) { detail::force_iron_kernels(k); }
  ~ForcedKernels() { detail::force_iron_kernels(nullptr); }
  ForcedKernels(const ForcedKernels&) = delete;
  ForcedKernels& operator=(const ForcedKernels&) = delete;
};

/// Every kernel set this build has and this CPU runs. A build with dispatch on a CPU with
/// AVX-512 must offer all three, or the vector kernels would go unchecked.
std::vector<const detail::IronKernels*> kernel_sets() {
  std::vector<const detail::IronKernels*> sets = detail::available_iron_kernels();
  EXPECT_STREQ(sets.front()->name, "scalar");
#if IRONBAG_HAVE_AVX512
  if (__builtin_cpu_supports("avx512f")) {
    EXPECT_EQ(sets.size(), 3u);
  }
#endif
  return sets;
}

/// A random unit vector (float) from `rng`.
Eigen::Vector3f random_unit(std::mt19937_64& rng) {
  std::normal_distribution<float> g(0.0f, 1.0f);
  Eigen::Vector3f v(g(rng), g(rng), g(rng));
  while (v.norm() < 1e-3f) v = Eigen::Vector3f(g(rng), g(rng), g(rng));
  return v.normalized();
}

/// A random surfel set for the pair kernels, with surfel 0 the query, and candidate runs over
/// it. The edge cases come up often: candidates coincident with the query; at squared distances
/// on the radius and the distance bin edges (dist_scale is a power of two, so the edges
/// d^2 = k / dist_scale are exact) and one float step either side; cosines exactly on an angle
/// bin edge, a table cell boundary (k / 16), 0, 1 or a little above 1 (normals slightly longer
/// than 1), and one float step either side, for all three angles (a candidate a power of two away
/// along z, with coordinates on a 2^-10 grid, has d exactly along z, so the cosines of the line
/// with the normals are the normals' z exactly); runs of every length from 1 up, most not a whole
/// number of blocks. The room past the last surfel holds copies of the query, so a kernel that
/// counted past a run's end would be caught.
struct PairCase {
  std::vector<float> x, y, z, nx, ny, nz;
  detail::CandidateRuns runs;
  detail::Binning bin{};
  std::vector<float> edges;
  detail::AngleTable table;
  std::size_t candidates = 0;
};

PairCase random_pair_case(std::mt19937_64& rng, int D, int A) {
  PairCase c;
  c.edges = detail::iron_cos_edges(A);
  c.table = detail::AngleTable(c.edges);
  const float dist_scale = 4.0f;  // d^2 bin edges at 0.25, 0.5, ...
  const float r_sq = static_cast<float>(D) / dist_scale;
  c.bin = {D, A, dist_scale, r_sq, c.edges.data(), &c.table};
  std::vector<float> probes = {0.0f, 1.0f, 1.0000001f, 1.0000002f};
  for (const float e : c.edges) probes.push_back(e);
  for (int k = 1; k < detail::AngleTable::kCells; ++k) probes.push_back(static_cast<float>(k) / detail::AngleTable::kCells);
  std::vector<float> d_edges = {r_sq};
  for (int k = 1; k < D; ++k) d_edges.push_back(static_cast<float>(k) / dist_scale);
  auto pick = [&](const std::vector<float>& v) { return v[rng() % v.size()]; };
  auto step = [&](float v) {  // v or one float step either side
    const auto k = rng() % 3;
    return k == 0 ? std::nextafter(v, 0.0f) : k == 1 ? std::nextafter(v, 2.0f) : v;
  };
  // A normal whose z is `cz` (either sign), |normal| = 1 up to rounding.
  auto probe_normal = [&](float cz) {
    const float sx = cz < 1.0f ? std::sqrt(1.0f - cz * cz) : 0.0f;
    return Eigen::Vector3f(sx, 0.0f, rng() % 2 ? cz : -cz);
  };
  std::uniform_int_distribution<int> size(1, 120), kind(0, 5), grid(-600, 600);
  std::uniform_real_distribution<float> coord(-0.6f, 0.6f);
  const std::size_t n = static_cast<std::size_t>(size(rng));
  const bool at_origin = rng() % 4 == 0;  // then candidates on an axis have d^2 exactly x^2
  Eigen::Vector3f qpos = Eigen::Vector3f::Zero();
  if (!at_origin) qpos = Eigen::Vector3f(static_cast<float>(grid(rng)), static_cast<float>(grid(rng)), static_cast<float>(grid(rng))) / 1024.0f;
  const auto normal_kind = rng() % 3;  // z: c1 = |n_j z|; a probe: c2i is a probe along z
  const Eigen::Vector3f qn = normal_kind == 0   ? Eigen::Vector3f(Eigen::Vector3f::UnitZ())
                             : normal_kind == 1 ? probe_normal(step(pick(probes)))
                                                : random_unit(rng);
  auto push = [&](const Eigen::Vector3f& p, const Eigen::Vector3f& nrm) {
    c.x.push_back(p.x()), c.y.push_back(p.y()), c.z.push_back(p.z());
    c.nx.push_back(nrm.x()), c.ny.push_back(nrm.y()), c.nz.push_back(nrm.z());
  };
  push(qpos, qn);
  for (std::size_t j = 1; j < n; ++j) {
    Eigen::Vector3f p = qpos + Eigen::Vector3f(coord(rng), coord(rng), coord(rng));
    Eigen::Vector3f nrm = random_unit(rng);
    switch (kind(rng)) {
      case 0:  // coincident with the query
        p = qpos;
        break;
      case 1:  // on a distance edge along an axis
        p = qpos;
        p[static_cast<Eigen::Index>(rng() % 3)] += (rng() % 2 ? 1.0f : -1.0f) * step(std::sqrt(pick(d_edges)));
        break;
      case 2:  // |n_i . n_j| on a probe when n_i is z
        nrm = probe_normal(step(pick(probes)));
        break;
      case 3:  // 1/8, 1/4 or 1/2 along z, normal z on a probe: c2j is the probe, c2i the query's
        p = qpos + Eigen::Vector3f(0.0f, 0.0f, (rng() % 2 ? 1.0f : -1.0f) * std::ldexp(1.0f, -1 - static_cast<int>(rng() % 3)));
        nrm = probe_normal(step(pick(probes)));
        break;
      default:
        break;
    }
    push(p, nrm);
  }
  for (std::size_t k = 0; k < detail::kBlock; ++k) push(qpos, qn);
  // Up to nine runs, in order, not overlapping, of random lengths.
  std::size_t at = 1;
  while (at < n && c.runs.count < 9) {
    std::uniform_int_distribution<std::size_t> gap(0, 3), len(1, std::min<std::size_t>(n - at, 40));
    const std::size_t begin = std::min(n - 1, at + gap(rng));
    const std::size_t l = std::min(len(rng), n - begin);
    c.runs.begin[c.runs.count] = begin;
    c.runs.len[c.runs.count] = l;
    ++c.runs.count;
    c.candidates += l;
    at = begin + l;
  }
  return c;
}

struct KernelPairs {
  std::vector<int> packed, row1;
};

KernelPairs run_kernel(detail::PairKernel kernel, const PairCase& c) {
  detail::PairBufferStore store;
  const detail::PairBuffers out = store.resize(c.x.size(), true);
  const detail::Surfels s{c.x.data(), c.y.data(), c.z.data(), c.nx.data(), c.ny.data(), c.nz.data()};
  const detail::Query q{c.x[0], c.y[0], c.z[0], c.nx[0], c.ny[0], c.nz[0]};
  const std::size_t count = kernel(q, s, c.runs, c.bin, out);
  EXPECT_LE(count, c.candidates);
  return {std::vector<int>(out.near_packed, out.near_packed + count), std::vector<int>(out.near_row1, out.near_row1 + count)};
}

// The scalar kernel is the reference: every other pair kernel must give the same pairs within r,
// with the same bins, in the same order, on random surfel sets full of edge cases.
TEST(IronKernels, PairKernelsGiveTheScalarKernelsPairs) {
  struct Bins {
    int D, A;
  };
  std::mt19937_64 rng(31);
  int compared = 0, pairs = 0;
  for (const Bins b : {Bins{3, 8}, Bins{2, 5}, Bins{1, 1}, Bins{6, 3}, Bins{3, 12}, Bins{2, 16}})
    for (int trial = 0; trial < 400; ++trial) {
      const PairCase c = random_pair_case(rng, b.D, b.A);
      const KernelPairs expected = run_kernel(detail::pairs_by_comparison_scalar, c);
      pairs += static_cast<int>(expected.packed.size());
      for (const detail::IronKernels* k : kernel_sets())
        for (const detail::PairKernel kernel : {k->pairs_by_comparison, k->pairs_by_table}) {
          if (kernel == nullptr || (kernel == k->pairs_by_table && !c.table.valid)) continue;
          SCOPED_TRACE(testing::Message() << k->name << (kernel == k->pairs_by_table ? " table" : " comparison")
                                          << " D " << b.D << " A " << b.A << " trial " << trial);
          const KernelPairs got = run_kernel(kernel, c);
          ASSERT_EQ(got.packed, expected.packed);
          ASSERT_EQ(got.row1, expected.row1);
          ++compared;
        }
    }
  EXPECT_GT(pairs, 10000);
  EXPECT_GT(compared, 2400);
}

// Every cell_normals kernel gives the scalar one's normals and filter outcome, bit for bit, on
// random covariances of every shape (planes, needles, spheres, discs; tiny, huge, zero, rank one).
TEST(IronKernels, CellNormalKernelsGiveTheScalarKernelsNormals) {
  std::mt19937_64 rng(32);
  std::uniform_real_distribution<double> exponent(-12.0, 3.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> xx, xy, xz, yy, yz, zz;
  for (int k = 0; k < 5000; ++k) {
    const Eigen::Matrix3d r = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
    Eigen::Vector3d l(std::pow(10.0, exponent(rng)), std::pow(10.0, exponent(rng)), std::pow(10.0, exponent(rng)));
    if (k % 7 == 0) l.y() = l.z();   // discs
    if (k % 11 == 0) l.x() = 0.0;    // exactly planar
    if (k % 13 == 0) l = Eigen::Vector3d::Constant(l.x());
    if (k % 17 == 0) l.x() = l.y() = 0.0;
    if (k % 19 == 0) l.setZero();
    const Eigen::Matrix3d c = r * l.asDiagonal() * r.transpose();
    xx.push_back(c(0, 0)), xy.push_back(c(0, 1)), xz.push_back(c(0, 2));
    yy.push_back(c(1, 1)), yz.push_back(c(1, 2)), zz.push_back(c(2, 2));
  }
  const std::size_t n = xx.size();
  auto run = [&](detail::CellNormalsKernel kernel) {
    std::vector<double> out(4 * n);
    kernel({n, xx.data(), xy.data(), xz.data(), yy.data(), yz.data(), zz.data(), out.data(), out.data() + n,
            out.data() + 2 * n, out.data() + 3 * n},
           0.9, 0.1);
    return out;
  };
  const std::vector<double> expected = run(detail::cell_normals_scalar);
  int kept = 0;
  for (std::size_t i = 0; i < n; ++i) kept += expected[3 * n + i] != 0.0 ? 1 : 0;
  EXPECT_GT(kept, 500);  // both outcomes, often
  EXPECT_LT(kept, 4500);
  for (const detail::IronKernels* k : kernel_sets()) {
    SCOPED_TRACE(k->name);
    const std::vector<double> got = run(k->cell_normals);
    for (std::size_t i = 0; i < 4 * n; ++i)
      ASSERT_EQ(std::bit_cast<std::uint64_t>(got[i]), std::bit_cast<std::uint64_t>(expected[i])) << "entry " << i;
  }
}

// ---- pinned results ---------------------------------------------------------------------------

// The descriptors of a fixed set of maps, hashed over every value's bits and every row's cell,
// must equal the hashes recorded from the implementation before the kernels moved behind their
// function table (commit 45988c8), under every kernel set: restructuring the kernels must not
// change a single bit. The maps: every demo shape at six seeds (a few thousand points each), at
// two seeds sampled densely (20,000-50,000 points), three scenes of all shapes side by side, and
// two hand-built maps: cosines exactly on the angle bin edges and one float step either side, and
// coincident cells and cells on the radius and the distance bin edges.
std::uint64_t fnv1a(std::uint64_t h, std::uint32_t word) {
  for (int byte = 0; byte < 4; ++byte) {
    h ^= (word >> (8 * byte)) & 0xFFu;
    h *= 0x100000001B3ULL;
  }
  return h;
}

std::uint64_t hash_descriptors(std::uint64_t h, const Descriptors& d) {
  h = fnv1a(h, static_cast<std::uint32_t>(d.rows()));
  h = fnv1a(h, static_cast<std::uint32_t>(d.values.cols()));
  for (int r = 0; r < d.rows(); ++r) {
    h = fnv1a(h, static_cast<std::uint32_t>(d.cell[static_cast<std::size_t>(r)]));
    for (Eigen::Index k = 0; k < d.values.cols(); ++k) h = fnv1a(h, std::bit_cast<std::uint32_t>(d.values(r, k)));
  }
  return h;
}

/// Cell 0 (normal z) and, 0.1 m around it, a cell for every angle bin edge of `angle_bins` and
/// one float step to either side of it, whose normal's z is that cosine.
NdtMap bin_edge_map(int angle_bins) {
  std::vector<Planar> cells = {{{0, 0, 0}, Eigen::Vector3d::UnitZ()}};
  int probe = 0;
  for (const float e : detail::iron_cos_edges(angle_bins))
    for (const float to : {0.0f, -1.0f, 2.0f}) {
      const double z = to < 0.0f ? e : std::nextafter(e, to);
      const double a = 0.3 * probe++;
      cells.push_back({{0.1 * std::cos(a), 0.1 * std::sin(a), 0.0}, Eigen::Vector3d(std::sqrt(1.0 - z * z), 0.0, z)});
    }
  return make_map(cells);
}

/// Cells on a line along x at distances that are exactly the radius, the distance bin edges
/// (d^2 = r^2 k / D) and one float step either side, plus coincident twins.
NdtMap distance_edge_map(const IronConfig& config) {
  std::vector<Planar> cells = {{{0, 0, 0}, Eigen::Vector3d::UnitZ()}, {{0, 0, 0}, Eigen::Vector3d::UnitX()}};
  const double r = config.radius_m;
  for (int k = 1; k <= config.distance_bins; ++k) {
    const float d = static_cast<float>(r * std::sqrt(static_cast<double>(k) / config.distance_bins));
    for (const float to : {0.0f, -1.0f, 2.0f}) {
      const double x = to < 0.0f ? d : std::nextafter(d, to);
      cells.push_back({{x, 0.01 * k, 0.0}, Eigen::Vector3d(0.0, 0.6, 0.8)});
      cells.push_back({{-x, 0.0, 0.0}, Eigen::Vector3d::UnitZ()});
    }
  }
  cells.push_back({{0.05, 0.05, 0.0}, Eigen::Vector3d::UnitY()});
  cells.push_back({{0.05, 0.05, 0.0}, Eigen::Vector3d::UnitY()});
  return make_map(cells);
}

const std::vector<NdtMap>& pinned_scan_maps() {
  static const std::vector<NdtMap> maps = [] {
    std::vector<NdtMap> out;
    NdtBuilder ndt;
    std::uint64_t seed = 1000;
    for (const sim::Shape shape : sim::all_shapes()) {
      for (int k = 0; k < 6; ++k) out.push_back(ndt.build(sim::scan_shape(shape, ++seed)));
      sim::ShapeScanOptions dense;
      dense.spacing_m = 0.004;
      for (int k = 0; k < 2; ++k) out.push_back(ndt.build(sim::scan_shape(shape, ++seed, dense)));
    }
    // Scenes: one scan of every shape side by side, 0.9 m apart (wide clouds, many buckets).
    for (int k = 0; k < 3; ++k) {
      Cloud scene;
      float offset = -3.0f;
      for (const sim::Shape shape : sim::all_shapes()) {
        for (const Point& p : sim::scan_shape(shape, ++seed)) scene.push_back(p + Point(offset, 0.3f * k, 0.0f));
        offset += 0.9f;
      }
      out.push_back(ndt.build(scene));
    }
    return out;
  }();
  return maps;
}

/// The hash of every pinned map's descriptors under `config`, and how many descriptors.
std::pair<std::uint64_t, int> pinned_hash(const IronConfig& config) {
  IronExtractor iron(config);
  std::uint64_t h = 0xCBF29CE484222325ULL;
  int rows = 0;
  auto add = [&](const NdtMap& map) {
    const Descriptors d = iron.compute(map);
    h = hash_descriptors(h, d);
    rows += d.rows();
  };
  for (const NdtMap& map : pinned_scan_maps()) add(map);
  add(bin_edge_map(config.angle_bins));
  IronConfig few = config;
  few.min_neighbours = 1;
  IronExtractor relaxed(few);
  for (const NdtMap& map : {bin_edge_map(config.angle_bins), distance_edge_map(config)}) {
    const Descriptors d = relaxed.compute(map);
    h = hash_descriptors(h, d);
    rows += d.rows();
  }
  return {h, rows};
}

struct PinnedCase {
  const char* name;
  int distance_bins, angle_bins;
  double radius_m;
  int min_neighbours;
  std::uint64_t hash;
  int rows;
};

// Default config (the paper's D = 3, A = 8: the table kernels), other bin counts and radii, and
// more angle bins than the table holds (12 and 16: binning by comparison).
const PinnedCase kPinned[] = {
    {"paper", 3, 8, 0.5, 5, 0x93839618bd5c0f69ULL, 20679},
    {"D2_A5_r0.32", 2, 5, 0.32, 5, 0xae6f7bf71f8234b9ULL, 20622},
    {"D6_A3_r0.3", 6, 3, 0.3, 3, 0xec35eea1c13207dULL, 20650},
    {"D1_A1", 1, 1, 0.5, 5, 0x826882bc78f39db0ULL, 20623},
    {"D3_A12", 3, 12, 0.5, 5, 0xc37d29926745a960ULL, 20703},
    {"D2_A16_r0.4", 2, 16, 0.4, 4, 0x11dd2b15bb6e21feULL, 20710},
};

TEST(IronPinned, DescriptorsAreBitIdenticalToTheRecordedOnes) {
#if !defined(__GLIBCXX__)
  GTEST_SKIP() << "the scans are drawn with the standard library's distributions; recorded with libstdc++";
#endif
  for (const detail::IronKernels* k : kernel_sets()) {
    const ForcedKernels forced(k);
    for (const PinnedCase& c : kPinned) {
      IronConfig config;
      config.distance_bins = c.distance_bins;
      config.angle_bins = c.angle_bins;
      config.radius_m = c.radius_m;
      config.min_neighbours = c.min_neighbours;
      const auto [hash, rows] = pinned_hash(config);
      EXPECT_TRUE(rows == c.rows && hash == c.hash)
          << k->name << " kernels, " << c.name << ": " << rows << " rows, hash 0x" << std::hex << hash
          << " (recorded: " << std::dec << c.rows << " rows, 0x" << std::hex << c.hash << ")";
    }
  }
}

// The buffers are private (a workspace behind a pointer); copies and moves keep the config, and
// each extractor computes the same descriptors.
TEST(IronDescriptor, ExtractorsCopyAndMove) {
  IronConfig config;
  config.angle_bins = 5;
  const NdtMap map = make_map(floor_and_wall());
  IronExtractor original(config);
  const Descriptors expected = original.compute(map);
  IronExtractor copy = original;
  IronExtractor moved = std::move(original);
  IronExtractor assigned;
  assigned = copy;
  IronExtractor move_assigned;
  move_assigned = std::move(moved);
  for (IronExtractor* e : {&copy, &assigned, &move_assigned}) {
    EXPECT_EQ(e->config().angle_bins, 5);
    expect_same_descriptors(e->compute(map), expected, 0.0);
  }
}

TEST(IronDescriptor, InvalidConfigThrows) {
  IronConfig c;
  c.distance_bins = 0;
  EXPECT_THROW(IronExtractor{c}, ConfigError);
  c = IronConfig{};
  c.radius_m = 0.0;
  EXPECT_THROW(IronExtractor{c}, ConfigError);
}

}  // namespace
}  // namespace ironbag
