#include "ironbag/sim/depth_sensor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "ironbag/core/error.hpp"

namespace ironbag::sim {
namespace {
constexpr double kMinNorm = 1e-9;  // below this a direction is degenerate

void require(bool ok, const std::string& field) {
  if (!ok) throw ConfigError("sensor config: " + field + " out of range");
}
}  // namespace

NoiseConfig NoiseConfig::none() {
  NoiseConfig n;
  n.axial = n.quantisation = n.lateral = false;
  n.grazing_dropout = n.edge_dropout = n.projector_shadow = false;
  return n;
}

void SensorConfig::validate() const {
  const auto& k = intrinsics;
  require(k.width > 0 && k.height > 0, "intrinsics width/height");
  require(k.fx > 0 && k.fy > 0, "intrinsics fx/fy");
  k.validate();  // finite values and a positive depth unit
  require(min_range_m > 0 && max_range_m > min_range_m, "min_range_m/max_range_m");
  require(noise.axial_a_m >= 0 && noise.axial_b_per_m >= 0 && noise.axial_angle_c_m >= 0, "noise.axial_*");
  require(noise.quantisation_k_per_m > 0, "noise.quantisation_k_per_m");
  require(noise.lateral_sigma_px >= 0, "noise.lateral_sigma_px");
  require(noise.max_incidence_deg > 0 && noise.max_incidence_deg <= 90, "noise.max_incidence_deg");
  require(noise.edge_jump_relative > 0 && noise.edge_dropout_px >= 0, "noise.edge_*");
  require(noise.projector_baseline_m >= 0, "noise.projector_baseline_m");
}

Pose look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up,
             double roll_rad) {
  const Eigen::Vector3d forward = target - eye;
  if (forward.norm() < kMinNorm) throw InputError("look_at: eye and target coincide");
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d right = z.cross(up);
  if (right.norm() < kMinNorm) throw InputError("look_at: view direction is parallel to up");
  const Eigen::Vector3d x = right.normalized();
  const Eigen::Vector3d y = z.cross(x);  // image rows go down
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  Pose pose = Pose::Identity();
  pose.linear() = r * Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = eye;
  return pose;
}

DepthNoise depth_noise(const SensorConfig& sensor) {
  const NoiseConfig& n = sensor.noise;
  DepthNoise d;
  if (n.axial) {
    d.axial_a_m = n.axial_a_m;
    d.axial_b_per_m = n.axial_b_per_m;
    d.axial_z0_m = n.axial_z0_m;
  }
  if (n.quantisation) d.quantisation_k_per_m = n.quantisation_k_per_m;
  if (n.lateral) d.lateral_rad = n.lateral_sigma_px / std::min(sensor.intrinsics.fx, sensor.intrinsics.fy);
  return d;
}

}  // namespace ironbag::sim
