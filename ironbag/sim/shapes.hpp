#pragma once
// Generated test data that needs no 3D model: partial, noisy samples of simple shapes at random
// poses, as a depth camera would see them (only surface facing the viewpoint, some views cut).
// Used by the tests and by `ironbag dataset shapes`.
#include <cstdint>
#include <string>
#include <vector>

#include "ironbag/core/types.hpp"

namespace ironbag::sim {

enum class Shape { Box, Sphere, Cylinder, Cone, Torus, Table, Chair };
const std::vector<Shape>& all_shapes();
std::string to_string(Shape shape);
/// Throws InputError for an unknown name.
Shape shape_from_string(const std::string& name);

struct ShapeScanOptions {
  double noise_sigma_m = 0.004;   ///< Gaussian noise on every coordinate
  double spacing_m = 0.01;        ///< mean distance between surface samples
  double scale = 1.0;             ///< size multiplier (1: about 0.6-1.2 m objects)
  double cut_probability = 0.3;   ///< chance that a view keeps only part of the object
};

/// One partial scan of `shape`: surface points visible from a random viewpoint (a random
/// rotation of the object), with noise. Deterministic for a given seed.
Cloud scan_shape(Shape shape, std::uint64_t seed, const ShapeScanOptions& options = {});

}  // namespace ironbag::sim
