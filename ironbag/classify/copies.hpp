#pragma once
// The copies of a training cloud that the linear classifier learns besides the cloud itself
// (docs/method.md §10): translated by a fraction of an NDT cell (ClassifierConfig::grid_copies),
// and with one side cut away as an occluder beside the object or the image's edge cuts a scan
// (ClassifierConfig::cut_copies).
#include <cstddef>
#include <cstdint>

#include "ironbag/core/types.hpp"

namespace ironbag {

/// Grid copy `copy` (1 .. kMaxGridCopies-1): `cloud` translated by a fixed fraction of a cell of
/// `cell_m` metres along every axis: half a cell for the first (where the grid cuts farthest
/// from the cloud as given), then steps of a quarter and three quarters. Copy 0 is the cloud.
void grid_copy(const Cloud& cloud, int copy, double cell_m, Cloud& out);

/// The share of the x extent a cut copy keeps is uniform in [kCutKeepMin, kCutKeepMax]: a room's
/// objects are often more than half hidden, and 0.3 gained over 0.5 and 0.7 on new objects
/// (docs/studies.md); above 95%, the cut hardly changes the cells.
inline constexpr double kCutKeepMin = 0.3, kCutKeepMax = 0.95;

/// Cut copy `copy` (0-based) of cloud number `index` of a training set: the points of `cloud`
/// within a share of its extent along the camera's x axis (left-right in the image), measured
/// from its lower or its upper end. Share and end are drawn from (seed, index, copy), so the
/// copy is the same in every run and with any number of threads. The points keep their order.
void cut_copy(const Cloud& cloud, std::uint64_t seed, std::size_t index, int copy, Cloud& out);

}  // namespace ironbag
