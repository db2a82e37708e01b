#include "ironbag/iron/detail/bins.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ironbag::detail {

namespace {
int table_cell(float c) { return std::min(static_cast<int>(c * AngleTable::kCells), AngleTable::kCells - 1); }
}  // namespace

std::vector<float> iron_cos_edges(int angle_bins) {
  const double width = (std::numbers::pi / 2 + kBinEpsilon) / angle_bins;
  std::vector<float> edges;
  for (int b = 1; b < angle_bins; ++b) edges.push_back(static_cast<float>(std::cos(b * width)));
  return edges;
}

AngleTable::AngleTable(const std::vector<float>& descending_edges) {
  edge.fill(-1.0f);
  above.fill(0);
  valid = true;
  for (const float e : descending_edges) {
    const int cell = table_cell(e);
    valid = valid && edge[cell] < 0.0f;
    edge[cell] = e;
    for (int k = 0; k < cell; ++k) ++above[k];
  }
}

int AngleTable::bin(float c) const {
  const int cell = table_cell(c);
  return above[cell] + (c <= edge[cell] ? 1 : 0);
}

}  // namespace ironbag::detail
