#pragma once
// Reading and writing point clouds and depth images. Every reader throws IoError/FormatError
// naming the file and the problem; none prints. read_cloud keeps the finite points; read_frame
// keeps every point in the file's order, as an organized frame needs.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ironbag/core/camera.hpp"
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

/// An integer field of a PCD file beside x y z (TYPE I, SIZE 4), one value per point.
struct PcdIntField {
  std::string name;
  const std::vector<int>* values = nullptr;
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
/// The same from a PNG file's bytes held in memory (`name` stands for the file in messages).
void decode_depth_png(std::string_view bytes, const std::string& name, DepthImage& image);
void write_depth_png(const std::string& path, const DepthImage& image);

/// The intrinsics for `png_path`: `defaults` overridden by the JSON sidecar `<png_path minus
/// .png>.json` (keys fx fy cx cy depth_scale_m, any subset) when it exists.
CameraIntrinsics intrinsics_for(const std::string& png_path, const CameraIntrinsics& defaults = {});
/// The same from a sidecar's text (`name` stands for the sidecar in messages).
CameraIntrinsics parse_intrinsics(std::string_view json_text, const CameraIntrinsics& defaults,
                                  const std::string& name);

/// The formats the readers know, chosen by extension (.pcd .ply .xyz .txt .png, any case).
enum class CloudFormat { Pcd, Ply, Xyz, DepthPng };
/// The format of `path` by its extension; empty when no reader knows it.
std::optional<CloudFormat> format_of(const std::string& path);
/// True when read_cloud knows the extension of `path`.
bool is_cloud_file(const std::string& path);

/// Reads any supported file by its extension; only the finite points are kept. A depth PNG is
/// back-projected with intrinsics_for(path, png_defaults). Throws FormatError for an unknown
/// extension or a malformed file, IoError when it cannot be read.
Cloud read_cloud(const std::string& path, const CameraIntrinsics& png_defaults = {});

/// A cloud as its file holds it: every point in the file's order, non-finite ones included. An
/// organized cloud (a PCD with HEIGHT > 1, a depth image) has one point per pixel, row-major,
/// NaN where there is no measurement; others have height 1.
struct Frame {
  Cloud points;
  int width = 0, height = 0;
  /// A PCD's VIEWPOINT as read (sensor translation x y z, quaternion w x y z; not applied to
  /// the points), identity for the other formats; write_pcd writes it back.
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};
  bool organized() const { return height > 1; }
  /// Sets width x height (must equal points.size()); throws FormatError naming `name` when the
  /// size does not fit an int.
  void set_size(std::uint64_t w, std::uint64_t h, const std::string& name);
};

/// Reads a file whole, keeping every point in order (see Frame).
Frame read_frame(const std::string& path, const CameraIntrinsics& png_defaults = {});

/// Writes `frame` as a binary PCD: every point in order (NaN stays NaN) with the frame's WIDTH
/// and HEIGHT (an organized frame stays organized), then `fields` (named x, y or z never; each
/// holding one value per point; otherwise InputError). Throws IoError when it cannot be written.
void write_pcd(const std::string& path, const Frame& frame, const std::vector<PcdIntField>& fields);

/// The readers on a file's bytes held in memory, without touching the file system: `name`
/// stands for the file in messages, and a depth PNG uses `png_intrinsics` (no sidecar is read).
/// decode_cloud keeps the finite points, decode_frame all of them (as read_cloud, read_frame).
Cloud decode_cloud(std::string_view bytes, CloudFormat format, const std::string& name,
                   const CameraIntrinsics& png_intrinsics = {});
Frame decode_frame(std::string_view bytes, CloudFormat format, const std::string& name,
                   const CameraIntrinsics& png_intrinsics = {});

}  // namespace ironbag::io
