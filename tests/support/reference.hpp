#pragma once
// Slow, obvious reference implementations of the pipeline stages (style habit 9): each one is
// written straight from ../shared/docs/method.md in double precision, with no buffers, buckets
// or algebraic shortcuts, so that the fast paths of the library can be checked against them.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <map>
#include <vector>

#include "ironbag/core/config.hpp"
#include "ironbag/core/types.hpp"

namespace ironbag::test {

// ---- docs/method.md §1: NDT cell of a set of points ------------------------------------------------

struct ReferenceCell {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< divided by N
  int points = 0;
  std::size_t first_point = 0;  ///< input index of the first point of the cell
};

/// Mean and covariance (divided by N) of `points`, two-pass in double.
void mean_covariance(const std::vector<Eigen::Vector3d>& points, Eigen::Vector3d& mean, Eigen::Matrix3d& covariance);

/// Voxel index floor(coordinate / cell) of a point, computed in double.
Eigen::Vector3i voxel_index(const Point& p, double cell_size_m);

/// NDT cells of `cloud` by direct grouping: finite points only, at most `max_points` per cell (0 = all)
/// (the first in input order), cells with fewer than `min_points` dropped. Keyed by voxel.
std::map<std::array<int, 3>, ReferenceCell> reference_ndt(const Cloud& cloud, double cell_size_m, int min_points,
                                                          int max_points);

// ---- docs/method.md §2: IRON descriptor ----------------------------------------------------------

struct ReferenceSurfel {
  Eigen::Vector3d mean;
  Eigen::Vector3d normal;  ///< any sign
};

struct ReferenceIron {
  /// Descriptor (2*D*A values) of every surfel with at least min_neighbours neighbours,
  /// keyed by surfel position in the input.
  std::map<int, std::vector<double>> descriptors;
  /// Surfels one of whose neighbour pairs lies within `tie_tolerance` of a bin edge or of the
  /// radius: float and double arithmetic may legitimately bin them differently.
  std::vector<bool> near_tie;
  /// Smallest distance of any pair to a bin edge or to the radius, in units of d^2 [m^2] and
  /// of the angle [rad] respectively.
  double min_distance_margin = 1e300;
  double min_angle_margin = 1e300;
};

/// IRON descriptors of `surfels` by the formulas of docs/method.md §2, all pairs, acos() and floor().
ReferenceIron reference_iron(const std::vector<ReferenceSurfel>& surfels, const IronConfig& config,
                             double tie_tolerance = 1e-5);

// ---- docs/method.md §6: signature ----------------------------------------------------------------

/// Paper V-E evaluated directly in double: t_k = exp(-gamma |x - mu_k|^2) (shifted by the row's
/// smallest |x - mu|^2 only when `stable`), L1-normalised per descriptor, averaged.
Eigen::VectorXd reference_signature(const RowMatrixf& whitened, const RowMatrixf& codebook, double gamma,
                                    bool stable = false);

// ---- docs/method.md §7: nearest neighbours ---------------------------------------------------------

struct ReferenceNeighbour {
  int index;
  double distance;  ///< L2, not squared
};

/// The k nearest rows of `points` to `query` by a full sort on (distance, index), in double.
std::vector<ReferenceNeighbour> brute_force_knn(const RowMatrixf& points, const VectorXf& query, int k);

}  // namespace ironbag::test
