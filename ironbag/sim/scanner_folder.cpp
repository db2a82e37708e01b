#include "ironbag/sim/scanner_folder.hpp"

#include <cstdio>
#include <filesystem>
#include <mutex>

#include <tbb/parallel_for.h>

#include "ironbag/core/error.hpp"
#include "ironbag/sim/depth_sensor_rng.hpp"

namespace ironbag::sim {
namespace fs = std::filesystem;
namespace {
constexpr const char* kManifest = "manifest.json";

// Only what earlier runs wrote here: scan files, sidecars and the manifest.
void clear_previous_scans(const fs::path& folder) {
  std::error_code ec;
  if (!fs::exists(folder, ec)) return;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("scan-", 0) == 0 || name == kManifest) fs::remove(e.path(), ec);
  }
}
}  // namespace

std::string scan_stem(int index) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "scan-%05d", index);
  return buffer;
}

FolderScanResult scan_into_folder(const Mesh& placed, const FolderScanJob& job, const std::function<void()>& on_scan) {
  job.config.validate();  // before any file is touched
  const fs::path folder(job.folder);
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw IoError(job.folder, "cannot create the folder: " + ec.message());
  clear_previous_scans(folder);

  const Raycaster raycaster(placed);
  const Scene scene{&raycaster, bounding_box(placed), true, 0.0};
  std::vector<ScanRecord> records(static_cast<std::size_t>(std::max(0, job.views)));
  std::vector<char> written(records.size(), 0);
  std::vector<std::uintmax_t> bytes(records.size(), 0);
  std::mutex progress;
  tbb::parallel_for(std::size_t{0}, records.size(), [&](std::size_t i) {  // one view per task
    ScanRecord& r = records[i];
    r.seed = hash_combine(job.seed, i);  // the render seed scan_recording uses
    r.scan = scan_recording(scene, job.config, job.seed, static_cast<int>(i));
    r.file = scan_stem(static_cast<int>(i)) + extension(job.format);
    r.points = r.scan.points.size();
    if (r.scan.points.size() >= static_cast<std::size_t>(job.config.min_points)) {
      bytes[i] = write_scan((folder / scan_stem(static_cast<int>(i))).string(), r.scan, job.config.sensor.intrinsics, job.format);
      written[i] = 1;
    }
    r.scan.points.clear();  // the manifest needs the counters only
    r.scan.points.shrink_to_fit();
    r.scan.pixels = {};
    if (on_scan) {
      const std::lock_guard lock(progress);
      on_scan();
    }
  });

  FolderScanResult result;
  ObjectManifest manifest{job.class_name, job.object, job.source, bounding_box(placed).size(), job.config, job.seed, job.format, {}};
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (!written[i]) { ++result.dropped; continue; }
    result.points.push_back(records[i].points);
    result.bytes += bytes[i];
    manifest.scans.push_back(std::move(records[i]));
  }
  const std::string manifest_path = (folder / kManifest).string();
  write_manifest(manifest_path, manifest);
  result.bytes += fs::file_size(manifest_path, ec);
  return result;
}

}  // namespace ironbag::sim
