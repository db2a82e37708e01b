#pragma once
// Basic value types shared by every module.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace ironbag {

/// A point in metres, sensor or world frame (the method never needs to know which).
using Point = Eigen::Vector3f;

/// A point cloud: points only, no colour or normals. Non-finite points may be present;
/// every stage skips them (organized depth clouds mark missing depth that way).
using Cloud = std::vector<Point, Eigen::aligned_allocator<Point>>;

/// Row-major float matrix: one descriptor / signature per row, contiguous rows.
using RowMatrixf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using VectorXf = Eigen::VectorXf;
using MatrixXd = Eigen::MatrixXd;
using VectorXd = Eigen::VectorXd;

}  // namespace ironbag
