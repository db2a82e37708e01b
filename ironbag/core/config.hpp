#pragma once
// Every parameter of IRON-BAG in one place. The config travels inside the trained model, so
// classification always uses the values the model was trained with.
// Two presets (preset_config): "paper" is the paper's exact method with its values (section
// VI-A): the weighted kNN on the signatures and the chi-squared outlier test. "default", the
// values a Config starts with, adds the shape features, a linear classifier and a rejection
// test calibrated on held-out training objects, which recognise objects never trained far
// better (docs/method.md §10). Every
// stage up to the signature is the paper's in both.
#include <cstdint>
#include <string>
#include <vector>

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

/// Global shape of the map (bag/shape.hpp): the size and spread that the bag of words throws
/// away. Used by the linear classifier.
struct ShapeConfig {
  bool enabled = true;       ///< paper: no (it classifies the signature alone)
  int max_pair_cells = 256;  ///< the pair histograms use at most this many cells: bounds their cost
  /// Also the upright features (bag/shape.hpp): height and vertical profile along "up", the
  /// scan's own when known (ClassifyOptions::up, TrainingSource::up), else the camera's -y.
  bool upright = true;
  /// Also the cell shapes (bag/shape.hpp): how many of the NDT cells, and of the cells of twice
  /// the size, are linear (a leg, a frame tube), planar (a panel, a seat) or scattered (a
  /// curved body, a bush), from their covariances' eigenvalues.
  bool cell_shapes = true;
};

/// The most copies ClassifierConfig::grid_copies allows (the translations of classify/copies.cpp).
inline constexpr int kMaxGridCopies = 5;
/// The most copies ClassifierConfig::cut_copies allows.
inline constexpr int kMaxCutCopies = 3;

/// The classifier on a scan's features.
struct ClassifierConfig {
  /// "knn": the paper's weighted kNN on the signatures (paper V-F, docs/method.md §7, KnnConfig).
  /// "linear": logistic regression on the Hellinger map of the signature and the shape
  /// features (classify/linear.hpp), which generalises to new objects of a class where the
  /// kNN answers with the training frames most like the query.
  std::string method = "linear";
  /// L2 penalty of "linear" on the standardised features, per training scan (the loss is a
  /// mean over the scans, so it need not change with their number; walk frames of one object
  /// are near copies, and a penalty per scan would otherwise shrink as they multiply). 1e-3
  /// was chosen by object-level cross-validation on the quick set (docs/evaluation.md).
  double l2 = 1e-3;
  int max_iterations = 1000;  ///< L-BFGS iterations at most
  double tolerance = 1e-5;    ///< converged when every gradient entry is below this fraction of its start
  /// "linear" only: a scan whose nearest training signature (Hellinger distance, any class) is
  /// closer than the recall distance takes that signature's class instead of the linear
  /// classifier's: it is taken for a training object seen again (docs/method.md §10). The
  /// recall distance is the quantile at `recall` of the training scans' distances to the nearest
  /// scan of another object of their class, so a new object comes that close for about this
  /// share of its scans. 0: off. 0.1 keeps the paper's Table I (scans of the training objects'
  /// own walks) at the cost of half a point on new objects (docs/studies.md).
  double recall = 0.1;
  /// "linear" only: the linear fit learns every training cloud this many times, each copy
  /// translated by a fixed fraction of a cell (the first by none, the second by half a cell
  /// along every axis, then the steps of classify/copies.hpp): the NDT grid cuts an object
  /// differently at every position, and a new object's scan is cut at a position of its own.
  /// The code book, the stored signatures, the rejection and the recall use the clouds as given.
  /// 1: off. 2 gains 1.2 points on new objects of the paper preset; 3 and 5 no more there, at up
  /// to twice the training time (docs/studies.md).
  int grid_copies = 2;
  /// "linear" only: the linear fit also learns this many copies of every training cloud with
  /// one side cut away, as an occluder beside the object or the image's edge cuts a scan: each
  /// copy keeps the points within a seeded 30-95% of the cloud's extent along the camera's x
  /// axis, measured from a seeded side (classify/copies.hpp). Like the grid copies, they stay
  /// out of the code book, the stored signatures, the rejection and the recall. 0: off. 1 gains
  /// 0.5-2.0 points on new objects of both presets, with two sets of objects held out
  /// (docs/studies.md).
  int cut_copies = 1;
  /// "linear" only, for training with background scans (train()'s `background`: things of no
  /// class, such as the furniture of data/beyond-catalog.tsv): the linear fit learns them as
  /// one more class, whose scans together weigh this share of an average class's scans. 0.25
  /// costs little on the known classes and refuses most such things (docs/studies.md).
  double background_weight = 0.25;
  /// A scan whose background probability is at least this is rejected as unknown (with
  /// rejection on); otherwise it takes the most probable known class. Rejection off: the
  /// background class is never the answer.
  double background_probability = 0.5;
  /// How many times the linear fit sees each training cloud: as given, then its grid and cut copies.
  int fitted_copies() const { return grid_copies + cut_copies; }
};

/// Weighted nearest neighbours (docs/method.md §7).
struct KnnConfig {
  int neighbours = 17;   ///< K_neigh; paper: 17
  double gamma = 2.0;    ///< gamma_neigh; paper: 2.0
};

/// Outlier rejection (docs/method.md §8).
struct OutlierConfig {
  /// "chi_squared": the paper's test (V-G): the class Gaussian of the training signatures and
  /// the chi-squared(K-1) quantile at p. "neighbour": the Hellinger distance to the
  /// neighbour_rank-th nearest training signature of the predicted class against a threshold
  /// calibrated leave object out (classify/novelty.hpp): the test then expects new objects of a
  /// known class, where the paper's Gaussians, fitted to the training frames, reject most.
  std::string method = "neighbour";
  /// k of "neighbour": the score is a local density, not one odd training frame. Small, since
  /// a class of few training scans must still have a near neighbourhood: 5 and 20 reject
  /// alike on the quick set, 20 of a class of 40 scans reaches across the class.
  int neighbour_rank = 5;
  /// "neighbour": the share of held-out training objects' scans the threshold accepts (the
  /// quantile of their leave-object-out scores). A trade-off the user chooses: eval prints the
  /// result at other values from the same classifications.
  double acceptance = 0.8;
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
  ShapeConfig shape;
  ClassifierConfig classifier;
  KnnConfig knn;
  OutlierConfig outlier;
  std::uint64_t seed = 1;  ///< every random draw of training derives from this

  /// Throws ConfigError naming the first field out of range.
  void validate() const;
  bool uses_linear() const { return classifier.method == "linear"; }
  bool uses_neighbour_rejection() const { return outlier.method == "neighbour"; }
};

/// "default" (= Config{}) or "paper" (the paper's exact method: kNN, chi-squared, no shape
/// features; the results of this library before the default changed, bit for bit). Throws
/// ConfigError for another name.
Config preset_config(const std::string& name);
/// The names preset_config knows.
const std::vector<std::string>& preset_names();

/// Config <-> JSON text. Fields missing from the JSON keep the values of `base` (or of the
/// preset the JSON names with a top-level "preset": "paper" key, which is read first); an
/// unknown key or a value of the wrong type throws ConfigError naming it (`origin` is put in
/// the message). config_to_json writes every field and no preset.
Config config_from_json(const std::string& json_text, const std::string& origin = "config",
                        const Config& base = Config{});
std::string config_to_json(const Config& config);

}  // namespace ironbag
