// Whole frames (docs/method.md §9): DBSCAN against the all-pairs definition, NDT cells mapped back
// to their points, and the frame pipeline on synthetic frames of a floor and separated shapes.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "ironbag/classify/trainer.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/ndt/ndt_map.hpp"
#include "ironbag/segment/cluster_union.hpp"
#include "ironbag/segment/dbscan.hpp"
#include "ironbag/segment/fragments.hpp"
#include "ironbag/segment/scene.hpp"
#include "ironbag/segment/scene_config.hpp"
#include "ironbag/segment/stacking.hpp"
#include "ironbag/sim/shapes.hpp"
#include "support/shapes_data.hpp"

namespace ironbag {
namespace {

using Points = std::vector<Eigen::Vector3d>;

// ---- DBSCAN -------------------------------------------------------------------------------------

/// DBSCAN by its definition, with all pairs: core flags, and the connected components of the
/// core points (-1 for the others).
struct Reference {
  std::vector<std::uint8_t> core;
  std::vector<int> component;
  std::vector<std::vector<int>> neighbours;
};

Reference brute_force(const Points& p, double eps, int min_points) {
  const std::size_t n = p.size();
  Reference r{std::vector<std::uint8_t>(n, 0), std::vector<int>(n, -1), std::vector<std::vector<int>>(n)};
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (i != j && (p[i] - p[j]).squaredNorm() <= eps * eps) r.neighbours[i].push_back(static_cast<int>(j));
  for (std::size_t i = 0; i < n; ++i) r.core[i] = static_cast<int>(r.neighbours[i].size()) + 1 >= min_points;
  int next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!r.core[i] || r.component[i] >= 0) continue;
    std::vector<int> stack{static_cast<int>(i)};
    r.component[i] = next;
    while (!stack.empty()) {
      const int a = stack.back();
      stack.pop_back();
      for (int b : r.neighbours[static_cast<std::size_t>(a)])
        if (r.core[static_cast<std::size_t>(b)] && r.component[static_cast<std::size_t>(b)] < 0) {
          r.component[static_cast<std::size_t>(b)] = next;
          stack.push_back(b);
        }
    }
    ++next;
  }
  return r;
}

/// Blobs of points plus uniform noise in a 4 m box; some coordinates snapped to multiples of
/// eps, so that points sit exactly on bucket faces.
Points random_points(std::mt19937& rng, int blobs, int per_blob, int noise, double eps) {
  std::uniform_real_distribution<double> box(-2.0, 2.0);
  std::normal_distribution<double> spread(0.0, 0.15);
  Points p;
  for (int b = 0; b < blobs; ++b) {
    const Eigen::Vector3d centre(box(rng), box(rng), box(rng));
    for (int i = 0; i < per_blob; ++i) p.push_back(centre + Eigen::Vector3d(spread(rng), spread(rng), spread(rng)));
  }
  for (int i = 0; i < noise; ++i) p.emplace_back(box(rng), box(rng), box(rng));
  for (std::size_t i = 0; i < p.size(); i += 7) p[i].x() = std::round(p[i].x() / eps) * eps;
  return p;
}

void expect_same_as_definition(const Points& p, const DbscanConfig& config) {
  const Clusters c = Dbscan(config).run(p);
  const Reference r = brute_force(p, config.eps_m, config.min_points);
  ASSERT_EQ(c.label.size(), p.size());
  std::set<int> components;
  for (int v : r.component)
    if (v >= 0) components.insert(v);
  EXPECT_EQ(c.count, static_cast<int>(components.size()));
  std::vector<int> label_of_component(components.size(), -2);
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(c.core[i], r.core[i]) << "point " << i;
    if (r.core[i]) {  // core points: the same partition, and clusters numbered by first core point
      int& expected = label_of_component[static_cast<std::size_t>(r.component[i])];
      if (expected == -2) expected = c.label[i];
      EXPECT_EQ(c.label[i], expected) << "point " << i;
      continue;
    }
    // Others: noise exactly when no neighbour is core; else the cluster of a core neighbour,
    // the nearest one.
    int nearest = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int j : r.neighbours[i]) {
      const double d = (p[i] - p[static_cast<std::size_t>(j)]).squaredNorm();
      if (r.core[static_cast<std::size_t>(j)] && d < best) best = d, nearest = j;
    }
    if (nearest < 0) EXPECT_EQ(c.label[i], Clusters::kNoise) << "point " << i;
    else EXPECT_EQ(c.label[i], c.label[static_cast<std::size_t>(nearest)]) << "point " << i;
  }
  for (std::size_t k = 1; k < label_of_component.size(); ++k)
    EXPECT_EQ(label_of_component[k], static_cast<int>(k)) << "clusters in order of their first core point";
}

TEST(Dbscan, SameClustersAsTheAllPairsDefinitionOnRandomPointSets) {
  std::mt19937 rng(5);
  for (const double eps : {0.05, 0.1, 0.3})
    for (const int min_points : {1, 2, 4, 9})
      for (int trial = 0; trial < 3; ++trial) {
        SCOPED_TRACE("eps " + std::to_string(eps) + " min_points " + std::to_string(min_points));
        expect_same_as_definition(random_points(rng, 1 + trial * 3, 60, 80, eps), {eps, min_points});
      }
}

