#pragma once
// Scanning one placed object into one folder: N views (independent, or the frames of one walk:
// ScanConfig::views.capture) rendered in parallel (TBB), one scan file per view and the
// folder's manifest.json. Used by `ironbag scan` and by the data set builder for every object.
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "ironbag/sim/mesh.hpp"
#include "ironbag/sim/scanner.hpp"
#include "ironbag/sim/scanner_output.hpp"
#include "ironbag/sim/variants.hpp"

namespace ironbag::sim {

struct FolderScanJob {
  std::string folder;          ///< created if needed; its previous scans and manifest are replaced
  std::string class_name, object, source;  ///< written to the manifest
  int views = 0;
  ScanConfig config;
  ScanFormat format = ScanFormat::Pcd;
  std::uint64_t seed = 0;      ///< view i: scan_recording(seed, i) (render seed hash_combine(seed, i);
                               ///< walk: frame i of walk_view(seed))
};

struct FolderScanResult {
  std::vector<std::size_t> points;  ///< points of every written scan, in view order
  int dropped = 0;                  ///< views that kept fewer than config.min_points after all attempts
                                    ///< (walk: frames keeping fewer, never redrawn)
  std::uintmax_t bytes = 0;         ///< bytes written (scans, sidecars, manifest)
};

/// Renders and writes `job.views` scans of `placed` (world frame: z up, floor z = 0).
/// `on_scan` (optional) is called once per finished view, from worker threads, never at once.
/// Deterministic for a seed whatever the number of threads. Throws IoError when a file
/// cannot be written, ConfigError (before writing anything) for walk fields out of range.
FolderScanResult scan_into_folder(const Mesh& placed, const FolderScanJob& job,
                                  const std::function<void()>& on_scan = {});
/// The same over shape variants of one object (sim/variants.hpp): the views are split into
/// consecutive blocks, one per variant (view i renders variant i * V / views; a walk goes on
/// across the blocks). `variants[k]` is the placed mesh of `transforms[k]`; both have the same
/// size, at least one. The manifest lists the transforms and each scan's variant.
FolderScanResult scan_into_folder(std::span<const Mesh> variants, std::span<const VariantTransform> transforms,
                                  const FolderScanJob& job, const std::function<void()>& on_scan = {});

/// File name of view `index` ("scan-0007").
std::string scan_stem(int index);

}  // namespace ironbag::sim
