// The paper's exact method stays one flag away: the "paper" preset (preset_config, `--preset
// paper` of train and eval, or {"preset": "paper"} in a config file) must give what this library
// gave before its default changed, bit for bit. The expectations below were computed by the
// paper's method as it was before the default method existed, never by this code: the hashes
// of every trained matrix and classification field by the library at 45988c8, the
// `classify --json` lines and tests/data/paper-v1-shapes.ibm (format version 1) by the `ironbag`
// command built from 3f24f54 (whose lines equal those of 45988c8). A version-1 model file must
// still load as the paper's method and classify the same, and a model trained today with the
// preset must hold the same matrices as that file, bit for bit.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ironbag/core/parallel.hpp"
#include "ironbag/ironbag.hpp"
#include "ironbag/classify/model_file.hpp"
#include "support/paths.hpp"
#include "support/shapes_data.hpp"

namespace ironbag {
namespace {

namespace fs = std::filesystem;
using sim::Shape;

// FNV-1a over raw bytes: equal hashes mean equal bits.
struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  template <class M>
  void matrix(const M& m) {
    add(m.data(), static_cast<std::size_t>(m.size()) * sizeof(*m.data()));
  }
};

std::string hex(std::uint64_t v) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

TEST(PaperPreset, TrainsAndClassifiesAsTheCodeBeforeTheDefaultChanged) {
  const test::ShapeSet set = test::make_shape_set({Shape::Box, Shape::Sphere, Shape::Cylinder, Shape::Table}, 30, 11);
  Config config = preset_config("paper");
  config.codebook.max_iterations = 100;
  TrainOptions options;
  options.threads = 2;
  const Model m = train(InMemorySource(set.clouds, set.labels), set.names, config, options);
  Fnv model;
  model.matrix(m.whitening.mean), model.matrix(m.whitening.transform), model.matrix(m.codebook);
  model.matrix(m.signatures);
  model.add(m.labels.data(), m.labels.size() * sizeof(int));
  for (const ClassGaussian& g : m.gaussians) model.matrix(g.mean), model.matrix(g.inverse_cov);
  model.add(&m.threshold, sizeof m.threshold);
  EXPECT_EQ(hex(model.h), "85f51315678488a9");
  EXPECT_EQ(m.threshold, 85.350564608593089);

  Classifier classifier(m);
  const test::ShapeSet probes = test::make_shape_set(
      {Shape::Box, Shape::Sphere, Shape::Cylinder, Shape::Table, Shape::Torus, Shape::Cone}, 5, 777);
  Fnv answers;
  for (std::size_t i = 0; i < probes.clouds.size(); ++i) {
    const Classification r = classifier.classify(probes.clouds[i]);
    answers.add(&r.label, sizeof r.label), answers.add(&r.nearest_class, sizeof r.nearest_class);
    answers.add(&r.d2, sizeof r.d2), answers.add(&r.threshold, sizeof r.threshold);
    answers.add(r.weights.data(), r.weights.size() * sizeof(double));
    answers.matrix(r.signature);
    answers.add(&r.cells, sizeof r.cells), answers.add(&r.descriptors, sizeof r.descriptors);
    EXPECT_EQ(r.score, r.d2) << "the paper's test compares d2";
    if (i == 0) {  // the first box, written out
      EXPECT_EQ(r.label, -1);
      EXPECT_EQ(r.nearest_class, 3);
      EXPECT_EQ(r.d2, 4192.7901265967203);
      EXPECT_EQ(r.weights[0], 1.1720671861578407);
    }
    if (i == 15) {  // the first table
      EXPECT_EQ(r.label, 3);
      EXPECT_EQ(r.d2, 68.603915839859511);
      EXPECT_EQ(r.weights[0], 0.16622182407723715);
    }
  }
  EXPECT_EQ(hex(answers.h), "76c34cd0f97c4ae8");
}

// `classify --json` of the command before the default changed, for a model trained by `train` on
// `dataset shapes --shapes box,sphere,table --scans-per-class 20 --seed 5` with
// {"codebook": {"words": 20, "max_iterations": 50}}, of the first scans of `--seed 6`; the
// path is left out.
const char* const kGoldenJson[] = {
    R"({"cells":327,"d2":296.4461418201365,"descriptors":312,"label":"unknown","nearest_class":"box","rejected":true,"threshold":43.82019596451753,"weights":{"box":4.751619777072866,"sphere":0.0,"table":0.9114845570819894}})",
    R"({"cells":129,"d2":626.4317915956549,"descriptors":127,"label":"unknown","nearest_class":"sphere","rejected":true,"threshold":43.82019596451753,"weights":{"box":0.0,"sphere":6.178182668482881,"table":0.13890929892879259}})",
    R"({"cells":382,"d2":76.64637997640997,"descriptors":372,"label":"unknown","nearest_class":"table","rejected":true,"threshold":43.82019596451753,"weights":{"box":0.0,"sphere":0.0,"table":4.444027548076445}})",
    R"({"cells":283,"d2":299169.18880425463,"descriptors":273,"label":"unknown","nearest_class":"table","rejected":true,"threshold":43.82019596451753,"weights":{"box":0.0,"sphere":0.1359586022660689,"table":2.65697663910911}})",
};

class PaperPresetCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir("ironbag-paper");
    const std::string cli = test::cli_path().string(), d = dir_->path().string();
    for (const std::string& args : {" --out " + d + "/train --scans-per-class 20 --seed 5",
                                    " --out " + d + "/test --unknown-out " + d + "/unknown --unknown-shapes torus " +
                                        "--scans-per-class 3 --seed 6"}) {
      const auto made = test::run_command(cli + " dataset shapes --shapes box,sphere,table --quiet" + args);
      ASSERT_EQ(made.status, 0) << made.err;
    }
    test::write_file(*dir_ / "config.json", R"({"codebook": {"words": 20, "max_iterations": 50}})");
  }
  static void TearDownTestSuite() { delete dir_; }

  /// `classify --json` of the four probes with `model`, one parsed line each, paths removed.
  static std::vector<nlohmann::json> classify(const fs::path& model) {
    const fs::path d = dir_->path();
    const auto r = test::run_command(test::cli_path().string() + " classify --json --model " + model.string() + " " +
                                     (d / "test/box/box-1/000000.pcd").string() + " " +
                                     (d / "test/sphere/sphere-1/000000.pcd").string() + " " +
                                     (d / "test/table/table-1/000000.pcd").string() + " " +
                                     (d / "unknown/torus/torus-1/000000.pcd").string());
    EXPECT_EQ(r.status, 0) << r.err;
    std::vector<nlohmann::json> lines;
    std::istringstream in(r.out);
    for (std::string line; std::getline(in, line);) {
      lines.push_back(nlohmann::json::parse(line));
      lines.back().erase("path");
    }
    return lines;
  }
  static void expect_golden(const std::vector<nlohmann::json>& lines) {
    ASSERT_EQ(lines.size(), std::size(kGoldenJson));
    for (std::size_t i = 0; i < lines.size(); ++i)  // numbers compare exactly: JSON doubles round-trip
      EXPECT_EQ(lines[i], nlohmann::json::parse(kGoldenJson[i])) << lines[i].dump();
  }
  static test::TempDir* dir_;
};
test::TempDir* PaperPresetCli::dir_ = nullptr;

