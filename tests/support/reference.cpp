#include "support/reference.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ironbag::test {

namespace {

// docs/method.md §2: every bin is floor(value * bins / (range + 1e-6)).
constexpr double kBinEpsilon = 1e-6;

// Angle between two directions folded into [0, pi/2] (docs/method.md §2: a > pi/2 -> pi - a).
double folded_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0);
  const double angle = std::acos(c);
  return angle > std::numbers::pi / 2 ? std::numbers::pi - angle : angle;
}

// Distance of `value` to the nearest interior bin edge of [0, range) cut into `bins`.
double edge_margin(double value, double range, int bins) {
  double margin = 1e300;
  for (int b = 1; b < bins; ++b) margin = std::min(margin, std::abs(value - b * (range + kBinEpsilon) / bins));
  return margin;
}

}  // namespace

void mean_covariance(const std::vector<Eigen::Vector3d>& points, Eigen::Vector3d& mean, Eigen::Matrix3d& covariance) {
  mean.setZero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  covariance.setZero();
  for (const auto& p : points) covariance += (p - mean) * (p - mean).transpose();
  covariance /= static_cast<double>(points.size());
}

Eigen::Vector3i voxel_index(const Point& p, double cell_size_m) {
  return Eigen::Vector3i(static_cast<int>(std::floor(static_cast<double>(p.x()) / cell_size_m)),
                         static_cast<int>(std::floor(static_cast<double>(p.y()) / cell_size_m)),
                         static_cast<int>(std::floor(static_cast<double>(p.z()) / cell_size_m)));
}

std::map<std::array<int, 3>, ReferenceCell> reference_ndt(const Cloud& cloud, double cell_size_m, int min_points,
                                                          int max_points) {
  std::map<std::array<int, 3>, std::vector<Eigen::Vector3d>> members;
  std::map<std::array<int, 3>, std::size_t> first;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud[i].allFinite()) continue;
    const Eigen::Vector3i v = voxel_index(cloud[i], cell_size_m);
    const std::array<int, 3> key{v.x(), v.y(), v.z()};
    auto& list = members[key];
    if (list.empty()) first[key] = i;
    if (max_points == 0 || static_cast<int>(list.size()) < max_points) list.push_back(cloud[i].cast<double>());
  }
  std::map<std::array<int, 3>, ReferenceCell> cells;
  for (const auto& [key, list] : members) {
    if (static_cast<int>(list.size()) < min_points) continue;
    ReferenceCell cell;
    mean_covariance(list, cell.mean, cell.covariance);
    cell.points = static_cast<int>(list.size());
    cell.first_point = first[key];
    cells[key] = cell;
  }
  return cells;
}

