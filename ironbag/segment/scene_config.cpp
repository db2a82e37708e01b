#include "ironbag/segment/scene_config.hpp"

#include <cmath>

#include "ironbag/core/detail/json_fields.hpp"
#include "ironbag/core/error.hpp"

namespace ironbag {
namespace {

using nlohmann::json;

template <class C, class F>
void for_each_field(C& c, F&& f) {
  f("", "remove_floor", c.remove_floor);
  f("floor", "iterations", c.floor.iterations);
  f("floor", "max_iterations", c.floor.max_iterations);
  f("floor", "confidence", c.floor.confidence);
  f("floor", "sample_points", c.floor.sample_points);
  f("floor", "refine_iterations", c.floor.refine_iterations);
  f("floor", "min_threshold_m", c.floor.min_threshold_m);
  f("floor", "noise_sigmas", c.floor.noise_sigmas);
  f("floor", "fixed_threshold_m", c.floor.fixed_threshold_m);
  f("floor", "max_normal_angle_deg", c.floor.max_normal_angle_deg);
  f("floor", "max_below_fraction", c.floor.max_below_fraction);
  f("floor", "below_margin_m", c.floor.below_margin_m);
  f("floor", "min_inlier_fraction", c.floor.min_inlier_fraction);
  f("", "level_max_angle_deg", c.level_max_angle_deg);
  f("", "noise_model", c.noise_model);
  f("noise", "axial_a_m", c.noise.axial_a_m);
  f("noise", "axial_b_per_m", c.noise.axial_b_per_m);
  f("noise", "axial_z0_m", c.noise.axial_z0_m);
  f("noise", "quantisation_k_per_m", c.noise.quantisation_k_per_m);
  f("noise", "lateral_rad", c.noise.lateral_rad);
  f("walls", "enabled", c.walls.enabled);
  f("walls", "max_walls", c.walls.max_walls);
  f("walls", "max_normal_angle_deg", c.walls.max_normal_angle_deg);
  f("walls", "min_inlier_fraction", c.walls.min_inlier_fraction);
  f("walls", "min_inliers", c.walls.min_inliers);
  f("walls", "min_width_m", c.walls.min_width_m);
  f("walls", "min_height_m", c.walls.min_height_m);
  f("dbscan", "eps_m", c.dbscan.eps_m);
  f("dbscan", "min_points", c.dbscan.min_points);
  f("", "cluster_min_points_per_cell", c.cluster_min_points_per_cell);
  f("stacking", "enabled", c.stacking.enabled);
  f("stacking", "min_lift_m", c.stacking.min_lift_m);
  f("stacking", "max_gap_m", c.stacking.max_gap_m);
  f("stacking", "tolerance_m", c.stacking.tolerance_m);
  f("stacking", "footprint_cell_m", c.stacking.footprint_cell_m);
  f("stacking", "min_under_share", c.stacking.min_under_share);
  f("stacking", "overhang", c.stacking.overhang);
  f("stacking", "overhang_gap_m", c.stacking.overhang_gap_m);
  f("fragments", "enabled", c.fragments.enabled);
  f("fragments", "max_cells", c.fragments.max_cells);
  f("fragments", "max_gap_m", c.fragments.max_gap_m);
  f("", "min_object_cells", c.min_object_cells);
  f("", "min_object_height_m", c.min_object_height_m);
  f("", "max_range_m", c.max_range_m);
  f("", "reject", c.reject);
  f("", "seed", c.seed);
}

void require(bool ok, const std::string& what) {
  if (!ok) throw ConfigError(what);
}

bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }
bool in_unit(double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; }

}  // namespace

