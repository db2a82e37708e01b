#pragma once
// The data set layout of the core issue:
//   DIR/<class>/<object>/<scan>.<ext>   (object = the physical object the scan shows)
//   DIR/<class>/<scan>.<ext>            (accepted too: object = class)
// Files with unknown extensions (and a scan folder's manifest) are ignored.
#include <string>
#include <vector>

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

}  // namespace ironbag::io
