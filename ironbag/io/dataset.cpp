// Listing a data set laid out as DIR/<class>/<object>/<scan>.<ext> or DIR/<class>/<scan>.<ext>
// (ironbag/io/dataset.hpp). The result is sorted so it never depends on the file system order.
#include "ironbag/io/dataset.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <numeric>

#include <Eigen/Geometry>
#include <fstream>
#include <nlohmann/json.hpp>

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

/// The ups that `folder`/manifest.json gives, by file name; empty without one.
std::map<std::string, Eigen::Vector3d> manifest_ups(const fs::path& folder) {
  std::map<std::string, Eigen::Vector3d> ups;
  const fs::path path = (folder.empty() ? fs::path(".") : folder) / "manifest.json";
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return ups;
  std::ifstream in(path);
  nlohmann::json manifest = nlohmann::json::parse(in, nullptr, false);
  if (manifest.is_discarded()) throw FormatError(path.string(), "not valid JSON");
  const auto scans = manifest.find("scans");
  if (!manifest.is_object() || scans == manifest.end() || !scans->is_array()) return ups;
  const auto numbers = [&](const nlohmann::json& v, std::size_t n, const std::string& what) {
    if (!v.is_array() || v.size() != n) throw FormatError(path.string(), what + " must be " + std::to_string(n) + " numbers");
    Eigen::VectorXd out(static_cast<Eigen::Index>(n));
    for (std::size_t k = 0; k < n; ++k) {
      if (!v[k].is_number()) throw FormatError(path.string(), what + " must be " + std::to_string(n) + " numbers");
      out[static_cast<Eigen::Index>(k)] = v[k].get<double>();
    }
    return out;
  };
  for (const nlohmann::json& scan : *scans) {
    if (!scan.is_object() || !scan.contains("file") || !scan["file"].is_string()) continue;
    const std::string file = scan["file"].get<std::string>();
    Eigen::Vector3d up;
    if (scan.contains("up_camera")) {
      up = numbers(scan["up_camera"], 3, file + ": up_camera");
    } else if (scan.contains("camera_to_world") && scan["camera_to_world"].is_object() &&
               scan["camera_to_world"].contains("rotation_wxyz")) {
      const Eigen::VectorXd q = numbers(scan["camera_to_world"]["rotation_wxyz"], 4, file + ": rotation_wxyz");
      const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
      if (!(q.allFinite() && rotation.norm() > 0.0)) throw FormatError(path.string(), file + ": rotation_wxyz is not a rotation");
      up = rotation.normalized().toRotationMatrix().transpose() * Eigen::Vector3d::UnitZ();  // the world's z
    } else {
      continue;
    }
    if (!(up.allFinite() && up.norm() > 0.0)) throw FormatError(path.string(), file + ": up must be a finite non-zero vector");
    ups[file] = up.normalized();
  }
  return ups;
}

}  // namespace

std::optional<Eigen::Vector3d> ManifestUps::of(const std::string& scan_path) {
  const fs::path file(scan_path);
  const std::string folder = file.parent_path().string();
  auto it = by_folder_.find(folder);
  if (it == by_folder_.end()) it = by_folder_.emplace(folder, manifest_ups(file.parent_path())).first;
  if (const auto up = it->second.find(file.filename().string()); up != it->second.end()) return up->second;
  return std::nullopt;
}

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
  ManifestUps ups;
  for (Found& f : found) {
    std::optional<Eigen::Vector3d> up = ups.of(f.path);
    dataset.scans.push_back({std::move(f.path), class_index.at(f.class_name), std::move(f.object), up});
  }
  return dataset;
}

DatasetSource::DatasetSource(const Dataset& dataset) : dataset_(dataset), scans_(dataset.scans.size()) {
  std::iota(scans_.begin(), scans_.end(), std::size_t{0});
}

DatasetSource::DatasetSource(const Dataset& dataset, std::vector<std::size_t> scans)
    : dataset_(dataset), scans_(std::move(scans)) {}

Cloud DatasetSource::cloud(std::size_t i) const { return read_cloud(dataset_.scans[scans_[i]].path); }

}  // namespace ironbag::io
