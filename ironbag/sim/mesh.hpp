#pragma once
// A triangle mesh loaded through assimp (OBJ with MTL, PLY, STL, OFF, glTF, 3DS, ... whatever
// assimp reads), and its placement in the world: scaled to a size in metres, standing on the
// floor z = 0, centred on the z axis.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace Assimp {
class IOSystem;
}

namespace ironbag::sim {

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< indices into vertices
};

/// Axis-aligned box.
struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
  Eigen::Vector3d size() const { return max - min; }
  Eigen::Vector3d centre() const { return 0.5 * (min + max); }
};

/// Bounding box of the vertices that triangles use (some OBJs carry unused vertices far away:
/// sweethome3d-classes.md). Throws InputError for a mesh without triangles.
Box bounding_box(const Mesh& mesh);

/// Reads a mesh file with assimp: every face triangulated, node transforms applied, lines and
/// points dropped. `io` (optional) serves the file and its companions (MTL) from elsewhere
/// than the file system, e.g. a zip archive. Throws FormatError naming the file when assimp
/// cannot read it or it holds no triangle.
Mesh load_mesh(const std::string& path, Assimp::IOSystem* io = nullptr);

enum class UpAxis { Y, Z };
/// Throws InputError unless `name` is "y" or "z".
UpAxis up_axis_from_string(const std::string& name);

/// How a model is put into the world (sweethome3d-classes.md "Geometry").
struct Placement {
  UpAxis up = UpAxis::Y;
  /// Applied first as v' = M v (a catalog's model_rotation), before the up axis is resolved.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  /// Target size [m]: width (x), depth (horizontal, the other axis), height (up). Unset: the
  /// model's units are taken as metres.
  std::optional<Eigen::Vector3d> size_m;
  /// false: each axis is fitted on its own, as Sweet Home 3D does (exact catalog size);
  /// true: one scale factor, the height is fitted and proportions kept.
  bool keep_proportions = false;
};

/// Transforms `mesh` into the world frame (z up, metres): rotation, up axis, scale, then the
/// bounding box centred on x = y = 0 with its bottom on z = 0.
Mesh place(Mesh mesh, const Placement& placement);

}  // namespace ironbag::sim