TEST(Dbscan, DistanceExactlyEpsIsANeighbour) {
  // Points 0.25 apart on a line (exact in binary): with eps = 0.25 they chain into one cluster.
  Points line;
  for (int i = 0; i < 6; ++i) line.emplace_back(0.25 * i, 0.0, 0.0);
  const Clusters c = Dbscan({0.25, 3}).run(line);
  EXPECT_EQ(c.count, 1);
  EXPECT_EQ(std::count(c.core.begin(), c.core.end(), 1), 4);  // the two ends have one neighbour
  for (int label : c.label) EXPECT_EQ(label, 0);              // the ends are border points
  EXPECT_EQ(Dbscan({0.2499, 3}).run(line).count, 0);         // just below: all noise
}

TEST(Dbscan, EmptySingleAndCoincidentPoints) {
  Dbscan dbscan({0.1, 3});
  EXPECT_EQ(dbscan.run(Points{}).count, 0);
  const Clusters one = dbscan.run(Points{Eigen::Vector3d(1, 2, 3)});
  EXPECT_EQ(one.count, 0);
  EXPECT_EQ(one.label[0], Clusters::kNoise);
  const Clusters same = dbscan.run(Points(5, Eigen::Vector3d(-1, -1, -1)));
  EXPECT_EQ(same.count, 1);
  for (int label : same.label) EXPECT_EQ(label, 0);
}

TEST(Dbscan, RefusesBadConfigsNonFinitePointsAndHugeExtents) {
  EXPECT_THROW(Dbscan({0.0, 3}), ConfigError);
  EXPECT_THROW(Dbscan({std::numeric_limits<double>::quiet_NaN(), 3}), ConfigError);
  EXPECT_THROW(Dbscan({0.1, 0}), ConfigError);
  Dbscan dbscan({0.1, 3});
  EXPECT_THROW(dbscan.run(Points{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, std::nan(""), 0)}), InputError);
  try {
    dbscan.run(Points{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1e6, 0, 0)});
    ADD_FAILURE() << "a 1000 km extent was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("DBSCAN buckets"), std::string::npos) << e.what();
  }
}

// ---- NDT cells back to points -----------------------------------------------------------------

TEST(NdtPointCells, EveryPointMapsToTheCellOfItsVoxel) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.4f, 0.4f);
  Cloud cloud;
  for (int i = 0; i < 5000; ++i) cloud.emplace_back(u(rng), u(rng), 1.0f + u(rng));
  cloud.emplace_back(std::nanf(""), 0.0f, 0.0f);
  cloud.emplace_back(5.0f, 5.0f, 5.0f);  // alone in its cell: dropped (fewer than 5 points)
  NdtBuilder ndt;
  const NdtMap map = ndt.build(cloud);
  std::vector<std::int32_t> cell;
  ndt.point_cells(cell);
  ASSERT_EQ(cell.size(), cloud.size());
  EXPECT_EQ(cell[5000], -1);
  EXPECT_EQ(cell[5001], -1);
  std::vector<int> count(map.cells.size(), 0);
  for (std::size_t i = 0; i < 5000; ++i) {
    if (cell[i] < 0) continue;
    const NdtCell& c = map.cells[static_cast<std::size_t>(cell[i])];
    const Eigen::Vector3i voxel = (cloud[i].cast<double>() / map.cell_size_m).array().floor().cast<int>();
    EXPECT_EQ(voxel, c.index) << "point " << i;
    ++count[static_cast<std::size_t>(cell[i])];
  }
  for (std::size_t c = 0; c < map.cells.size(); ++c) EXPECT_EQ(count[c], map.cells[c].points) << "cell " << c;
}

// ---- the frame pipeline ---------------------------------------------------------------------------

// Shapes without thin parts: each stays one cluster whatever its pose (a table's legs may not).
const std::vector<sim::Shape> kShapes{sim::Shape::Box, sim::Shape::Sphere, sim::Shape::Cylinder, sim::Shape::Cone};

const Model& shape_model() {
  static const Model model = [] {
    const test::ShapeSet set = test::make_shape_set(kShapes, 50, 21);
    Config config;
    config.codebook.max_iterations = 100;
    return train(InMemorySource(set.clouds, set.labels), set.names, config);
  }();
  return model;
}

/// A floor 1.2 m below the camera (camera frame: y down), 3 x 5 m at 1.5 cm spacing with 3 mm
/// of noise, and optionally a NaN in every 10th point.
Cloud floor_frame(bool with_nan) {
  std::mt19937 rng(8);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  Cloud frame;
  for (float z = 1.0f; z < 6.0f; z += 0.015f)
    for (float x = -1.5f; x < 1.5f; x += 0.015f) {
      frame.emplace_back(x, 1.2f + noise(rng), z);
      if (with_nan && frame.size() % 10 == 0) frame.emplace_back(std::nanf(""), std::nanf(""), std::nanf(""));
    }
  return frame;
}

/// A shape's scan standing on that floor at (x, z): its lowest point 5 cm above the floor, beyond
/// the floor's inlier distance (2 cm without a noise model).
void place(Cloud& frame, const Cloud& shape, float x, float z) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo;
  for (const Point& p : shape) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector3f centre = (lo + hi) / 2;
  const Eigen::Vector3f shift(x - centre.x(), 1.15f - hi.y(), z - centre.z());
  for (const Point& p : shape) frame.push_back(p + shift);
}

