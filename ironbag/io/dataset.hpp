#pragma once
// The data set layout:
//   DIR/<class>/<object>/<scan>.<ext>   (object = the physical object the scan shows)
//   DIR/<class>/<scan>.<ext>            (accepted too: object = class)
// Files with unknown extensions are ignored. A folder's manifest.json may give each scan's "up"
// (gravity's opposite, in the scan's camera frame) for the upright shape features
// (docs/method.md §10): {"scans": [{"file": "scan-00000.png", "up_camera": [x, y, z]}, ...]}, or
// the camera's pose in a world whose z is up, "camera_to_world": {"rotation_wxyz": [w, x, y, z]}
// (as `ironbag dataset` writes it); other keys are ignored.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ironbag/classify/trainer.hpp"

namespace ironbag::io {

struct ScanEntry {
  std::string path;    ///< file to read with read_cloud
  int class_index;     ///< index into Dataset::classes
  std::string object;  ///< "<class>/<object>", unique across classes
  std::optional<Eigen::Vector3d> up;  ///< from the folder's manifest (unit length), if it gives one
};

struct Dataset {
  std::string root;
  std::vector<std::string> classes;  ///< sorted class names
  std::vector<ScanEntry> scans;      ///< sorted by path: the order never depends on the file system
  /// Number of scans per class, indexed like `classes`.
  std::vector<std::size_t> scans_per_class() const;
};

/// Lists the data set at `root`. Throws IoError when `root` is not a readable directory or
/// holds no scan at all, FormatError naming a manifest.json that is not JSON or gives a bad up.
Dataset list_dataset(const std::string& root);

/// Scans' ups from the manifest.json of their folders (the format above), each manifest read
/// once: list_dataset's, and `classify`'s for files given one by one.
class ManifestUps {
 public:
  /// The up that the manifest beside `scan_path` gives it (unit length), if any. Throws
  /// FormatError naming a manifest that is not JSON or gives a bad up.
  std::optional<Eigen::Vector3d> of(const std::string& scan_path);

 private:
  std::map<std::string, std::map<std::string, Eigen::Vector3d>> by_folder_;  // folder -> file -> up
};

/// Training clouds of a data set (every scan, or those listed), read from disk with read_cloud
/// when train() asks for them: thread-safe, and nothing is held in memory between calls.
/// `dataset` (and `scans`) must outlive the source.
class DatasetSource : public TrainingSource {
 public:
  explicit DatasetSource(const Dataset& dataset);
  DatasetSource(const Dataset& dataset, std::vector<std::size_t> scans);
  std::size_t size() const override { return scans_.size(); }
  int label(std::size_t i) const override { return dataset_.scans[scans_[i]].class_index; }
  Cloud cloud(std::size_t i) const override;
  std::string name(std::size_t i) const override { return dataset_.scans[scans_[i]].path; }
  std::string object(std::size_t i) const override { return dataset_.scans[scans_[i]].object; }
  std::optional<Eigen::Vector3d> up(std::size_t i) const override { return dataset_.scans[scans_[i]].up; }

 private:
  const Dataset& dataset_;
  std::vector<std::size_t> scans_;
};

}  // namespace ironbag::io
