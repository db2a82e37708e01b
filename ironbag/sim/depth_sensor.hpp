#pragma once
// A PrimeSense (Asus Xtion / Kinect v1) depth sensor: geometry, working range and the published
// noise model of ../shared/docs/sensor.md. Every noise term can be switched off on its own.
#include <cstdint>
#include <string>

#include <Eigen/Geometry>

namespace ironbag::sim {

/// Pinhole geometry of the depth image (sensor.md "Geometry").
struct CameraIntrinsics {
  int width = 640, height = 480;
  double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
  /// The sensor's VGA mode (the default values).
  static CameraIntrinsics vga() { return {}; }
  /// The sensor's QVGA mode: half the resolution, same field of view.
  static CameraIntrinsics qvga() { return {320, 240, 262.5, 262.5, 159.5, 119.5}; }
};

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
  CameraIntrinsics intrinsics;
  double min_range_m = 0.5;  ///< working range (sensor.md: 0.5-0.8 m to 3.5-4.5 m)
  double max_range_m = 4.5;
  NoiseConfig noise;
  /// Throws ConfigError naming the field that is out of range.
  void validate() const;
};

/// Axial noise sigma [m] at depth z [m] and incidence angle theta [rad] (sensor.md, Nguyen et al.).
double axial_sigma(const NoiseConfig& noise, double z_m, double incidence_rad);
/// Depth step [m] of the disparity quantisation at depth z: k z^2.
double quantisation_step(const NoiseConfig& noise, double z_m);
/// Rounds z to the disparity grid: 1/z is quantised in steps of k.
double quantise_depth(const NoiseConfig& noise, double z_m);

/// Camera pose: camera-to-world transform. Camera frame as the sensor gives points:
/// x right, y down, z forward (optical axis).
using Pose = Eigen::Isometry3d;

/// A camera at `eye` looking at `target`, with world up `up` and a roll [rad] about the
/// optical axis. Throws InputError when eye and target coincide or the view is along `up`.
Pose look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
             const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ(), double roll_rad = 0.0);

}  // namespace ironbag::sim
