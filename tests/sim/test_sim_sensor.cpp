// The virtual depth sensor: exact geometry with the noise off, the published noise with it on.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "ironbag/core/error.hpp"
#include "ironbag/sim/depth_sensor.hpp"
#include "ironbag/sim/scene.hpp"
#include "sim_meshes.hpp"

namespace ironbag::sim {
namespace {

// Camera looking straight down from `height` (image x = world x, image y = world -y).
Pose looking_down(double height) {
  Pose p = Pose::Identity();
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d::UnitX();
  r.col(1) = -Eigen::Vector3d::UnitY();
  r.col(2) = -Eigen::Vector3d::UnitZ();
  p.linear() = r;
  p.translation() = Eigen::Vector3d(0, 0, height);
  return p;
}

SensorConfig exact_sensor() {
  SensorConfig s;
  s.noise = NoiseConfig::none();
  return s;
}

TEST(SimSensor, FloorAtKnownDistanceGivesThatDepthEverywhere) {
  const double height = 2.0;
  Scene scene;  // floor only
  const DepthFrame f = render(scene, looking_down(height), exact_sensor(), 1);
  ASSERT_EQ(f.depth.size(), 640u * 480u);
  for (std::size_t i = 0; i < f.depth.size(); ++i) {
    ASSERT_FLOAT_EQ(f.depth[i], static_cast<float>(height)) << "pixel " << i;
    ASSERT_EQ(f.source[i], PixelSource::Floor);
  }
}

TEST(SimSensor, OutOfRangeGivesNoDepth) {
  Scene scene;
  const DepthFrame f = render(scene, looking_down(5.0), exact_sensor(), 1);  // beyond 4.5 m
  for (float z : f.depth) ASSERT_EQ(z, 0.0F);
}

// A standing camera tilted 10 degrees down sees the floor near, the floor beyond the range and
// the sky. render() skips the pixels that cannot reach the floor within range; this checks that
// it skips none that can: against the depth of each pixel's ray computed here.
struct TiltedFloorView {
  Scene scene;  // floor only
  Pose pose = look_at({0, 0, 1.5}, {3, 0, 1.5 - 3 * std::tan(10 * std::numbers::pi / 180)}, Eigen::Vector3d::UnitZ(), 0);
  struct Pixel {
    int u = 0, v = 0;
    double t = 0;  ///< depth of the floor along the ray through the pixel centre; 0: it misses
    float z = 0;   ///< depth rendered
  };
  // Every pixel of `f`, rendered with `s` from this view.
  std::vector<Pixel> pixels(const SensorConfig& s, const DepthFrame& f) const {
    const auto& k = s.intrinsics;
    std::vector<Pixel> out;
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u) {
        const Eigen::Vector3d dir = pose.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
        out.push_back({u, v, dir.z() < 0 ? -pose.translation().z() / dir.z() : 0.0,
                       f.depth[static_cast<std::size_t>(v) * k.width + u]});
      }
    return out;
  }
};

TEST(SimSensor, TiltedFloorHasExactlyTheDepthsWithinRange) {
  const TiltedFloorView view;
  const SensorConfig s = exact_sensor();
  const DepthFrame f = render(view.scene, view.pose, s, 1);
  int in_range = 0, beyond = 0;
  for (const auto& [u, v, t, z] : view.pixels(s, f)) {
    if (t >= s.min_range_m && t <= s.max_range_m) {
      ++in_range;
      ASSERT_NEAR(z, t, 1e-5 * t) << u << "," << v;
    } else {
      beyond += t > 0 ? 1 : 0;
      ASSERT_EQ(z, 0.0F) << u << "," << v;
    }
  }
  EXPECT_GT(in_range, 640 * 100);  // the view holds all three parts
  EXPECT_GT(beyond, 640 * 20);
  EXPECT_GT(640 * 480 - in_range - beyond, 640 * 100);
}

TEST(SimSensor, LateralJitterStillBringsFloorJustBeyondTheRangeIntoIt) {
  const TiltedFloorView view;
  SensorConfig s = exact_sensor();
  s.noise.lateral = true;
  const DepthFrame f = render(view.scene, view.pose, s, 7);
  int near_edge = 0, near_edge_with_depth = 0;
  for (const auto& [u, v, t, z] : view.pixels(s, f)) {
    if (t > 0 && t <= 0.95 * s.max_range_m) {
      ASSERT_GT(z, 0.0F) << u << "," << v;
    }
    if (t == 0 || t > 1.5 * s.max_range_m) {
      ASSERT_EQ(z, 0.0F) << u << "," << v;
    }
    if (t > s.max_range_m && t <= 1.01 * s.max_range_m) {
      ++near_edge;
      near_edge_with_depth += z > 0 ? 1 : 0;
    }
  }
  // Pixels up to 1% beyond the range are 2 rows here, and a 0.8-pixel jitter brings some of
  // their rays within it; a skip that ignored the jitter would leave them all empty.
  ASSERT_GT(near_edge, 640);
  EXPECT_GT(near_edge_with_depth, near_edge / 20);
  EXPECT_LT(near_edge_with_depth, near_edge / 2);
}

TEST(SimSensor, CubeDepthMatchesAnalyticSilhouette) {
  // Camera at the origin looking along +z (identity pose), cube [-0.25,0.25]^2 x [1.75,2.25].
  const Mesh cube = test::box_mesh({-0.25F, -0.25F, 1.75F}, {0.25F, 0.25F, 2.25F});
  const Raycaster rc(cube);
  Scene scene{&rc, bounding_box(cube), false, 0.0};
  const SensorConfig s = exact_sensor();
  const DepthFrame f = render(scene, Pose::Identity(), s, 1);
  const auto& k = s.intrinsics;
  const double half_px = 0.25 * k.fx / 1.75;  // the front face spans 75 pixels each side
  int inside = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const bool in = std::abs(u - k.cx) <= half_px && std::abs(v - k.cy) <= half_px;
      const float z = f.depth[static_cast<std::size_t>(v) * k.width + u];
      if (in) {
        ++inside;
        ASSERT_NEAR(z, 1.75F, 1e-5F) << u << "," << v;
      } else {
        ASSERT_EQ(z, 0.0F) << u << "," << v;
      }
    }
  EXPECT_EQ(inside, 150 * 150);
}

