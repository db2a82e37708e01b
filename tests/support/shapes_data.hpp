#pragma once
// Small generated data sets of shape scans for end-to-end tests.
#include <vector>

#include "ironbag/sim/shapes.hpp"

namespace ironbag::test {

struct ShapeSet {
  std::vector<Cloud> clouds;
  std::vector<int> labels;
  std::vector<std::string> names;
};

/// `per_class` scans of each shape, label = position in `shapes`; seeds derive from `seed`.
ShapeSet make_shape_set(const std::vector<sim::Shape>& shapes, int per_class, std::uint64_t seed);

}  // namespace ironbag::test