void SceneConfig::validate() const {
  require(floor.iterations >= 1, "floor.iterations must be >= 1");
  require(floor.max_iterations >= floor.iterations, "floor.max_iterations must be >= floor.iterations");
  require(std::isfinite(floor.confidence) && floor.confidence > 0.0 && floor.confidence < 1.0,
          "floor.confidence must be in (0, 1)");
  require(floor.sample_points >= 3, "floor.sample_points must be >= 3");
  require(floor.refine_iterations >= 0, "floor.refine_iterations must be >= 0");
  require(std::isfinite(floor.min_threshold_m) && floor.min_threshold_m >= 0.0, "floor.min_threshold_m must be >= 0");
  require(finite_positive(floor.noise_sigmas), "floor.noise_sigmas must be > 0");
  require(finite_positive(floor.fixed_threshold_m), "floor.fixed_threshold_m must be > 0");
  require(std::isfinite(floor.max_normal_angle_deg) && floor.max_normal_angle_deg >= 0.0 &&
              floor.max_normal_angle_deg <= 90.0,
          "floor.max_normal_angle_deg must be in [0, 90]");
  require(in_unit(floor.max_below_fraction), "floor.max_below_fraction must be in [0, 1]");
  require(std::isfinite(floor.below_margin_m) && floor.below_margin_m >= 0.0, "floor.below_margin_m must be >= 0");
  require(in_unit(floor.min_inlier_fraction), "floor.min_inlier_fraction must be in [0, 1]");
  for (const double v : {noise.axial_a_m, noise.axial_b_per_m, noise.quantisation_k_per_m, noise.lateral_rad})
    require(std::isfinite(v) && v >= 0.0, "noise terms must be finite and >= 0");
  require(std::isfinite(noise.axial_z0_m), "noise.axial_z0_m must be finite");
  require(std::isfinite(level_max_angle_deg) && level_max_angle_deg >= 0.0 && level_max_angle_deg <= 90.0,
          "level_max_angle_deg must be in [0, 90]");
  if (up) require(up->allFinite() && up->norm() > 0.0, "up must be a finite non-zero vector");
  require(walls.max_walls >= 0, "walls.max_walls must be >= 0");
  require(std::isfinite(walls.max_normal_angle_deg) && walls.max_normal_angle_deg >= 0.0 &&
              walls.max_normal_angle_deg <= 90.0,
          "walls.max_normal_angle_deg must be in [0, 90]");
  require(in_unit(walls.min_inlier_fraction), "walls.min_inlier_fraction must be in [0, 1]");
  require(walls.min_inliers >= 3, "walls.min_inliers must be >= 3");
  require(std::isfinite(walls.min_width_m) && walls.min_width_m >= 0.0, "walls.min_width_m must be >= 0");
  require(std::isfinite(walls.min_height_m) && walls.min_height_m >= 0.0, "walls.min_height_m must be >= 0");
  require(std::isfinite(min_object_height_m), "min_object_height_m must be finite");
  dbscan.validate();
  require(cluster_min_points_per_cell >= 1, "cluster_min_points_per_cell must be >= 1");
  stacking.validate();
  fragments.validate();
  require(min_object_cells >= 1, "min_object_cells must be >= 1");
  require(std::isfinite(max_range_m) && max_range_m >= 0.0, "max_range_m must be finite and >= 0");
  if (acceptance) require(in_unit(*acceptance), "acceptance must be in [0, 1]");
}

FloorRemovalConfig floor_search(const SceneConfig& config, std::optional<Eigen::Vector3d>& up) {
  FloorRemovalConfig floor = config.floor;
  up = config.up;
  if (!up && config.level_max_angle_deg < 90.0) {
    up = Eigen::Vector3d(0.0, -1.0, 0.0);
    floor.max_normal_angle_deg = config.level_max_angle_deg;
  }
  return floor;
}

SceneConfig scene_config_from_json(const std::string& json_text, const std::string& origin) {
  json root = detail::parse_object(json_text, origin, "the scene config");
  SceneConfig config;
  if (const auto it = root.find("up"); it != root.end()) {  // a vector or null, not a scalar field
    if (!it->is_null()) {
      if (!it->is_array() || it->size() != 3 || !(*it)[0].is_number() || !(*it)[1].is_number() || !(*it)[2].is_number())
        detail::wrong_type(origin, "up", "[x, y, z] or null", *it);
      config.up = Eigen::Vector3d((*it)[0].get<double>(), (*it)[1].get<double>(), (*it)[2].get<double>());
    }
    root.erase(it);
  }
  if (const auto it = root.find("acceptance"); it != root.end()) {  // a number, or null: the model's own
    if (it->is_null()) {
      config.acceptance.reset();
    } else {
      if (!it->is_number()) detail::wrong_type(origin, "acceptance", "a number in [0, 1] or null", *it);
      config.acceptance = it->get<double>();
    }
    root.erase(it);
  }
  detail::read_fields(root, origin, config, [](auto& c, auto&& f) { for_each_field(c, f); });
  detail::with_origin(origin, [&] { config.validate(); });
  return config;
}

std::string scene_config_to_json(const SceneConfig& config) {
  nlohmann::ordered_json root = detail::write_fields(config, [](auto& c, auto&& f) { for_each_field(c, f); });
  root["up"] = config.up ? nlohmann::ordered_json::array({config.up->x(), config.up->y(), config.up->z()})
                         : nlohmann::ordered_json(nullptr);
  root["acceptance"] = config.acceptance ? nlohmann::ordered_json(*config.acceptance) : nlohmann::ordered_json(nullptr);
  return root.dump(2) + "\n";
}

}  // namespace ironbag
