// Listing a data set laid out as DIR/<class>/<object>/<scan>.<ext> or DIR/<class>/<scan>.<ext>
// (ironbag/io/dataset.hpp). The result is sorted so it never depends on the file system order.
#include "ironbag/io/dataset.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <numeric>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"

namespace ironbag::io {

namespace {

namespace fs = std::filesystem;

/// One scan found while walking, before classes are indexed.
struct Found {
  std::string path, class_name, object;
};

bool hidden(const fs::path& entry) {
  const std::string name = entry.filename().string();
  return !name.empty() && name.front() == '.';
}

/// The visible entries of `dir`, sorted by name. Throws IoError naming `root` on failure.
std::vector<fs::directory_entry> entries(const fs::path& dir, const std::string& root) {
  std::error_code ec;
  fs::directory_iterator it(dir, ec), end;
  std::vector<fs::directory_entry> result;
  for (; !ec && it != end; it.increment(ec))
    if (!hidden(it->path())) result.push_back(*it);
  if (ec) throw IoError(root, "cannot list " + dir.string() + ": " + ec.message());
  std::sort(result.begin(), result.end(),
            [](const fs::directory_entry& a, const fs::directory_entry& b) { return a.path() < b.path(); });
  return result;
}

bool is_dir(const fs::directory_entry& entry) {
  std::error_code ec;
  return entry.is_directory(ec);
}

bool is_scan(const fs::directory_entry& entry) {
  std::error_code ec;
  return entry.is_regular_file(ec) && is_cloud_file(entry.path().string());
}

/// Scans of one class folder: files directly inside (object = class) and files one folder
/// down (object = that folder). Deeper folders are not part of the layout and are ignored.
void collect_class(const fs::directory_entry& class_dir, const std::string& root, std::vector<Found>& found) {
  const std::string class_name = class_dir.path().filename().string();
  for (const fs::directory_entry& entry : entries(class_dir.path(), root)) {
    if (is_scan(entry)) {
      found.push_back({entry.path().string(), class_name, class_name + "/" + class_name});
    } else if (is_dir(entry)) {
      const std::string object = class_name + "/" + entry.path().filename().string();
      for (const fs::directory_entry& scan : entries(entry.path(), root))
        if (is_scan(scan)) found.push_back({scan.path().string(), class_name, object});
    }
  }
}

}  // namespace

std::vector<std::size_t> Dataset::scans_per_class() const {
  std::vector<std::size_t> counts(classes.size(), 0);
  for (const ScanEntry& scan : scans)
    if (scan.class_index >= 0 && static_cast<std::size_t>(scan.class_index) < counts.size())
      ++counts[static_cast<std::size_t>(scan.class_index)];
  return counts;
}

Dataset list_dataset(const std::string& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throw IoError(root, "not a directory" + (ec ? ": " + ec.message() : ""));
  std::vector<Found> found;
  for (const fs::directory_entry& entry : entries(root, root))
    if (is_dir(entry)) collect_class(entry, root, found);
  if (found.empty())
    throw IoError(root, "no scans found (expected DIR/<class>/<object>/<scan> or DIR/<class>/<scan> with "
                        "extension .pcd .ply .xyz .txt or .png)");

  Dataset dataset;
  dataset.root = root;
  std::map<std::string, int> class_index;  // classes that hold at least one scan, sorted by name
  for (const Found& f : found) class_index.emplace(f.class_name, 0);
  for (auto& [name, index] : class_index) {
    index = static_cast<int>(dataset.classes.size());
    dataset.classes.push_back(name);
  }
  std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) { return a.path < b.path; });
  for (Found& f : found) dataset.scans.push_back({std::move(f.path), class_index.at(f.class_name), std::move(f.object)});
  return dataset;
}

DatasetSource::DatasetSource(const Dataset& dataset) : dataset_(dataset), scans_(dataset.scans.size()) {
  std::iota(scans_.begin(), scans_.end(), std::size_t{0});
}

DatasetSource::DatasetSource(const Dataset& dataset, std::vector<std::size_t> scans)
    : dataset_(dataset), scans_(std::move(scans)) {}

Cloud DatasetSource::cloud(std::size_t i) const { return read_cloud(dataset_.scans[scans_[i]].path); }

}  // namespace ironbag::io
