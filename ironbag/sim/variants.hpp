#pragma once
// Shape variety for training data: every catalog object rendered as several variants, each
// scaled on its own (an overall size and a per-axis aspect change) and every second one
// mirrored. A class of a few models then covers people and things of other sizes and
// proportions than the models', which is what a robot meets (docs/method.md §10).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "ironbag/sim/mesh.hpp"

namespace ironbag::sim {

struct ShapeVariation {
  int variants = 1;      ///< variants per object; 1: the model as placed, nothing else
  double scale = 0.1;    ///< overall size factor drawn log-uniformly in [1/(1+s), 1+s]
  double aspect = 0.1;   ///< each axis further scaled log-uniformly in [1/(1+a), 1+a]
  /// Throws InputError for variants < 1 or a scale or aspect outside [0, 1].
  void validate() const;
};

/// One variant: v' = diag(scale) v with x negated first when mirrored (world frame, z up).
struct VariantTransform {
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  bool mirrored = false;
};

/// The variants of one object: variant 0 is the model itself; variant k >= 1 is mirrored for odd
/// k, and its factors are drawn from (seed, k), so they do not depend on the other variants.
std::vector<VariantTransform> draw_variants(const ShapeVariation& variation, std::uint64_t seed);

/// `placed` (standing on z = 0, centred on the z axis) transformed by `t`; it still stands on
/// z = 0 centred on the z axis. A mirrored mesh's triangles keep their outward winding.
Mesh apply_variant(const Mesh& placed, const VariantTransform& t);

}  // namespace ironbag::sim
