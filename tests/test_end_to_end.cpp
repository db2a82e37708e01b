// End to end on generated data: partial, noisy scans of clearly different shapes at random
// poses. Train on some, classify held-out ones; shapes never trained must be rejected. The
// paper's method (the "paper" preset) and the default one.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>

#include "ironbag/classify/copies.hpp"
#include "ironbag/classify/features.hpp"
#include "ironbag/ironbag.hpp"
#include "ironbag/sim/shapes.hpp"
#include "support/shapes_data.hpp"

namespace ironbag {
namespace {

using sim::Shape;

const std::vector<Shape> kKnown{Shape::Box, Shape::Sphere, Shape::Cylinder, Shape::Table};
const std::vector<Shape> kUnknown{Shape::Torus, Shape::Cone};

Config small_config(const std::string& preset = "paper") {
  Config c = preset_config(preset);
  c.codebook.max_iterations = 100;
  return c;
}

TrainOptions with_threads(int n) {
  TrainOptions o;
  o.threads = n;
  return o;
}

struct Trained {
  test::ShapeSet train_set;
  Model model;
  TrainReport report;
};

const Trained& trained() {
  static const Trained t = [] {
    Trained out;
    out.train_set = test::make_shape_set(kKnown, 60, 11);
    InMemorySource source(out.train_set.clouds, out.train_set.labels);
    out.model = train(source, out.train_set.names, small_config(), {}, &out.report);
    return out;
  }();
  return t;
}

TEST(EndToEnd, HeldOutShapesAreClassifiedAtLeast92Percent) {
  const Trained& t = trained();
  const test::ShapeSet test_set = test::make_shape_set(kKnown, 40, 999);  // other seeds: held out
  Classifier classifier(t.model);
  int correct = 0;
  std::vector<int> per_class_correct(kKnown.size(), 0);
  for (std::size_t i = 0; i < test_set.clouds.size(); ++i) {
    const Classification c = classifier.classify(test_set.clouds[i], {.reject = false});
    if (c.label == test_set.labels[i]) ++correct, ++per_class_correct[static_cast<std::size_t>(c.label)];
  }
  const double accuracy = double(correct) / double(test_set.clouds.size());
  for (std::size_t c = 0; c < kKnown.size(); ++c) RecordProperty(test_set.names[c], per_class_correct[c]);
  // Measured 150 of 160 (93.75%) with the default whitening epsilon 0.3 and 153 (95.6%) with
  // exact whitening: a few scans either way on so small a set. A pipeline that breaks a stage
  // falls far lower (chance is 25%).
  EXPECT_GE(accuracy, 0.92) << "accuracy " << accuracy;
}

TEST(EndToEnd, NeverTrainedShapesAreMostlyRejected) {
  const Trained& t = trained();
  const test::ShapeSet unknown = test::make_shape_set(kUnknown, 40, 555);
  Classifier classifier(t.model);
  int rejected = 0;
  for (const Cloud& cloud : unknown.clouds) rejected += classifier.classify(cloud).rejected ? 1 : 0;
  const double rate = double(rejected) / double(unknown.clouds.size());
  EXPECT_GT(rate, 0.5) << "rejection rate of unknown shapes " << rate;
}

TEST(EndToEnd, KnownShapesAreRejectedLessOftenThanUnknownOnes) {
  // With 60 training scans per class in K = 50 dimensions the class covariances are rough, so
  // known scans are rejected too (the paper trains on thousands); the order must still hold.
  const Trained& t = trained();
  const test::ShapeSet known = test::make_shape_set(kKnown, 20, 4242);
  const test::ShapeSet unknown = test::make_shape_set(kUnknown, 20, 4343);
  Classifier classifier(t.model);
  auto rejection_rate = [&](const test::ShapeSet& set) {
    int rejected = 0;
    for (const Cloud& cloud : set.clouds) rejected += classifier.classify(cloud).rejected ? 1 : 0;
    return double(rejected) / double(set.clouds.size());
  };
  EXPECT_LT(rejection_rate(known), rejection_rate(unknown));
}

TEST(EndToEnd, ShrinkageAcceptsMoreKnownScans) {
  const Trained& t = trained();
  Model shrunk = t.model;
  OutlierConfig outlier = shrunk.config.outlier;
  outlier.shrinkage = 0.5;
  shrunk.gaussians = fit_class_gaussians(shrunk.signatures, shrunk.labels, static_cast<int>(kKnown.size()), outlier);
  const test::ShapeSet known = test::make_shape_set(kKnown, 20, 4242);
  Classifier plain(t.model), regularised(shrunk);
  int plain_accepted = 0, shrunk_accepted = 0;
  for (const Cloud& cloud : known.clouds) {
    plain_accepted += plain.classify(cloud).rejected ? 0 : 1;
    shrunk_accepted += regularised.classify(cloud).rejected ? 0 : 1;
  }
  EXPECT_GT(shrunk_accepted, plain_accepted);
}

TEST(EndToEnd, TrainingIsDeterministicForSeedAndThreadCount) {
  const test::ShapeSet set = test::make_shape_set({Shape::Box, Shape::Sphere, Shape::Table}, 12, 3);
  InMemorySource source(set.clouds, set.labels);
  Config config = small_config();
  config.codebook.words = 20;
  const Model one = train(source, set.names, config, with_threads(1));
  const Model two = train(source, set.names, config, with_threads(2));
  const Model again = train(source, set.names, config, with_threads(2));
  EXPECT_EQ(one.codebook, two.codebook);
  EXPECT_EQ(one.signatures, two.signatures);
  EXPECT_EQ(two.signatures, again.signatures);
  EXPECT_EQ(one.whitening.transform, two.whitening.transform);
  config.seed = 2;
  const Model other = train(source, set.names, config, with_threads(2));
  EXPECT_NE(other.codebook, one.codebook);
}

TEST(EndToEnd, ReportCountsWhatWasTrained) {
  const Trained& t = trained();
  EXPECT_EQ(t.report.clouds, t.train_set.clouds.size());
  EXPECT_EQ(t.report.clouds_per_class.size(), kKnown.size());
  std::size_t sum = 0;
  for (auto n : t.report.clouds_per_class) sum += n;
  EXPECT_EQ(sum + t.report.skipped_clouds, t.report.clouds);
  EXPECT_EQ(static_cast<std::size_t>(t.model.signatures.rows()), sum);
  EXPECT_GT(t.report.kmeans.iterations, 1);
  EXPECT_NEAR(t.model.threshold, chi_squared_quantile(49, 0.999), 1e-9);
}


// ---- the default method: shape features, linear classifier, neighbour rejection ------------

struct TrainedDefault {
  test::ShapeSet train_set;
  std::vector<std::string> objects;  ///< three "objects" per shape, as `dataset shapes` names them
  Model model;
  TrainReport report;
};

const TrainedDefault& trained_default() {
  static const TrainedDefault t = [] {
    TrainedDefault out;
    out.train_set = test::make_shape_set(kKnown, 60, 11);
    for (std::size_t i = 0; i < out.train_set.clouds.size(); ++i)
      out.objects.push_back(out.train_set.names[static_cast<std::size_t>(out.train_set.labels[i])] + "-" +
                            std::to_string(i % 3));
    InMemorySource source(out.train_set.clouds, out.train_set.labels, &out.objects);
    out.model = train(source, out.train_set.names, small_config("default"), {}, &out.report);
    return out;
  }();
  return t;
}

double rejection_rate(const Model& model, const test::ShapeSet& set) {
  Classifier classifier(model);
  int rejected = 0;
  for (const Cloud& cloud : set.clouds) rejected += classifier.classify(cloud).rejected ? 1 : 0;
  return double(rejected) / double(set.clouds.size());
}

TEST(EndToEndDefault, HeldOutShapesAreClassifiedAtLeast95Percent) {
  const TrainedDefault& t = trained_default();
  const test::ShapeSet test_set = test::make_shape_set(kKnown, 40, 999);
  Classifier classifier(t.model);
  int correct = 0;
  for (std::size_t i = 0; i < test_set.clouds.size(); ++i) {
    const Classification c = classifier.classify(test_set.clouds[i], {.reject = false});
    correct += c.label == test_set.labels[i] ? 1 : 0;
    // The weights of the linear classifier are probabilities.
    double sum = 0.0;
    for (double w : c.weights) {
      sum += w;
      EXPECT_GE(w, 0.0);
    }
    EXPECT_NEAR(sum, 1.0, 1e-9);
    EXPECT_EQ(c.shape.size(), ShapeFeatures::size(t.model.config.shape));
  }
  // Measured 159 of 160; the paper's method gives 150 of 160 on the same scans.
  EXPECT_GE(double(correct) / double(test_set.clouds.size()), 0.95) << correct;
}

TEST(EndToEndDefault, NeverTrainedShapesAreRejectedFarMoreOftenThanKnownOnes) {
  const TrainedDefault& t = trained_default();
  const double known = rejection_rate(t.model, test::make_shape_set(kKnown, 20, 4242));
  const double unknown = rejection_rate(t.model, test::make_shape_set(kUnknown, 20, 4343));
  // Measured: known 12.5%, unknown 77.5% (the threshold accepts 80% of held-out objects' scans).
  EXPECT_GT(unknown, 0.5);
  EXPECT_LT(known, 0.3);
}

TEST(EndToEndDefault, ThresholdIsTheQuantileOfTheLeaveObjectOutScores) {
  const TrainedDefault& t = trained_default();
  std::vector<int> ids;
  for (const std::string& o : t.objects) ids.push_back(static_cast<int>(o.back() - '0') + 10 * static_cast<int>(o[0]));
  const std::vector<double> scores = leave_object_out_scores(t.model.signatures, t.model.labels, ids,
                                                             static_cast<int>(kKnown.size()), t.model.config.outlier.neighbour_rank);
  EXPECT_DOUBLE_EQ(t.model.threshold, quantile(scores, t.model.config.outlier.acceptance));
  ASSERT_EQ(t.model.rejection_quantiles.size(), 101);
  EXPECT_NEAR(quantile_from_table(t.model.rejection_quantiles, t.model.config.outlier.acceptance), t.model.threshold,
              1e-6);
  EXPECT_EQ(t.report.objects, 12u);
  EXPECT_GT(t.report.linear.iterations, 0);
  EXPECT_TRUE(t.report.linear.converged);
}

TEST(EndToEndDefault, ClassifyingTheSignatureAndShapeGivesTheSameAnswer) {
  const TrainedDefault& t = trained_default();
  Classifier classifier(t.model);
  const test::ShapeSet set = test::make_shape_set(kKnown, 3, 77);
  for (const Cloud& cloud : set.clouds) {
    const Classification a = classifier.classify(cloud);
    const Classification b = classifier.classify_signature(a.signature, true, a.shape);
    EXPECT_EQ(a.label, b.label);
    EXPECT_EQ(a.weights, b.weights);
    EXPECT_EQ(a.score, b.score);
  }
  EXPECT_THROW(classifier.classify_signature(classifier.classify(set.clouds[0]).signature), InputError);
}

// classifier.recall: the recall distance is the quantile of the training scans' distances to
// the nearest scan of another object of their class; a training scan seen again (distance 0)
// takes its own class, and a scan farther than the recall distance from every training scan
// keeps the linear classifier's answer.
TEST(EndToEndDefault, RecallGivesTrainingScansTheirClassAndLeavesFarScansToTheLinearClassifier) {
  const TrainedDefault& t = trained_default();
  Config config = small_config("default");
  config.classifier.recall = 0.05;
  InMemorySource source(t.train_set.clouds, t.train_set.labels, &t.objects);
  const Model recall = train(source, t.train_set.names, config);
  std::vector<int> ids;
  for (const std::string& o : t.objects) ids.push_back(static_cast<int>(o.back() - '0') + 10 * static_cast<int>(o[0]));
  const std::vector<double> nearest =
      leave_object_out_scores(recall.signatures, recall.labels, ids, static_cast<int>(kKnown.size()), 1);
  EXPECT_DOUBLE_EQ(recall.recall_distance, quantile(nearest, 0.05));
  ASSERT_GT(recall.recall_distance, 0.0);

  Model linear_only = recall;
  linear_only.config.classifier.recall = 0.0;
  linear_only.recall_distance = 0.0;
  Classifier with(recall), without(linear_only);
  for (std::size_t i = 0; i < t.train_set.clouds.size(); ++i)
    EXPECT_EQ(with.classify(t.train_set.clouds[i], {.reject = false}).label, t.train_set.labels[i]) << i;
  const NeighbourDistance index(recall.signatures, recall.labels, static_cast<int>(kKnown.size()));
  std::vector<float> scratch;
  const test::ShapeSet test_set = test::make_shape_set(kKnown, 10, 31337);
  int far = 0;
  for (const Cloud& cloud : test_set.clouds) {
    const Classification a = with.classify(cloud, {.reject = false}), b = without.classify(cloud, {.reject = false});
    const auto [c, d] = index.nearest(a.signature, scratch);
    EXPECT_EQ(a.label, d < recall.recall_distance ? c : b.label);
    far += d >= recall.recall_distance ? 1 : 0;
    if (a.label == b.label) {
      EXPECT_EQ(a.score, b.score) << "the same class, the same rejection score";
    }
  }
  EXPECT_GT(far, 0) << "some test scans must be far, or the second case is never tested";
}

// Trains the clouds of trained_default() without copies and with one copy per cloud (`with` sets
// classifier.grid_copies or cut_copies) and checks what the copies must leave alone: the code
// book, the stored signatures, the rejection and the recall stay those of the clouds as given, bit
// for bit, and only the linear fit differs. The scaler's mean must then be that of the features of
// every cloud and of its copy `copy_of(i, cloud)`, as the classifier computes them from the clouds
// (a copy that gives no descriptor repeats its cloud, as in training).
TrainReport expect_one_copy_changes_only_the_linear_fit(const std::function<void(Config&)>& with,
                                                         const std::function<Cloud(std::size_t, const Cloud&)>& copy_of) {
  const TrainedDefault& t = trained_default();
  InMemorySource source(t.train_set.clouds, t.train_set.labels, &t.objects);
  Config config = small_config("default");
  config.classifier.grid_copies = 1;
  config.classifier.cut_copies = 0;
  const Model plain = train(source, t.train_set.names, config);
  with(config);
  TrainReport report;
  const Model copies = train(source, t.train_set.names, config, {}, &report);
  EXPECT_EQ(copies.codebook, plain.codebook);
  EXPECT_EQ(copies.signatures, plain.signatures);
  EXPECT_EQ(copies.labels, plain.labels);
  EXPECT_EQ(copies.threshold, plain.threshold);
  EXPECT_EQ(copies.rejection_quantiles, plain.rejection_quantiles);
  EXPECT_EQ(copies.recall_distance, plain.recall_distance);
  EXPECT_NE(copies.linear.weights, plain.linear.weights);

  const auto used = static_cast<std::size_t>(copies.signatures.rows());
  EXPECT_EQ(used, t.train_set.clouds.size());  // every generated scan gives descriptors
  Classifier classifier(copies);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(linear_feature_count(config));
  VectorXf features(linear_feature_count(config));
  for (std::size_t i = 0; i < t.train_set.clouds.size(); ++i) {
    const Cloud& cloud = t.train_set.clouds[i];
    const Classification whole = classifier.classify(cloud, {.reject = false});
    const Classification part = classifier.classify(copy_of(i, cloud), {.reject = false});
    for (const Classification* r : {&whole, part.descriptors > 0 ? &part : &whole}) {
      assemble_features(r->signature, r->shape, config, features);
      sum += features.cast<double>();
    }
  }
  const Eigen::VectorXd mean = sum / static_cast<double>(2 * t.train_set.clouds.size());
  EXPECT_EQ(copies.scaler.mean.size(), mean.size());
  for (Eigen::Index d = 0; d < std::min(mean.size(), copies.scaler.mean.size()); ++d)
    EXPECT_NEAR(copies.scaler.mean[d], mean[d], 1e-4 * std::max(1.0, std::abs(mean[d]))) << "feature " << d;
  return report;
}

// classifier.grid_copies: the linear fit also learns every training cloud translated by half a
// cell along every axis.
TEST(EndToEndDefault, GridCopiesAddTranslatedCloudsToTheLinearFitOnly) {
  const auto half = static_cast<float>(0.5 * small_config("default").ndt.cell_size_m);
  const TrainReport report = expect_one_copy_changes_only_the_linear_fit(
      [](Config& c) { c.classifier.grid_copies = 2; },
      [half](std::size_t, const Cloud& cloud) {
        Cloud shifted = cloud;
        for (Point& p : shifted) p += Point(half, half, half);
        return shifted;
      });
  EXPECT_EQ(report.grid_copy_clouds, trained_default().train_set.clouds.size());
  EXPECT_EQ(report.cut_copy_clouds, 0u);
}

// classifier.cut_copies: the linear fit also learns every training cloud with one side cut away
// (classify/copies.hpp).
TEST(EndToEndDefault, CutCopiesAddCutCloudsToTheLinearFitOnly) {
  const std::uint64_t seed = small_config("default").seed;
  std::size_t smaller = 0;
  const TrainReport report = expect_one_copy_changes_only_the_linear_fit(
      [](Config& c) { c.classifier.cut_copies = 1; },
      [seed, &smaller](std::size_t i, const Cloud& cloud) {
        Cloud copy;
        cut_copy(cloud, seed, i, 0, copy);
        smaller += copy.size() < cloud.size() ? 1 : 0;
        return copy;
      });
  EXPECT_EQ(report.cut_copy_clouds, trained_default().train_set.clouds.size());
  EXPECT_EQ(report.grid_copy_clouds, 0u);
  EXPECT_EQ(smaller, trained_default().train_set.clouds.size()) << "every copy loses a side";
}

// A background (train()'s `background`): scans of tori, which belong to no class, change the
// linear fit alone; new tori are then refused far more often, the known shapes keep their
// accuracy, and the model file keeps the background class.
TEST(EndToEndDefault, BackgroundChangesOnlyTheLinearFitAndRefusesThingsLikeIt) {
  const TrainedDefault& t = trained_default();
  const test::ShapeSet torus = test::make_shape_set({Shape::Torus}, 60, 21);
  std::vector<std::string> torus_objects;
  for (std::size_t i = 0; i < torus.clouds.size(); ++i) torus_objects.push_back("torus-" + std::to_string(i % 3));
  const InMemorySource source(t.train_set.clouds, t.train_set.labels, &t.objects);
  const InMemorySource background(torus.clouds, torus.labels, &torus_objects);
  TrainReport report;
  const Model m = train(source, t.train_set.names, small_config("default"), {}, &report, &background);
  ASSERT_TRUE(m.background);
  EXPECT_FALSE(t.model.background);
  EXPECT_EQ(report.background_clouds, torus.clouds.size());
  EXPECT_EQ(m.linear.classes(), static_cast<int>(kKnown.size()) + 1);
  // Everything but the linear fit is the model trained without it.
  EXPECT_EQ(m.codebook, t.model.codebook);
  EXPECT_EQ(m.signatures, t.model.signatures);
  EXPECT_EQ(m.scaler.mean, t.model.scaler.mean);
  EXPECT_EQ(m.threshold, t.model.threshold);
  EXPECT_EQ(m.rejection_quantiles, t.model.rejection_quantiles);
  EXPECT_EQ(m.recall_distance, t.model.recall_distance);

  // The neighbour test alone already refuses every torus here: its threshold is lifted out of
  // reach, so that only the background class refuses.
  auto tally = [](const Model& model, const test::ShapeSet& set, bool reject) {
    Classifier classifier(model);
    int right = 0, refused = 0, by_background = 0;
    for (std::size_t i = 0; i < set.clouds.size(); ++i) {
      const Classification c = classifier.classify(set.clouds[i], {.reject = reject, .threshold = 1e9});
      right += c.label == set.labels[i] ? 1 : 0;
      refused += c.label < 0 ? 1 : 0;
      by_background += c.background_rejected ? 1 : 0;
      EXPECT_EQ(c.weights.size(), kKnown.size());  // the known classes' alone, renormalised
      double sum = 0.0;
      for (const double w : c.weights) sum += w;
      EXPECT_NEAR(sum, 1.0, 1e-9);
      EXPECT_GE(c.background, 0.0);
      EXPECT_LE(c.background, 1.0);
      EXPECT_EQ(c.background_rejected, c.background >= model.config.classifier.background_probability);
      if (!reject) {
        EXPECT_GE(c.label, 0);  // without rejection the answer is a known class
      }
    }
    return std::array<int, 3>{right, refused, by_background};
  };
  const test::ShapeSet new_tori = test::make_shape_set({Shape::Torus}, 40, 5151);
  const auto before = tally(t.model, new_tori, true), after = tally(m, new_tori, true);
  EXPECT_EQ(before[1], 0);
  EXPECT_EQ(after[1], after[2]);
  // Measured: 40 of 40 new tori refused, and 160 of 160 known scans right, none called background.
  EXPECT_GE(after[1], 36) << after[1] << " of 40 new tori refused as background";
  // The known shapes: no fewer right without rejection, and few of them called background.
  const test::ShapeSet known = test::make_shape_set(kKnown, 40, 999);
  const auto closed = tally(m, known, false), open = tally(m, known, true);
  EXPECT_GE(closed[0], 152) << closed[0] << " of 160";
  EXPECT_LE(open[2], 8) << open[2] << " of 160 called background";

  // The model file keeps the background: the same answers after a round trip.
  const Model loaded = load_model_from_memory(save_model_to_memory(m));
  EXPECT_TRUE(loaded.background);
  Classifier a(m), b(loaded);
  for (const Cloud& cloud : new_tori.clouds) {
    const Classification ca = a.classify(cloud), cb = b.classify(cloud);
    EXPECT_EQ(ca.label, cb.label);
    EXPECT_EQ(ca.background, cb.background);
  }
  // The paper's kNN has no use for a background.
  EXPECT_THROW(train(source, t.train_set.names, small_config("paper"), {}, nullptr, &background), InputError);
}

TEST(EndToEndDefault, TrainingIsDeterministicForSeedAndThreadCount) {
  const test::ShapeSet set = test::make_shape_set({Shape::Box, Shape::Sphere, Shape::Table}, 12, 3);
  std::vector<std::string> objects;
  for (std::size_t i = 0; i < set.clouds.size(); ++i) objects.push_back(std::to_string(set.labels[i]) + "/" + std::to_string(i % 2));
  InMemorySource source(set.clouds, set.labels, &objects);
  Config config = small_config("default");
  config.codebook.words = 20;
  const Model one = train(source, set.names, config, with_threads(1));
  const Model two = train(source, set.names, config, with_threads(2));
  EXPECT_EQ(one.linear.weights, two.linear.weights);
  EXPECT_EQ(one.linear.bias, two.linear.bias);
  EXPECT_EQ(one.scaler.mean, two.scaler.mean);
  EXPECT_EQ(one.rejection_quantiles, two.rejection_quantiles);
  EXPECT_EQ(one.threshold, two.threshold);
}

}  // namespace
}  // namespace ironbag
