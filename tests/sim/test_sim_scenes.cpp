// Rooms of several objects (multi_scene, scene_layout, footprint): labels are what each ray hits
// first, visible and unoccluded pixel counts, footprints that never overlap, objects in range,
// walls behind the objects, determinism, and one object rendered both ways alike.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "ironbag/core/error.hpp"
#include "ironbag/core/random.hpp"
#include "ironbag/sim/footprint.hpp"
#include "ironbag/sim/multi_scene.hpp"
#include "ironbag/sim/raycaster.hpp"
#include "ironbag/sim/scene.hpp"
#include "ironbag/sim/scene_layout.hpp"
#include "sim_meshes.hpp"

namespace ironbag::sim {
namespace {

// Boxes of catalog-like sizes (width, depth, height [m]): a person, a chair, a table, a bike, a
// toy, a container; each mesh placed as place() places one (centred on its axis, bottom z = 0).
struct Objects {
  std::vector<Box> boxes;
  std::vector<std::unique_ptr<Raycaster>> casters;
  std::vector<const Raycaster*> pointers;
  Objects() {
    const Eigen::Vector3f sizes[] = {{0.47F, 0.46F, 1.66F}, {0.5F, 0.55F, 0.9F}, {1.2F, 0.8F, 0.75F},
                                     {1.7F, 0.6F, 1.0F},    {0.2F, 0.2F, 0.2F},  {0.6F, 0.4F, 0.5F}};
    for (const auto& s : sizes) {
      const Mesh m = test::box_mesh({-s.x() / 2, -s.y() / 2, 0.0F}, {s.x() / 2, s.y() / 2, s.z()});
      boxes.push_back(bounding_box(m));
      casters.push_back(std::make_unique<Raycaster>(m));
      pointers.push_back(casters.back().get());
    }
  }
};

const Objects& objects() {
  static const Objects o;
  return o;
}

SensorConfig qvga(bool noise) {
  SensorConfig s;
  s.intrinsics = CameraIntrinsics::qvga();
  if (!noise) s.noise = NoiseConfig::none();
  return s;
}

// The test's own overlap check: two convex quadrilaterals are disjoint when one of the four edge
// normals separates them (by more than a nanometre: touching is not overlapping).
bool quads_overlap(const Footprint& a, const Footprint& b) {
  for (const Footprint* f : {&a, &b})
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d e = (*f)[(i + 1) % 4] - (*f)[i], n(-e.y(), e.x());
      double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
      for (const auto& p : a) amin = std::min(amin, p.dot(n)), amax = std::max(amax, p.dot(n));
      for (const auto& p : b) bmin = std::min(bmin, p.dot(n)), bmax = std::max(bmax, p.dot(n));
      if (amax <= bmin + 1e-9 * n.norm() || bmax <= amin + 1e-9 * n.norm()) return false;
    }
  return true;
}

// Four of the six objects, chosen by the seed (a few appear twice).
std::size_t pick(std::uint64_t seed, int i) { return (seed + static_cast<std::uint64_t>(3 * i)) % objects().boxes.size(); }

std::vector<Box> boxes_of(std::uint64_t seed) {
  std::vector<Box> boxes;
  for (int i = 0; i < 4; ++i) boxes.push_back(objects().boxes[pick(seed, i)]);
  return boxes;
}

std::vector<const Raycaster*> casters_of(std::uint64_t seed) {
  std::vector<const Raycaster*> c;
  for (int i = 0; i < 4; ++i) c.push_back(objects().pointers[pick(seed, i)]);
  return c;
}

SceneLayout some_layout(std::uint64_t seed, bool walls) {
  LayoutConfig c;
  c.walls = walls;
  return layout_scene(boxes_of(seed), c, seed);
}

// Noise off and the range opened wide: each object rendered alone, and the room without objects,
// predict every pixel of the room (the nearest object hit, else the background).
TEST(SimScenes, LabelsAreWhatEachRayHitsFirst) {
  for (std::uint64_t seed : {3u, 8u}) {
    const bool walls = seed == 8u;
    const SceneLayout layout = some_layout(seed, walls);
    const MultiScene room = make_scene(layout, boxes_of(seed), casters_of(seed));
    ASSERT_GE(room.objects.size(), 2u);
    SensorConfig s = qvga(false);
    s.min_range_m = 0.01;
    s.max_range_m = 30.0;
    const Pose pose = scene_pose(layout, boxes_of(seed), LayoutConfig{}, seed);
    const SceneFrame frame = render_scene(room, pose, s, seed);
    MultiScene empty = room;
    empty.objects.clear();
    const SceneFrame background = render_scene(empty, pose, s, seed);
    std::vector<SceneFrame> alone;
    for (const SceneObject& o : room.objects) {
      MultiScene one = room;
      one.objects = {o};
      alone.push_back(render_scene(one, pose, s, seed));
    }
    std::size_t object_pixels = 0, ties = 0;
    for (std::size_t i = 0; i < frame.depth.size(); ++i) {
      constexpr float kFar = 1e30F;  // no depth
      std::uint16_t label = background.label[i];
      float depth = label == io::kLabelNone ? kFar : background.depth[i], second = kFar;
      for (std::size_t j = 0; j < alone.size(); ++j) {
        if (alone[j].label[i] != io::kLabelFirstObject) continue;
        if (alone[j].depth[i] < depth) {
          second = std::min(second, depth);
          depth = alone[j].depth[i];
          label = static_cast<std::uint16_t>(io::kLabelFirstObject + j);
        } else {
          second = std::min(second, alone[j].depth[i]);
        }
      }
      if (second < kFar && second - depth < 1e-6F) {  // two surfaces at the same depth: either may win
        ++ties;
        continue;
      }
      ASSERT_EQ(frame.label[i], label) << "pixel " << i;
      ASSERT_EQ(frame.depth[i], label == io::kLabelNone ? 0.0F : depth) << "pixel " << i;
      object_pixels += label >= io::kLabelFirstObject ? 1 : 0;
    }
    EXPECT_GT(object_pixels, 1000u);
      EXPECT_LT(ties, frame.depth.size() / 1000);
    if (walls) {
      EXPECT_GT(frame.wall_pixels, 1000u);
    }
  }
}

// With the noise on: a label exactly where there is depth, and the counts are the labels'.
TEST(SimScenes, LabelsAndCountsAgreeWithTheDepth) {
  const SceneLayout layout = some_layout(5, true);
  const MultiScene room = make_scene(layout, boxes_of(5), casters_of(5));
  const SceneFrame f = render_scene(room, scene_pose(layout, boxes_of(5), LayoutConfig{}, 5), qvga(true), 5);
  std::vector<std::size_t> visible(room.objects.size(), 0);
  std::size_t floor = 0, wall = 0;
  for (std::size_t i = 0; i < f.depth.size(); ++i) {
    ASSERT_EQ(f.depth[i] > 0.0F, f.label[i] != io::kLabelNone) << i;
    floor += f.label[i] == io::kLabelFloor ? 1 : 0;
    wall += f.label[i] == io::kLabelWall ? 1 : 0;
    if (f.label[i] >= io::kLabelFirstObject) ++visible.at(f.label[i] - io::kLabelFirstObject);
  }
  EXPECT_EQ(f.visible_pixels, visible);
  EXPECT_EQ(f.floor_pixels, floor);
  EXPECT_EQ(f.wall_pixels, wall);
  for (std::size_t j = 0; j < visible.size(); ++j) EXPECT_LE(f.visible_pixels[j], f.unoccluded_pixels[j]) << j;
}

// A person-sized box 2 m ahead hides part of a chair-sized one 1 m behind it; a third box off to
// the side is hidden by nothing; a toy far to the side is out of view. Noise on: the hidden one
// keeps fewer pixels than it has alone, the others all of theirs.
TEST(SimScenes, AnObjectBehindAnotherHasFewerVisiblePixels) {
  const auto& o = objects();
  MultiScene room;
  room.objects = {{o.pointers[0], o.boxes[0], {0.0, 2.0}, 0.2}, {o.pointers[1], o.boxes[1], {0.35, 3.0}, 0.7},
                  {o.pointers[5], o.boxes[5], {0.8, 2.5}, 0.0}, {o.pointers[4], o.boxes[4], {4.0, 1.0}, 0.0}};
  const Pose pose = look_at({0.0, 0.0, 1.0}, {0.0, 2.5, 0.6});
  const SensorConfig s = qvga(true);
  const SceneFrame f = render_scene(room, pose, s, 11);
  ASSERT_GT(f.unoccluded_pixels[1], 500u);
  EXPECT_GT(f.visible_pixels[1], f.unoccluded_pixels[1] / 10);
  EXPECT_LT(f.visible_pixels[1], f.unoccluded_pixels[1] * 9 / 10);
  EXPECT_EQ(f.visible_pixels[0], f.unoccluded_pixels[0]);
  EXPECT_EQ(f.visible_pixels[2], f.unoccluded_pixels[2]);
  EXPECT_EQ(f.unoccluded_pixels[3], 0u);  // out of view
  // Unoccluded: the pixels it has alone, and those the room gives it besides (the box off to the
  // side keeps a few silhouette pixels in the room, where the chair behind it stands at a similar
  // depth and hides the depth jump that drops them when it is alone).
  for (std::size_t j = 0; j < room.objects.size(); ++j) {
    MultiScene one;
    one.objects = {room.objects[j]};
    const SceneFrame alone = render_scene(one, pose, s, 11);
    std::size_t either = 0;
    for (std::size_t i = 0; i < f.label.size(); ++i)
      either += (alone.label[i] == io::kLabelFirstObject || f.label[i] == io::kLabelFirstObject + j) ? 1 : 0;
    EXPECT_EQ(f.unoccluded_pixels[j], either) << j;
  }
}

TEST(SimScenes, FootprintsNeverOverlapAndEveryPoseSeesThemInRange) {
  const LayoutConfig c;
  std::size_t beside = 0, behind = 0, close = 0, placed = 0;
  for (std::uint64_t seed = 1; seed <= 150; ++seed) {
    const SceneLayout layout = some_layout(seed, seed % 2 == 0);
    const std::vector<Box> boxes = boxes_of(seed);
    placed += layout.objects.size();
    for (std::size_t a = 0; a < layout.objects.size(); ++a) {
      const LayoutObject& oa = layout.objects[a];
      ASSERT_EQ(oa.footprint, footprint(boxes[oa.item], oa.yaw_rad, oa.position));
      for (std::size_t b = a + 1; b < layout.objects.size(); ++b)
        ASSERT_FALSE(quads_overlap(oa.footprint, layout.objects[b].footprint)) << "seed " << seed;
      if (oa.kind == PlacementKind::Free) continue;
      const double g = gap(oa.footprint, layout.objects[static_cast<std::size_t>(oa.relative_to)].footprint);
      EXPECT_GE(g, oa.gap_m - 1e-12);
      EXPECT_LE(g, oa.gap_m + 1e-6);  // the slide stops within a micrometre of the gap asked for
      (oa.kind == PlacementKind::Beside ? beside : behind) += 1;
      close += g <= c.max_beside_gap_m ? 1 : 0;
    }
    for (std::uint64_t k = 0; k < 3; ++k) {
      const Pose pose = scene_pose(layout, boxes, c, hash_combine(seed, k));
      const Eigen::Vector2d eye = pose.translation().head<2>();
      EXPECT_LE(eye.norm(), c.camera_offset_m + 1e-12);
      EXPECT_GE(pose.translation().z(), c.min_height_m);
      EXPECT_LE(pose.translation().z(), c.max_height_m);
      // The roll: the camera's x axis leaves the horizontal plane by at most max_roll_deg.
      EXPECT_LE(std::abs(std::asin(pose.linear().col(0).z())), c.max_roll_deg * std::numbers::pi / 180.0 + 1e-9);
      for (const LayoutObject& o : layout.objects) {
        EXPECT_GE(nearest_distance(o.footprint, eye), 0.5 - 1e-12) << "seed " << seed;   // sensor.md: 0.5 m ...
        EXPECT_LE(farthest_distance(o.footprint, eye), 4.0 + 1e-12) << "seed " << seed;  // ... to 4 m
      }
    }
  }
  // Every kind occurs, and many objects stand within 30 cm of another.
  EXPECT_GT(beside, placed / 6);
  EXPECT_GT(behind, placed / 10);  // fewer: a slide behind a far object often leaves the range
  EXPECT_GT(close, placed / 5);
}

// Placed behind another: hidden in part from the nominal camera in most rooms.
TEST(SimScenes, ObjectsPlacedBehindOthersAreOftenHidden) {
  std::size_t behind = 0, hidden = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const SceneLayout layout = some_layout(seed, false);
    const MultiScene room = make_scene(layout, boxes_of(seed), casters_of(seed));
    const SceneFrame f = render_scene(room, look_at({0.0, 0.0, 1.0}, {0.0, 2.0, 0.5}), qvga(false), seed);
    for (std::size_t j = 0; j < layout.objects.size(); ++j) {
      if (layout.objects[j].kind != PlacementKind::Behind || f.unoccluded_pixels[j] == 0) continue;
      ++behind;
      hidden += f.visible_pixels[j] < f.unoccluded_pixels[j] ? 1 : 0;
    }
  }
  ASSERT_GT(behind, 8u);
  EXPECT_GT(hidden, behind / 2);
}

