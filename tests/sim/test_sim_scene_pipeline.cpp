// The frame pipeline (segment/scene) on rendered rooms: a model trained on single-object scans
// of two shapes, then a room with four of them standing apart, seen by a tilted, rolled camera
// with the sensor's full noise. Each object must come out as one cluster that matches its
// pixels (intersection over union at least 0.5) with its class, and every cluster must hold the
// points of one object only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <map>
#include <memory>
#include <vector>

#include "ironbag/classify/trainer.hpp"
#include "ironbag/core/camera.hpp"
#include "ironbag/io/scene_truth.hpp"
#include "ironbag/segment/scene.hpp"
#include "ironbag/sim/depth_sensor.hpp"
#include "ironbag/sim/multi_scene.hpp"
#include "ironbag/sim/raycaster.hpp"
#include "ironbag/sim/scanner.hpp"
#include "sim_meshes.hpp"

namespace ironbag::sim {
namespace {

void append(Mesh& to, const Mesh& part) {
  const auto base = static_cast<std::uint32_t>(to.vertices.size());
  to.vertices.insert(to.vertices.end(), part.vertices.begin(), part.vertices.end());
  for (auto t : part.triangles) to.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

// Two classes that differ in shape, not only in size: a post (one tall box) and a table (a top
// on four legs), each centred on its z axis with its bottom on z = 0, as place() leaves a mesh.
Mesh post_mesh() { return test::box_mesh({-0.15F, -0.15F, 0.0F}, {0.15F, 0.15F, 1.6F}); }

Mesh table_mesh() {
  Mesh m = test::box_mesh({-0.5F, -0.35F, 0.68F}, {0.5F, 0.35F, 0.72F});
  for (const float x : {-0.45F, 0.4F})
    for (const float y : {-0.3F, 0.25F}) append(m, test::box_mesh({x, y, 0.0F}, {x + 0.05F, y + 0.05F, 0.68F}));
  return m;
}

SensorConfig qvga() {
  SensorConfig s;
  s.intrinsics = CameraIntrinsics::qvga();
  return s;
}

struct Shapes {
  std::vector<Mesh> meshes{post_mesh(), table_mesh()};
  std::vector<std::unique_ptr<Raycaster>> casters;
  std::vector<Box> boxes;
  Shapes() {
    for (const Mesh& m : meshes) {
      casters.push_back(std::make_unique<Raycaster>(m));
      boxes.push_back(bounding_box(m));
    }
  }
};

const Shapes& shapes() {
  static const Shapes s;
  return s;
}

// Trained as the data sets are: scans of each object alone, floor removed, region of interest.
const Model& model() {
  static const Model m = [] {
    ScanConfig scan;
    scan.sensor = qvga();
    std::vector<Cloud> clouds;
    std::vector<int> labels;
    for (int c = 0; c < 2; ++c) {
      const Scene scene{shapes().casters[static_cast<std::size_t>(c)].get(), shapes().boxes[static_cast<std::size_t>(c)],
                        true, 0.0};
      for (int i = 0; i < 40; ++i) {
        Scan s = scan_object(scene, scan, 1000 * static_cast<std::uint64_t>(c + 1) + static_cast<std::uint64_t>(i));
        if (s.points.size() < 200) continue;
        clouds.push_back(std::move(s.points));
        labels.push_back(c);
      }
    }
    Config config;
    config.codebook.words = 30;
    config.codebook.max_iterations = 100;
    return train(InMemorySource(clouds, labels), {"post", "table"}, config);
  }();
  return m;
}

TEST(SimScenePipeline, ObjectsStandingApartAreFoundOnceEachWithTheirClass) {
  const Shapes& s = shapes();
  // World: z up, floor z = 0, the camera at the origin looking along +y. Footprints at least
  // 0.4 m apart, none hiding another from the camera.
  struct Placed {
    int shape;
    Eigen::Vector2d position;
    double yaw;
  };
  const std::vector<Placed> placed{{0, {0.3, 1.5}, 0.3}, {1, {-1.0, 2.8}, 0.3}, {1, {1.0, 2.5}, -0.2}, {0, {-0.3, 3.5}, 0.0}};
  MultiScene room;
  for (const Placed& p : placed) {
    const auto k = static_cast<std::size_t>(p.shape);
    room.objects.push_back({s.casters[k].get(), s.boxes[k], p.position, p.yaw});
  }
  // 1.2 m high, pitched down about 17 degrees and rolled 3 degrees.
  const Pose pose = look_at({0.0, 0.0, 1.2}, {0.0, 2.6, 0.4}, Eigen::Vector3d::UnitZ(), 0.05);
  const SensorConfig sensor = qvga();
  const SceneFrame frame = render_scene(room, pose, sensor, 5);

  std::vector<std::uint32_t> pixels;
  const Cloud cloud = back_project(std::span<const float>(frame.depth), frame.width, frame.height,
                                   sensor.intrinsics, &pixels);
  SceneConfig config;
  config.reject = false;
  config.noise = depth_noise(sensor);
  ScenePipeline pipeline(model(), config);
  const SceneResult& r = pipeline.process(cloud);
  ASSERT_TRUE(r.floor.has_value());

  // Per object: its pixels with a point, and how many of them each cluster holds.
  const std::size_t n = placed.size();
  std::vector<std::size_t> truth_points(n, 0);
  std::vector<std::map<int, std::size_t>> shared(n);
  for (std::size_t k = 0; k < cloud.size(); ++k) {
    const int label = frame.label[pixels[k]];
    if (label < io::kLabelFirstObject) continue;
    const auto o = static_cast<std::size_t>(label - io::kLabelFirstObject);
    ++truth_points[o];
    if (r.point_cluster[k] >= 0) ++shared[o][r.point_cluster[k]];
  }
  EXPECT_GE(r.objects.size(), n);
  EXPECT_LE(r.objects.size(), n + 1) << "more than one fragment";
  std::vector<int> matched_by(r.objects.size(), -1);
  for (std::size_t o = 0; o < n; ++o) {
    SCOPED_TRACE("object " + std::to_string(o));
    ASSERT_GT(truth_points[o], 300u);
    bool found = false;
    for (const auto& [cluster, common] : shared[o]) {
      const std::size_t cluster_points = r.objects[static_cast<std::size_t>(cluster)].points.size();
      const double iou = double(common) / double(truth_points[o] + cluster_points - common);
      if (iou < 0.5) continue;
      found = true;
      EXPECT_EQ(matched_by[static_cast<std::size_t>(cluster)], -1) << "cluster " << cluster << " matches two objects";
      matched_by[static_cast<std::size_t>(cluster)] = static_cast<int>(o);
      EXPECT_EQ(r.objects[static_cast<std::size_t>(cluster)].classification.label, placed[o].shape)
          << "cluster " << cluster << " of " << cluster_points << " points";
    }
    EXPECT_TRUE(found) << truth_points[o] << " points, clusters sharing them: " << shared[o].size();
  }
  // Every cluster is (nearly all) points of one object: no floor remnant, no two objects joined.
  // A cluster that matches none is a fragment the object's own gaps cut off (a table leg whose
  // top the table hides: docs/evaluation.md, scenes).
  for (std::size_t c = 0; c < r.objects.size(); ++c) {
    std::map<int, std::size_t> what;
    for (const std::uint32_t k : r.objects[c].points) ++what[frame.label[pixels[k]]];
    std::size_t most = 0;
    for (const auto& [label, count] : what)
      if (label >= io::kLabelFirstObject) most = std::max(most, count);
    EXPECT_GE(most, r.objects[c].points.size() * 9 / 10) << "cluster " << c << " of " << r.objects[c].points.size()
                                                        << " points holds points of several things";
  }
}

}  // namespace
}  // namespace ironbag::sim
