#include "support/shapes_data.hpp"

#include "ironbag/core/parallel.hpp"

namespace ironbag::test {

ShapeSet make_shape_set(const std::vector<sim::Shape>& shapes, int per_class, std::uint64_t seed) {
  ShapeSet set;
  for (std::size_t c = 0; c < shapes.size(); ++c) {
    set.names.push_back(sim::to_string(shapes[c]));
    for (int i = 0; i < per_class; ++i) {
      set.clouds.push_back(sim::scan_shape(shapes[c], mix64(seed ^ mix64(c * 100003 + static_cast<std::size_t>(i)))));
      set.labels.push_back(static_cast<int>(c));
    }
  }
  return set;
}

}  // namespace ironbag::test