TEST(ScenePipeline, EmptyAllNanAndFloorOnlyFramesGiveNoObjects) {
  ScenePipeline pipeline(shape_model());
  EXPECT_TRUE(pipeline.process(Cloud{}).objects.empty());
  const Cloud nan(1000, Point::Constant(std::numeric_limits<float>::quiet_NaN()));
  const SceneResult& r = pipeline.process(nan);
  EXPECT_TRUE(r.objects.empty());
  EXPECT_EQ(r.finite_points, 0u);
  ASSERT_EQ(r.point_label.size(), nan.size());
  for (int label : r.point_label) EXPECT_EQ(label, SceneResult::kBackground);
  const Cloud floor = floor_frame(true);
  const SceneResult& f = pipeline.process(floor);
  EXPECT_TRUE(f.floor.has_value());
  EXPECT_TRUE(f.objects.empty()) << f.objects.size() << " objects on an empty floor";
  EXPECT_GT(f.floor_points, f.finite_points * 95 / 100);
}

TEST(ScenePipeline, SeparatedShapesOnAFloorAreFoundAndClassifiedAsAlone) {
  const Model& model = shape_model();
  Cloud frame = floor_frame(true);
  const std::size_t floor_points = frame.size();
  const float xs[] = {-1.0f, 0.6f, -0.4f, 1.1f}, zs[] = {2.0f, 2.4f, 4.0f, 4.2f};
  std::vector<std::pair<std::size_t, std::size_t>> ranges;  // each shape's points in the frame
  sim::ShapeScanOptions options;
  options.cut_probability = 0.0;
  for (std::size_t s = 0; s < kShapes.size(); ++s) {
    const std::size_t first = frame.size();
    place(frame, sim::scan_shape(kShapes[s], 700 + s, options), xs[s], zs[s]);
    ranges.emplace_back(first, frame.size());
  }
  Classifier alone(model);
  SceneConfig config;
  config.reject = false;
  ScenePipeline pipeline(model, config);
  const SceneResult& r = pipeline.process(frame);
  ASSERT_TRUE(r.floor.has_value());
  EXPECT_NEAR(std::abs(r.floor->normal.y()), 1.0, 0.01);
  EXPECT_NEAR(r.floor->offset, 1.2, 0.01);
  ASSERT_EQ(r.objects.size(), kShapes.size());
  for (std::size_t s = 0; s < kShapes.size(); ++s) {
    // The shape's points in cells of at least five of them (the NDT map of the shape alone) go
    // to one object, nearly all (DBSCAN may leave a few cells as noise).
    const Cloud shape(frame.begin() + static_cast<std::ptrdiff_t>(ranges[s].first),
                      frame.begin() + static_cast<std::ptrdiff_t>(ranges[s].second));
    NdtBuilder ndt(model.config.ndt);
    ndt.build(shape);
    std::vector<std::int32_t> cell;
    ndt.point_cells(cell);
    std::map<int, std::size_t> votes;
    std::size_t in_cells = 0;
    for (std::size_t k = 0; k < shape.size(); ++k)
      if (cell[k] >= 0) ++in_cells, ++votes[r.point_cluster[ranges[s].first + k]];
    const auto best = std::max_element(votes.begin(), votes.end(),
                                       [](const auto& a, const auto& b) { return a.second < b.second; });
    const int id = best->first;
    ASSERT_GE(id, 0) << model.class_names[s];
    EXPECT_GT(best->second, in_cells * 95 / 100) << model.class_names[s];
    const SceneObject& object = r.objects[static_cast<std::size_t>(id)];
    // Only the shape's points, and the object is classified from its own cells: as the cloud of
    // its points alone is (the grid is the world's, so the cells are the same).
    Cloud own;
    for (const std::uint32_t i : object.points) {
      EXPECT_TRUE(i >= ranges[s].first && i < ranges[s].second) << model.class_names[s] << ": point " << i;
      own.push_back(frame[i]);
    }
    // Up: the frame's floor normal, as the pipeline passes it.
    const Classification expected = alone.classify(own, {.reject = false, .up = r.floor->normal});
    EXPECT_EQ(object.classification.label, expected.label) << model.class_names[s];
    EXPECT_EQ(object.classification.weights, expected.weights) << model.class_names[s];
    EXPECT_EQ(object.classification.descriptors, expected.descriptors) << model.class_names[s];
    EXPECT_EQ(object.cells, expected.cells) << model.class_names[s];
    for (const std::uint32_t i : object.points) ASSERT_EQ(r.point_label[i], object.classification.label);
    EXPECT_GT(object.centroid.z(), zs[s] - 0.7);
    EXPECT_LT(object.centroid.z(), zs[s] + 0.7);
    // Heights above the floor (y = 1.2, normal along -y): the box's y extent, seen from below.
    ASSERT_TRUE(object.height_above_floor_m.has_value());
    const auto [low, high] = *object.height_above_floor_m;
    EXPECT_GT(low, 0.04);  // it stands 5 cm above the floor
    EXPECT_NEAR(high - low, object.box_max.y() - object.box_min.y(), 0.01);
    EXPECT_NEAR(low, 1.2 - object.box_max.y(), 0.01);
  }
  // Floor and NaN points are background.
  std::size_t background = 0;
  for (std::size_t i = 0; i < floor_points; ++i) background += r.point_label[i] == SceneResult::kBackground;
  EXPECT_GT(background, floor_points * 99 / 100);
}

