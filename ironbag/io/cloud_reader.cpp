// Reading any supported point cloud file, chosen by its extension (case-insensitive), from disk
// or from memory.
#include <algorithm>
#include <array>
#include <filesystem>
#include <limits>
#include <string_view>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/detail/bytes.hpp"
#include "ironbag/io/detail/decode.hpp"
#include "ironbag/io/detail/text.hpp"

namespace ironbag::io {

namespace {

struct Extension {
  std::string_view suffix;
  CloudFormat format;
};
constexpr std::array<Extension, 5> kExtensions = {{
    {".pcd", CloudFormat::Pcd},
    {".ply", CloudFormat::Ply},
    {".xyz", CloudFormat::Xyz},
    {".txt", CloudFormat::Xyz},
    {".png", CloudFormat::DepthPng},
}};

CloudFormat known_format(const std::string& path) {
  if (const std::optional<CloudFormat> format = format_of(path)) return *format;
  throw FormatError(path, "unknown point cloud extension '" + std::filesystem::path(path).extension().string() +
                              "' (known: .pcd .ply .xyz .txt .png)");
}

/// One decode buffer per thread (600 KB for a VGA frame): allocating and zeroing it for every
/// frame can cost more than decoding the frame.
DepthImage& depth_buffer() {
  thread_local DepthImage image;
  return image;
}

Frame depth_frame(const DepthImage& image, const CameraIntrinsics& intrinsics, bool all, const std::string& name) {
  Frame frame;
  if (all) {
    frame.points = back_project_organized(image.depth, image.width, image.height, intrinsics);
    frame.set_size(static_cast<std::uint64_t>(image.width), static_cast<std::uint64_t>(image.height), name);
  } else {
    frame.points = back_project(image.depth, image.width, image.height, intrinsics);
    frame.set_size(frame.points.size(), 1, name);
  }
  return frame;
}

Frame decode(std::string_view bytes, CloudFormat format, const std::string& name, const CameraIntrinsics& intrinsics,
             bool all) {
  switch (format) {
    case CloudFormat::Pcd: return detail::decode_pcd(bytes, name, all);
    case CloudFormat::Ply: return detail::decode_ply(bytes, name, all);
    case CloudFormat::Xyz: return detail::decode_xyz(bytes, name, all);
    case CloudFormat::DepthPng: {
      DepthImage& image = depth_buffer();
      decode_depth_png(bytes, name, image);
      return depth_frame(image, intrinsics, all, name);
    }
  }
  throw FormatError(name, "unknown point cloud format");
}

Frame read(const std::string& path, const CameraIntrinsics& png_defaults, bool all) {
  const CloudFormat format = known_format(path);
  if (format == CloudFormat::DepthPng) {
    DepthImage& image = depth_buffer();
    read_depth_png(path, image);
    return depth_frame(image, intrinsics_for(path, png_defaults), all, path);
  }
  return decode(detail::read_whole_file(path), format, path, png_defaults, all);
}

}  // namespace

std::optional<CloudFormat> format_of(const std::string& path) {
  const std::string extension = detail::to_lower(std::filesystem::path(path).extension().string());
  const auto it = std::find_if(kExtensions.begin(), kExtensions.end(),
                               [&](const Extension& e) { return e.suffix == extension; });
  if (it == kExtensions.end()) return std::nullopt;
  return it->format;
}

bool is_cloud_file(const std::string& path) { return format_of(path).has_value(); }

void Frame::set_size(std::uint64_t w, std::uint64_t h, const std::string& name) {
  constexpr auto kMax = static_cast<std::uint64_t>(std::numeric_limits<int>::max());
  if (w > kMax || h > kMax)
    throw FormatError(name, "a cloud of " + std::to_string(w) + " x " + std::to_string(h) +
                                " points is larger than this reader takes");
  width = static_cast<int>(w);
  height = static_cast<int>(h);
}

Cloud read_cloud(const std::string& path, const CameraIntrinsics& png_defaults) {
  return read(path, png_defaults, false).points;
}

Frame read_frame(const std::string& path, const CameraIntrinsics& png_defaults) { return read(path, png_defaults, true); }

Cloud decode_cloud(std::string_view bytes, CloudFormat format, const std::string& name,
                   const CameraIntrinsics& png_intrinsics) {
  return decode(bytes, format, name, png_intrinsics, false).points;
}

Frame decode_frame(std::string_view bytes, CloudFormat format, const std::string& name,
                   const CameraIntrinsics& png_intrinsics) {
  return decode(bytes, format, name, png_intrinsics, true);
}

}  // namespace ironbag::io
