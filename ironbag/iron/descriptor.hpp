#pragma once
// IRON descriptors (paper IV and V-B, docs/method.md §2): one per NDT cell with a well-defined
// normal and enough neighbours within r. Each descriptor is two D x A histograms side by side,
// of the angles between the normals and between a normal and the line to the neighbour, over
// distance rows; rows are normalised so each histogram sums to 1.
#include <memory>
#include <vector>

#include "ironbag/core/config.hpp"
#include "ironbag/core/types.hpp"
#include "ironbag/iron/cell_normals.hpp"
#include "ironbag/ndt/ndt_map.hpp"

namespace ironbag {

struct Descriptors {
  RowMatrixf values;           ///< rows = descriptors, cols = 2*D*A
  std::vector<int> cell;       ///< index into NdtMap::cells of each row
  int rows() const { return static_cast<int>(values.rows()); }
};

/// Computes descriptors. Keeps its buffers between calls; one instance per thread. Copies get
/// the same config and buffers of their own.
class IronExtractor {
 public:
  /// Throws ConfigError for bin counts or a radius out of range.
  explicit IronExtractor(IronConfig config = {});
  IronExtractor(const IronExtractor& other);
  IronExtractor& operator=(const IronExtractor& other);
  IronExtractor(IronExtractor&&) noexcept;
  IronExtractor& operator=(IronExtractor&&) noexcept;
  ~IronExtractor();

  /// The descriptors of `map` into `out` (reusing its storage). Throws InputError for clouds too
  /// wide or with too many cells for the neighbour search.
  void compute(const NdtMap& map, Descriptors& out);
  Descriptors compute(const NdtMap& map);
  const IronConfig& config() const { return config_; }

 private:
  struct Workspace;  // the buffers of compute() and the kernels it runs (descriptor.cpp)
  IronConfig config_;
  std::unique_ptr<Workspace> work_;
};

}  // namespace ironbag