/// A wall 3 m wide and 2 m high standing on that floor, facing the camera, `z` metres away.
void add_wall(Cloud& frame, float z) {
  std::mt19937 rng(9);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  for (float y = -0.8f; y < 1.2f; y += 0.015f)
    for (float x = -1.5f; x < 1.5f; x += 0.015f) frame.emplace_back(x, y, z + noise(rng));
}

TEST(ScenePipeline, AWallBehindTheObjectsIsRemovedAndTheObjectsStay) {
  Cloud frame = floor_frame(false);
  add_wall(frame, 5.0f);
  sim::ShapeScanOptions options;
  options.cut_probability = 0.0;
  const std::size_t first = frame.size();
  place(frame, sim::scan_shape(sim::Shape::Box, 31, options), 0.0f, 4.5f);  // 10 cm or so from the wall
  ScenePipeline pipeline(shape_model());
  const SceneResult& r = pipeline.process(frame);
  ASSERT_TRUE(r.floor.has_value());
  ASSERT_EQ(r.walls.size(), 1u);
  EXPECT_NEAR(std::abs(r.walls[0].normal.z()), 1.0, 0.01);
  EXPECT_NEAR(r.walls[0].offset, 5.0, 0.02);
  ASSERT_EQ(r.objects.size(), 1u) << "the wall or its leftovers became objects";
  for (const std::uint32_t i : r.objects[0].points) EXPECT_GE(i, first) << "a wall or floor point in the object";
  // Without the walls' removal the box and the wall are one cluster, or the wall is one more.
  SceneConfig config;
  config.walls.enabled = false;
  ScenePipeline keeping(shape_model(), config);
  const SceneResult& k = keeping.process(frame);
  EXPECT_TRUE(k.walls.empty());
  bool wall_in_an_object = false;
  for (const SceneObject& o : k.objects)
    for (const std::uint32_t i : o.points) wall_in_an_object = wall_in_an_object || i < first;
  EXPECT_TRUE(wall_in_an_object);
}

TEST(ScenePipeline, WallsNeedToKnowUp) {
  // No floor removal and no "up": nothing tells a wall from a large flat object.
  Cloud frame;
  add_wall(frame, 3.0f);
  SceneConfig config;
  config.remove_floor = false;
  ScenePipeline pipeline(shape_model(), config);
  EXPECT_TRUE(pipeline.process(frame).walls.empty());
  config.up = Eigen::Vector3d(0, -1, 0);  // the camera's -y is up
  ScenePipeline told(shape_model(), config);
  EXPECT_EQ(told.process(frame).walls.size(), 1u);
  EXPECT_TRUE(told.process(frame).objects.empty());
}

TEST(ScenePipeline, ReusedPipelineGivesTheSameResultAsAFreshOne) {
  Cloud frame = floor_frame(false);
  place(frame, sim::scan_shape(sim::Shape::Box, 3), 0.0f, 2.5f);
  ScenePipeline reused(shape_model());
  reused.process(floor_frame(true));  // another frame first
  const SceneResult& a = reused.process(frame);
  ScenePipeline fresh(shape_model());
  const SceneResult& b = fresh.process(frame);
  EXPECT_EQ(a.point_cluster, b.point_cluster);
  EXPECT_EQ(a.point_label, b.point_label);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].points, b.objects[i].points);
    EXPECT_EQ(a.objects[i].classification.weights, b.objects[i].classification.weights);
    EXPECT_EQ(a.objects[i].classification.d2, b.objects[i].classification.d2);
  }
}

TEST(ScenePipeline, WithoutFloorRemovalTheFloorIsAnObject) {
  SceneConfig config;
  config.remove_floor = false;
  ScenePipeline pipeline(shape_model(), config);
  const SceneResult& r = pipeline.process(floor_frame(false));
  EXPECT_FALSE(r.floor.has_value());
  EXPECT_EQ(r.objects.size(), 1u);  // nothing removed: the floor is one big cluster
}

TEST(ScenePipeline, AcceptanceReadsTheObjectsThresholdOffTheModelsQuantiles) {
  const Model& model = shape_model();
  ASSERT_TRUE(model.config.uses_neighbour_rejection());
  ASSERT_EQ(model.rejection_quantiles.size(), 101);  // acceptance 0, 0.01, ..., 1
  Cloud frame = floor_frame(false);
  sim::ShapeScanOptions options;
  options.cut_probability = 0.0;
  place(frame, sim::scan_shape(sim::Shape::Box, 41, options), -0.6f, 2.5f);
  place(frame, sim::scan_shape(sim::Shape::Sphere, 42, options), 0.6f, 3.0f);
  const auto run = [&](std::optional<double> acceptance) {
    SceneConfig config;
    config.acceptance = acceptance;
    ScenePipeline pipeline(model, config);
    return std::pair{pipeline.threshold(), pipeline.process(frame).objects};
  };
  const auto [own, own_objects] = run(std::nullopt);
  EXPECT_EQ(own, model.threshold);
  EXPECT_DOUBLE_EQ(ScenePipeline(model).threshold(), model.rejection_quantiles(70)) << "frames default to 0.7";
  ASSERT_EQ(own_objects.size(), 2u);
  // The table's entries themselves at 0, 0.3 and 1: no interpolation.
  for (const auto& [acceptance, entry] : {std::pair{0.0, 0}, std::pair{0.3, 30}, std::pair{1.0, 100}}) {
    const auto [threshold, objects] = run(acceptance);
    EXPECT_DOUBLE_EQ(threshold, model.rejection_quantiles(entry)) << acceptance;
    ASSERT_EQ(objects.size(), own_objects.size());
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const Classification &c = objects[i].classification, &o = own_objects[i].classification;
      EXPECT_EQ(c.threshold, threshold);
      EXPECT_EQ(c.score, o.score);  // the same objects, only the threshold moves
      EXPECT_EQ(c.nearest_class, o.nearest_class);
      EXPECT_EQ(c.rejected, c.score > threshold);
      EXPECT_EQ(c.label, c.rejected ? -1 : c.nearest_class);
    }
  }
  // The paper's chi-squared test keeps its own threshold (its model holds no quantile table).
  const test::ShapeSet set = test::make_shape_set(kShapes, 20, 22);
  Config paper = preset_config("paper");
  paper.codebook.words = 8;
  const Model chi = train(InMemorySource(set.clouds, set.labels), set.names, paper);
  SceneConfig config;
  config.acceptance = 0.3;
  EXPECT_EQ(ScenePipeline(chi, config).threshold(), chi.threshold);
}

