// Floor removal (RANSAC, paper section VI) on rendered scenes whose ground truth is known.
#include <limits>

#include <gtest/gtest.h>

#include "ironbag/core/error.hpp"
#include "ironbag/segment/floor.hpp"
#include "ironbag/sim/scanner.hpp"
#include "sim_meshes.hpp"

namespace ironbag::sim {
namespace {

struct Totals {
  std::size_t object_rendered = 0, object_kept = 0, floor_rendered = 0, floor_left = 0;
};

Totals scan_many(const Mesh& mesh, const ScanConfig& config, int views) {
  const Raycaster rc(mesh);
  const Scene scene{&rc, bounding_box(mesh), true, 0.0};
  Totals t;
  for (int i = 0; i < views; ++i) {
    const View view = sample_view(scene.object_box, config.views, config.sensor.intrinsics, 100 + i);
    const Scan s = scan_view(scene, view, config, 200 + i);
    if (s.floor_rendered > 1000) {
      EXPECT_TRUE(s.floor_found) << "view " << i;
    }
    t.object_rendered += s.object_rendered;
    t.object_kept += s.object_kept;
    t.floor_left += s.floor_left;
    t.floor_rendered += s.floor_rendered;
  }
  return t;
}

TEST(SimFloor, RemovesFloorKeepsObjectWithNoiseOn) {
  // A person-sized box (50 x 30 x 170 cm) on the floor, the full noise model. The removal
  // takes the object's bottom ~1-2 cm with the floor (the sensor noise band): a lower object
  // loses a larger share (about 1% for 1 m, see docs/sim.md).
  const Mesh box = test::box_mesh({-0.25F, -0.15F, 0.0F}, {0.25F, 0.15F, 1.7F});
  ScanConfig config;
  config.views.cut_fraction = 0.0;
  config.region_margin_m.reset();  // the RANSAC alone: the region would hide what it misses
  const Totals t = scan_many(box, config, 12);
  ASSERT_GT(t.object_rendered, 10000u);
  ASSERT_GT(t.floor_rendered, 100000u);
  EXPECT_LT(static_cast<double>(t.floor_left), 0.01 * static_cast<double>(t.floor_rendered));
  EXPECT_GT(static_cast<double>(t.object_kept), 0.99 * static_cast<double>(t.object_rendered));
}

TEST(SimFloor, WideTableTopIsNotTakenForTheFloor) {
  // A 1.6 x 0.9 m slab 75 cm high on four legs: seen from above its top is a big plane, but
  // the floor lies below it.
  Mesh table = test::box_mesh({-0.8F, -0.45F, 0.72F}, {0.8F, 0.45F, 0.75F});
  for (float x : {-0.75F, 0.7F})
    for (float y : {-0.4F, 0.35F}) {
      const Mesh leg = test::box_mesh({x, y, 0.0F}, {x + 0.05F, y + 0.05F, 0.72F});
      const auto off = static_cast<std::uint32_t>(table.vertices.size());
      table.vertices.insert(table.vertices.end(), leg.vertices.begin(), leg.vertices.end());
      for (auto tri : leg.triangles) table.triangles.push_back({tri[0] + off, tri[1] + off, tri[2] + off});
    }
  ScanConfig config;
  config.views.cut_fraction = 0.0;
  config.region_margin_m.reset();
  config.views.min_height_m = 1.6;  // high views: the top fills much of the image
  const Totals t = scan_many(table, config, 6);
  EXPECT_GT(static_cast<double>(t.object_kept), 0.95 * static_cast<double>(t.object_rendered));
  EXPECT_LT(static_cast<double>(t.floor_left), 0.01 * static_cast<double>(t.floor_rendered));
}

TEST(SimFloor, PlaneOfSyntheticPointsIsFoundExactly) {
  Cloud pts;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 50; ++j) pts.emplace_back(-1.0F + 0.04F * i, 1.0F, 1.0F + 0.04F * j);  // floor y = 1 (camera frame)
  for (int i = 0; i < 100; ++i) pts.emplace_back(0.0F, 0.5F - 0.004F * i, 2.0F);  // a pole standing on it
  FloorRemovalConfig c;
  const FloorRemoval r = find_floor(pts, c, nullptr, Eigen::Vector3d(0, -1, 0), 5);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(std::abs(r.plane.normal.y()), 1.0, 1e-6);
  EXPECT_NEAR(r.plane.offset, 1.0, 1e-6);
  EXPECT_EQ(r.removed, 2500u);
  EXPECT_EQ(r.kept.size(), 100u);
}

TEST(SimFloor, NoPlaneInTinyOrEmptyInput) {
  const FloorRemovalConfig c;
  EXPECT_FALSE(find_floor(Cloud{}, c, nullptr, std::nullopt, 1).found);
  Cloud two{{0, 0, 1}, {1, 0, 1}};
  const FloorRemoval r = find_floor(two, c, nullptr, std::nullopt, 1);
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.kept.size(), 2u);
}

