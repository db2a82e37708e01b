#pragma once
// The built-in data set rendered from a model catalog: every listed object of
// Debian's sweethome3d-furniture (or of any catalog in the same format) is read from its .sh3f
// archive, placed as Sweet Home 3D places it, and scanned; the scans of a class are spread
// evenly over its objects so that every class gets the same number of scans.
// Output: DIR/<class>/<object>/scan-NNNNN.<ext> + manifest.json; unknown classes to DIR2.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ironbag/sim/catalog.hpp"
#include "ironbag/sim/catalog_models.hpp"  // kDefaultFurnitureDir, kFurnitureInstallHint
#include "ironbag/sim/scanner.hpp"
#include "ironbag/sim/scanner_output.hpp"
#include "ironbag/sim/variants.hpp"

namespace ironbag::sim {

enum class DatasetPreset {
  Quick,  ///< about 300 scans per class (tests, CI, the README's demo), independent views
  Paper,  ///< about 5,000 scans per known class and 12,000 unknown scans, as in the paper,
          ///< each object's scans the consecutive 30 Hz frames of one walk around it
  Views   ///< 1,000 independent views per class: the training set for objects never seen
          ///< (every object from every side, distance and height; docs/studies.md)
};
/// Throws InputError unless `name` is "quick", "paper" or "views".
DatasetPreset preset_from_string(const std::string& name);

struct DatasetOptions {
  std::string furniture_dir = kDefaultFurnitureDir;
  std::string out_dir;             ///< known classes
  std::string unknown_out_dir;     ///< unknown classes; empty: they are not rendered
  std::vector<std::string> classes;          ///< only these classes (empty: all of the catalog)
  std::vector<std::string> unknown_classes = {"toy", "rock", "plant"};
  int scans_per_class = 300;       ///< per known class
  int unknown_scans_per_class = 300;
  /// At most this many objects of each known class (0: all). The paper recorded five objects per
  /// class; the catalog has 2-38. The objects kept are drawn with the seed among the models that
  /// load; unknown classes keep all their objects.
  int objects_per_class = 0;
  ScanConfig scan;                 ///< sensor, floor removal, views (scan.views.capture: views or walk)
  /// Shape variants of every known object (sim/variants.hpp), its scans spread over them; the
  /// unknown classes are always rendered as modelled. Default: none.
  ShapeVariation variation;
  ScanFormat format = ScanFormat::Pcd;
  std::uint64_t seed = 1;
  int threads = 0;                 ///< 0: all cores
  /// The preset's scan counts, capture and format, all at the sensor's VGA mode 640 x 480
  /// (quick: 300 per class, independent views, PCD; paper: 5000 per known class, 4000 per
  /// unknown class, recorded as the paper recorded: Capture::Walk at 30 Hz, every object's scans
  /// one continuous walk around it, written as 16-bit depth PNG to meet the disk budget of
  /// docs/sim.md; views: 1000 per class, independent views, PNG).
  static DatasetOptions from_preset(DatasetPreset preset);
};

/// Progress report: stage "load" (models read) or "render" (scans written).
struct DatasetProgress {
  std::string stage;
  std::size_t done = 0, total = 0;
  std::string message;  ///< non-empty for a warning (a skipped model)
};
using DatasetProgressCallback = std::function<void(const DatasetProgress&)>;

struct SkippedModel {
  std::string class_name, instance, reason;
};
struct ClassSummary {
  std::string name;
  bool unknown = false;
  int objects = 0;
  std::size_t scans = 0;
};
struct DatasetSummary {
  std::vector<ClassSummary> classes;   ///< in catalog order of first appearance
  std::vector<SkippedModel> skipped;   ///< models that could not be loaded, with the reason
  int objects = 0;                     ///< objects rendered
  std::size_t scans = 0;               ///< scans written
  int dropped_views = 0;               ///< views keeping too few points even after redrawing
                                       ///< (walk: frames keeping too few, never redrawn)
  std::size_t points_min = 0, points_median = 0, points_max = 0;  ///< points per written scan
  std::uintmax_t bytes = 0;            ///< bytes written
  double seconds = 0.0;                ///< wall time
};

/// Renders the data set. Throws IoError (with kFurnitureInstallHint) when the furniture folder
/// holds no .sh3f archive, InputError for a requested class that the catalog lacks or options
/// out of range. A model that cannot be read is skipped, reported through `progress` and
/// listed in the summary; its class's scans go to its other objects. Deterministic for a seed
/// whatever the number of threads. The library prints nothing.
DatasetSummary build_catalog_dataset(const std::vector<CatalogEntry>& catalog, const DatasetOptions& options,
                                     const DatasetProgressCallback& progress = {});

}  // namespace ironbag::sim
