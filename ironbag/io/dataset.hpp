#pragma once
// The data set layout:
//   DIR/<class>/<object>/<scan>.<ext>   (object = the physical object the scan shows)
//   DIR/<class>/<scan>.<ext>            (accepted too: object = class)
// Files with unknown extensions (and a scan folder's manifest) are ignored.
#include <string>
#include <vector>

#include "ironbag/classify/trainer.hpp"

namespace ironbag::io {

struct ScanEntry {
  std::string path;    ///< file to read with read_cloud
  int class_index;     ///< index into Dataset::classes
  std::string object;  ///< "<class>/<object>", unique across classes
};

struct Dataset {
  std::string root;
  std::vector<std::string> classes;  ///< sorted class names
  std::vector<ScanEntry> scans;      ///< sorted by path: the order never depends on the file system
  /// Number of scans per class, indexed like `classes`.
  std::vector<std::size_t> scans_per_class() const;
};

/// Lists the data set at `root`. Throws IoError when `root` is not a readable directory or
/// holds no scan at all.
Dataset list_dataset(const std::string& root);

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

 private:
  const Dataset& dataset_;
  std::vector<std::size_t> scans_;
};

}  // namespace ironbag::io