TEST(SimFloor, RegionKeepsThePointsInTheGrownBoxAndOnlyThoseTheRansacLeft) {
  // A 40 x 30 x 45 cm box (a low stool's size): far views leave floor points scattered far from
  // it; the region of interest (box + 10 cm) must drop those and nothing of the object. Same views and seeds with and without it, so the floor removal is
  // identical and the region only subtracts.
  const Mesh box = test::box_mesh({-0.2F, -0.15F, 0.0F}, {0.2F, 0.15F, 0.45F});
  const Raycaster rc(box);
  const Scene scene{&rc, bounding_box(box), true, 0.0};
  ScanConfig with, without;
  without.region_margin_m.reset();
  ASSERT_TRUE(with.region_margin_m.has_value());
  const double margin = *with.region_margin_m;
  EXPECT_DOUBLE_EQ(margin, 0.10);
  std::size_t far_floor = 0;
  for (int i = 0; i < 10; ++i) {
    const View view = sample_view(scene.object_box, with.views, with.sensor.intrinsics, 300 + i);
    const Scan a = scan_view(scene, view, with, 400 + i), b = scan_view(scene, view, without, 400 + i);
    // Every point kept lies in the grown box (world frame), and the counters add up.
    for (const auto& p : a.points) {
      const Eigen::Vector3d w = view.pose * p.cast<double>();
      EXPECT_TRUE((w.array() >= scene.object_box.min.array() - margin - 1e-6).all() &&
                  (w.array() <= scene.object_box.max.array() + margin + 1e-6).all())
          << "view " << i << ": " << w.transpose();
    }
    EXPECT_EQ(a.points.size() + a.outside_region, b.points.size()) << "view " << i;
    EXPECT_EQ(b.outside_region, 0u);
    EXPECT_EQ(a.floor_removed, b.floor_removed);
    EXPECT_LE(a.floor_left, b.floor_left);
    // The object's points are all inside (the noise moves few of them 10 cm along the ray).
    EXPECT_GE(static_cast<double>(a.object_kept), 0.995 * static_cast<double>(b.object_kept)) << "view " << i;
    far_floor += b.floor_left - a.floor_left;
  }
  EXPECT_GT(far_floor, 0u);  // the views did leave floor points outside the region
}

TEST(SimFloor, RegionMarginMustBeFiniteAndNonNegative) {
  const Mesh box = test::box_mesh({-0.2F, -0.2F, 0.0F}, {0.2F, 0.2F, 1.0F});
  const Raycaster rc(box);
  const Scene scene{&rc, bounding_box(box), true, 0.0};
  ScanConfig config;
  const View view = sample_view(scene.object_box, config.views, config.sensor.intrinsics, 1);
  for (double bad : {-0.01, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    config.region_margin_m = bad;
    EXPECT_THROW(config.validate(), ConfigError) << bad;
    EXPECT_THROW(scan_view(scene, view, config, 2), ConfigError) << bad;
  }
  config.region_margin_m = 0.0;  // the bare box is allowed
  EXPECT_NO_THROW(config.validate());
  EXPECT_NO_THROW(scan_view(scene, view, config, 2));
}

TEST(SimFloor, RegionLeavesAFloorOnlySceneAlone) {
  // No object, so no box to cut around: what the floor removal keeps stays.
  const Scene floor_only;
  ScanConfig with, without;
  without.region_margin_m.reset();
  const View view = sample_view(Box{{-0.2, -0.2, 0.0}, {0.2, 0.2, 1.0}}, with.views, with.sensor.intrinsics, 5);
  const Scan a = scan_view(floor_only, view, with, 6), b = scan_view(floor_only, view, without, 6);
  ASSERT_GT(b.points.size(), 0u);  // the RANSAC leaves some of the floor
  EXPECT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(a.outside_region, 0u);
}

TEST(SimFloor, DeterministicForASeed) {
  const Mesh box = test::box_mesh({-0.2F, -0.2F, 0.0F}, {0.2F, 0.2F, 1.0F});
  const Raycaster rc(box);
  const Scene scene{&rc, bounding_box(box), true, 0.0};
  const ScanConfig config;
  const Scan a = scan_object(scene, config, 42), b = scan_object(scene, config, 42);
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_TRUE(a.view.pose.isApprox(b.view.pose));
}

TEST(SimFloor, TheVirtualSensorsNoiseIsThePublishedPrimeSenseOne) {
  // The frame pipeline's default noise (segment/floor.hpp) is the simulator's sensor at VGA.
  const DepthNoise sim = depth_noise(SensorConfig{});
  const DepthNoise published = DepthNoise::primesense();
  EXPECT_EQ(sim.axial_a_m, published.axial_a_m);
  EXPECT_EQ(sim.axial_b_per_m, published.axial_b_per_m);
  EXPECT_EQ(sim.axial_z0_m, published.axial_z0_m);
  EXPECT_EQ(sim.quantisation_k_per_m, published.quantisation_k_per_m);
  EXPECT_DOUBLE_EQ(sim.lateral_rad, published.lateral_rad);
  SensorConfig quiet;
  quiet.noise = NoiseConfig::none();
  const DepthNoise none = depth_noise(quiet);
  EXPECT_EQ(none.axial_a_m + none.axial_b_per_m + none.quantisation_k_per_m + none.lateral_rad, 0.0);
}

}  // namespace
}  // namespace ironbag::sim
