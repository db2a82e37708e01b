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
  const VariantTransform identity;
  return scan_into_folder(std::span<const Mesh>(&placed, 1), std::span<const VariantTransform>(&identity, 1), job, on_scan);
}

FolderScanResult scan_into_folder(std::span<const Mesh> variants, std::span<const VariantTransform> transforms,
                                  const FolderScanJob& job, const std::function<void()>& on_scan) {
  job.config.validate();  // before any file is touched
  if (variants.empty() || variants.size() != transforms.size())
    throw InputError("scan_into_folder: " + std::to_string(variants.size()) + " meshes for " +
                     std::to_string(transforms.size()) + " variant transforms");
  const fs::path folder(job.folder);
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw IoError(job.folder, "cannot create the folder: " + ec.message());
  clear_previous_scans(folder);

  std::vector<Raycaster> raycasters;
  std::vector<Scene> scenes;
  raycasters.reserve(variants.size());  // the scenes point into it
  for (const Mesh& m : variants) {
    raycasters.emplace_back(m);
    scenes.push_back({&raycasters.back(), bounding_box(m), true, 0.0});
  }
  std::vector<ScanRecord> records(static_cast<std::size_t>(std::max(0, job.views)));
  const std::size_t nv = variants.size();
  std::vector<char> written(records.size(), 0);
  std::vector<std::uintmax_t> bytes(records.size(), 0);
  std::mutex progress;
  tbb::parallel_for(std::size_t{0}, records.size(), [&](std::size_t i) {  // one view per task
    ScanRecord& r = records[i];
    r.seed = hash_combine(job.seed, i);  // the render seed scan_recording uses
    r.variant = nv > 1 ? static_cast<int>(i * nv / records.size()) : -1;
    r.scan = scan_recording(scenes[r.variant < 0 ? 0 : static_cast<std::size_t>(r.variant)], job.config, job.seed,
                            static_cast<int>(i));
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
  ObjectManifest manifest{job.class_name, job.object, job.source, bounding_box(variants[0]).size(), job.config, job.seed, job.format, {}, {}};
  if (nv > 1) manifest.variants.assign(transforms.begin(), transforms.end());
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
