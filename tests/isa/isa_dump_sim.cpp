// The simulator's part of the instruction-set check (isa_dump.cpp has the classifier's): prints,
// as exact hexadecimal floats, the depth frames the virtual sensor renders (its edge dropout and
// disparity quantisation are dispatched loops), of one object and of a room of several objects
// with walls (multi_scene.hpp, the same loops), and the floor planes RANSAC finds in them (its
// per-point sigmas and scoring are too). The tests build it against the simulator with runtime
// dispatch, without it and without AVX-512, and require identical output: a data set must not
// depend on the machine that rendered it.
#include <cstdio>
#include <initializer_list>
#include <optional>
#include <vector>

#include "../sim/sim_meshes.hpp"
#include "ironbag/segment/floor.hpp"
#include "ironbag/sim/multi_scene.hpp"
#include "ironbag/sim/raycaster.hpp"
#include "ironbag/sim/scene.hpp"

int main() {
  using namespace ironbag;
  using namespace ironbag::sim;
  // A box standing on the floor and a thin slab across it: edges, a top, and floor all round.
  Mesh mesh = test::box_mesh({1.8F, -0.3F, 0.0F}, {2.4F, 0.2F, 0.9F});
  const Mesh slab = test::box_mesh({1.5F, 0.3F, 0.0F}, {1.6F, 0.9F, 0.45F});
  const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), slab.vertices.begin(), slab.vertices.end());
  for (auto t : slab.triangles) mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  const Raycaster raycaster(mesh);
  const Scene scene{&raycaster, bounding_box(mesh), true, 0.0};

  struct View {
    Eigen::Vector3d eye;
    double roll;
    bool vga;
  };
  const View views[] = {{{0.0, 0.0, 1.2}, 0.0, true}, {{0.6, -1.1, 0.8}, 0.1, true},
                        {{-0.8, 0.9, 1.6}, -0.05, false}, {{3.9, 1.4, 1.0}, 0.0, true}};
  std::uint64_t seed = 11;
  for (const View& view : views) {
    SensorConfig sensor;
    if (!view.vga) sensor.intrinsics = CameraIntrinsics::qvga();
    const Pose pose = look_at(view.eye, {2.0, 0.0, 0.4}, Eigen::Vector3d::UnitZ(), view.roll);
    const DepthFrame frame = render(scene, pose, sensor, ++seed);
    std::size_t lit = 0;
    for (std::size_t i = 0; i < frame.depth.size(); ++i) {
      if (frame.depth[i] <= 0.0F) continue;
      ++lit;
      std::printf("%zu %a %d\n", i, static_cast<double>(frame.depth[i]), static_cast<int>(frame.source[i]));
    }
    std::printf("frame %d x %d: %zu pixels with depth\n", frame.width, frame.height, lit);
    const Cloud cloud = back_project(frame.depth, frame.width, frame.height, sensor.intrinsics);
    const Eigen::Vector3d up = pose.linear().transpose() * Eigen::Vector3d::UnitZ();
    const DepthNoise sensor_noise = depth_noise(sensor);
    for (const DepthNoise* noise : std::initializer_list<const DepthNoise*>{&sensor_noise, nullptr}) {
      const FloorRemoval floor = find_floor(cloud, FloorRemovalConfig{}, noise, up, seed);
      std::printf("floor %d %a %a %a %a removed %zu kept %zu:", floor.found ? 1 : 0, floor.plane.normal.x(),
                  floor.plane.normal.y(), floor.plane.normal.z(), floor.plane.offset, floor.removed,
                  floor.kept.size());
      for (std::size_t k = 0; k < floor.kept.size(); k += 97) std::printf(" %u", floor.kept[k]);
      std::printf("\n");
    }
  }
  // A room: the box and the slab turned and moved, a tall box, and two walls at a corner.
  const Mesh tall = test::box_mesh({-0.25F, -0.2F, 0.0F}, {0.25F, 0.2F, 1.7F});
  const Raycaster tall_caster(tall);
  MultiScene room;
  room.objects = {{&raycaster, bounding_box(mesh), {-1.0, 0.4}, 0.6}, {&tall_caster, bounding_box(tall), {0.3, 2.6}, -0.3},
                  {&tall_caster, bounding_box(tall), {-0.2, 3.1}, 1.1}};
  room.walls = {{{3.0, 3.6}, {-2.0, 3.6}, 2.5}, {{-2.0, 3.6}, {-2.0, -1.0}, 2.5}};
  for (const bool vga : {true, false}) {
    SensorConfig sensor;
    if (!vga) sensor.intrinsics = CameraIntrinsics::qvga();
    const Pose pose = look_at({0.1, -0.2, 1.4}, {0.0, 2.5, 0.6}, Eigen::Vector3d::UnitZ(), 0.04);
    const SceneFrame frame = render_scene(room, pose, sensor, ++seed);
    for (std::size_t i = 0; i < frame.depth.size(); ++i)
      if (frame.depth[i] > 0.0F) std::printf("%zu %a %d\n", i, static_cast<double>(frame.depth[i]), frame.label[i]);
    std::printf("room %d x %d:", frame.width, frame.height);
    for (std::size_t j = 0; j < frame.visible_pixels.size(); ++j)
      std::printf(" %zu/%zu", frame.visible_pixels[j], frame.unoccluded_pixels[j]);
    std::printf(" floor %zu wall %zu\n", frame.floor_pixels, frame.wall_pixels);
  }
  return 0;
}
