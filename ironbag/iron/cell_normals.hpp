#pragma once
// The normal of an NDT cell and IRON's eigenvalue filter (paper IV: the eigenvector of the
// smallest eigenvalue is the surface normal, "with certain restrictions"; docs/method.md §2).
#include <Eigen/Core>

#include "ironbag/core/config.hpp"

namespace ironbag {

/// True when a cell passes the eigenvalue filter of docs/method.md §2 (l0/l1 <= 0.9,
/// l1/l2 >= 0.1 by default, from `config`); `normal` receives the unit eigenvector of the
/// smallest eigenvalue l0.
bool cell_normal(const Eigen::Matrix3d& covariance, const IronConfig& config, Eigen::Vector3d& normal);

}  // namespace ironbag
