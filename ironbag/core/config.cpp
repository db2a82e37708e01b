#include "ironbag/core/config.hpp"

#include <charconv>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <string_view>

#include "ironbag/core/detail/json_fields.hpp"
#include "ironbag/core/error.hpp"

namespace ironbag {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

/// A cell needs three points before its covariance can span the plane whose normal IRON uses
/// (docs/method.md §1-2); with fewer, every eigenvalue ratio is 0/0.
constexpr long long kMinPointsForPlane = 3;
/// Chi-squared(K-1) needs K-1 >= 1 degrees of freedom (docs/method.md §8).
constexpr long long kMinWords = 2;
/// Indentation of config_to_json, for people who edit the file.
constexpr int kJsonIndent = 2;
/// The top-level key that names a preset (preset_config) to start from.
constexpr const char* kPresetKey = "preset";

// ---- range checks of validate(): messages read "<field> must be <rule> (got <value>)" -------

std::string format_value(double value) {
  // Shortest text that reads back as the same double.
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string format_value(long long value) { return std::to_string(value); }
std::string format_value(int value) { return std::to_string(value); }

[[noreturn]] void fail(std::string_view field, std::string_view rule, const std::string& got) {
  throw ConfigError(std::string(field) + " must be " + std::string(rule) + " (got " + got + ")");
}

void require_finite(std::string_view field, double value) {
  if (!std::isfinite(value)) fail(field, "finite", format_value(value));
}

void require_positive(std::string_view field, double value) {
  require_finite(field, value);
  if (!(value > 0.0)) fail(field, "> 0", format_value(value));
}

void require_non_negative(std::string_view field, double value) {
  require_finite(field, value);
  if (!(value >= 0.0)) fail(field, ">= 0", format_value(value));
}

enum class End { Open, Closed };

/// value in the unit interval with the given ends, e.g. (0, 1] is {Open, Closed}.
void require_unit_interval(std::string_view field, double value, End low, End high) {
  require_finite(field, value);
  const bool low_ok = low == End::Open ? value > 0.0 : value >= 0.0;
  const bool high_ok = high == End::Open ? value < 1.0 : value <= 1.0;
  if (!low_ok || !high_ok) {
    const std::string interval = std::string(low == End::Open ? "(" : "[") + "0, 1" + (high == End::Open ? ")" : "]");
    fail(field, "in " + interval, format_value(value));
  }
}

void require_at_least(std::string_view field, long long value, long long minimum) {
  if (value < minimum) fail(field, ">= " + format_value(minimum), format_value(value));
}

void require_at_most(std::string_view field, long long value, long long maximum) {
  if (value > maximum) fail(field, "<= " + format_value(maximum), format_value(value));
}

/// Products that the library stores in an int (descriptor length, seed count) must fit.
void require_int_product(std::string_view what, long long a, long long b) {
  constexpr long long kMax = std::numeric_limits<int>::max();
  if (a * b > kMax) fail(what, "<= " + format_value(kMax), format_value(a * b));
}

void validate_ndt(const NdtConfig& c) {
  require_positive("ndt.cell_size_m", c.cell_size_m);
  require_at_least("ndt.min_points_per_cell", c.min_points_per_cell, kMinPointsForPlane);
  if (c.max_points_per_cell != 0 && c.max_points_per_cell < c.min_points_per_cell)
    fail("ndt.max_points_per_cell", "0 (no cap) or >= ndt.min_points_per_cell = " + format_value(c.min_points_per_cell),
         format_value(c.max_points_per_cell));
  require_unit_interval("ndt.subsample_fraction", c.subsample_fraction, End::Open, End::Closed);
  require_non_negative("ndt.max_range_m", c.max_range_m);
}

void validate_iron(const IronConfig& c) {
  require_positive("iron.radius_m", c.radius_m);
  require_at_least("iron.distance_bins", c.distance_bins, 1);
  require_at_least("iron.angle_bins", c.angle_bins, 1);
  // The distance and angle bins are at least 1 here, so 2*D*A is positive.
  require_int_product("the IRON descriptor length 2*iron.distance_bins*iron.angle_bins", 2LL * c.distance_bins,
                      c.angle_bins);
  if (static_cast<long long>(c.distance_bins) * c.angle_bins > kMaxIronHistogramBins)
    fail("the IRON histogram size iron.distance_bins*iron.angle_bins", "<= " + format_value(kMaxIronHistogramBins),
         format_value(static_cast<long long>(c.distance_bins) * c.angle_bins));
  require_at_least("iron.min_neighbours", c.min_neighbours, 1);
  // l0/l1 and l1/l2 of sorted eigenvalues lie in [0, 1]: 1 keeps every cell for the planarity
  // cut, 0 keeps every cell for the linearity cut (docs/method.md §2).
  require_unit_interval("iron.max_planarity_ratio", c.max_planarity_ratio, End::Open, End::Closed);
  require_unit_interval("iron.min_linearity_ratio", c.min_linearity_ratio, End::Closed, End::Closed);
}

void require_one_of(std::string_view field, const std::string& value, std::initializer_list<const char*> allowed) {
  std::string rule = "one of";
  for (const char* a : allowed) {
    if (value == a) return;
    rule += std::string(" \"") + a + "\"";
  }
  fail(field, rule, "\"" + value + "\"");
}

void validate_classifier(const ClassifierConfig& c) {
  require_one_of("classifier.method", c.method, {"knn", "linear"});
  require_non_negative("classifier.l2", c.l2);
  require_at_least("classifier.max_iterations", c.max_iterations, 1);
  require_unit_interval("classifier.tolerance", c.tolerance, End::Open, End::Open);
  require_unit_interval("classifier.recall", c.recall, End::Closed, End::Open);
  require_at_least("classifier.grid_copies", c.grid_copies, 1);
  require_at_most("classifier.grid_copies", c.grid_copies, kMaxGridCopies);
  require_at_least("classifier.cut_copies", c.cut_copies, 0);
  require_at_most("classifier.cut_copies", c.cut_copies, kMaxCutCopies);
  require_positive("classifier.background_weight", c.background_weight);
  require_unit_interval("classifier.background_probability", c.background_probability, End::Open, End::Closed);
}

void validate_codebook(const CodebookConfig& c) {
  require_at_least("codebook.words", c.words, kMinWords);
  require_at_least("codebook.seed_factor", c.seed_factor, 1);
  require_int_product("the seed count codebook.seed_factor*codebook.words", c.seed_factor, c.words);
  require_at_least("codebook.max_iterations", c.max_iterations, 1);
  require_unit_interval("codebook.tolerance", c.tolerance, End::Closed, End::Open);
  require_at_least("codebook.max_descriptors", c.max_descriptors, 0);
  if (c.max_descriptors != 0 && c.max_descriptors < c.words)
    fail("codebook.max_descriptors", "0 (all) or >= codebook.words = " + format_value(c.words),
         format_value(c.max_descriptors));
}

// ---- the field list shared by config_from_json and config_to_json ---------------------------

/// Calls f(section, key, field) for every field; section "" is the top level (seed).
template <class C, class F>
void for_each_field(C& c, F&& f) {
  f("ndt", "cell_size_m", c.ndt.cell_size_m);
  f("ndt", "min_points_per_cell", c.ndt.min_points_per_cell);
  f("ndt", "max_points_per_cell", c.ndt.max_points_per_cell);
  f("ndt", "subsample_fraction", c.ndt.subsample_fraction);
  f("ndt", "max_range_m", c.ndt.max_range_m);
  f("iron", "radius_m", c.iron.radius_m);
  f("iron", "distance_bins", c.iron.distance_bins);
  f("iron", "angle_bins", c.iron.angle_bins);
  f("iron", "min_neighbours", c.iron.min_neighbours);
  f("iron", "max_planarity_ratio", c.iron.max_planarity_ratio);
  f("iron", "min_linearity_ratio", c.iron.min_linearity_ratio);
  f("whitening", "relative_eigenvalue_floor", c.whitening.relative_eigenvalue_floor);
  f("whitening", "epsilon", c.whitening.epsilon);
  f("codebook", "words", c.codebook.words);
  f("codebook", "seed_factor", c.codebook.seed_factor);
  f("codebook", "max_iterations", c.codebook.max_iterations);
  f("codebook", "tolerance", c.codebook.tolerance);
  f("codebook", "max_descriptors", c.codebook.max_descriptors);
  f("signature", "gamma", c.signature.gamma);
  f("shape", "enabled", c.shape.enabled);
  f("shape", "max_pair_cells", c.shape.max_pair_cells);
  f("shape", "upright", c.shape.upright);
  f("shape", "cell_shapes", c.shape.cell_shapes);
  f("classifier", "method", c.classifier.method);
  f("classifier", "l2", c.classifier.l2);
  f("classifier", "max_iterations", c.classifier.max_iterations);
  f("classifier", "tolerance", c.classifier.tolerance);
  f("classifier", "recall", c.classifier.recall);
  f("classifier", "grid_copies", c.classifier.grid_copies);
  f("classifier", "cut_copies", c.classifier.cut_copies);
  f("classifier", "background_weight", c.classifier.background_weight);
  f("classifier", "background_probability", c.classifier.background_probability);
  f("knn", "neighbours", c.knn.neighbours);
  f("knn", "gamma", c.knn.gamma);
  f("outlier", "method", c.outlier.method);
  f("outlier", "neighbour_rank", c.outlier.neighbour_rank);
  f("outlier", "acceptance", c.outlier.acceptance);
  f("outlier", "p", c.outlier.p);
  f("outlier", "relative_eigenvalue_floor", c.outlier.relative_eigenvalue_floor);
  f("outlier", "shrinkage", c.outlier.shrinkage);
  f("", "seed", c.seed);
}

}  // namespace

void Config::validate() const {
  validate_ndt(ndt);
  validate_iron(iron);
  // A floor of 0 would keep the null directions of docs/method.md §4 and divide by ~0.
  require_unit_interval("whitening.relative_eigenvalue_floor", whitening.relative_eigenvalue_floor, End::Open,
                        End::Open);
  require_non_negative("whitening.epsilon", whitening.epsilon);
  validate_codebook(codebook);
  require_positive("signature.gamma", signature.gamma);
  require_at_least("shape.max_pair_cells", shape.max_pair_cells, 2);
  validate_classifier(classifier);
  require_at_least("knn.neighbours", knn.neighbours, 1);
  require_positive("knn.gamma", knn.gamma);
  require_one_of("outlier.method", outlier.method, {"chi_squared", "neighbour"});
  require_at_least("outlier.neighbour_rank", outlier.neighbour_rank, 1);
  require_unit_interval("outlier.acceptance", outlier.acceptance, End::Open, End::Closed);
  require_unit_interval("outlier.p", outlier.p, End::Open, End::Open);
  require_unit_interval("outlier.relative_eigenvalue_floor", outlier.relative_eigenvalue_floor, End::Open, End::Open);
  // shrinkage: -1 (Ledoit-Wolf) or a fixed intensity in [0, 1].
  if (outlier.shrinkage != -1.0) {
    if (!std::isfinite(outlier.shrinkage)) throw ConfigError("outlier.shrinkage must be finite");
    require_unit_interval("outlier.shrinkage", outlier.shrinkage, End::Closed, End::Closed);
  }
  // seed: every 64-bit value is a valid seed.
}

Config preset_config(const std::string& name) {
  Config c;
  if (name == "default") return c;
  if (name != "paper") throw ConfigError("unknown preset \"" + name + "\" (default or paper)");
  c.shape.enabled = false;
  c.shape.upright = false;
  c.shape.cell_shapes = false;
  c.classifier.method = "knn";
  c.classifier.recall = 0.0;
  c.classifier.grid_copies = 1;
  c.classifier.cut_copies = 0;
  c.outlier.method = "chi_squared";
  return c;
}

const std::vector<std::string>& preset_names() {
  static const std::vector<std::string> names{"default", "paper"};
  return names;
}

Config config_from_json(const std::string& json_text, const std::string& origin, const Config& base) {
  json root = detail::parse_object(json_text, origin, "the config");
  Config config = base;
  if (const auto it = root.find(kPresetKey); it != root.end()) {  // the preset first, then the fields over it
    if (!it->is_string()) detail::wrong_type(origin, kPresetKey, "a string", *it);
    detail::with_origin(origin, [&] { config = preset_config(it->get<std::string>()); });
    root.erase(it);
  }
  detail::read_fields(root, origin, config, [](auto& c, auto&& f) { for_each_field(c, f); });
  detail::with_origin(origin, [&] { config.validate(); });
  return config;
}

std::string config_to_json(const Config& config) {
  const ordered_json root = detail::write_fields(config, [](const auto& c, auto&& f) { for_each_field(c, f); });
  // nlohmann writes doubles in a form that parses back to the same bits.
  return root.dump(kJsonIndent) + "\n";
}

}  // namespace ironbag
