#pragma once
// Ray casting against one triangle mesh with Embree 3.
// Threading contract: construction is not thread-safe with respect to the object; once built,
// intersect() and occluded() may be called from any number of threads at once.
#include <memory>

#include <Eigen/Core>

#include "ironbag/sim/mesh.hpp"

namespace ironbag::sim {

struct RayHit {
  bool hit = false;
  float t = 0.0F;              ///< ray parameter of the hit (distance in units of |direction|)
  Eigen::Vector3f normal;      ///< geometric normal of the hit triangle, unit length
};

class Raycaster {
 public:
  /// Builds the BVH of `mesh`. Throws InputError for an empty mesh, Error when Embree fails.
  explicit Raycaster(const Mesh& mesh);
  ~Raycaster();
  Raycaster(const Raycaster&) = delete;
  Raycaster& operator=(const Raycaster&) = delete;
  Raycaster(Raycaster&&) noexcept;
  Raycaster& operator=(Raycaster&&) noexcept;

  /// Nearest hit of origin + t direction with t in (0, t_far).
  RayHit intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_far) const;
  /// True when anything lies on origin + t direction, t in (0, t_far).
  bool occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_far) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ironbag::sim