/// Two upright panels 40 cm apart on the floor, joined by a row of points that fills each 5 cm
/// voxel with only 3 points (a thin rim seen at a grazing angle), and a sparse row of the floor's
/// noise under one of them.
TEST(ScenePipeline, SparseCellsHoldAnObjectTogetherButAreNotDescribed) {
  Cloud frame = floor_frame(false);
  const std::size_t floor_points = frame.size();
  for (float x0 : {-0.5f, 0.2f})
    for (float x = x0; x < x0 + 0.3f; x += 0.01f)
      for (float y = 0.4f; y < 1.1f; y += 0.01f) frame.emplace_back(x, y, 2.51f);
  const auto sparse_row = [&](float x0, int cells, float y) {  // 3 points in each 5 cm voxel
    for (int i = 0; i < 3 * cells; ++i)
      frame.emplace_back(x0 + 0.05f * static_cast<float>(i / 3) + 0.008f + 0.016f * static_cast<float>(i % 3), y, 2.51f);
  };
  const std::size_t bridge = frame.size();
  sparse_row(-0.2f, 8, 0.71f);
  // The floor's noise under the left panel, 3 cm above the floor (beyond its inlier distance).
  const std::size_t speckles = frame.size();
  sparse_row(-0.5f, 6, 1.17f);
  SceneConfig config;
  config.reject = false;
  ScenePipeline pipeline(shape_model(), config);
  const SceneResult& r = pipeline.process(frame);
  ASSERT_EQ(r.objects.size(), 1u);
  // The panels' 2 x 6 x 14 cells are described; the bridge's 8 cells are not, but hold it together.
  EXPECT_EQ(r.objects[0].cells, 2 * 6 * 14);
  EXPECT_EQ(r.cells, static_cast<std::size_t>(2 * 6 * 14));
  EXPECT_EQ(r.objects[0].points.size(), speckles - floor_points) << "the bridge's points belong to it";
  EXPECT_EQ(r.point_cluster[bridge], 0);
  EXPECT_EQ(r.point_cluster[speckles], SceneResult::kNotObject) << "sparse cells this low are the floor's noise";
  SceneConfig no_height = config;
  no_height.min_object_height_m = 0.0;
  EXPECT_EQ(ScenePipeline(shape_model(), no_height).process(frame).point_cluster[speckles], 0);
  config.cluster_min_points_per_cell = 5;  // the model's: the bridge is dropped
  ScenePipeline apart_pipeline(shape_model(), config);
  const SceneResult& apart = apart_pipeline.process(frame);
  ASSERT_EQ(apart.objects.size(), 2u);
  EXPECT_EQ(apart.objects[0].cells + apart.objects[1].cells, 2 * 6 * 14);
  EXPECT_EQ(apart.point_cluster[bridge], SceneResult::kNotObject);
}

// ---- Stacked parts (segment/stacking.hpp) --------------------------------------------------------

/// The floor of these tests in the camera frame (y down): 1.2 m below the camera.
Plane test_floor() { return Plane{Eigen::Vector3d(0, -1, 0), 1.2}; }

/// Cell means filling a box at 5 cm spacing: x and z ranges in the camera frame, heights above
/// test_floor().
void add_block(Points& p, double x0, double x1, double h0, double h1, double z0, double z1) {
  for (double x = x0; x <= x1 + 1e-9; x += 0.05)
    for (double h = h0; h <= h1 + 1e-9; h += 0.05)
      for (double z = z0; z <= z1 + 1e-9; z += 0.05) p.emplace_back(x, 1.2 - h, z);
}

int clusters_after_stacking(const Points& p, StackingConfig config = {}) {
  Clusters c = Dbscan(DbscanConfig{0.125, 4}).run(p);
  StackJoin(config).run(p, test_floor(), c);
  return c.count;
}

