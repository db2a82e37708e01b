#pragma once
// Scene data: rooms of several catalog objects (scene_layout.hpp), each rendered from a few
// poses of the virtual sensor with the full noise model and written with its ground truth
// (docs/sim.md "Scenes"):
//   DIR/scenes.json                         summary: options, sensor, every scene's objects
//   DIR/scene-NNNN/frame-KK.png, .json      16-bit depth [mm] + intrinsics (io::read_frame)
//   DIR/scene-NNNN/truth/frame-KK.ids.png   per-pixel labels (io/scene_truth.hpp)
//   DIR/scene-NNNN/truth/frame-KK.json      objects, camera pose, floor and walls, pixel counts
// A tool reading every PNG of a scene folder (not recursing) gets its frames only.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ironbag/sim/catalog.hpp"
#include "ironbag/sim/catalog_dataset.hpp"  // DatasetProgress, SkippedModel
#include "ironbag/sim/catalog_models.hpp"
#include "ironbag/sim/depth_sensor.hpp"
#include "ironbag/sim/scene_layout.hpp"

namespace ironbag::sim {

struct SceneDatasetOptions {
  std::string furniture_dir = kDefaultFurnitureDir;
  std::string out_dir;
  int scenes = 10;
  int min_objects = 2, max_objects = 6;  ///< objects drawn per scene, uniform in [min, max]
  int poses = 3;                         ///< frames per scene
  std::vector<std::string> classes;      ///< draw from these classes only (empty: all of the catalog)
  /// Classes the classifier is not trained on (the truth says known: false); the catalog's toy,
  /// rock and plant, and mixed scans if a catalog has them.
  std::vector<std::string> unknown_classes = {"toy", "rock", "plant", "mixed"};
  LayoutConfig layout;                   ///< placement, walls (layout.walls) and camera poses
  SensorConfig sensor;                   ///< VGA, every noise term on
  std::uint64_t seed = 1;
  int threads = 0;                       ///< 0: all cores
  /// Throws InputError or ConfigError naming the first option out of range.
  void validate() const;
};

struct SceneClassSummary {
  std::string name;
  bool unknown = false;
  std::size_t objects = 0;        ///< objects placed in the scenes
  std::size_t in_view = 0;        ///< object frames with at least one visible pixel
  std::size_t half_visible = 0;   ///< ... with a visible fraction of at least 0.5
};

struct SceneDatasetSummary {
  int scenes = 0;
  std::size_t frames = 0;
  std::size_t objects = 0;        ///< objects placed
  std::size_t left_out = 0;       ///< objects drawn that found no place (scene_layout.hpp)
  std::size_t walls = 0;
  std::size_t occluded = 0;       ///< object frames in view with a visible fraction below 0.9
  std::vector<SceneClassSummary> classes;  ///< catalog order
  std::vector<SkippedModel> skipped;       ///< models that could not be read
  std::uintmax_t bytes = 0;
  double seconds = 0.0;
};

/// Renders the scene data set. Throws IoError (with kFurnitureInstallHint) when the furniture
/// folder holds no .sh3f archive, InputError for a class the catalog lacks, options out of range
/// or no model that loads, IoError when a file cannot be written. Models that cannot be read are
/// skipped, reported through `progress` ("load" stage) and listed; frames are reported as stage
/// "render". Deterministic for a seed whatever the number of threads. Prints nothing.
SceneDatasetSummary build_scene_dataset(const std::vector<CatalogEntry>& catalog, const SceneDatasetOptions& options,
                                        const DatasetProgressCallback& progress = {});

}  // namespace ironbag::sim
