// Prints, as exact hexadecimal floats, every result of the dispatched hot loops (NDT moments,
// IRON histograms, signatures, kNN distances) for generated scans. The tests build this program
// three times, against the library with runtime dispatch (AVX-512 or AVX2 where the CPU has them),
// against a copy built with IRONBAG_NO_DISPATCH (baseline x86-64 only) and against one built with
// IRONBAG_NO_AVX512 (AVX2 at most), and require identical output: results must not depend on the
// instruction set the loader chose (ironbag/core/simd.hpp).
#include <cmath>
#include <cstdio>
#include <vector>

#include "ironbag/bag/signature.hpp"
#include "ironbag/bag/standardise.hpp"
#include "ironbag/classify/neighbour_index.hpp"
#include "ironbag/iron/descriptor.hpp"
#include "ironbag/iron/detail/bins.hpp"
#include "ironbag/ndt/ndt_map.hpp"
#include "ironbag/sim/shapes.hpp"

int main() {
  using namespace ironbag;
  NdtBuilder ndt;
  IronExtractor iron;
  std::vector<RowMatrixf> all;
  int seed = 0;
  for (sim::Shape shape : sim::all_shapes())
    for (int view = 0; view < 3; ++view) {
      const NdtMap map = ndt.build(sim::scan_shape(shape, static_cast<std::uint64_t>(++seed)));
      for (const NdtCell& c : map.cells) {
        std::printf("cell %d", c.points);
        for (int k = 0; k < 3; ++k) std::printf(" %a", c.mean(k));
        for (int k = 0; k < 9; ++k) std::printf(" %a", c.covariance(k));
        std::printf("\n");
      }
      Descriptors d = iron.compute(map);
      for (Eigen::Index r = 0; r < d.values.rows(); ++r) {
        std::printf("iron %d", d.cell[static_cast<std::size_t>(r)]);
        for (Eigen::Index k = 0; k < d.values.cols(); ++k) std::printf(" %a", static_cast<double>(d.values(r, k)));
        std::printf("\n");
      }
      if (d.values.rows() == 0) continue;
      standardise_rows(d.values);
      all.push_back(d.values);
    }
  // Cosines exactly on the angle bin edges and one float step to either side (the IRON kernels
  // bin them by table or by comparisons): cell 0 with normal z, and a cell 0.1 m away for each
  // probe whose normal's z is the probe. Planar cells: covariance 1e-4 (I - n n^T) + 1e-8 n n^T.
  {
    auto planar = [](const Eigen::Vector3d& mean, const Eigen::Vector3d& n) {
      NdtCell c;
      c.mean = mean;
      c.covariance = 1e-4 * (Eigen::Matrix3d::Identity() - n * n.transpose()) + 1e-8 * n * n.transpose();
      c.points = 50;
      return c;
    };
    NdtMap map;
    map.cell_size_m = 0.05;
    map.cells.push_back(planar(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()));
    int probe = 0;
    for (const float e : detail::iron_cos_edges(iron.config().angle_bins))
      for (const float to : {0.0f, -1.0f, 2.0f}) {
        const double z = to < 0.0f ? e : std::nextafter(e, to);
        const double a = 0.3 * probe++;
        map.cells.push_back(planar(Eigen::Vector3d(0.1 * std::cos(a), 0.1 * std::sin(a), 0.0),
                                   Eigen::Vector3d(std::sqrt(1.0 - z * z), 0.0, z)));
      }
    const Descriptors d = iron.compute(map);
    for (Eigen::Index r = 0; r < d.values.rows(); ++r) {
      std::printf("edge %d", d.cell[static_cast<std::size_t>(r)]);
      for (Eigen::Index k = 0; k < d.values.cols(); ++k) std::printf(" %a", static_cast<double>(d.values(r, k)));
      std::printf("\n");
    }
  }
  // A code book of 50 words (not a multiple of the 8 vector lanes) taken from the descriptors.
  const RowMatrixf& first = all.front();
  RowMatrixf codebook(50, first.cols());
  for (Eigen::Index k = 0; k < 50; ++k) codebook.row(k) = all[static_cast<std::size_t>(k) % all.size()].row(k % 7);
  SignatureEncoder encoder(codebook, SignatureConfig{0.01});
  RowMatrixf signatures(static_cast<Eigen::Index>(all.size()), 50);
  for (std::size_t s = 0; s < all.size(); ++s) {
    signatures.row(static_cast<Eigen::Index>(s)) = encoder.encode(all[s]).transpose();
    std::printf("signature");
    for (Eigen::Index k = 0; k < 50; ++k) std::printf(" %a", static_cast<double>(signatures(static_cast<Eigen::Index>(s), k)));
    std::printf("\n");
  }
  for (IndexKind kind : {IndexKind::Scan, IndexKind::KdTree}) {
    const auto index = make_index(signatures, kind);
    Neighbours out;
    for (Eigen::Index s = 0; s < signatures.rows(); ++s) {
      index->query(signatures.row(s).transpose(), 5, out);
      std::printf("knn");
      for (std::size_t j = 0; j < out.index.size(); ++j) std::printf(" %d:%a", out.index[j], static_cast<double>(out.distance[j]));
      std::printf("\n");
    }
  }
  return 0;
}