// Every wall pixel lies on a wall's vertical plane between the floor and the wall's top, every
// object and camera on its room side, and every object between the camera and the back wall.
TEST(SimScenes, WallsAreVerticalAndBehindTheObjects) {
  const LayoutConfig c;
  std::size_t corners = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const SceneLayout layout = some_layout(seed, true);
    ASSERT_GE(layout.walls.size(), 1u);
    corners += layout.walls.size() == 2 ? 1 : 0;
    const Pose pose = scene_pose(layout, boxes_of(seed), c, seed);
    const Eigen::Vector2d eye = pose.translation().head<2>();
    for (const Wall& w : layout.walls) {
      EXPECT_GE(w.signed_distance(eye), c.wall_clearance_m);
      for (const LayoutObject& o : layout.objects)
        for (const auto& p : o.footprint) EXPECT_GE(w.signed_distance(p), 0.0) << "seed " << seed;
    }
    const Wall& back = layout.walls.front();
    for (const LayoutObject& o : layout.objects)
      for (const auto& p : o.footprint) EXPECT_LT(back.signed_distance(p), back.signed_distance(eye));
    const MultiScene room = make_scene(layout, boxes_of(seed), casters_of(seed));
    const SensorConfig s = qvga(false);
    const SceneFrame f = render_scene(room, pose, s, seed);
    const auto& k = s.intrinsics;
    std::size_t checked = 0;
    for (std::size_t i = 0; i < f.depth.size(); ++i) {
      if (f.label[i] != io::kLabelWall) continue;
      const double z = f.depth[i], u = static_cast<double>(i % static_cast<std::size_t>(k.width)),
                   v = static_cast<double>(i / static_cast<std::size_t>(k.width));
      const Eigen::Vector3d p = pose * Eigen::Vector3d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
      double nearest = 1e300;
      for (const Wall& w : layout.walls) nearest = std::min(nearest, std::abs(w.signed_distance(p.head<2>())));
      ASSERT_LT(nearest, 1e-5 * z) << "pixel " << i;  // float depth: relative rounding
      EXPECT_GE(p.z(), -1e-5);
      EXPECT_LE(p.z(), c.wall_height_m + 1e-5);
      ++checked;
    }
    EXPECT_GT(checked, 100u) << "seed " << seed;
  }
  EXPECT_GT(corners, 0u);
  EXPECT_LT(corners, 6u);
}

