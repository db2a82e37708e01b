#include "ironbag/sim/mesh.hpp"

#include <limits>

#include <assimp/Importer.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "ironbag/core/error.hpp"

namespace ironbag::sim {
namespace {
constexpr double kMinExtent = 1e-9;  // an axis flatter than this is not rescaled

constexpr unsigned kImportFlags = aiProcess_Triangulate | aiProcess_PreTransformVertices |
                                  aiProcess_SortByPType;  // (validation rejects the `l` lines of some OBJs)

void append_triangles(const aiMesh& in, Mesh& out) {
  const auto offset = static_cast<std::uint32_t>(out.vertices.size());
  for (unsigned i = 0; i < in.mNumVertices; ++i) {
    const aiVector3D& v = in.mVertices[i];
    out.vertices.emplace_back(v.x, v.y, v.z);
  }
  for (unsigned f = 0; f < in.mNumFaces; ++f) {
    const aiFace& face = in.mFaces[f];
    if (face.mNumIndices != 3) continue;  // lines and points carry no surface
    bool valid = true;
    for (unsigned k = 0; k < 3; ++k) valid = valid && face.mIndices[k] < in.mNumVertices;
    if (valid) out.triangles.push_back({offset + face.mIndices[0], offset + face.mIndices[1], offset + face.mIndices[2]});
  }
}

// The model's (x, y, z) after rotation, expressed in the world (z up) frame.
Eigen::Matrix3d up_axis_to_world(UpAxis up) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  if (up == UpAxis::Y) m << 1, 0, 0,   // width stays x
                            0, 0, -1,  // depth (model z) becomes -y: a right-handed frame
                            0, 1, 0;   // model y is up
  return m;
}

Eigen::Vector3d scale_factors(const Box& box, const Placement& p) {
  if (!p.size_m) return Eigen::Vector3d::Ones();
  const Eigen::Vector3d have = box.size();
  const Eigen::Vector3d& want = *p.size_m;
  if (p.keep_proportions) {
    const double s = have.z() > kMinExtent ? want.z() / have.z() : 1.0;
    return Eigen::Vector3d::Constant(s);
  }
  Eigen::Vector3d s;
  for (int a = 0; a < 3; ++a) s[a] = have[a] > kMinExtent ? want[a] / have[a] : 1.0;
  return s;
}
}  // namespace

Box bounding_box(const Mesh& mesh) {
  if (mesh.triangles.empty()) throw InputError("bounding_box: mesh has no triangle");
  Box box;
  box.min.setConstant(std::numeric_limits<double>::infinity());
  box.max.setConstant(-std::numeric_limits<double>::infinity());
  for (const auto& t : mesh.triangles)
    for (const auto i : t) {
      const Eigen::Vector3d v = mesh.vertices[i].cast<double>();
      box.min = box.min.cwiseMin(v);
      box.max = box.max.cwiseMax(v);
    }
  return box;
}

Mesh load_mesh(const std::string& path, Assimp::IOSystem* io) {
  Assimp::Importer importer;
  if (io != nullptr) importer.SetIOHandler(io);
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(path, kImportFlags);
  if (io != nullptr) importer.SetIOHandler(nullptr);  // the caller owns `io`; the scene stays
  std::string problem = scene == nullptr ? importer.GetErrorString() : "";
  Mesh mesh;
  if (scene != nullptr)
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) append_triangles(*scene->mMeshes[m], mesh);
  if (scene == nullptr) throw FormatError(path, "cannot read the mesh: " + problem);
  if (mesh.triangles.empty()) throw FormatError(path, "the mesh holds no triangle");
  return mesh;
}

UpAxis up_axis_from_string(const std::string& name) {
  if (name == "y") return UpAxis::Y;
  if (name == "z") return UpAxis::Z;
  throw InputError("up axis must be y or z, not '" + name + "'");
}

// sweethome3d-classes.md "Geometry": rotate, centre the bounding box, scale each axis to the
// catalog size; then z up and the bottom on the floor.
Mesh place(Mesh mesh, const Placement& placement) {
  const Eigen::Matrix3d to_world = up_axis_to_world(placement.up) * placement.rotation;
  for (auto& v : mesh.vertices) v = (to_world * v.cast<double>()).cast<float>();
  const Box box = bounding_box(mesh);
  const Eigen::Vector3d scale = scale_factors(box, placement);
  const Eigen::Vector3d anchor(box.centre().x(), box.centre().y(), box.min.z());
  for (auto& v : mesh.vertices) v = ((v.cast<double>() - anchor).cwiseProduct(scale)).cast<float>();
  return mesh;
}

}  // namespace ironbag::sim
