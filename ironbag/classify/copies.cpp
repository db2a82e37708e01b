#include "ironbag/classify/copies.hpp"

#include <algorithm>
#include <array>
#include <string>

#include "ironbag/core/config.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/core/random.hpp"

namespace ironbag {
namespace {

// In cells; the first row (no shift) is never read, so that a copy's number indexes its shift.
constexpr std::array<std::array<float, 3>, kMaxGridCopies> kGridShifts{
    {{0.0f, 0.0f, 0.0f}, {0.5f, 0.5f, 0.5f}, {0.25f, 0.75f, 0.5f}, {0.75f, 0.25f, 0.25f}, {0.5f, 0.25f, 0.75f}}};

}  // namespace

void grid_copy(const Cloud& cloud, int copy, double cell_m, Cloud& out) {
  if (copy < 1 || copy >= kMaxGridCopies) throw InputError("grid copy " + std::to_string(copy) + " does not exist");
  const auto& f = kGridShifts[static_cast<std::size_t>(copy)];
  const auto cell = static_cast<float>(cell_m);
  const Point shift(f[0] * cell, f[1] * cell, f[2] * cell);
  out.resize(cloud.size());
  for (std::size_t p = 0; p < cloud.size(); ++p) out[p] = cloud[p] + shift;
}

void cut_copy(const Cloud& cloud, std::uint64_t seed, std::size_t index, int copy, Cloud& out) {
  out.clear();
  if (cloud.empty()) return;
  float lo = cloud[0].x(), hi = lo;
  for (const Point& q : cloud) lo = std::min(lo, q.x()), hi = std::max(hi, q.x());
  const std::uint64_t stream = 2 * static_cast<std::uint64_t>(copy);
  const double keep = kCutKeepMin + (kCutKeepMax - kCutKeepMin) * uniform01(seed, index, stream);
  const auto reach = static_cast<float>(keep * static_cast<double>(hi - lo));
  const bool from_lower = uniform01(seed, index, stream + 1) < 0.5;
  for (const Point& q : cloud)
    if (from_lower ? q.x() <= lo + reach : q.x() >= hi - reach) out.push_back(q);
}

}  // namespace ironbag