TEST(StackJoin, ABodyAboveItsLegsIsOneObjectAndAStandingNeighbourStaysApart) {
  Points p;
  add_block(p, -0.2, 0.2, 0.8, 1.7, 2.0, 2.2);    // a body whose hips a table top hides
  add_block(p, -0.15, 0.15, 0.05, 0.5, 2.05, 2.15);  // its legs, 30 cm lower
  add_block(p, 0.6, 0.9, 0.05, 0.6, 2.0, 2.2);    // a box on the floor beside it (40 cm gap)
  ASSERT_EQ(Dbscan(DbscanConfig{0.125, 4}).run(p).count, 3);
  Clusters c = Dbscan(DbscanConfig{0.125, 4}).run(p);
  EXPECT_EQ(StackJoin().run(p, test_floor(), c), 1);
  ASSERT_EQ(c.count, 2);
  // Body and legs share label 0 (the body's, the lowest), the box is 1.
  const std::size_t body = 0, legs = p.size() / 2, box = p.size() - 1;
  EXPECT_EQ(c.label[body], 0);
  EXPECT_EQ(c.label[legs], 0);
  EXPECT_EQ(c.label[box], 1);
  StackingConfig off;
  off.enabled = false;
  EXPECT_EQ(clusters_after_stacking(p, off), 3);
}

TEST(StackJoin, ACupOnATableAndALampHighAboveABoxStayApart) {
  Points cup_on_table;
  add_block(cup_on_table, -0.5, 0.5, 0.7, 0.75, 2.0, 3.0);   // a table top ...
  for (double x : {-0.5, 0.5})
    for (double z : {2.0, 3.0}) add_block(cup_on_table, x, x, 0.05, 0.65, z, z);  // ... on four legs
  add_block(cup_on_table, 0.0, 0.1, 0.95, 1.05, 2.5, 2.6);  // something held 20 cm above it
  ASSERT_EQ(Dbscan(DbscanConfig{0.125, 4}).run(cup_on_table).count, 2);
  // The floating cup is far narrower than the table under it: the table is not under the cup.
  EXPECT_EQ(clusters_after_stacking(cup_on_table), 2);

  Points lamp;
  add_block(lamp, -0.2, 0.2, 0.05, 0.5, 2.0, 2.3);  // a box
  add_block(lamp, -0.1, 0.1, 1.3, 1.5, 2.1, 2.2);   // a hanging lamp 80 cm above it
  ASSERT_EQ(Dbscan(DbscanConfig{0.125, 4}).run(lamp).count, 2);
  EXPECT_EQ(clusters_after_stacking(lamp), 2);
  StackingConfig wider;
  wider.max_gap_m = 1.0;
  EXPECT_EQ(clusters_after_stacking(lamp, wider), 1) << "the gap is the only reason they stayed apart";
}

TEST(StackJoin, ATableTopIsJoinedWithTheLegsItHides) {
  Points table;
  add_block(table, -0.5, 0.5, 0.7, 0.75, 2.0, 2.6);
  for (double x : {-0.45, 0.45}) add_block(table, x, x, 0.05, 0.45, 2.05, 2.05);  // the near legs' lower parts
  ASSERT_EQ(Dbscan(DbscanConfig{0.125, 4}).run(table).count, 3);
  EXPECT_EQ(clusters_after_stacking(table), 1);
}

TEST(StackJoin, ALegUnderATableTopHeldUpByAnotherLegIsJoinedAndABoxUnderItIsNot) {
  Points table;
  add_block(table, -0.5, 0.5, 0.7, 0.75, 2.0, 2.6);   // a table top ...
  add_block(table, 0.45, 0.45, 0.05, 0.65, 2.55, 2.55);  // ... with a far leg in its cluster: it does not float
  add_block(table, -0.45, -0.45, 0.05, 0.55, 2.05, 2.05);  // a near leg whose top 15 cm the sensor missed
  ASSERT_EQ(Dbscan(DbscanConfig{0.125, 4}).run(table).count, 2);
  EXPECT_EQ(clusters_after_stacking(table), 1) << "the near leg stands under the top's lifted squares";
  StackingConfig plain;
  plain.overhang = false;
  EXPECT_EQ(clusters_after_stacking(table, plain), 2) << "the top's cluster reaches the floor";

  Points box_under = table;
  box_under.resize(box_under.size() - 11);  // the near leg's 11 cell means out
  add_block(box_under, -0.1, 0.1, 0.05, 0.35, 2.2, 2.4);  // a box under the top, 35 cm below it
  ASSERT_EQ(Dbscan(DbscanConfig{0.125, 4}).run(box_under).count, 2);
  EXPECT_EQ(clusters_after_stacking(box_under), 2);
  StackingConfig wider;
  wider.overhang_gap_m = 0.4;
  EXPECT_EQ(clusters_after_stacking(box_under, wider), 1) << "the gap is the only reason they stayed apart";
}

TEST(StackJoin, BadConfigIsRefused) {
  for (auto change : std::vector<void (*)(StackingConfig&)>{
           [](StackingConfig& c) { c.max_gap_m = -1; }, [](StackingConfig& c) { c.footprint_cell_m = 0; },
           [](StackingConfig& c) { c.min_under_share = 0; }, [](StackingConfig& c) { c.min_lift_m = NAN; },
           [](StackingConfig& c) { c.overhang_gap_m = -0.1; }}) {
    StackingConfig c;
    change(c);
    EXPECT_THROW(StackJoin{c}, ConfigError);
  }
}

TEST(ClusterUnion, GroupsTakeTheOrderOfTheirLowestLabelAndNoiseStaysNoise) {
  ClusterUnion groups;
  groups.reset(5);
  EXPECT_TRUE(groups.join(3, 4));
  EXPECT_TRUE(groups.join(4, 1));
  EXPECT_FALSE(groups.join(1, 3)) << "one group already";
  EXPECT_EQ(groups.find(4), 1);
  Clusters c;
  c.label = {4, Clusters::kNoise, 0, 2, 3, 1};
  c.count = 5;
  groups.relabel(c);
  // Groups {0}, {1, 3, 4}, {2}: numbered 0, 1, 2 by their lowest old label.
  EXPECT_EQ(c.label, (std::vector<int>{1, Clusters::kNoise, 0, 2, 1, 1}));
  EXPECT_EQ(c.count, 3);
}

