#pragma once
// Reading and writing point clouds. Every reader throws IoError/FormatError naming the file and
// the problem; none prints. Non-finite points are skipped by the readers.
#include <array>
#include <string>

#include "ironbag/core/types.hpp"

namespace ironbag::io {

/// PCD (ascii, binary, binary_compressed; fields x y z in any order among others, F4 or F8;
/// organized or not). The result keeps only finite points.
Cloud read_pcd(const std::string& path);

enum class PcdEncoding { Ascii, Binary, BinaryCompressed };
/// Writes fields x y z as float. Throws IoError when the file cannot be written.
void write_pcd(const std::string& path, const Cloud& cloud, PcdEncoding encoding = PcdEncoding::Binary);

/// PLY (ascii, binary_little_endian, binary_big_endian; vertex x y z float/double among other
/// properties; other elements such as faces are skipped).
Cloud read_ply(const std::string& path);
enum class PlyEncoding { Ascii, BinaryLittleEndian, BinaryBigEndian };
void write_ply(const std::string& path, const Cloud& cloud, PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);

/// Plain text: one point a line, "x y z" (commas also accepted as separators), further columns
/// ignored, '#' starts a comment.
Cloud read_xyz(const std::string& path);
void write_xyz(const std::string& path, const Cloud& cloud);

/// Pinhole intrinsics of a depth camera (pixels). Defaults: the PrimeSense values of
/// ../shared/docs/sensor.md.
struct Intrinsics {
  double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
  double depth_scale_m = 0.001;  ///< metres per depth unit (PNG holds millimetres)
};

/// A 16-bit depth image, row-major, 0 = no measurement.
struct DepthImage {
  int width = 0, height = 0;
  std::vector<std::uint16_t> depth;  ///< width*height values
};

DepthImage read_depth_png(const std::string& path);
/// The same into `image`, reusing its storage: reading frames of one size into one image
/// allocates nothing after the first. On error `image` holds no valid frame.
void read_depth_png(const std::string& path, DepthImage& image);
void write_depth_png(const std::string& path, const DepthImage& image);

/// Back-projects every valid pixel: X = (u - cx) z / fx, Y = (v - cy) z / fy, Z = z.
Cloud depth_to_cloud(const DepthImage& image, const Intrinsics& intrinsics);

/// Intrinsics for `png_path`: those in the JSON sidecar `<png_path minus .png>.json` (keys fx fy
/// cx cy depth_scale_m, any subset) when it exists, else `defaults`.
Intrinsics intrinsics_for(const std::string& png_path, const Intrinsics& defaults = {});

/// Reads any supported file by its extension (.pcd .ply .xyz .txt .png). PNG uses
/// intrinsics_for(path, png_defaults). Throws FormatError for an unknown extension.
Cloud read_cloud(const std::string& path, const Intrinsics& png_defaults = {});

/// True when read_cloud knows the extension of `path`.
bool is_cloud_file(const std::string& path);

}  // namespace ironbag::io