TEST(SimSensor, SameSeedSameFrameOtherSeedOtherNoise) {
  const Mesh wall = test::wall_mesh(2.0F, 10.0F);
  const Raycaster rc(wall);
  Scene scene{&rc, bounding_box(wall), false, 0.0};
  const SensorConfig s;
  const DepthFrame a = render(scene, Pose::Identity(), s, 7), b = render(scene, Pose::Identity(), s, 7);
  const DepthFrame c = render(scene, Pose::Identity(), s, 8);
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_NE(a.depth, c.depth);
}

// Standard deviation of the depth in the central 100 x 100 pixels (incidence under 6 degrees).
double central_spread(const DepthFrame& f) {
  double sum = 0, sum_sq = 0;
  int n = 0;
  for (int v = f.height / 2 - 50; v < f.height / 2 + 50; ++v)
    for (int u = f.width / 2 - 50; u < f.width / 2 + 50; ++u) {
      const double z = f.depth[static_cast<std::size_t>(v) * f.width + u];
      if (z <= 0) continue;
      sum += z;
      sum_sq += z * z;
      ++n;
    }
  const double mean = sum / n;
  return std::sqrt(sum_sq / n - mean * mean);
}

class WallSpread : public ::testing::TestWithParam<double> {};

TEST_P(WallSpread, AxialNoiseMatchesNguyenModel) {
  const double d = GetParam();
  const Mesh wall = test::wall_mesh(static_cast<float>(d), 20.0F);
  const Raycaster rc(wall);
  Scene scene{&rc, bounding_box(wall), false, 0.0};
  SensorConfig s = exact_sensor();
  s.noise.axial = true;
  const double expected = 0.0012 + 0.0019 * (d - 0.4) * (d - 0.4);  // sensor.md
  EXPECT_NEAR(central_spread(render(scene, Pose::Identity(), s, 3)), expected, 0.1 * expected);
}

TEST_P(WallSpread, FullNoiseModelMatchesAxialPlusQuantisation) {
  const double d = GetParam();
  const Mesh wall = test::wall_mesh(static_cast<float>(d), 20.0F);
  const Raycaster rc(wall);
  Scene scene{&rc, bounding_box(wall), false, 0.0};
  const SensorConfig s;  // every term on
  const double sigma = 0.0012 + 0.0019 * (d - 0.4) * (d - 0.4);
  const double step = 0.0028 * d * d;  // 7 cm at 5 m
  const double expected = std::sqrt(sigma * sigma + step * step / 12.0);  // Sheppard's correction
  EXPECT_NEAR(central_spread(render(scene, Pose::Identity(), s, 4)), expected, 0.1 * expected);
}

