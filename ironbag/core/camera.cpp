#include "ironbag/core/camera.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "ironbag/core/error.hpp"

namespace ironbag {
namespace {

void check_size(std::size_t values, int width, int height) {
  if (width < 0 || height < 0 || values != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    throw InputError("depth image of " + std::to_string(width) + " x " + std::to_string(height) + " pixels holds " +
                     std::to_string(values) + " values");
}

// A raw 16-bit depth in metres, or 0 when the pixel has none.
struct RawDepth {
  double scale;
  bool valid(std::uint16_t raw) const { return raw != 0; }
  double metres(std::uint16_t raw) const { return raw * scale; }
};
struct MetricDepth {
  bool valid(float z) const { return z > 0.0F; }
  double metres(float z) const { return z; }
};

// The columns' and the rows' factors (u - cx) / fx and (v - cy) / fy, so that a point costs two
// multiplications instead of two divisions.
std::vector<double> factors(int n, double centre, double focal) {
  std::vector<double> f(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) f[static_cast<std::size_t>(i)] = (i - centre) / focal;
  return f;
}

// Depth images are mostly empty around an object: the valid pixels are counted in one pass, and
// runs of four empty ones are skipped with one comparison of their bytes.
template <class T, class Depth>
Cloud sparse(std::span<const T> depth, int width, int height, const CameraIntrinsics& k, Depth unit,
             std::vector<std::uint32_t>* pixels) {
  check_size(depth.size(), width, height);
  k.validate();
  const auto measured =
      static_cast<std::size_t>(std::count_if(depth.begin(), depth.end(), [&](T d) { return unit.valid(d); }));
  constexpr int kRun = 4;
  const T zeros[kRun] = {};
  auto empty_run = [&](std::size_t i) { return std::memcmp(depth.data() + i, zeros, sizeof zeros) == 0; };
  const std::vector<double> column = factors(width, k.cx, k.fx);
  Cloud cloud;
  cloud.reserve(measured);
  if (pixels != nullptr) {
    pixels->clear();
    pixels->reserve(measured);
  }
  for (int v = 0; v < height; ++v) {
    const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(width);
    const double row_factor = (v - k.cy) / k.fy;
    for (int u = 0; u < width;) {
      if (u + kRun <= width && empty_run(row + static_cast<std::size_t>(u))) {
        u += kRun;
        continue;
      }
      const T d = depth[row + static_cast<std::size_t>(u)];
      if (unit.valid(d)) {
        const double z = unit.metres(d);
        cloud.emplace_back(static_cast<float>(column[static_cast<std::size_t>(u)] * z),
                           static_cast<float>(row_factor * z), static_cast<float>(z));
        if (pixels != nullptr) pixels->push_back(static_cast<std::uint32_t>(row + static_cast<std::size_t>(u)));
      }
      ++u;
    }
  }
  return cloud;
}

}  // namespace

void CameraIntrinsics::validate() const {
  struct Field {
    const char* name;
    double value;
    bool positive;
  };
  const Field fields[] = {{"fx", fx, true}, {"fy", fy, true}, {"cx", cx, false}, {"cy", cy, false},
                          {"depth_scale_m", depth_scale_m, true}};
  for (const Field& f : fields)
    if (!std::isfinite(f.value) || (f.positive && f.value <= 0.0))
      throw ConfigError(std::string("CameraIntrinsics.") + f.name + " = " + std::to_string(f.value) +
                        (f.positive ? " must be finite and > 0" : " must be finite"));
  if (width < 0 || height < 0)
    throw ConfigError("CameraIntrinsics size " + std::to_string(width) + " x " + std::to_string(height) +
                      " must not be negative");
}

Cloud back_project(std::span<const std::uint16_t> depth, int width, int height, const CameraIntrinsics& k,
                   std::vector<std::uint32_t>* pixels) {
  return sparse(depth, width, height, k, RawDepth{k.depth_scale_m}, pixels);
}

Cloud back_project(std::span<const float> depth_m, int width, int height, const CameraIntrinsics& k,
                   std::vector<std::uint32_t>* pixels) {
  return sparse(depth_m, width, height, k, MetricDepth{}, pixels);
}

Cloud back_project_organized(std::span<const std::uint16_t> depth, int width, int height, const CameraIntrinsics& k) {
  check_size(depth.size(), width, height);
  k.validate();
  const std::vector<double> column = factors(width, k.cx, k.fx);
  constexpr float kNone = std::numeric_limits<float>::quiet_NaN();
  Cloud cloud(depth.size(), Point(kNone, kNone, kNone));
  for (int v = 0; v < height; ++v) {
    const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(width);
    const double row_factor = (v - k.cy) / k.fy;
    for (int u = 0; u < width; ++u) {
      const std::uint16_t raw = depth[row + static_cast<std::size_t>(u)];
      if (raw == 0) continue;
      const double z = raw * k.depth_scale_m;
      cloud[row + static_cast<std::size_t>(u)] = Point(static_cast<float>(column[static_cast<std::size_t>(u)] * z),
                                                       static_cast<float>(row_factor * z), static_cast<float>(z));
    }
  }
  return cloud;
}

}  // namespace ironbag
