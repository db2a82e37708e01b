#pragma once
// Every parameter of IRON-BAG in one place, with the paper's values (section VI-A) as defaults.
// The config travels inside the trained model, so classification always uses the values the
// model was trained with.
#include <cstdint>
#include <string>

namespace ironbag {

/// NDT map construction (docs/method.md §1).
struct NdtConfig {
  double cell_size_m = 0.05;        ///< edge of a voxel [m]; paper: 5 cm
  int min_points_per_cell = 5;      ///< cells with fewer points are dropped (IRON reference: 5)
  /// 0 = no cap: every point counts (the paper). N > 0 ignores a cell's points after its first N
  /// (the IRON reference keeps 100). The first N of a depth image are its top rows within the
  /// cell, so a cap that binds describes a strip of the cell, not the cell (docs/evaluation.md).
  int max_points_per_cell = 0;
  double subsample_fraction = 1.0;  ///< keep this fraction of the points first (1 = all; reference: 0.2)
  double max_range_m = 0.0;         ///< drop points farther than this from the origin (0 = off; reference: 5 m)
};

/// Most bins of one IRON histogram (distance_bins * angle_bins): IRON packs a pair's three bins
/// into one 32-bit word, 10 bits each (iron/descriptor.cpp). The paper uses 3 * 8 = 24.
inline constexpr int kMaxIronHistogramBins = 1024;

/// IRON descriptor (docs/method.md §2).
struct IronConfig {
  double radius_m = 0.5;                ///< neighbourhood radius [m]; paper: 0.5 m
  int distance_bins = 3;                ///< D; paper: 3
  int angle_bins = 8;                   ///< A; paper: 8
  int min_neighbours = 5;               ///< cells with fewer neighbours get no descriptor
  double max_planarity_ratio = 0.9;     ///< drop cell when l0/l1 above this (nearly spherical)
  double min_linearity_ratio = 0.1;     ///< drop cell when l1/l2 below this (needle-like)
  int dimension() const { return 2 * distance_bins * angle_bins; }
};

/// PCA whitening (docs/method.md §4). Directions whose eigenvalue is below
/// `relative_eigenvalue_floor` times the largest are dropped (they are the null directions
/// that standardisation creates); the others are scaled by (L + epsilon)^(-1/2).
struct WhiteningConfig {
  double relative_eigenvalue_floor = 1e-6;
  /// Regularisation of the kept eigenvalues, as Coates et al. (the paper's [9]) whiten: a
  /// direction of variance L comes out with variance L / (L + epsilon), so directions far
  /// below epsilon (mostly noise) are damped instead of blown up to unit variance. 0 is the
  /// exact L^(-1/2) of the paper's formula. A standardised descriptor has squared length equal
  /// to its dimension, so the eigenvalues average at most about 1 whatever the data, and
  /// epsilon needs no rescaling. The choice of 0.3: docs/evaluation.md, "Parameter studies".
  double epsilon = 0.3;
};

/// Code book (docs/method.md §5).
struct CodebookConfig {
  int words = 50;                    ///< K; paper: 50
  int seed_factor = 100;             ///< draw seed_factor*K seeds, thin to K (paper V-D)
  int max_iterations = 1000;         ///< paper: "until convergence"; this only bounds it
  double tolerance = 1e-4;           ///< converged when under this fraction of descriptors change word
  long long max_descriptors = 300000;///< K-means runs on at most this many descriptors, drawn at
                                     ///< random (0 = all). Whitening always uses all of them.
};

/// Signature (docs/method.md §6).
struct SignatureConfig {
  double gamma = 0.01;  ///< gamma_sig; paper: 0.01
};

/// Weighted nearest neighbours (docs/method.md §7).
struct KnnConfig {
  int neighbours = 17;   ///< K_neigh; paper: 17
  double gamma = 2.0;    ///< gamma_neigh; paper: 2.0
};

/// Outlier rejection (docs/method.md §8).
struct OutlierConfig {
  double p = 0.999;                          ///< chi-squared quantile; paper: 0.999
  double relative_eigenvalue_floor = 1e-9;   ///< pseudo-inverse cut for the class covariance
  /// Shrinkage of each class covariance toward a multiple of the identity (on the sum-zero
  /// subspace): Sigma' = (1 - a) Sigma + a (tr Sigma / (K-1)) P. 0 (default) is the paper's
  /// plain covariance; a value in (0, 1] fixes a; -1 picks a by Ledoit-Wolf from the data.
  /// With few scans per class the plain covariance inflates d^2 of known scans; shrinkage
  /// accepts more of them but also rejects fewer unknowns (docs/evaluation.md).
  double shrinkage = 0.0;
};

struct Config {
  NdtConfig ndt;
  IronConfig iron;
  WhiteningConfig whitening;
  CodebookConfig codebook;
  SignatureConfig signature;
  KnnConfig knn;
  OutlierConfig outlier;
  std::uint64_t seed = 1;  ///< every random draw of training derives from this

  /// Throws ConfigError naming the first field out of range.
  void validate() const;
};

/// Config <-> JSON text. Fields missing from the JSON keep their defaults; an unknown key or
/// a value of the wrong type throws ConfigError naming it (`origin` is put in the message).
Config config_from_json(const std::string& json_text, const std::string& origin = "config");
std::string config_to_json(const Config& config);

}  // namespace ironbag
