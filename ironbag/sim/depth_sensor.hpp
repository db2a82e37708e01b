#pragma once
// A PrimeSense (Asus Xtion / Kinect v1) depth sensor: geometry, working range and the published
// noise model of ../shared/docs/sensor.md. Every noise term can be switched off on its own.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "ironbag/core/camera.hpp"
#include "ironbag/segment/floor.hpp"

namespace ironbag::sim {

/// Noise terms of sensor.md "Noise". All on by default; each can be switched off.
struct NoiseConfig {
  bool axial = true;             ///< Gaussian depth noise sigma_z(z, theta) (Nguyen et al. 2012)
  double axial_a_m = 0.0012;     ///< sigma_z = a + b (z - z0)^2 + c theta^2 / (sqrt(z) (pi/2 - theta)^2)
  double axial_b_per_m = 0.0019;
  double axial_z0_m = 0.4;
  double axial_angle_c_m = 0.0001;  ///< angular term of Nguyen et al. (rises at grazing incidence)
  bool quantisation = true;      ///< disparity quantisation: depth step = k z^2
  double quantisation_k_per_m = 0.0028;  ///< k [1/m]: 7 cm step at 5 m (Khoshelham & Elberink 2012)
  bool lateral = true;           ///< the ray of a pixel is jittered by this many pixels (1 sigma)
  double lateral_sigma_px = 0.8;
  bool grazing_dropout = true;   ///< no depth when the incidence angle exceeds the limit
  double max_incidence_deg = 80.0;
  bool edge_dropout = true;      ///< no depth next to a depth discontinuity
  double edge_jump_relative = 0.05;  ///< neighbours differing by more than this fraction of z
  int edge_dropout_px = 1;       ///< pixels removed on each side of a discontinuity
  bool projector_shadow = true;  ///< no depth where the projector cannot see the surface
  double projector_baseline_m = 0.075;  ///< projector offset along the camera's +x axis

  /// All terms off: the exact geometry (tests).
  static NoiseConfig none();
};

/// The whole sensor model.
struct SensorConfig {
  CameraIntrinsics intrinsics;  ///< pinhole geometry (sensor.md "Geometry"); ironbag/core/camera.hpp
  double min_range_m = 0.5;  ///< working range (sensor.md: 0.5-0.8 m to 3.5-4.5 m)
  double max_range_m = 4.5;
  NoiseConfig noise;
  /// Throws ConfigError naming the field that is out of range.
  void validate() const;
};

/// Axial noise sigma [m] at depth z [m] and incidence angle theta [rad] (sensor.md, Nguyen et al.).
/// sensor.md "Noise": sigma_z(z) = 0.0012 + 0.0019 (z - 0.4)^2 for incidence under ~60 degrees;
/// Nguyen et al. add 0.0001/sqrt(z) * theta^2 / (pi/2 - theta)^2, which rises sharply at grazing.
/// Inline (as quantisation_step) so that the floor removal's per-point loop vectorises.
inline double axial_sigma(const NoiseConfig& noise, double z_m, double incidence_rad) {
  constexpr double kMinRest = 1e-9;  // (pi/2 - theta) never below this: no division by zero
  const double dz = z_m - noise.axial_z0_m;
  const double base = noise.axial_a_m + noise.axial_b_per_m * dz * dz;
  const double rest = std::max(std::numbers::pi / 2 - incidence_rad, kMinRest);
  return base + noise.axial_angle_c_m / std::sqrt(z_m) * incidence_rad * incidence_rad / (rest * rest);
}
/// Depth step [m] of the disparity quantisation at depth z: k z^2.
inline double quantisation_step(const NoiseConfig& noise, double z_m) { return noise.quantisation_k_per_m * z_m * z_m; }
/// Rounds z to the disparity grid: 1/z is quantised in steps of k. Disparity is proportional to
/// 1/z and read in fixed sub-pixel steps, so 1/z is quantised uniformly; the depth step is then
/// k z^2 (Khoshelham & Elberink 2012). Inline, so that the render's loop over pixels vectorises.
inline double quantise_depth(const NoiseConfig& noise, double z_m) {
  const double k = noise.quantisation_k_per_m;
  const double steps = std::round(1.0 / (z_m * k));
  return steps > 0 ? 1.0 / (steps * k) : z_m;
}

/// The sensor's noise at normal incidence, for the floor removal's inlier distances
/// (segment/floor.hpp): the axial and quantisation terms that are on, and the lateral ray jitter
/// in radians (lateral_sigma_px over the smaller focal length).
DepthNoise depth_noise(const SensorConfig& sensor);

/// Camera pose: camera-to-world transform. Camera frame as the sensor gives points:
/// x right, y down, z forward (optical axis).
using Pose = Eigen::Isometry3d;

/// A camera at `eye` looking at `target`, with world up `up` and a roll [rad] about the
/// optical axis. Throws InputError when eye and target coincide or the view is along `up`.
Pose look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
             const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ(), double roll_rad = 0.0);

}  // namespace ironbag::sim
