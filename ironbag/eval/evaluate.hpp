#pragma once
// Evaluation rounds (paper VI-D, Tables I and II): per round, split the known data
// set, train on the training part, classify the test part (and, with an unknown data set, all
// of its scans with outlier rejection on), and time every stage.
// Clouds are never cached: training reads each training scan once (train() computes its
// descriptors), classification reads each test scan again.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ironbag/classify/classifier.hpp"
#include "ironbag/classify/trainer.hpp"
#include "ironbag/core/config.hpp"
#include "ironbag/eval/confusion.hpp"
#include "ironbag/eval/split.hpp"
#include "ironbag/io/dataset.hpp"

namespace ironbag::eval {

inline constexpr std::size_t kStages = static_cast<std::size_t>(Stage::Count);

struct EvalOptions {
  Protocol protocol = Protocol::Random;
  int rounds = 10;                ///< paper: 10
  double train_fraction = 0.7;    ///< paper: 70% train, 30% test
  std::uint64_t seed = 1;         ///< drives the splits; training uses Config::seed
  int threads = 0;                ///< training and classification threads (0 = all cores)
  /// The first `timed_scans` test scans of every round are classified alone on the calling
  /// thread with per-stage timing (no other work runs meanwhile); the rest run in parallel
  /// untimed. 0 = time every test scan (then everything runs on one thread).
  std::size_t timed_scans = 300;
  std::size_t examples_per_row = 1;  ///< right and wrong examples kept per row (round 0) for the report
};

enum class EvalPhase { Training, Classifying };
struct EvalProgress {
  int round = 0, rounds = 0;
  EvalPhase phase = EvalPhase::Training;
  TrainProgress train;              ///< Training only
  std::size_t done = 0, total = 0;  ///< Classifying only: scans classified so far
};
using EvalProgressFn = std::function<void(const EvalProgress&)>;

/// Per-stage classification time measured on one thread (loading from disk excluded).
struct StageTimes {
  std::size_t samples = 0;
  std::array<double, kStages> mean_seconds{};
  double mean_total_seconds = 0;
};

struct RoundResult {
  int round = 0;
  ConfusionMatrix closed_set;  ///< see EvalResult::closed_set
  std::size_t train_scans = 0, test_scans = 0, unknown_scans = 0;  ///< train_scans: of the training data
  std::size_t train_objects = 0, test_objects = 0;
  TrainReport training;
  ConfusionMatrix confusion;
  ConfusionSummary summary;
  StageTimes timing;
  double classify_wall_seconds = 0;  ///< every test classification of the round, reading included
  /// With background data: its scans and objects in training and held out, and how the
  /// held-out ones were classified (rows of the background's classes, after the known ones;
  /// tested with rejection on only).
  std::size_t background_train_scans = 0, background_test_scans = 0;
  std::size_t background_train_objects = 0, background_test_objects = 0;
  ConfusionMatrix background;
};

/// One scan drawn in the report: its NDT cell means and what it was called.
struct ExampleScan {
  std::string path;
  int true_row = 0;
  int predicted = kFailed;  ///< known class, kRejected or kFailed
  int nearest_class = -1;
  std::vector<std::array<float, 3>> cell_means;
};

struct DatasetSummary {
  std::string root;
  std::vector<std::string> classes;
  std::vector<std::size_t> scans_per_class, objects_per_class;
};

struct MachineInfo {
  std::string cpu_model;
  unsigned hardware_threads = 0;
  int threads_used = 0;
};

/// How the scans of one object fared, summed over every round that tested it (which
/// objects lower the accuracy). Unknown objects count as right when rejected.
struct ObjectResult {
  int row = 0;                  ///< confusion-matrix row of its class (unknown classes after the known)
  std::string object;
  std::size_t scans = 0;        ///< classifications of its scans
  std::size_t right = 0;
  std::size_t failed = 0;       ///< scans that gave no descriptor
  std::vector<std::size_t> said;  ///< per confusion-matrix column: how often it was called that
  double accuracy() const { return scans ? static_cast<double>(right) / static_cast<double>(scans) : 0.0; }
};

/// Table II at another value of the rejection's parameter, from the same classifications (the
/// trade-off between rejecting unknowns and keeping knowns). The label before rejection does
/// not depend on it, so a scan is rejected exactly when its score exceeds the threshold there.
/// outlier.method "chi_squared": the parameter is outlier.p and the threshold the chi-squared
/// quantile at p. "neighbour": the parameter is outlier.acceptance and each round's threshold is
/// read off its model's leave-object-out quantiles (Model::rejection_quantiles).
struct RejectionPoint {
  double p = 0;              ///< outlier.p or outlier.acceptance
  double threshold = 0;      ///< the threshold (the mean over the rounds for "neighbour")
  ConfusionMatrix confusion;  ///< summed over the rounds
  ConfusionSummary summary;
};

/// The values of p of EvalResult::rejection_curve: 0.9, 0.99, ..., 1 - 1e-10, and the config's.
std::vector<double> rejection_curve_p(double config_p);
/// The values of outlier.acceptance of the curve ("neighbour"): 0.5, 0.6, 0.7, 0.75, 0.8,
/// 0.85, 0.9, 0.95, 0.99, and the config's.
std::vector<double> rejection_curve_acceptance(double config_acceptance);
/// The rejection threshold of `model` at parameter value `value` (see RejectionPoint): its own
/// threshold at the config's value.
double rejection_threshold_at(const Model& model, double value);
/// The parameter the rejection curve varies: "p" (chi_squared) or "acceptance" (neighbour),
/// and the config's value of it.
const char* rejection_parameter_name(const Config& config);
double rejection_parameter(const Config& config);

struct EvalResult {
  Config config;
  EvalOptions options;
  bool rejection = false;  ///< outlier rejection on (an unknown data set was given)
  DatasetSummary known, unknown;
  DatasetSummary train_data;  ///< evaluate's `train_data` (root empty when none was given)
  MachineInfo machine;
  std::vector<RoundResult> rounds;
  ConfusionMatrix confusion;  ///< summed over the rounds
  ConfusionSummary summary;   ///< of the summed matrix
  StageTimes timing;          ///< over every timed classification of every round
  std::vector<ExampleScan> examples;
  std::vector<ObjectResult> objects;  ///< every tested object, by row then name
  /// With rejection on: the summed Table II at every p of rejection_curve_p(config.outlier.p),
  /// in increasing p (the row at the config's p equals `confusion`). Empty without rejection.
  std::vector<RejectionPoint> rejection_curve;
  /// With rejection on: the known test scans' classifications without it (each scan's class
  /// before the rejection test, summed over the rounds), so one run gives the closed-set figures
  /// of the same models too. Empty without rejection (`confusion` is the closed set then).
  ConfusionMatrix closed_set;
  ConfusionSummary closed_set_summary;
  /// evaluate's `background` (root empty when none was given): its summary, and its held-out
  /// objects' classifications summed over the rounds (with rejection on; the summary's
  /// unknown_rejection is the share refused).
  DatasetSummary background_data;
  ConfusionMatrix background;
  ConfusionSummary background_summary;
  double seconds_total = 0;
};

/// Runs options.rounds rounds. `unknown` may be null (rejection off, as Table I); otherwise
/// rejection is on and its scans are classified every round (Table II). Throws InputError for
/// a data set the protocol cannot split, ConfigError for a bad config, IoError for unreadable
/// scans.
///
/// `train_data` (optional, object protocol only): the training objects' scans are taken from it
/// instead of `known`, matched by class and object name (e.g. the same catalog rendered with
/// shape variants), while the held-out objects are still tested on `known`'s scans. Its classes
/// must equal `known`'s and it must hold every object of `known` (InputError otherwise).
///
/// `background` (optional, classifier.method "linear"): things of no class (train()'s
/// `background`). Every round splits its objects as the object protocol does; the training
/// part trains as background, and with rejection on the held-out part is classified too
/// (EvalResult::background), kept apart from `unknown`'s figures.
EvalResult evaluate(const io::Dataset& known, const io::Dataset* unknown, const Config& config,
                    const EvalOptions& options, const EvalProgressFn& progress = {},
                    const io::Dataset* train_data = nullptr, const io::Dataset* background = nullptr);

/// CPU model (from /proc/cpuinfo when readable, else "unknown") and hardware threads.
MachineInfo machine_info(int threads_used);

}  // namespace ironbag::eval
