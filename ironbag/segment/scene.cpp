#include "ironbag/segment/scene.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include "ironbag/core/error.hpp"
#include "ironbag/core/random.hpp"

namespace ironbag {
namespace {

using Clock = std::chrono::steady_clock;

// Adds the time since the last mark to a stage's slot.
class StageClock {
 public:
  explicit StageClock(SceneResult& result) : result_(result), last_(Clock::now()) {}
  void mark(SceneStage stage) {
    const auto now = Clock::now();
    result_.seconds[static_cast<std::size_t>(stage)] += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }
  void restart() { last_ = Clock::now(); }

 private:
  SceneResult& result_;
  Clock::time_point last_;
};

}  // namespace

const char* to_string(SceneStage stage) {
  switch (stage) {
    case SceneStage::Prepare: return "prepare";
    case SceneStage::Floor: return "floor";
    case SceneStage::Ndt: return "ndt_map";
    case SceneStage::Clusters: return "dbscan";
    case SceneStage::Descriptors: return "descriptors";
    case SceneStage::Classify: return "classify";
    case SceneStage::Objects: return "objects";
    case SceneStage::Count: break;
  }
  return "?";
}

double SceneResult::total_seconds() const { return std::accumulate(seconds.begin(), seconds.end(), 0.0); }

namespace {

// The frame's grid: the model's, keeping the cells DBSCAN needs as well as those it describes.
NdtConfig frame_grid(NdtConfig ndt, const SceneConfig& config) {
  ndt.min_points_per_cell = std::min(ndt.min_points_per_cell, config.cluster_min_points_per_cell);
  return ndt;
}

}  // namespace

ScenePipeline::ScenePipeline(const Model& model, SceneConfig config)
    : config_((config.validate(), config)),
      classifier_(model),
      described_min_points_(model.config.ndt.min_points_per_cell),
      ndt_(frame_grid(model.config.ndt, config_)),
      dbscan_(config_.dbscan),
      stacking_(config_.stacking),
      fragments_(config_.fragments) {
  if (config_.acceptance && model.config.uses_neighbour_rejection() && model.rejection_quantiles.size() >= 2)
    threshold_ = quantile_from_table(model.rejection_quantiles, *config_.acceptance);
}

const SceneResult& ScenePipeline::process(const Cloud& frame) {
  result_.seconds.fill(0.0);
  StageClock clock(result_);
  prepare(frame);
  clock.mark(SceneStage::Prepare);
  remove_planes();
  clock.mark(SceneStage::Floor);
  ndt_.build(points_, map_);
  ndt_.point_cells(cell_of_point_);
  result_.cells = 0;
  for (const NdtCell& cell : map_.cells) result_.cells += described(cell) ? 1 : 0;
  clock.mark(SceneStage::Ndt);
  cluster();
  clock.mark(SceneStage::Clusters);
  classify_objects();  // times its descriptors and the rest of the classification itself
  clock.restart();
  collect_points();
  clock.mark(SceneStage::Objects);
  return result_;
}

// The finite points within range, with their index in the frame; every point starts as background.
void ScenePipeline::prepare(const Cloud& frame) {
  const std::size_t n = frame.size();
  if (n > std::numeric_limits<std::uint32_t>::max()) throw InputError("a frame of more than 2^32 points");
  result_.input_points = n;
  result_.objects.clear();
  result_.floor.reset();
  result_.walls.clear();
  result_.floor_points = 0;
  result_.wall_points = 0;
  result_.point_cluster.assign(n, SceneResult::kNotObject);
  result_.point_label.assign(n, SceneResult::kBackground);
  points_.clear();
  input_of_.clear();
  const double range_sq = config_.max_range_m * config_.max_range_m;
  for (std::size_t i = 0; i < n; ++i) {
    const Point& p = frame[i];
    if (!(std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()))) continue;
    if (config_.max_range_m > 0.0 && p.cast<double>().squaredNorm() > range_sq) continue;
    points_.push_back(p);
    input_of_.push_back(static_cast<std::uint32_t>(i));
  }
  result_.finite_points = points_.size();
}