ReferenceIron reference_iron(const std::vector<ReferenceSurfel>& surfels, const IronConfig& config,
                             double tie_tolerance) {
  const int D = config.distance_bins, A = config.angle_bins, DA = D * A;
  const double r_sq = config.radius_m * config.radius_m;
  const double half_pi = std::numbers::pi / 2;
  ReferenceIron out;
  out.near_tie.assign(surfels.size(), false);
  for (std::size_t i = 0; i < surfels.size(); ++i) {
    std::vector<double> h1(static_cast<std::size_t>(DA), 0.0), h2(static_cast<std::size_t>(DA), 0.0);
    int neighbours = 0;
    for (std::size_t j = 0; j < surfels.size(); ++j) {
      if (j == i) continue;
      const Eigen::Vector3d diff = surfels[i].mean - surfels[j].mean;
      const double d_sq = diff.squaredNorm();
      const double radius_margin = std::abs(d_sq - r_sq);
      if (radius_margin < tie_tolerance) out.near_tie[i] = true;
      out.min_distance_margin = std::min(out.min_distance_margin, radius_margin);
      if (d_sq > r_sq || d_sq == 0.0) continue;  // a coincident cell has no direction
      ++neighbours;
      const int dbin = static_cast<int>(std::floor(d_sq * D / (r_sq + kBinEpsilon)));
      const double a1 = folded_angle(surfels[i].normal, surfels[j].normal);
      const double a2 = folded_angle(surfels[i].normal, diff);
      const int a1bin = static_cast<int>(std::floor(a1 * A / (half_pi + kBinEpsilon)));
      const int a2bin = static_cast<int>(std::floor(a2 * A / (half_pi + kBinEpsilon)));
      h1[static_cast<std::size_t>(dbin * A + a1bin)] += 1.0;
      h2[static_cast<std::size_t>(dbin * A + a2bin)] += 1.0;
      const double dm = edge_margin(d_sq, r_sq, D);
      const double am = std::min(edge_margin(a1, half_pi, A), edge_margin(a2, half_pi, A));
      out.min_distance_margin = std::min(out.min_distance_margin, dm);
      out.min_angle_margin = std::min(out.min_angle_margin, am);
      if (dm < tie_tolerance || am < tie_tolerance) out.near_tie[i] = true;
    }
    if (neighbours < config.min_neighbours) continue;
    // Row d of both histograms divided by F * n_d, F = rows with a neighbour.
    std::vector<double> n_d(static_cast<std::size_t>(D), 0.0);
    for (int d = 0; d < D; ++d)
      for (int a = 0; a < A; ++a) n_d[static_cast<std::size_t>(d)] += h1[static_cast<std::size_t>(d * A + a)];
    const double filled = static_cast<double>(std::count_if(n_d.begin(), n_d.end(), [](double v) { return v > 0.0; }));
    std::vector<double> descriptor(static_cast<std::size_t>(2 * DA), 0.0);
    for (int d = 0; d < D; ++d) {
      if (n_d[static_cast<std::size_t>(d)] == 0.0) continue;
      for (int a = 0; a < A; ++a) {
        const std::size_t k = static_cast<std::size_t>(d * A + a);
        descriptor[k] = h1[k] / (filled * n_d[static_cast<std::size_t>(d)]);
        descriptor[static_cast<std::size_t>(DA) + k] = h2[k] / (filled * n_d[static_cast<std::size_t>(d)]);
      }
    }
    out.descriptors[static_cast<int>(i)] = descriptor;
  }
  return out;
}

Eigen::VectorXd reference_signature(const RowMatrixf& whitened, const RowMatrixf& codebook, double gamma, bool stable) {
  const Eigen::Index K = codebook.rows();
  Eigen::VectorXd signature = Eigen::VectorXd::Zero(K);
  for (Eigen::Index r = 0; r < whitened.rows(); ++r) {
    Eigen::VectorXd d_sq(K);
    for (Eigen::Index k = 0; k < K; ++k)
      d_sq(k) = (whitened.row(r).cast<double>() - codebook.row(k).cast<double>()).squaredNorm();
    const double shift = stable ? d_sq.minCoeff() : 0.0;
    Eigen::VectorXd t(K);
    for (Eigen::Index k = 0; k < K; ++k) t(k) = std::exp(-gamma * (d_sq(k) - shift));
    signature += t / t.sum();
  }
  return signature / static_cast<double>(whitened.rows());
}

std::vector<ReferenceNeighbour> brute_force_knn(const RowMatrixf& points, const VectorXf& query, int k) {
  std::vector<ReferenceNeighbour> all;
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    all.push_back({static_cast<int>(i), (points.row(i).transpose().cast<double>() - query.cast<double>()).norm()});
  std::sort(all.begin(), all.end(), [](const ReferenceNeighbour& a, const ReferenceNeighbour& b) {
    return a.distance != b.distance ? a.distance < b.distance : a.index < b.index;
  });
  all.resize(std::min(all.size(), static_cast<std::size_t>(std::max(k, 0))));
  return all;
}

}  // namespace ironbag::test
