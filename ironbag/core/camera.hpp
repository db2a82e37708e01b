#pragma once
// A depth camera's pinhole intrinsics, and the back-projection of its depth images into clouds.
// One type for the file readers (depth PNG and its sidecar) and the virtual sensor.
#include <cstdint>
#include <span>
#include <vector>

#include "ironbag/core/types.hpp"

namespace ironbag {

/// Pinhole intrinsics in pixels, and the unit of a 16-bit depth image. Defaults: the
/// PrimeSense (Asus Xtion, Kinect v1) VGA mode of ../shared/docs/sensor.md.
struct CameraIntrinsics {
  int width = 640, height = 480;       ///< image size [px] (the readers take it from the file)
  double fx = 525.0, fy = 525.0;       ///< focal lengths [px]
  double cx = 319.5, cy = 239.5;       ///< principal point [px]
  double depth_scale_m = 0.001;        ///< metres per unit of a 16-bit depth image (PNG: mm)
  /// The sensor's VGA mode (the default values).
  static CameraIntrinsics vga() { return {}; }
  /// The sensor's QVGA mode: half the resolution, same field of view.
  static CameraIntrinsics qvga() { return {320, 240, 262.5, 262.5, 159.5, 119.5, 0.001}; }
  /// Throws ConfigError naming the field unless the focal lengths and the depth scale are
  /// finite and > 0, the centre finite, and the size >= 0.
  void validate() const;
};

/// Back-projects the pixels of a row-major `width` x `height` depth image that hold a depth:
/// z = raw * intrinsics.depth_scale_m for 16-bit raw depths (0 = none), and z = value for depths
/// in metres (<= 0 or NaN = none); X = (u - cx) z / fx, Y = (v - cy) z / fy, Z = z, camera
/// frame (x right, y down, z forward). `pixels` (optional) receives the row-major pixel index of
/// every point. Throws InputError when `depth` does not hold width * height values, ConfigError
/// for invalid intrinsics.
Cloud back_project(std::span<const std::uint16_t> depth, int width, int height, const CameraIntrinsics& intrinsics,
                   std::vector<std::uint32_t>* pixels = nullptr);
Cloud back_project(std::span<const float> depth_m, int width, int height, const CameraIntrinsics& intrinsics,
                   std::vector<std::uint32_t>* pixels = nullptr);

/// The organized form: one point per pixel, row-major, NaN where there is no depth.
Cloud back_project_organized(std::span<const std::uint16_t> depth, int width, int height,
                             const CameraIntrinsics& intrinsics);

}  // namespace ironbag
