// Reading any supported point cloud file, chosen by its extension (case-insensitive).
#include <algorithm>
#include <array>
#include <filesystem>
#include <string_view>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/detail/text.hpp"

namespace ironbag::io {

namespace {

enum class CloudFormat { Pcd, Ply, Xyz, DepthPng, Unknown };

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

CloudFormat format_of(const std::string& path) {
  const std::string extension = detail::to_lower(std::filesystem::path(path).extension().string());
  const auto it = std::find_if(kExtensions.begin(), kExtensions.end(),
                               [&](const Extension& e) { return e.suffix == extension; });
  return it == kExtensions.end() ? CloudFormat::Unknown : it->format;
}

}  // namespace

Cloud read_cloud(const std::string& path, const Intrinsics& png_defaults) {
  switch (format_of(path)) {
    case CloudFormat::Pcd: return read_pcd(path);
    case CloudFormat::Ply: return read_ply(path);
    case CloudFormat::Xyz: return read_xyz(path);
    case CloudFormat::DepthPng: {
      // One decode buffer per thread (600 KB for a VGA frame): allocating and zeroing it for
      // every frame can cost more than decoding the frame.
      thread_local DepthImage image;
      read_depth_png(path, image);
      return depth_to_cloud(image, intrinsics_for(path, png_defaults));
    }
    case CloudFormat::Unknown: break;
  }
  throw FormatError(path, "unknown point cloud extension '" + std::filesystem::path(path).extension().string() +
                              "' (known: .pcd .ply .xyz .txt .png)");
}

bool is_cloud_file(const std::string& path) { return format_of(path) != CloudFormat::Unknown; }

}  // namespace ironbag::io
