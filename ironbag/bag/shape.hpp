#pragma once
// Global shape of one NDT map: what the bag of words throws away (docs/method.md §10). A
// signature is a histogram of local surface structure and says nothing about how large the
// object is or how its surface is spread out; a person and a chair
// back share many local patches but not their height. These features restore that, from the
// cell means alone. The first ShapeFeatures::kInvariant are invariant to rotation and
// translation of the cloud: no sensor pose, floor or up direction is used.
//
// The invariant part, with m_i the means of the map's n cells, mu their mean, l1 >= l2 >= l3
// the eigenvalues of their covariance and e1..e3 its eigenvectors:
//   [0, 3)   sqrt(l1), sqrt(l2), sqrt(l3): spread along the principal axes [m]
//   [3, 6)   log of those + kLogFloorM (a flat or thin object keeps a finite value)
//   [6, 9)   extents along e1..e3: max - min of (m_i - mu) . e_k, plus the cell size [m]
//   [9, 12)  log of the extents
//   [12]     log n
//   [13, 24) D2 distribution: pairwise distances |m_i - m_j| in bins with edges
//            kPairEdgesM (the last bin is open), as fractions of the pairs
//   [24, 34) the same distances divided by the largest one, ten equal bins (size-free shape)
//   [34, 42) distances |m_i - mu| in bins with edges kRadialEdgesM (the last bin open)
//   [42]     descriptors / n: the share of cells IRON describes (flat, well sampled surfaces)
// The pair histograms use at most `max_pair_cells` cells, every ceil(n / max) -th one, so
// their cost is bounded (a VGA scan holds a few hundred cells).
//
// The upright part (ShapeConfig::upright; kUpright values after the invariant ones) measures
// along "up", gravity's opposite: the floor's normal (a frame, or a scan whose floor was removed),
// an IMU, or the camera's pose; without one, the camera's -y, as for a sensor mounted roughly
// level. What stands upright (a person) and what lies wide (a bike, a table top) differ there
// even at equal principal spreads. With h_i = up . (m_i - mu) the height of a cell over the
// centroid, H = max h - min h + the cell size, and s1 >= s2 the spreads (square roots of the
// eigenvalues) of the horizontal covariance (the plane normal to up):
//   [0, 2)   H [m], log H
//   [2, 4)   log(s1 + kLogFloorM), log(s2 + kLogFloorM)
//   [4]      log(H / (s1 + kLogFloorM)): tall or wide
//   [5]      -min h / H: how high the centroid sits
//   [6, 11)  the share of cells in each of kBands equal height bands from the lowest cell up
//   [11, 16) each band's horizontal RMS radius about its own centre / sqrt(s1^2 + s2^2)
// They are invariant to translation and to a turn about the vertical axis.
//
// The cell shapes (ShapeConfig::cell_shapes; kCellShapes values after the others): with
// l1 >= l2 >= l3 the eigenvalues of a cell's covariance, its linearity (l1 - l2) / l1, planarity
// (l2 - l3) / l1 and scattering l3 / l1 (they sum to 1). Each in kShapeBins equal bins of [0, 1],
// as fractions of the cells:
//   [0, 15)   the map's cells: linearity, planarity, scattering histograms
//   [15, 30)  the same of the cells of twice the edge, each the union of the map's cells in it
// A bag of words counts local patterns, not how much of an object is thin, flat or round; a
// bicycle and a person, a bin and a person, differ there. The coarse cells are aligned to the
// grid, as the map's, so these values are invariant to rotation and translation only up to how
// the grid cuts the surface.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "ironbag/core/config.hpp"
#include "ironbag/core/types.hpp"
#include "ironbag/ndt/ndt_map.hpp"

namespace ironbag {

struct ShapeFeatures {
  static constexpr int kInvariant = 43;  ///< the rotation-invariant values
  static constexpr int kBands = 5;
  static constexpr int kUpright = 6 + 2 * kBands;  ///< the upright values
  static constexpr int kShapeBins = 5;
  static constexpr int kCellShapes = 2 * 3 * kShapeBins;  ///< the cell shapes' values
  /// The number of values the extractor gives for `config`: kInvariant (+ kUpright when upright,
  /// + kCellShapes when cell_shapes).
  static int size(const ShapeConfig& config) {
    return kInvariant + (config.upright ? kUpright : 0) + (config.cell_shapes ? kCellShapes : 0);
  }
  static constexpr double kLogFloorM = 0.01;
  static constexpr std::array<double, 11> kPairEdgesM{0.0, 0.1, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0, 1.3, 1.7, 2.2};
  static constexpr int kRelativeBins = 10;
  static constexpr std::array<double, 8> kRadialEdgesM{0.0, 0.1, 0.2, 0.3, 0.45, 0.6, 0.8, 1.1};
};

/// Computes shape features; keeps its buffers between calls. One instance per thread.
class ShapeExtractor {
 public:
  explicit ShapeExtractor(ShapeConfig config = {}) : config_(config) {}
  /// The shape features of `map` (which gave `descriptors` IRON descriptors) into `out`
  /// (ShapeFeatures::size(config) values). A map with fewer than two cells gives all zeros.
  /// `up`: the direction of gravity's opposite in the cloud's frame (from the floor's normal, an
  /// IMU or the camera's pose), for the upright values; none: the camera's -y.
  void compute(const NdtMap& map, int descriptors, Eigen::Ref<VectorXf> out,
               const std::optional<Eigen::Vector3d>& up = std::nullopt);

 private:
  void pair_histograms(Eigen::Ref<VectorXf> out);
  void upright(const NdtMap& map, const Eigen::Vector3d& mu, const Eigen::Vector3d& up, Eigen::Ref<VectorXf> out) const;
  void cell_shapes(const NdtMap& map, Eigen::Ref<VectorXf> out);
  ShapeConfig config_;
  std::vector<std::uint32_t> coarse_;  // the map's cells in order of their coarse cell
  std::vector<float> x_, y_, z_;  // the strided cells' means, relative to their mean
  std::vector<float> sq_;         // every pair's squared distance
};

/// One call of ShapeExtractor::compute.
VectorXf shape_features(const NdtMap& map, int descriptors, const ShapeConfig& config,
                        const std::optional<Eigen::Vector3d>& up = std::nullopt);

}  // namespace ironbag
