#pragma once
// Whole depth frames (paper VI-E, docs/method.md §9): remove the floor, build the frame's NDT map
// once, split its cells into objects with DBSCAN on the cell means, and classify every object
// from its own cells, as a training scan's cells are (the model's NDT config, so the same grid).
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "ironbag/classify/classifier.hpp"
#include "ironbag/ndt/ndt_map.hpp"
#include "ironbag/segment/dbscan.hpp"
#include "ironbag/segment/floor.hpp"
#include "ironbag/segment/fragments.hpp"
#include "ironbag/segment/scene_config.hpp"
#include "ironbag/segment/stacking.hpp"

namespace ironbag {

/// The stages of a frame: the finite points, the floor and walls, the NDT map, DBSCAN, every object's
/// descriptors, the rest of every object's classification, and the objects' points and boxes.
enum class SceneStage { Prepare, Floor, Ndt, Clusters, Descriptors, Classify, Objects, Count };
const char* to_string(SceneStage stage);

/// One object of a frame: a DBSCAN cluster of NDT cells with at least min_object_cells cells.
struct SceneObject {
  int id = 0;                        ///< 0, 1, ... in order of the cluster's first cell
  /// The classification of the object's cells (label -1: unknown, rejected or without a
  /// descriptor; see `described`), with weights, d2, threshold and signature.
  Classification classification;
  bool described = false;            ///< its cells gave at least one IRON descriptor
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< mean of its points, camera frame [m]
  Eigen::Vector3d box_min = Eigen::Vector3d::Zero();   ///< axis-aligned box of its points, camera frame [m]
  Eigen::Vector3d box_max = Eigen::Vector3d::Zero();
  /// With a floor: the lowest and highest distance of its points above the floor plane [m].
  std::optional<std::array<double, 2>> height_above_floor_m;
  int cells = 0;
  std::vector<std::uint32_t> points;  ///< indices into the input cloud
};

struct SceneResult {
  static constexpr int kNotObject = -1;  ///< cluster of a floor, plane, noise or dropped point
  static constexpr int kUnknown = -1;    ///< label of a point of an object of no known class
  static constexpr int kBackground = -2; ///< label of a point that is not on an object
  std::vector<SceneObject> objects;
  std::optional<Plane> floor;          ///< when found (camera frame)
  std::vector<Plane> walls;            ///< walls removed (camera frame)
  std::size_t input_points = 0, finite_points = 0, floor_points = 0, wall_points = 0, cells = 0;
  std::vector<int> point_cluster;      ///< per input point: its object's id, or kNotObject
  std::vector<int> point_label;        ///< per input point: class index, kUnknown or kBackground
  std::array<double, static_cast<int>(SceneStage::Count)> seconds{};  ///< per-stage wall time
  double total_seconds() const;
};

/// The frame pipeline. Reused from frame to frame, it keeps every buffer, so a video's frames
/// cost no allocation after the first few.
///
/// Threading contract: not thread-safe (process() rewrites the pipeline's buffers and its
/// result); give each thread its own pipeline. Any number of pipelines may share one const Model
/// and process frames at once, each with the single-thread results (tests/test_threads.cpp, run
/// under ThreadSanitizer). The SceneResult a pipeline returns belongs to it: read it on the
/// pipeline's thread, or copy it, before the next process().
class ScenePipeline {
 public:
  /// `model` must outlive the pipeline. Throws ConfigError for a bad config.
  explicit ScenePipeline(const Model& model, SceneConfig config = {});
  /// Processes one frame: its points in any order, non-finite ones allowed (an organized frame
  /// keeps its layout: the per-point results are indexed like `frame`). The result stays valid
  /// until the next call.
  const SceneResult& process(const Cloud& frame);
  const SceneConfig& config() const { return config_; }
  const Model& model() const { return classifier_.model(); }
  /// The threshold the objects' scores are compared with: the model's quantile at
  /// config().acceptance when set (neighbour rejection), otherwise the model's own threshold.
  double threshold() const { return threshold_.value_or(model().threshold); }

 private:
  void prepare(const Cloud& frame);
  void remove_planes();
  void keep(const std::vector<std::uint32_t>& kept);
  void cluster();
  void tally_clusters();
  void classify_objects();
  void collect_points();
  bool described(const NdtCell& cell) const { return cell.points >= described_min_points_; }

  const SceneConfig config_;
  Classifier classifier_;
  int described_min_points_;            // the model's ndt.min_points_per_cell
  std::optional<double> threshold_;    // the objects' rejection threshold at config_.acceptance, if set
  NdtBuilder ndt_;
  PlaneFinder planes_;
  FloorRemoval floor_;
  WallRemoval walls_;
  Dbscan dbscan_;
  StackJoin stacking_;
  FragmentJoin fragments_;
  SceneResult result_;
  Cloud points_;                        // the finite points kept, then those off the floor
  std::vector<std::uint32_t> input_of_; // index in the frame of each of points_
  NdtMap map_, object_map_;
  std::vector<std::int32_t> cell_of_point_;
  std::vector<Eigen::Vector3d> means_;  // the cells DBSCAN clusters ...
  std::vector<std::int32_t> cell_of_mean_;  // ... and their index in map_
  Clusters mean_clusters_, clusters_;   // over means_, and over map_'s cells
  std::vector<int> cells_of_;           // per cluster of mean_clusters_: its described cells ...
  std::vector<double> top_;            // ... its highest cell mean above the floor ...
  std::vector<std::uint8_t> is_object_;  // ... and whether it is an object
  std::vector<int> object_of_cluster_;
  std::vector<Eigen::Vector3d> sums_;   // per object: the sum of its points
};

}  // namespace ironbag
