#pragma once
// Small meshes for the simulator tests (header-only: each test program includes what it needs).
#include "ironbag/sim/mesh.hpp"

namespace ironbag::sim::test {

/// Axis-aligned box [min, max] as 12 outward-facing triangles.
inline Mesh box_mesh(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  Mesh m;
  for (int c = 0; c < 8; ++c)
    m.vertices.emplace_back((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
  const std::uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

/// A square of side `size` in the plane z = `z`, centred on the z axis.
inline Mesh wall_mesh(float z, float size) {
  Mesh m;
  const float h = size / 2;
  m.vertices = {{-h, -h, z}, {h, -h, z}, {h, h, z}, {-h, h, z}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

}  // namespace ironbag::sim::test
