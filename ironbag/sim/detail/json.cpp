#include "ironbag/sim/detail/json.hpp"

#include <Eigen/Geometry>

namespace ironbag::sim::detail {

nlohmann::json pose_json(const Pose& pose) {
  const Eigen::Quaterniond q(pose.linear());
  const Eigen::Vector3d t = pose.translation();
  return {{"position_m", {t.x(), t.y(), t.z()}}, {"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

nlohmann::json sensor_json(const SensorConfig& s) {
  const auto& k = s.intrinsics;
  const auto& n = s.noise;
  return {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy},
          {"min_range_m", s.min_range_m}, {"max_range_m", s.max_range_m},
          {"noise", {{"axial", n.axial}, {"axial_a_m", n.axial_a_m}, {"axial_b_per_m", n.axial_b_per_m},
                     {"axial_z0_m", n.axial_z0_m}, {"axial_angle_c_m", n.axial_angle_c_m},
                     {"quantisation", n.quantisation}, {"quantisation_k_per_m", n.quantisation_k_per_m},
                     {"lateral", n.lateral}, {"lateral_sigma_px", n.lateral_sigma_px},
                     {"grazing_dropout", n.grazing_dropout}, {"max_incidence_deg", n.max_incidence_deg},
                     {"edge_dropout", n.edge_dropout}, {"edge_jump_relative", n.edge_jump_relative},
                     {"edge_dropout_px", n.edge_dropout_px}, {"projector_shadow", n.projector_shadow},
                     {"projector_baseline_m", n.projector_baseline_m}}}};
}

}  // namespace ironbag::sim::detail