// ---- Fragments (segment/fragments.hpp) ----------------------------------------------------------

/// Every point is one described cell; clusters of at least 12 are objects.
int clusters_after_fragments(const Points& p, FragmentConfig config, Clusters& c, std::uint8_t first_is_object = 1) {
  c = Dbscan(DbscanConfig{0.125, 4}).run(p);
  std::vector<int> cells(static_cast<std::size_t>(c.count), 0);
  for (const int label : c.label)
    if (label >= 0) ++cells[static_cast<std::size_t>(label)];
  std::vector<std::uint8_t> object(cells.size());
  for (std::size_t k = 0; k < cells.size(); ++k) object[k] = cells[k] >= 12 ? 1 : 0;
  if (!object.empty()) object[0] = object[0] && first_is_object;
  return FragmentJoin(config).run(p, cells, object, c);
}

TEST(FragmentJoin, AFragmentJoinsItsNearestObjectAndObjectsStayApart) {
  Points p;
  add_block(p, -0.2, 0.2, 0.4, 0.45, 2.0, 2.4);    // A: a seat, 162 cell means
  add_block(p, 0.35, 0.75, 0.4, 0.45, 2.0, 2.4);   // B: another object 15 cm beside it
  add_block(p, -0.2, 0.2, 0.6, 0.65, 2.4, 2.4);    // F1: 18 means, 15 cm above A's rear edge
  add_block(p, 0.45, 0.65, 0.6, 0.65, 2.4, 2.4);   // F2: 10 means, 15 cm above B, 25 cm from F1
  const std::size_t a = 0, b = 162, f1 = 2 * 162, f2 = f1 + 18;
  Clusters c;
  ASSERT_EQ(Dbscan(DbscanConfig{0.125, 4}).run(p).count, 4);
  EXPECT_EQ(clusters_after_fragments(p, FragmentConfig{}, c), 1) << "F2 (10 means) is no object, so it joins nothing";
  ASSERT_EQ(c.count, 3);
  EXPECT_EQ(c.label[f1], c.label[a]) << "F1 is nearer to A (15 cm) than to B (21 cm) or F2 (25 cm)";
  EXPECT_NE(c.label[a], c.label[b]) << "two objects of more than max_cells never join";
  EXPECT_EQ(c.label[a], 0);
  EXPECT_EQ(c.label[b], 1);
  EXPECT_EQ(c.label[f2], 2);

  add_block(p, 0.45, 0.45, 0.6, 0.65, 2.35, 2.35);  // F2 grows to 12 means: an object and a fragment
  EXPECT_EQ(clusters_after_fragments(p, FragmentConfig{}, c), 2);
  EXPECT_EQ(c.count, 2);
  EXPECT_EQ(c.label[f2], c.label[b]);
  EXPECT_EQ(c.label[f1], c.label[a]);

  FragmentConfig narrow;
  narrow.max_gap_m = 0.14;
  EXPECT_EQ(clusters_after_fragments(p, narrow, c), 0) << "the gap is the only reason they joined";
  EXPECT_EQ(c.count, 4);
  FragmentConfig small;
  small.max_cells = 11;
  EXPECT_EQ(clusters_after_fragments(p, small, c), 0) << "the size is the only reason they joined";
  FragmentConfig off;
  off.enabled = false;
  EXPECT_EQ(clusters_after_fragments(p, off, c), 0);
  EXPECT_EQ(c.count, 4);
  // Within the gap of two objects, a fragment joins the nearer, whatever their order.
  Points q;
  add_block(q, -0.6, -0.2, 0.4, 0.6, 2.0, 2.2);    // label 0, 18 cm from the fragment
  add_block(q, 0.23, 0.63, 0.4, 0.6, 2.0, 2.2);    // label 1, 15 cm from it
  add_block(q, -0.02, 0.08, 0.4, 0.45, 2.0, 2.05);  // the fragment: 12 means
  ASSERT_EQ(Dbscan(DbscanConfig{0.125, 4}).run(q).count, 3);
  EXPECT_EQ(clusters_after_fragments(q, FragmentConfig{}, c), 1);
  EXPECT_EQ(c.label[q.size() - 1], 1);
  EXPECT_EQ(c.label[0], 0);
  // A is no object (floor the RANSAC left, say): F1 finds no object within 20 cm, F2 still joins B.
  EXPECT_EQ(clusters_after_fragments(p, FragmentConfig{}, c, 0), 1);
  EXPECT_EQ(c.count, 3);
  EXPECT_NE(c.label[f1], c.label[a]);
  EXPECT_EQ(c.label[f2], c.label[b]);
}