// The floor's inliers leave points_ (docs/method.md §9: the paper removes the ground plane first),
// then the walls'.
void ScenePipeline::remove_planes() {
  const DepthNoise* noise = config_.noise_model ? &config_.noise : nullptr;
  if (config_.remove_floor) {
    std::optional<Eigen::Vector3d> up;
    const FloorRemovalConfig search = floor_search(config_, up);
    planes_.find_floor(points_, search, noise, up, config_.seed, floor_);
    if (floor_.found) {
      result_.floor = floor_.plane;
      result_.floor_points = floor_.removed;
      keep(floor_.kept);
    }
  }
  if (!config_.walls.enabled || config_.walls.max_walls == 0) return;
  std::optional<Eigen::Vector3d> up = config_.up;
  if (result_.floor) up = result_.floor->normal;
  if (!up) return;  // walls are vertical: without "up" there is no telling them from objects
  planes_.find_walls(points_, config_.floor, config_.walls, noise, *up, hash_combine(config_.seed, 1), walls_);
  if (walls_.walls.empty()) return;
  result_.walls = walls_.walls;
  result_.wall_points = walls_.removed;
  keep(walls_.kept);
}

// Keeps the points listed in `kept` (increasing: compaction in place).
void ScenePipeline::keep(const std::vector<std::uint32_t>& kept) {
  std::size_t n = 0;
  for (const std::uint32_t k : kept) {
    points_[n] = points_[k];
    input_of_[n] = input_of_[k];
    ++n;
  }
  points_.resize(n);
  input_of_.resize(n);
}

// DBSCAN on the means of every cell of the frame's grid (those with fewer points than the model's
// cells too, config_.cluster_min_points_per_cell), the stacked parts and the fragments joined;
// clusters of at least min_object_cells described cells become objects.
void ScenePipeline::cluster() {
  // A sparse cell less than min_object_height_m above the floor is the floor's own noise, which
  // the RANSAC's inlier distance left: kept, it would join objects to it.
  means_.clear();
  cell_of_mean_.clear();
  for (std::size_t c = 0; c < map_.cells.size(); ++c) {
    const NdtCell& cell = map_.cells[c];
    if (!described(cell) && result_.floor && result_.floor->distance(cell.mean) < config_.min_object_height_m) continue;
    means_.push_back(cell.mean);
    cell_of_mean_.push_back(static_cast<std::int32_t>(c));
  }
  dbscan_.run(means_, mean_clusters_);
  if (result_.floor) stacking_.run(means_, *result_.floor, mean_clusters_);
  tally_clusters();
  if (fragments_.run(means_, cells_of_, is_object_, mean_clusters_) > 0) tally_clusters();  // 0 when disabled
  clusters_.count = mean_clusters_.count;
  clusters_.label.assign(map_.cells.size(), Clusters::kNoise);
  for (std::size_t m = 0; m < means_.size(); ++m)
    clusters_.label[static_cast<std::size_t>(cell_of_mean_[m])] = mean_clusters_.label[m];
  const auto clusters = static_cast<std::size_t>(clusters_.count);
  object_of_cluster_.assign(clusters, SceneResult::kNotObject);
  for (std::size_t c = 0; c < clusters; ++c) {
    if (!is_object_[c]) continue;
    object_of_cluster_[c] = static_cast<int>(result_.objects.size());
    SceneObject object;
    object.id = static_cast<int>(result_.objects.size());
    object.cells = cells_of_[c];
    result_.objects.push_back(std::move(object));
  }
}

// Per cluster of mean_clusters_: its described cells, and whether it is an object: at least
// min_object_cells of them, and with a floor some cell min_object_height_m above it (a cluster
// lower than that is floor the RANSAC left).
void ScenePipeline::tally_clusters() {
  const auto clusters = static_cast<std::size_t>(mean_clusters_.count);
  cells_of_.assign(clusters, 0);
  top_.assign(clusters, -std::numeric_limits<double>::infinity());  // above the floor
  for (std::size_t m = 0; m < means_.size(); ++m) {
    const int label = mean_clusters_.label[m];
    if (label == Clusters::kNoise) continue;
    const NdtCell& cell = map_.cells[static_cast<std::size_t>(cell_of_mean_[m])];
    cells_of_[static_cast<std::size_t>(label)] += described(cell) ? 1 : 0;
    double& top = top_[static_cast<std::size_t>(label)];
    if (result_.floor) top = std::max(top, result_.floor->distance(cell.mean));
  }
  is_object_.assign(clusters, 0);
  for (std::size_t c = 0; c < clusters; ++c)
    is_object_[c] =
        cells_of_[c] >= config_.min_object_cells && !(result_.floor && top_[c] < config_.min_object_height_m);
}