TEST(SimScenes, SameSeedSameFrame) {
  const SceneLayout a = some_layout(21, true), b = some_layout(21, true);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) EXPECT_EQ(a.objects[i].position, b.objects[i].position);
  const MultiScene room = make_scene(a, boxes_of(21), casters_of(21));
  const Pose pose = scene_pose(a, boxes_of(21), LayoutConfig{}, 4);
  EXPECT_TRUE(pose.isApprox(scene_pose(b, boxes_of(21), LayoutConfig{}, 4), 0.0));
  const SceneFrame f = render_scene(room, pose, qvga(true), 9), g = render_scene(room, pose, qvga(true), 9);
  EXPECT_EQ(f.depth, g.depth);
  EXPECT_EQ(f.label, g.label);
  EXPECT_EQ(f.unoccluded_pixels, g.unoccluded_pixels);
  const SceneFrame h = render_scene(room, pose, qvga(true), 10);
  EXPECT_NE(f.depth, h.depth);  // another seed, other noise
}

// One object at the origin, unturned: the room renderer gives the single-object renderer's frame.
TEST(SimScenes, OneObjectRendersAsTheSingleObjectRenderer) {
  const auto& o = objects();
  const Scene single{o.pointers[1], o.boxes[1], true, 0.0};
  MultiScene room;
  room.objects = {{o.pointers[1], o.boxes[1], {0.0, 0.0}, 0.0}};
  const Pose pose = look_at({0.9, -1.4, 1.2}, {0.0, 0.0, 0.45}, Eigen::Vector3d::UnitZ(), 0.05);
  const DepthFrame a = render(single, pose, qvga(true), 17);
  const SceneFrame b = render_scene(room, pose, qvga(true), 17);
  EXPECT_EQ(a.depth, b.depth);
  for (std::size_t i = 0; i < a.depth.size(); ++i) {
    const std::uint16_t expected = a.source[i] == PixelSource::Object  ? io::kLabelFirstObject
                                   : a.source[i] == PixelSource::Floor ? io::kLabelFloor
                                                                       : io::kLabelNone;
    ASSERT_EQ(b.label[i], expected) << i;
  }
}

TEST(SimScenes, BadInputIsRefused) {
  MultiScene room;
  room.objects.push_back({});  // no ray caster
  EXPECT_THROW(render_scene(room, Pose::Identity(), qvga(false), 1), InputError);
  room.objects.clear();
  room.walls.push_back({{1.0, 1.0}, {1.0, 1.0}, 2.5});  // no length
  EXPECT_THROW(render_scene(room, Pose::Identity(), qvga(false), 1), InputError);
  LayoutConfig c;
  c.beside_share = 0.8;
  c.behind_share = 0.5;
  EXPECT_THROW(layout_scene(boxes_of(1), c, 1), ConfigError);
  c = LayoutConfig{};
  c.camera_offset_m = 1.0;  // the camera could stand in an object's footprint
  EXPECT_THROW(layout_scene(boxes_of(1), c, 1), ConfigError);
}

}  // namespace
}  // namespace ironbag::sim
