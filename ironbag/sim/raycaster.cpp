#include "ironbag/sim/raycaster.hpp"

#include <cstring>
#include <limits>

#include <embree3/rtcore.h>

#include "ironbag/core/error.hpp"

namespace ironbag::sim {
namespace {
constexpr float kTNear = 1e-5F;  // [m] skips the surface a ray starts on
constexpr unsigned kAllMask = 0xFFFFFFFFU;

void check(RTCDevice device, const char* what) {
  const RTCError code = rtcGetDeviceError(device);
  if (code != RTC_ERROR_NONE) throw Error(std::string("Embree: ") + what + " failed (code " + std::to_string(code) + ")");
}

RTCRay make_ray(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_far) {
  RTCRay ray{};
  ray.org_x = o.x(); ray.org_y = o.y(); ray.org_z = o.z();
  ray.dir_x = d.x(); ray.dir_y = d.y(); ray.dir_z = d.z();
  ray.tnear = kTNear;
  ray.tfar = t_far;
  ray.mask = kAllMask;
  return ray;
}
}  // namespace

struct Raycaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }
};

Raycaster::Raycaster(const Mesh& mesh) : impl_(std::make_unique<Impl>()) {
  if (mesh.triangles.empty()) throw InputError("Raycaster: mesh has no triangle");
  impl_->device = rtcNewDevice("verbose=0");
  if (impl_->device == nullptr) throw Error("Embree: cannot create a device");
  impl_->scene = rtcNewScene(impl_->device);
  RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh.vertices.size()));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), mesh.triangles.size()));
  check(impl_->device, "allocating the mesh buffers");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) std::memcpy(vertices + 3 * i, mesh.vertices[i].data(), 3 * sizeof(float));
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      if (mesh.triangles[i][k] >= mesh.vertices.size()) {
        rtcReleaseGeometry(geometry);
        throw InputError("Raycaster: triangle index out of range");
      }
      indices[3 * i + k] = mesh.triangles[i][k];
    }
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(impl_->scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(impl_->scene);
  check(impl_->device, "building the scene");
}

Raycaster::~Raycaster() = default;
Raycaster::Raycaster(Raycaster&&) noexcept = default;
Raycaster& Raycaster::operator=(Raycaster&&) noexcept = default;

RayHit Raycaster::intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray = make_ray(origin, direction, t_far);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  RayHit out;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
  out.hit = true;
  out.t = rh.ray.tfar;
  out.normal = Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  const float n = out.normal.norm();
  out.normal = n > 0.0F ? Eigen::Vector3f(out.normal / n) : Eigen::Vector3f::UnitZ();
  return out;
}

bool Raycaster::occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray = make_ray(origin, direction, t_far);
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar == -std::numeric_limits<float>::infinity();
}

}  // namespace ironbag::sim