INSTANTIATE_TEST_SUITE_P(Distances, WallSpread, ::testing::Values(1.0, 2.0, 3.0));

TEST(SimSensor, QuantisationStepGrowsWithSquareOfDepth) {
  const NoiseConfig n;
  EXPECT_NEAR(quantisation_step(n, 5.0), 0.07, 1e-12);
  // Neighbouring levels around 5 m are one step apart.
  const double z = quantise_depth(n, 5.0);
  const double next = quantise_depth(n, z + 0.75 * quantisation_step(n, z));
  EXPECT_NEAR(next - z, quantisation_step(n, z), 0.05 * quantisation_step(n, z));
  EXPECT_DOUBLE_EQ(quantise_depth(n, z), z);  // a level maps to itself
}

TEST(SimSensor, GrazingIncidenceGivesNoDepth) {
  // Looking at the floor from 0.3 m: far pixels see it beyond 80 degrees incidence.
  Scene scene;
  SensorConfig s = exact_sensor();
  s.noise.grazing_dropout = true;
  const Pose pose = look_at({0, 0, 0.3}, {0, 3, 0.3 - 0.6}, Eigen::Vector3d::UnitZ());
  const DepthFrame on = render(scene, pose, s, 1);
  s.noise.grazing_dropout = false;
  const DepthFrame off = render(scene, pose, s, 1);
  int dropped = 0;
  for (std::size_t i = 0; i < on.depth.size(); ++i) {
    if (off.depth[i] > 0 && on.depth[i] == 0) {
      ++dropped;
      // incidence = angle between the ray and the floor normal: cos = height / range
      const int u = static_cast<int>(i % 640), v = static_cast<int>(i / 640);
      const Eigen::Vector3d ray = pose.linear() * Eigen::Vector3d((u - 319.5) / 525, (v - 239.5) / 525, 1);
      EXPECT_LT(-ray.normalized().z(), std::cos(80.0 * M_PI / 180.0) + 1e-6);
    }
  }
  EXPECT_GT(dropped, 1000);
}

TEST(SimSensor, DepthDiscontinuitiesLoseTheirDepth) {
  const Mesh cube = test::box_mesh({-0.25F, -0.25F, 1.75F}, {0.25F, 0.25F, 2.25F});
  const Raycaster rc(cube);
  Scene scene{&rc, bounding_box(cube), false, 0.0};
  SensorConfig s = exact_sensor();
  s.noise.edge_dropout = true;
  const DepthFrame f = render(scene, Pose::Identity(), s, 1);
  int kept = 0;
  for (float z : f.depth) kept += z > 0 ? 1 : 0;
  EXPECT_EQ(kept, 148 * 148);  // a one-pixel ring at the silhouette is gone
}

TEST(SimSensor, ProjectorShadowFallsBesideTheObject) {
  // A small box in front of a wall: the projector (7.5 cm to the right) leaves a shadow on
  // the wall at one side of the box only.
  Mesh scene_mesh = test::wall_mesh(3.0F, 10.0F);
  const Mesh box = test::box_mesh({-0.1F, -0.1F, 1.0F}, {0.1F, 0.1F, 1.2F});
  const auto offset = static_cast<std::uint32_t>(scene_mesh.vertices.size());
  scene_mesh.vertices.insert(scene_mesh.vertices.end(), box.vertices.begin(), box.vertices.end());
  for (auto t : box.triangles) scene_mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  const Raycaster rc(scene_mesh);
  Scene scene{&rc, bounding_box(scene_mesh), false, 0.0};
  SensorConfig s = exact_sensor();
  s.noise.projector_shadow = true;
  const DepthFrame f = render(scene, Pose::Identity(), s, 1);
  int left = 0, right = 0;
  const int v = 240;
  for (int u = 0; u < 640; ++u)
    if (f.depth[static_cast<std::size_t>(v) * 640 + u] == 0) (u < 320 ? left : right)++;
  // The front-left edge (z = 1 m) casts it: width on the wall b (z_wall - z_edge) / z_edge, seen at fx / z_wall
  EXPECT_EQ(right, 0);
  EXPECT_NEAR(left, 0.075 * (3.0 - 1.0) / 1.0 * 525.0 / 3.0, 2.0);
}

TEST(SimSensor, InvalidConfigIsRejected) {
  SensorConfig s;
  s.max_range_m = 0.1;
  Scene scene;
  EXPECT_THROW(render(scene, Pose::Identity(), s, 1), ConfigError);
}

}  // namespace
}  // namespace ironbag::sim