// Each object's classification from its own cells with the model's point count, the cells the
// model would build from the object's points.
void ScenePipeline::classify_objects() {
  StageClock clock(result_);
  ClassifyOptions options;
  options.reject = config_.reject;
  options.timed = true;
  options.threshold = threshold_;
  // Up for the upright shape features: the floor's normal, else the one given.
  options.up = result_.floor ? std::optional<Eigen::Vector3d>(result_.floor->normal) : config_.up;
  for (SceneObject& object : result_.objects) {
    object_map_.cell_size_m = map_.cell_size_m;
    object_map_.cells.clear();
    for (std::size_t c = 0; c < map_.cells.size(); ++c) {
      const int label = clusters_.label[c];
      if (label != Clusters::kNoise && object_of_cluster_[static_cast<std::size_t>(label)] == object.id &&
          described(map_.cells[c]))
        object_map_.cells.push_back(map_.cells[c]);
    }
    try {
      object.classification = classifier_.classify(object_map_, options);
      object.described = true;
    } catch (const InputError&) {  // no descriptor: an object of no known class
      object.classification = Classification{};
      object.classification.cells = object.cells;
      object.classification.threshold = threshold();
      object.described = false;
    }
  }
  double descriptors = 0.0;
  for (const SceneObject& object : result_.objects)
    descriptors += object.classification.seconds[static_cast<std::size_t>(Stage::Descriptors)];
  clock.mark(SceneStage::Classify);
  result_.seconds[static_cast<std::size_t>(SceneStage::Descriptors)] = descriptors;
  result_.seconds[static_cast<std::size_t>(SceneStage::Classify)] -= descriptors;
}

// Every point of an object's cells (the sparse ones included): the per-point results, and each
// object's centroid, box and heights above the floor.
void ScenePipeline::collect_points() {
  sums_.assign(result_.objects.size(), Eigen::Vector3d::Zero());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (SceneObject& object : result_.objects) {
    object.points.clear();
    object.box_min.setConstant(kInf);
    object.box_max.setConstant(-kInf);
    if (result_.floor) object.height_above_floor_m = std::array<double, 2>{kInf, -kInf};
  }
  for (std::size_t k = 0; k < points_.size(); ++k) {
    const std::int32_t cell = cell_of_point_[k];
    if (cell < 0) continue;
    const int label = clusters_.label[static_cast<std::size_t>(cell)];
    if (label == Clusters::kNoise) continue;
    const int id = object_of_cluster_[static_cast<std::size_t>(label)];
    if (id == SceneResult::kNotObject) continue;
    SceneObject& object = result_.objects[static_cast<std::size_t>(id)];
    const Eigen::Vector3d p = points_[k].cast<double>();
    const std::uint32_t input = input_of_[k];
    object.points.push_back(input);
    sums_[static_cast<std::size_t>(id)] += p;
    object.box_min = object.box_min.cwiseMin(p);
    object.box_max = object.box_max.cwiseMax(p);
    if (result_.floor) {
      auto& h = *object.height_above_floor_m;
      const double d = result_.floor->normal.dot(p) + result_.floor->offset;
      h[0] = std::min(h[0], d);
      h[1] = std::max(h[1], d);
    }
    result_.point_cluster[input] = id;
    result_.point_label[input] = object.classification.label;
  }
  for (SceneObject& object : result_.objects)
    if (!object.points.empty()) object.centroid = sums_[static_cast<std::size_t>(object.id)] / static_cast<double>(object.points.size());
}

}  // namespace ironbag