TEST_F(PaperPresetCli, TrainPresetPaperGivesTheSameClassifyJson) {
  const fs::path model = *dir_ / "paper.ibm";
  const auto trained = test::run_command(test::cli_path().string() + " train --quiet --preset paper --data " +
                                         (*dir_ / "train").string() + " --out " + model.string() + " --config " +
                                         (*dir_ / "config.json").string());
  ASSERT_EQ(trained.status, 0) << trained.err;
  expect_golden(classify(model));
}

// Every matrix of a model trained with the preset today equals the version-1 file's (written by
// the command before the default changed, from the same scans and config).
TEST_F(PaperPresetCli, TrainedMatricesEqualTheVersionOneFile) {
  const Model old = load_model((fs::path(IRONBAG_SOURCE_DIR) / "tests/data/paper-v1-shapes.ibm").string());
  Config config = preset_config("paper");
  config.codebook.words = 20;
  config.codebook.max_iterations = 50;
  const io::Dataset dataset = io::list_dataset((*dir_ / "train").string());
  TrainOptions options;
  options.threads = 2;
  const Model m = train(io::DatasetSource(dataset), dataset.classes, config, options);
  EXPECT_EQ(m.class_names, old.class_names);
  EXPECT_EQ(m.labels, old.labels);
  EXPECT_EQ(m.threshold, old.threshold);
  EXPECT_TRUE(m.whitening.mean == old.whitening.mean);
  EXPECT_TRUE(m.whitening.transform == old.whitening.transform);
  EXPECT_TRUE(m.codebook == old.codebook);
  EXPECT_TRUE(m.signatures == old.signatures);
  ASSERT_EQ(m.gaussians.size(), old.gaussians.size());
  for (std::size_t c = 0; c < m.gaussians.size(); ++c) {
    EXPECT_TRUE(m.gaussians[c].mean == old.gaussians[c].mean) << c;
    EXPECT_TRUE(m.gaussians[c].inverse_cov == old.gaussians[c].inverse_cov) << c;
  }
}

TEST_F(PaperPresetCli, APresetKeyInTheConfigFileDoesTheSame) {
  const fs::path model = *dir_ / "paper-key.ibm", config = *dir_ / "paper.json";
  test::write_file(config, R"({"preset": "paper", "codebook": {"words": 20, "max_iterations": 50}})");
  const auto trained = test::run_command(test::cli_path().string() + " train --quiet --data " +
                                         (*dir_ / "train").string() + " --out " + model.string() + " --config " +
                                         config.string());
  ASSERT_EQ(trained.status, 0) << trained.err;
  expect_golden(classify(model));
}

TEST_F(PaperPresetCli, AVersionOneModelLoadsAsThePapersMethodAndClassifiesTheSame) {
  // tests/data/paper-v1-shapes.ibm: written by the code before the default changed (format
  // version 1), trained as the golden lines above.
  const fs::path v1 = fs::path(IRONBAG_SOURCE_DIR) / "tests/data/paper-v1-shapes.ibm";
  const Model m = load_model(v1.string());
  EXPECT_EQ(m.config.classifier.method, "knn");
  EXPECT_EQ(m.config.outlier.method, "chi_squared");
  EXPECT_FALSE(m.config.shape.enabled);
  EXPECT_EQ(m.linear.weights.size(), 0);
  expect_golden(classify(v1));
  // Saved again it becomes a file of today's version of the same model.
  const fs::path again = *dir_ / "again.ibm";
  save_model(m, again.string());
  expect_golden(classify(again));
  const std::string bytes = test::read_file(again);
  EXPECT_EQ(static_cast<unsigned char>(bytes[8]), static_cast<unsigned>(kModelFormatVersion));
}

}  // namespace
}  // namespace ironbag
