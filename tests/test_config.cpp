// Config: validation of every field, JSON round trip, and the errors of config_from_json.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "ironbag/core/config.hpp"
#include "ironbag/core/error.hpp"

namespace ironbag {
namespace {

using nlohmann::json;

/// The ConfigError message of f(), or a test failure when f does not throw one.
std::string config_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError thrown";
  return {};
}

std::string validate_error(const Config& c) {
  return config_error([&] { c.validate(); });
}

std::string from_json_error(const std::string& text) {
  return config_error([&] { config_from_json(text, "my.json"); });
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Every field differs from its default and is still valid; doubles chosen without a short
/// decimal form.
Config changed_config() {
  Config c;
  c.ndt.cell_size_m = 0.1 / 3.0;
  c.ndt.min_points_per_cell = 4;
  c.ndt.max_points_per_cell = 77;
  c.ndt.subsample_fraction = 0.2 + 0.1;  // 0.30000000000000004
  c.ndt.max_range_m = 4.75;
  c.iron.radius_m = std::sqrt(0.2);
  c.iron.distance_bins = 4;
  c.iron.angle_bins = 6;
  c.iron.min_neighbours = 7;
  c.iron.max_planarity_ratio = 0.85;
  c.iron.min_linearity_ratio = 1.0 / 7.0;
  c.whitening.relative_eigenvalue_floor = 2.5e-7;
  c.whitening.epsilon = 0.0625;
  c.codebook.words = 40;
  c.codebook.seed_factor = 20;
  c.codebook.max_iterations = 300;
  c.codebook.tolerance = std::nextafter(1e-3, 1.0);
  c.codebook.max_descriptors = 123456789012LL;  // beyond int
  c.signature.gamma = 0.0123456789012345;
  c.shape.enabled = false;
  c.shape.max_pair_cells = 100;
  c.shape.upright = false;
  c.shape.cell_shapes = false;
  c.classifier.method = "knn";
  c.classifier.l2 = 1.0 / 3.0;
  c.classifier.max_iterations = 77;
  c.classifier.tolerance = 2.5e-6;
  c.classifier.recall = 0.125;
  c.classifier.grid_copies = 3;
  c.classifier.cut_copies = 2;
  c.classifier.background_weight = 0.75;
  c.classifier.background_probability = 0.9;
  c.knn.neighbours = 9;
  c.knn.gamma = std::exp(1.0);
  c.outlier.method = "chi_squared";
  c.outlier.neighbour_rank = 11;
  c.outlier.acceptance = 0.7 + 0.2;  // 0.8999999999999999
  c.outlier.p = std::nextafter(1.0, 0.0);
  c.outlier.relative_eigenvalue_floor = 3e-10;
  c.outlier.shrinkage = 0.25;
  c.seed = std::numeric_limits<std::uint64_t>::max();  // beyond int64
  return c;
}

TEST(Config, DefaultsAreValidAndKeepThePapersParameters) {
  const Config c;
  EXPECT_NO_THROW(c.validate());
  // The default method: the paper's stages up to the signature, then the linear classifier on
  // signature and shape, and the neighbour rejection.
  EXPECT_EQ(c.classifier.method, "linear");
  EXPECT_TRUE(c.shape.enabled);
  EXPECT_EQ(c.outlier.method, "neighbour");
  EXPECT_EQ(c.ndt.cell_size_m, 0.05);
  EXPECT_EQ(c.iron.radius_m, 0.5);
  EXPECT_EQ(c.iron.dimension(), 48);
  EXPECT_EQ(c.codebook.words, 50);
  EXPECT_EQ(c.signature.gamma, 0.01);
  EXPECT_EQ(c.knn.neighbours, 17);
  EXPECT_EQ(c.knn.gamma, 2.0);
  EXPECT_EQ(c.outlier.p, 0.999);
}

TEST(Config, JsonKeysAreExactlyTheFieldNames) {
  const std::map<std::string, std::set<std::string>> expected = {
      {"ndt", {"cell_size_m", "min_points_per_cell", "max_points_per_cell", "subsample_fraction", "max_range_m"}},
      {"iron",
       {"radius_m", "distance_bins", "angle_bins", "min_neighbours", "max_planarity_ratio", "min_linearity_ratio"}},
      {"whitening", {"relative_eigenvalue_floor", "epsilon"}},
      {"codebook", {"words", "seed_factor", "max_iterations", "tolerance", "max_descriptors"}},
      {"signature", {"gamma"}},
      {"shape", {"enabled", "max_pair_cells", "upright", "cell_shapes"}},
      {"classifier",
       {"method", "l2", "max_iterations", "tolerance", "recall", "grid_copies", "cut_copies", "background_weight",
        "background_probability"}},
      {"knn", {"neighbours", "gamma"}},
      {"outlier", {"method", "neighbour_rank", "acceptance", "p", "relative_eigenvalue_floor", "shrinkage"}},
  };
  const json j = json::parse(config_to_json(Config{}));
  std::set<std::string> top;
  for (const auto& item : j.items()) top.insert(item.key());
  std::set<std::string> expected_top{"seed"};
  for (const auto& [section, keys] : expected) {
    expected_top.insert(section);
    ASSERT_TRUE(j.contains(section)) << section;
    std::set<std::string> got;
    for (const auto& item : j[section].items()) got.insert(item.key());
    EXPECT_EQ(got, keys) << section;
  }
  EXPECT_EQ(top, expected_top);
  EXPECT_EQ(j["ndt"]["cell_size_m"].get<double>(), 0.05);
  EXPECT_EQ(j["seed"].get<std::uint64_t>(), 1u);
}

TEST(Config, RoundTripKeepsEveryChangedField) {
  const Config c = changed_config();
  ASSERT_NO_THROW(c.validate());
  const std::string text = config_to_json(c);
  // Every leaf of the changed config differs from the default one, so the round trip below
  // covers every field.
  const json changed = json::parse(text).flatten(), defaults = json::parse(config_to_json(Config{})).flatten();
  ASSERT_EQ(changed.size(), defaults.size());
  for (const auto& item : changed.items()) EXPECT_NE(item.value(), defaults.at(item.key())) << item.key();

  const Config back = config_from_json(text);
  EXPECT_EQ(config_to_json(back), text);
  EXPECT_TRUE(same_bits(back.ndt.cell_size_m, c.ndt.cell_size_m));
  EXPECT_TRUE(same_bits(back.ndt.subsample_fraction, c.ndt.subsample_fraction));
  EXPECT_TRUE(same_bits(back.iron.radius_m, c.iron.radius_m));
  EXPECT_TRUE(same_bits(back.iron.min_linearity_ratio, c.iron.min_linearity_ratio));
  EXPECT_TRUE(same_bits(back.codebook.tolerance, c.codebook.tolerance));
  EXPECT_TRUE(same_bits(back.signature.gamma, c.signature.gamma));
  EXPECT_TRUE(same_bits(back.knn.gamma, c.knn.gamma));
  EXPECT_TRUE(same_bits(back.outlier.p, c.outlier.p));
  EXPECT_EQ(back.ndt.max_points_per_cell, 77);
  EXPECT_EQ(back.iron.distance_bins, 4);
  EXPECT_EQ(back.iron.angle_bins, 6);
  EXPECT_EQ(back.codebook.words, 40);
  EXPECT_EQ(back.codebook.max_descriptors, 123456789012LL);
  EXPECT_EQ(back.knn.neighbours, 9);
  EXPECT_EQ(back.seed, std::numeric_limits<std::uint64_t>::max());
}

TEST(Config, RandomDoublesSurviveTextBitExactly) {
  std::mt19937_64 rng(20240501);
  std::uniform_real_distribution<double> mantissa(0.5, 1.0), unit(0.0, 1.0);
  std::uniform_int_distribution<int> exponent(-1070, 1020);
  for (int trial = 0; trial < 2000; ++trial) {
    Config c;
    c.ndt.cell_size_m = std::ldexp(mantissa(rng), exponent(rng));
    c.iron.radius_m = std::ldexp(mantissa(rng), exponent(rng));
    c.signature.gamma = std::ldexp(mantissa(rng), exponent(rng));
    c.knn.gamma = std::ldexp(mantissa(rng), exponent(rng));
    c.outlier.p = std::max(unit(rng), std::numeric_limits<double>::denorm_min());
    c.seed = rng();
    const Config back = config_from_json(config_to_json(c));
    ASSERT_TRUE(same_bits(back.ndt.cell_size_m, c.ndt.cell_size_m)) << c.ndt.cell_size_m;
    ASSERT_TRUE(same_bits(back.iron.radius_m, c.iron.radius_m)) << c.iron.radius_m;
    ASSERT_TRUE(same_bits(back.signature.gamma, c.signature.gamma)) << c.signature.gamma;
    ASSERT_TRUE(same_bits(back.knn.gamma, c.knn.gamma)) << c.knn.gamma;
    ASSERT_TRUE(same_bits(back.outlier.p, c.outlier.p)) << c.outlier.p;
    ASSERT_EQ(back.seed, c.seed);
  }
  Config tiny;
  tiny.ndt.cell_size_m = std::numeric_limits<double>::denorm_min();
  tiny.iron.radius_m = std::numeric_limits<double>::max();
  const Config back = config_from_json(config_to_json(tiny));
  EXPECT_TRUE(same_bits(back.ndt.cell_size_m, tiny.ndt.cell_size_m));
  EXPECT_TRUE(same_bits(back.iron.radius_m, tiny.iron.radius_m));
}

TEST(Config, MissingFieldsKeepTheirDefaults) {
  EXPECT_EQ(config_to_json(config_from_json("{}")), config_to_json(Config{}));
  const Config c = config_from_json(R"({"iron": {"radius_m": 0.4}, "knn": {}, "seed": 99})");
  Config expected;
  expected.iron.radius_m = 0.4;
  expected.seed = 99;
  EXPECT_EQ(config_to_json(c), config_to_json(expected));
  // An integer is accepted for a double field.
  EXPECT_EQ(config_from_json(R"({"iron": {"radius_m": 1}})").iron.radius_m, 1.0);
}

TEST(Config, UnknownKeysAreNamed) {
  EXPECT_EQ(from_json_error(R"({"iron": {"radius": 0.4}})"), "my.json: unknown key 'iron.radius'");
  EXPECT_EQ(from_json_error(R"({"nd": {"cell_size_m": 0.1}})"), "my.json: unknown key 'nd'");
  EXPECT_EQ(from_json_error(R"({"seeds": 3})"), "my.json: unknown key 'seeds'");
  EXPECT_EQ(from_json_error(R"({"cell_size_m": 0.1})"), "my.json: unknown key 'cell_size_m'");
  // A field name put in the wrong section.
  EXPECT_EQ(from_json_error(R"({"knn": {"p": 0.9}})"), "my.json: unknown key 'knn.p'");
}

TEST(Config, WrongTypesNameTheKeyAndTheExpectedType) {
  struct Case {
    std::string json, key, expected;
  };
  const std::vector<Case> cases = {
      {R"({"iron": {"distance_bins": "3"}})", "'iron.distance_bins'", "must be an integer"},
      {R"({"iron": {"distance_bins": 3.5}})", "'iron.distance_bins'", "must be an integer"},
      {R"({"iron": {"distance_bins": 3000000000}})", "'iron.distance_bins'", "must be an integer in"},
      {R"({"ndt": {"min_points_per_cell": 1e1}})", "'ndt.min_points_per_cell'", "must be an integer"},
      {R"({"ndt": {"cell_size_m": true}})", "'ndt.cell_size_m'", "must be a number"},
      {R"({"ndt": {"cell_size_m": null}})", "'ndt.cell_size_m'", "must be a number (got null)"},
      {R"({"ndt": {"cell_size_m": [0.1]}})", "'ndt.cell_size_m'", "must be a number (got array)"},
      {R"({"codebook": {"max_descriptors": "all"}})", "'codebook.max_descriptors'", "must be an integer"},
      {R"({"seed": -1})", "'seed'", "must be a non-negative integer"},
      {R"({"seed": 1.5})", "'seed'", "must be a non-negative integer"},
      {R"({"ndt": 5})", "'ndt'", "must be an object"},
  };
  for (const Case& c : cases) {
    const std::string message = from_json_error(c.json);
    EXPECT_EQ(message.rfind("my.json: ", 0), 0u) << message;
    EXPECT_NE(message.find(c.key), std::string::npos) << c.json << " -> " << message;
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.json << " -> " << message;
  }
  EXPECT_EQ(from_json_error(R"({"iron": {"angle_bins": "8"}})"),
            "my.json: 'iron.angle_bins' must be an integer in [-2147483648, 2147483647] (got string \"8\")");
}

TEST(Config, InvalidJsonGivesTheParseError) {
  const std::string message = from_json_error(R"({"ndt": {"cell_size_m": 0.1)");
  EXPECT_EQ(message.rfind("my.json: invalid JSON: ", 0), 0u) << message;
  EXPECT_NE(message.find("parse error"), std::string::npos) << message;
  EXPECT_NE(from_json_error("").find("invalid JSON"), std::string::npos);
  EXPECT_NE(from_json_error("[1, 2]").find("must be a JSON object"), std::string::npos);
}

TEST(Config, ValuesFromJsonAreValidated) {
  EXPECT_EQ(from_json_error(R"({"ndt": {"cell_size_m": -1}})"), "my.json: ndt.cell_size_m must be > 0 (got -1)");
  EXPECT_EQ(from_json_error(R"({"codebook": {"words": 1}})"), "my.json: codebook.words must be >= 2 (got 1)");
  EXPECT_EQ(from_json_error(R"({"classifier": {"grid_copies": 6}})"), "my.json: classifier.grid_copies must be <= 5 (got 6)");
  EXPECT_EQ(from_json_error(R"({"classifier": {"cut_copies": -1}})"), "my.json: classifier.cut_copies must be >= 0 (got -1)");
  // JSON has no infinity; a number beyond double is a JSON error, not a silent inf.
  const std::string overflow = from_json_error(R"({"ndt": {"cell_size_m": 1e999}})");
  EXPECT_EQ(overflow.rfind("my.json: invalid JSON: ", 0), 0u) << overflow;
  EXPECT_NE(overflow.find("1e999"), std::string::npos) << overflow;
}

TEST(Config, ValidateNamesTheFieldOutOfRange) {
  EXPECT_EQ(validate_error([] {
              Config c;
              c.ndt.cell_size_m = -1;
              return c;
            }()),
            "ndt.cell_size_m must be > 0 (got -1)");

  struct Case {
    std::string field;
    std::function<void(Config&)> spoil;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Case> cases = {
      {"ndt.cell_size_m", [](Config& c) { c.ndt.cell_size_m = 0.0; }},
      {"ndt.cell_size_m", [=](Config& c) { c.ndt.cell_size_m = nan; }},
      {"ndt.min_points_per_cell", [](Config& c) { c.ndt.min_points_per_cell = 2; }},
      {"ndt.max_points_per_cell", [](Config& c) { c.ndt.max_points_per_cell = 4; }},
      {"ndt.max_points_per_cell", [](Config& c) { c.ndt.max_points_per_cell = -1; }},
      {"ndt.subsample_fraction", [](Config& c) { c.ndt.subsample_fraction = 0.0; }},
      {"ndt.subsample_fraction", [](Config& c) { c.ndt.subsample_fraction = 1.5; }},
      {"ndt.max_range_m", [](Config& c) { c.ndt.max_range_m = -0.5; }},
      {"ndt.max_range_m", [](Config& c) { c.ndt.max_range_m = std::numeric_limits<double>::infinity(); }},
      {"iron.radius_m", [](Config& c) { c.iron.radius_m = -0.5; }},
      {"iron.distance_bins", [](Config& c) { c.iron.distance_bins = 0; }},
      {"iron.angle_bins", [](Config& c) { c.iron.angle_bins = -3; }},
      {"iron.distance_bins", [](Config& c) { c.iron.distance_bins = c.iron.angle_bins = 50000; }},
      {"iron.distance_bins*iron.angle_bins", [](Config& c) { c.iron.distance_bins = 4, c.iron.angle_bins = 257; }},
      {"iron.min_neighbours", [](Config& c) { c.iron.min_neighbours = 0; }},
      {"iron.max_planarity_ratio", [](Config& c) { c.iron.max_planarity_ratio = 0.0; }},
      {"iron.max_planarity_ratio", [](Config& c) { c.iron.max_planarity_ratio = 1.01; }},
      {"iron.min_linearity_ratio", [](Config& c) { c.iron.min_linearity_ratio = -0.1; }},
      {"iron.min_linearity_ratio", [](Config& c) { c.iron.min_linearity_ratio = 1.5; }},
      {"whitening.relative_eigenvalue_floor", [](Config& c) { c.whitening.relative_eigenvalue_floor = 0.0; }},
      {"whitening.relative_eigenvalue_floor", [](Config& c) { c.whitening.relative_eigenvalue_floor = 1.0; }},
      {"whitening.epsilon", [](Config& c) { c.whitening.epsilon = -0.1; }},
      {"whitening.epsilon", [](Config& c) { c.whitening.epsilon = std::numeric_limits<double>::quiet_NaN(); }},
      {"codebook.words", [](Config& c) { c.codebook.words = 1; }},
      {"codebook.seed_factor", [](Config& c) { c.codebook.seed_factor = 0; }},
      {"codebook.seed_factor", [](Config& c) { c.codebook.seed_factor = 100000000; }},
      {"codebook.max_iterations", [](Config& c) { c.codebook.max_iterations = 0; }},
      {"codebook.tolerance", [](Config& c) { c.codebook.tolerance = -1e-4; }},
      {"codebook.tolerance", [](Config& c) { c.codebook.tolerance = 1.0; }},
      {"codebook.max_descriptors", [](Config& c) { c.codebook.max_descriptors = -1; }},
      {"codebook.max_descriptors", [](Config& c) { c.codebook.max_descriptors = 49; }},
      {"signature.gamma", [](Config& c) { c.signature.gamma = 0.0; }},
      {"shape.max_pair_cells", [](Config& c) { c.shape.max_pair_cells = 1; }},
      {"classifier.method", [](Config& c) { c.classifier.method = "svm"; }},
      {"classifier.l2", [](Config& c) { c.classifier.l2 = -1e-3; }},
      {"classifier.max_iterations", [](Config& c) { c.classifier.max_iterations = 0; }},
      {"classifier.tolerance", [](Config& c) { c.classifier.tolerance = 0.0; }},
      {"classifier.grid_copies", [](Config& c) { c.classifier.grid_copies = 0; }},
      {"classifier.grid_copies", [](Config& c) { c.classifier.grid_copies = kMaxGridCopies + 1; }},
      {"classifier.cut_copies", [](Config& c) { c.classifier.cut_copies = -1; }},
      {"classifier.cut_copies", [](Config& c) { c.classifier.cut_copies = kMaxCutCopies + 1; }},
      {"classifier.background_weight", [](Config& c) { c.classifier.background_weight = 0.0; }},
      {"classifier.background_probability", [](Config& c) { c.classifier.background_probability = 0.0; }},
      {"classifier.background_probability", [](Config& c) { c.classifier.background_probability = 1.5; }},
      {"outlier.method", [](Config& c) { c.outlier.method = "Chi_Squared"; }},
      {"outlier.neighbour_rank", [](Config& c) { c.outlier.neighbour_rank = 0; }},
      {"outlier.acceptance", [](Config& c) { c.outlier.acceptance = 0.0; }},
      {"outlier.acceptance", [](Config& c) { c.outlier.acceptance = 1.5; }},
      {"knn.neighbours", [](Config& c) { c.knn.neighbours = 0; }},
      {"knn.gamma", [](Config& c) { c.knn.gamma = -2.0; }},
      {"knn.gamma", [=](Config& c) { c.knn.gamma = nan; }},
      {"outlier.p", [](Config& c) { c.outlier.p = 1.0; }},
      {"outlier.p", [](Config& c) { c.outlier.p = 0.0; }},
      {"outlier.relative_eigenvalue_floor", [](Config& c) { c.outlier.relative_eigenvalue_floor = 0.0; }},
      {"outlier.shrinkage", [](Config& c) { c.outlier.shrinkage = 1.5; }},
      {"outlier.shrinkage", [](Config& c) { c.outlier.shrinkage = -0.5; }},
  };
  for (const Case& c : cases) {
    Config config;
    c.spoil(config);
    const std::string message = validate_error(config);
    EXPECT_NE(message.find(c.field), std::string::npos) << c.field << " -> " << message;
    EXPECT_NE(message.find("must be"), std::string::npos) << message;
  }
}

TEST(Config, BoundaryValuesAreAccepted) {
  Config c;
  c.ndt.min_points_per_cell = 3;
  c.ndt.max_points_per_cell = 3;
  c.ndt.subsample_fraction = 1.0;
  c.ndt.max_range_m = 0.0;
  c.iron.distance_bins = c.iron.angle_bins = 1;
  c.iron.min_neighbours = 1;
  c.iron.max_planarity_ratio = 1.0;
  c.iron.min_linearity_ratio = 0.0;
  c.codebook.words = 2;
  c.codebook.seed_factor = 1;
  c.codebook.max_iterations = 1;
  c.codebook.tolerance = 0.0;
  c.codebook.max_descriptors = 0;
  c.knn.neighbours = 1;
  c.seed = 0;
  EXPECT_NO_THROW(c.validate());
  c.codebook.max_descriptors = 2;  // == words
  EXPECT_NO_THROW(c.validate());
  c.ndt.max_points_per_cell = 0;  // no cap
  EXPECT_NO_THROW(c.validate());
}


TEST(Config, PaperPresetIsThePapersMethodAndDefaultOnlyChangesTheClassifier) {
  const Config paper = preset_config("paper"), fresh = preset_config("default");
  EXPECT_EQ(config_to_json(fresh), config_to_json(Config{}));
  EXPECT_EQ(paper.classifier.method, "knn");
  EXPECT_EQ(paper.outlier.method, "chi_squared");
  EXPECT_FALSE(paper.shape.enabled);
  EXPECT_NO_THROW(paper.validate());
  // Every field outside shape, classifier and outlier.method is the same in both presets: the
  // stages up to the signature are the paper's in either.
  json a = json::parse(config_to_json(paper)), b = json::parse(config_to_json(fresh));
  for (json* j : {&a, &b}) {
    j->erase("shape"), j->erase("classifier");
    (*j)["outlier"].erase("method");
  }
  EXPECT_EQ(a, b);
  EXPECT_EQ(config_error([] { preset_config("fast"); }), "unknown preset \"fast\" (default or paper)");
}

TEST(Config, JsonPresetKeyStartsFromThatPresetAndFieldsOverrideIt) {
  const Config c = config_from_json(R"({"preset": "paper", "knn": {"neighbours": 5}})");
  EXPECT_EQ(c.classifier.method, "knn");
  EXPECT_EQ(c.outlier.method, "chi_squared");
  EXPECT_EQ(c.knn.neighbours, 5);
  // A base given by the caller (the CLI's --preset) is used for the missing fields, and a
  // preset key in the file wins over it.
  const Config base = preset_config("paper");
  EXPECT_EQ(config_from_json(R"({"seed": 3})", "x", base).classifier.method, "knn");
  EXPECT_EQ(config_from_json(R"({"preset": "default"})", "x", base).classifier.method, "linear");
  EXPECT_EQ(from_json_error(R"({"preset": "fast"})"), "my.json: unknown preset \"fast\" (default or paper)");
  EXPECT_EQ(from_json_error(R"({"preset": 1})"), "my.json: 'preset' must be a string (got number 1)");
  EXPECT_EQ(from_json_error(R"({"classifier": {"method": true}})"),
            "my.json: 'classifier.method' must be a string (got boolean true)");
  EXPECT_EQ(from_json_error(R"({"shape": {"enabled": 1}})"), "my.json: 'shape.enabled' must be true or false (got number 1)");
  EXPECT_EQ(from_json_error(R"({"outlier": {"method": "gauss"}})"),
            "my.json: outlier.method must be one of \"chi_squared\" \"neighbour\" (got \"gauss\")");
  // The writer never writes the preset: every field is in the file.
  EXPECT_EQ(json::parse(config_to_json(c)).count("preset"), 0u);
}

}  // namespace
}  // namespace ironbag