TEST(FragmentJoin, BadConfigAndCountsAreRefused) {
  FragmentConfig c;
  c.max_cells = -1;
  EXPECT_THROW(FragmentJoin{c}, ConfigError);
  c = FragmentConfig{};
  c.max_gap_m = NAN;
  EXPECT_THROW(FragmentJoin{c}, ConfigError);
  Points p;
  add_block(p, 0.0, 0.3, 0.4, 0.45, 2.0, 2.0);
  add_block(p, 0.0, 0.3, 0.6, 0.65, 2.0, 2.0);
  Clusters clusters = Dbscan(DbscanConfig{0.125, 4}).run(p);
  ASSERT_EQ(clusters.count, 2);
  const std::vector<int> one_count{14};
  const std::vector<std::uint8_t> objects{1, 1};
  EXPECT_THROW(FragmentJoin().run(p, one_count, objects, clusters), InputError);
}

/// A wall facing the camera, 2 m away, 6 m wide and 2.5 m high, behind a strip of floor 1.5 m deep:
/// the wall has 3.4 times the floor's points and nothing behind it either.
TEST(ScenePipeline, AWallLargerThanTheFloorIsNotTakenForIt) {
  std::mt19937 rng(10);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  Cloud frame;
  for (float z = 0.5f; z < 1.98f; z += 0.015f)
    for (float x = -1.5f; x < 1.5f; x += 0.015f) frame.emplace_back(x, 1.2f + noise(rng), z);
  for (float y = -1.3f; y < 1.19f; y += 0.015f)
    for (float x = -3.0f; x < 3.0f; x += 0.015f) frame.emplace_back(x, y, 2.0f + noise(rng));
  SceneConfig config;
  config.walls.enabled = false;
  ScenePipeline level(shape_model(), config);
  const SceneResult& r = level.process(frame);
  ASSERT_TRUE(r.floor.has_value());
  EXPECT_NEAR(r.floor->normal.y(), -1.0, 0.01) << "the camera's -y is up for a camera mounted level";
  EXPECT_NEAR(r.floor->offset, 1.2, 0.01);
  config.level_max_angle_deg = 90.0;  // any orientation: the largest plane with nothing behind it wins
  ScenePipeline unrestricted(shape_model(), config);
  const SceneResult& any = unrestricted.process(frame);
  ASSERT_TRUE(any.floor.has_value());
  EXPECT_NEAR(std::abs(any.floor->normal.z()), 1.0, 0.01);
  // A given "up" replaces the assumption (here a camera rolled on its side: x is up).
  std::optional<Eigen::Vector3d> up;
  config.up = Eigen::Vector3d(-1, 0, 0);
  EXPECT_EQ(floor_search(config, up).max_normal_angle_deg, config.floor.max_normal_angle_deg);
  EXPECT_EQ(up, config.up);
  config.up.reset();
  config.level_max_angle_deg = 40.0;
  EXPECT_EQ(floor_search(config, up).max_normal_angle_deg, 40.0);
  EXPECT_EQ(up, Eigen::Vector3d(0, -1, 0));
}

TEST(SceneConfig, JsonRoundTripAndRefusals) {
  SceneConfig config;
  config.acceptance = 0.25;
  config.up = Eigen::Vector3d(0, -1, 0);
  config.min_object_cells = 7;
  config.level_max_angle_deg = 30.0;
  config.stacking.max_gap_m = 0.4;
  config.stacking.enabled = false;
  config.fragments.max_cells = 40;
  config.fragments.max_gap_m = 0.3;
  const SceneConfig back = scene_config_from_json(scene_config_to_json(config));
  EXPECT_EQ(back.level_max_angle_deg, 30.0);
  EXPECT_EQ(back.stacking.max_gap_m, 0.4);
  EXPECT_FALSE(back.stacking.enabled);
  EXPECT_EQ(back.fragments.max_cells, 40);
  EXPECT_EQ(back.fragments.max_gap_m, 0.3);
  EXPECT_TRUE(back.fragments.enabled);
  EXPECT_FALSE(scene_config_from_json(R"({"fragments": {"enabled": false}})").fragments.enabled);
  ASSERT_TRUE(back.acceptance.has_value());
  EXPECT_EQ(*back.acceptance, 0.25);
  EXPECT_EQ(back.up, config.up);
  EXPECT_EQ(back.min_object_cells, 7);
  EXPECT_EQ(scene_config_from_json(scene_config_to_json(SceneConfig{})).acceptance, 0.7);
  EXPECT_FALSE(scene_config_from_json(R"({"acceptance": null})").acceptance.has_value());
  SceneConfig own;
  own.acceptance.reset();
  EXPECT_FALSE(scene_config_from_json(scene_config_to_json(own)).acceptance.has_value());
  for (const char* bad : {R"({"acceptance": "high"})", R"({"acceptance": 1.5})", R"({"acceptance": -0.1})"}) {
    try {
      scene_config_from_json(bad, "room.json");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("room.json"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("acceptance"), std::string::npos) << e.what();
    }
  }
}

TEST(ScenePipeline, BadConfigIsRefused) {
  SceneConfig config;
  config.min_object_cells = 0;
  EXPECT_THROW(ScenePipeline(shape_model(), config), ConfigError);
  config = SceneConfig{};
  config.up = Eigen::Vector3d::Zero();
  EXPECT_THROW(ScenePipeline(shape_model(), config), ConfigError);
  config = SceneConfig{};
  config.dbscan.eps_m = -1.0;
  EXPECT_THROW(ScenePipeline(shape_model(), config), ConfigError);
  config = SceneConfig{};
  config.fragments.max_gap_m = -0.1;
  EXPECT_THROW(ScenePipeline(shape_model(), config), ConfigError);
}

}  // namespace
}  // namespace ironbag
