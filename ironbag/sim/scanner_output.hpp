#pragma once
// Writing scans in the data set layout of the core (DIR/<class>/<object>/<scan>.<ext>) and the
// manifest.json of each object folder (capture mode, camera poses, sensor parameters, points
// kept; walk captures add the frame rate and drift periods, and per scan its time t).
#include <cstdint>
#include <string>
#include <vector>

#include "ironbag/sim/depth_sensor.hpp"
#include "ironbag/sim/scanner.hpp"
#include "ironbag/sim/variants.hpp"

namespace ironbag::sim {

/// pcd: binary PCD, float x y z in the camera frame. png: 16-bit depth image in millimetres of
/// the kept pixels (0 elsewhere) plus `<name>.json` with the intrinsics (fx fy cx cy
/// depth_scale_m) that io::read_cloud uses to back-project it.
enum class ScanFormat { Pcd, Png };
/// Throws InputError unless `name` is "pcd" or "png".
ScanFormat scan_format_from_string(const std::string& name);
std::string extension(ScanFormat format);  ///< ".pcd" or ".png"

/// Writes `scan` to `stem` + extension(format); returns the bytes written (all files).
/// Throws IoError when a file cannot be written.
std::uintmax_t write_scan(const std::string& stem, const Scan& scan, const CameraIntrinsics& intrinsics, ScanFormat format);

/// One line of a manifest.
struct ScanRecord {
  std::string file;  ///< file name within the object folder
  Scan scan;         ///< only its pose and counters are written (not the points)
  std::size_t points = 0;  ///< points in the scan file
  std::uint64_t seed = 0;
  int variant = -1;  ///< shape variant rendered (ObjectManifest::variants); -1: no variants
};

struct ObjectManifest {
  std::string class_name, object, source;  ///< source: the mesh file or archive:model
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  ///< placed bounding box
  ScanConfig config;
  std::uint64_t seed = 0;
  ScanFormat format = ScanFormat::Pcd;
  std::vector<ScanRecord> scans;
  std::vector<VariantTransform> variants;  ///< shape variants (empty: the model only)
};

/// Writes the manifest as JSON to `path`. Throws IoError when it cannot be written.
void write_manifest(const std::string& path, const ObjectManifest& manifest);

}  // namespace ironbag::sim
