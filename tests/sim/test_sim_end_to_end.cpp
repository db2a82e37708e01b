// The core pipeline on rendered objects: the virtual sensor renders scans of real Sweet Home 3D
// models of two classes; half of every object's scans train, the other half are classified.
#include <gtest/gtest.h>

#include <filesystem>

#include "ironbag/classify/classifier.hpp"
#include "ironbag/classify/trainer.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/dataset.hpp"
#include "support/paths.hpp"

namespace ironbag {
namespace {

namespace fs = std::filesystem;

TEST(SimEndToEnd, RenderedHumansAndTablesAreToldApart) {
  if (!fs::exists("/usr/share/sweethome3d/furniture")) GTEST_SKIP() << "sweethome3d-furniture is not installed";
  test::TempDir dir("ironbag-sim-e2e");
  const std::string out = (dir / "data").string();
  const auto made = test::run_command(test::cli_path().string() + " dataset sweethome3d --catalog " +
                                      (test::shared_dir() / "data/sweethome3d-classes.tsv").string() +
                                      " --classes human,table --scans-per-class 80 --seed 3 --quiet --out " + out);
  ASSERT_EQ(made.status, 0) << made.err;
  const io::Dataset data = io::list_dataset(out);
  ASSERT_EQ(data.classes, (std::vector<std::string>{"human", "table"}));

  // Alternate scans (sorted by path, so by object then view) between training and test.
  std::vector<Cloud> train_clouds, test_clouds;
  std::vector<int> train_labels, test_labels;
  for (std::size_t i = 0; i < data.scans.size(); ++i) {
    Cloud cloud = io::read_cloud(data.scans[i].path);
    auto& clouds = i % 2 == 0 ? train_clouds : test_clouds;
    auto& labels = i % 2 == 0 ? train_labels : test_labels;
    clouds.push_back(std::move(cloud));
    labels.push_back(data.scans[i].class_index);
  }
  Config config;
  config.codebook.words = 30;
  config.codebook.max_iterations = 50;
  const Model model = train(InMemorySource(train_clouds, train_labels), data.classes, config);
  Classifier classifier(model);
  int correct = 0, classified = 0;
  for (std::size_t i = 0; i < test_clouds.size(); ++i) {
    try {
      ClassifyOptions options;
      options.reject = false;
      correct += classifier.classify(test_clouds[i], options).label == test_labels[i] ? 1 : 0;
      ++classified;
    } catch (const InputError&) {
      // a scan too small for one descriptor counts as wrong
    }
  }
  const double accuracy = double(correct) / double(test_clouds.size());
  EXPECT_GE(accuracy, 0.8) << correct << " of " << test_clouds.size() << " (" << classified << " classified)";
}

}  // namespace
}  // namespace ironbag
