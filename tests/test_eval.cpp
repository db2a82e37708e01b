// Evaluation: protocols split correctly, the confusion matrix adds up and its
// figures match hand-derived ones, and `ironbag eval` on a small generated data set writes
// the JSON and an HTML report that headless Chromium renders.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "ironbag/classify/outlier.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/core/parallel.hpp"
#include "ironbag/eval/confusion.hpp"
#include "ironbag/eval/evaluate.hpp"
#include "ironbag/eval/report_html.hpp"
#include "ironbag/eval/result_json.hpp"
#include "ironbag/eval/split.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/dataset.hpp"
#include "ironbag/sim/shapes.hpp"
#include "support/paths.hpp"

namespace ironbag {
namespace {

namespace fs = std::filesystem;
using eval::ConfusionMatrix;
using eval::Protocol;

// ---- splits -------------------------------------------------------------------------------

/// An in-memory data set: class c has objects_per_class[c] objects of scans_per_object scans.
io::Dataset fake_dataset(const std::vector<int>& objects_per_class, int scans_per_object) {
  io::Dataset d;
  d.root = "fake";
  for (std::size_t c = 0; c < objects_per_class.size(); ++c) {
    d.classes.push_back("class" + std::to_string(c));
    for (int o = 0; o < objects_per_class[c]; ++o)
      for (int s = 0; s < scans_per_object; ++s)
        d.scans.push_back({d.classes.back() + "/obj" + std::to_string(o) + "/" + std::to_string(s) + ".pcd",
                           static_cast<int>(c), d.classes.back() + "/obj" + std::to_string(o), std::nullopt});
  }
  return d;
}

void expect_partition(const io::Dataset& d, const eval::Split& split) {
  std::set<std::size_t> train(split.train.begin(), split.train.end()), test(split.test.begin(), split.test.end());
  EXPECT_EQ(train.size(), split.train.size()) << "a scan twice in training";
  EXPECT_EQ(test.size(), split.test.size()) << "a scan twice in testing";
  for (std::size_t i : train) EXPECT_EQ(test.count(i), 0u) << "scan " << i << " on both sides";
  EXPECT_EQ(train.size() + test.size(), d.scans.size());
}

TEST(Split, RandomKeepsTheFractionOfEveryClassAndNoScanOnBothSides) {
  const io::Dataset d = fake_dataset({2, 3, 5}, 10);  // 20, 30, 50 scans
  const eval::Split split = eval::make_split(d, Protocol::Random, 0.7, 7, 0);
  expect_partition(d, split);
  std::map<int, int> train_per_class;
  for (std::size_t i : split.train) ++train_per_class[d.scans[i].class_index];
  EXPECT_EQ(train_per_class[0], 14);  // round(0.7 * 20)
  EXPECT_EQ(train_per_class[1], 21);
  EXPECT_EQ(train_per_class[2], 35);
}

TEST(Split, RoundsDrawAnewAndTheSameRoundRepeats) {
  const io::Dataset d = fake_dataset({2, 3}, 10);
  const auto a = eval::make_split(d, Protocol::Random, 0.7, 7, 0);
  EXPECT_EQ(a.train, eval::make_split(d, Protocol::Random, 0.7, 7, 0).train);
  EXPECT_NE(a.train, eval::make_split(d, Protocol::Random, 0.7, 7, 1).train);
  EXPECT_NE(a.train, eval::make_split(d, Protocol::Random, 0.7, 8, 0).train);
}

TEST(Split, ObjectHoldsWholeObjectsOutAndKeepsOneOnEachSide) {
  const io::Dataset d = fake_dataset({2, 3, 5, 10}, 4);
  for (int round = 0; round < 10; ++round) {
    const eval::Split split = eval::make_split(d, Protocol::Object, 0.7, 3, round);
    expect_partition(d, split);
    std::set<std::string> train_objects, test_objects;
    for (std::size_t i : split.train) train_objects.insert(d.scans[i].object);
    for (std::size_t i : split.test) test_objects.insert(d.scans[i].object);
    for (const auto& o : train_objects) EXPECT_EQ(test_objects.count(o), 0u) << o << " on both sides";
    std::map<std::string, int> train_per_class, test_per_class;
    for (const auto& o : train_objects) ++train_per_class[o.substr(0, o.find('/'))];
    for (const auto& o : test_objects) ++test_per_class[o.substr(0, o.find('/'))];
    // round(0.7 n) clamped to [1, n - 1]: 2 -> 1, 3 -> 2, 5 -> 4 (3.5 rounds up), 10 -> 7.
    EXPECT_EQ(train_per_class["class0"], 1);
    EXPECT_EQ(train_per_class["class1"], 2);
    EXPECT_EQ(train_per_class["class2"], 4);
    EXPECT_EQ(train_per_class["class3"], 7);
    for (const auto& c : d.classes) EXPECT_GE(test_per_class[c], 1) << c;
  }
}

TEST(Split, RejectsWhatCannotBeSplit) {
  EXPECT_THROW(eval::make_split(fake_dataset({1, 3}, 5), Protocol::Object, 0.7, 1, 0), InputError);
  EXPECT_THROW(eval::make_split(fake_dataset({2, 3}, 5), Protocol::Random, 1.0, 1, 0), InputError);
  EXPECT_THROW(eval::make_split(fake_dataset({2, 3}, 5), Protocol::Random, 0.0, 1, 0), InputError);
  EXPECT_THROW(eval::make_split(fake_dataset({1}, 1), Protocol::Random, 0.7, 1, 0), InputError);
  EXPECT_THROW(eval::protocol_from_string("scans"), InputError);
}

// ---- confusion matrix ---------------------------------------------------------------------

/// Known a, b; unknown u.  a: 3 a, 1 b, 1 rejected;  b: 1 a, 2 b, 1 failed;  u: 1 a, 3 rejected.
ConfusionMatrix tiny_matrix() {
  ConfusionMatrix m({"a", "b"}, {"u"}, true);
  for (int p : {0, 0, 0, 1, eval::kRejected}) m.add(0, p);
  for (int p : {0, 1, 1, eval::kFailed}) m.add(1, p);
  for (int p : {0, eval::kRejected, eval::kRejected, eval::kRejected}) m.add(2, p);
  return m;
}

TEST(Confusion, SumsMatchTheClassificationsCounted) {
  const ConfusionMatrix m = tiny_matrix();
  EXPECT_EQ(m.total(), 13u);
  EXPECT_EQ(m.row_total(0), 5u);
  EXPECT_EQ(m.row_total(1), 4u);
  EXPECT_EQ(m.row_total(2), 4u);
  EXPECT_EQ(m.count(2, m.unknown_column()), 3u);
  EXPECT_EQ(m.failed(1), 1u);
  EXPECT_EQ(m.column_names(), (std::vector<std::string>{"a", "b", "unknown"}));
  EXPECT_DOUBLE_EQ(m.row_percent(0, 0), 60.0);
  EXPECT_DOUBLE_EQ(m.row_percent(2, 2), 75.0);
  ConfusionMatrix twice = m;
  twice.merge(m);
  EXPECT_EQ(twice.total(), 26u);
  EXPECT_EQ(twice.count(0, 0), 6u);
}

TEST(Confusion, FiguresMatchHandDerivedValues) {
  const eval::ConfusionSummary s = eval::summarise(tiny_matrix());
  ASSERT_EQ(s.class_accuracy.size(), 2u);
  EXPECT_DOUBLE_EQ(s.class_accuracy[0], 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(s.class_accuracy[1], 2.0 / 4.0);  // the failed scan counts as wrong
  EXPECT_DOUBLE_EQ(s.mean_accuracy, (3.0 / 5.0 + 2.0 / 4.0) / 2.0);
  EXPECT_DOUBLE_EQ(s.overall_accuracy, 5.0 / 9.0);
  EXPECT_DOUBLE_EQ(s.known_rejection, 1.0 / 9.0);
  EXPECT_DOUBLE_EQ(s.unknown_rejection, 3.0 / 4.0);
  ASSERT_EQ(s.unknown_class_rejection.size(), 1u);
  EXPECT_DOUBLE_EQ(s.unknown_class_rejection[0], 0.75);
  EXPECT_EQ(s.known_scans, 9u);
  EXPECT_EQ(s.unknown_scans, 4u);
  EXPECT_EQ(s.failed, 1u);
}

TEST(Confusion, RefusesCountsItHasNoPlaceFor) {
  ConfusionMatrix m({"a", "b"}, {}, false);
  EXPECT_THROW(m.add(0, eval::kRejected), InputError);
  EXPECT_THROW(m.add(2, 0), InputError);
  EXPECT_THROW(m.add(0, 2), InputError);
  EXPECT_THROW(ConfusionMatrix({"a"}, {"u"}, false), InputError);
  EXPECT_THROW(m.merge(tiny_matrix()), InputError);
}

// ---- evaluation on generated data -----------------------------------------------------------

constexpr int kObjects = 3, kScansPerObject = 15;
constexpr int kRounds = 2;

/// DIR/<shape>/<shape>-<o>/<i>.pcd; every object has its own size so objects really differ.
void write_shapes(const fs::path& root, const std::vector<sim::Shape>& shapes, int objects, int scans, std::uint64_t seed) {
  for (std::size_t c = 0; c < shapes.size(); ++c)
    for (int o = 0; o < objects; ++o) {
      const fs::path dir = root / sim::to_string(shapes[c]) / (sim::to_string(shapes[c]) + "-" + std::to_string(o));
      fs::create_directories(dir);
      sim::ShapeScanOptions options;
      options.scale = 0.8 + 0.2 * o;
      for (int i = 0; i < scans; ++i)
        io::write_pcd((dir / (std::to_string(i) + ".pcd")).string(),
                      sim::scan_shape(shapes[c], mix64(seed ^ (c * 1000 + static_cast<std::size_t>(o * 100 + i))), options));
    }
}

struct GeneratedData {
  test::TempDir dir{"ironbag-eval"};
  fs::path known = dir / "known", unknown = dir / "unknown", config = dir / "config.json";
  GeneratedData() {
    write_shapes(known, {sim::Shape::Box, sim::Shape::Sphere, sim::Shape::Table}, kObjects, kScansPerObject, 11);
    write_shapes(unknown, {sim::Shape::Torus}, 2, 10, 12);
    // K-means bounded so the test stays fast; the rest are the default method's parameters.
    test::write_file(config, R"({"codebook": {"max_iterations": 30}})");
  }
};

const GeneratedData& data() {
  static const GeneratedData d;
  return d;
}

Config fast_config(const std::string& preset = "default") {
  Config c = preset_config(preset);
  c.codebook.max_iterations = 30;
  return c;
}

TEST(Evaluate, RoundsCountEveryTestScanOnceAndClassifyWellAboveChance) {
  // Rejection off (Table I layout): with ~30 training scans per class in K = 50 dimensions the
  // class covariances are too rough for rejection to spare known scans (see test_end_to_end).
  const io::Dataset known = io::list_dataset(data().known.string());
  eval::EvalOptions options;
  options.rounds = kRounds;
  options.timed_scans = 10;
  const eval::EvalResult r = eval::evaluate(known, nullptr, fast_config(), options);
  ASSERT_EQ(r.rounds.size(), static_cast<std::size_t>(kRounds));
  EXPECT_FALSE(r.confusion.has_unknown_column());
  std::size_t sum = 0;
  for (const auto& round : r.rounds) {
    EXPECT_EQ(round.train_scans + round.test_scans, known.scans.size());
    EXPECT_EQ(round.test_scans, 3u * 14u) << "45 scans per class: 0.7 * 45 is 31.4999... in binary, 31 train";
    EXPECT_EQ(round.confusion.total(), round.test_scans);
    EXPECT_LE(round.timing.samples, 10u) << "timed scans";
    EXPECT_GT(round.timing.samples, 0u) << "timed scans";
    sum += round.confusion.total();
  }
  EXPECT_EQ(r.confusion.total(), sum);
  EXPECT_GT(r.summary.mean_accuracy, 0.6) << "chance is 1/3";
  EXPECT_EQ(r.summary.known_rejection, 0.0) << "rejection is off";
  EXPECT_TRUE(r.rejection_curve.empty()) << "no curve without rejection";
  EXPECT_GT(r.timing.mean_total_seconds, 0.0);
  EXPECT_FALSE(r.examples.empty());
  for (const auto& e : r.examples) EXPECT_FALSE(e.cell_means.empty()) << e.path;
  // Per object: every object of the data set is tested in some round (random split), and the
  // objects' counts add up to the matrix: scans to the total, right ones to the diagonal,
  // failed ones to the failed column, what they were called to each cell of their row.
  EXPECT_EQ(r.objects.size(), 3u * static_cast<std::size_t>(kObjects));
  std::size_t scans = 0, right = 0, failed = 0, diagonal = 0, failed_total = 0;
  std::vector<std::vector<std::size_t>> said(r.confusion.rows(), std::vector<std::size_t>(r.confusion.columns(), 0));
  for (const auto& o : r.objects) {
    scans += o.scans, right += o.right, failed += o.failed;
    EXPECT_EQ(o.said.size(), r.confusion.columns());
    for (std::size_t c = 0; c < o.said.size(); ++c) said[static_cast<std::size_t>(o.row)][c] += o.said[c];
    EXPECT_NEAR(o.accuracy(), static_cast<double>(o.right) / static_cast<double>(o.scans), 1e-12);
  }
  for (std::size_t row = 0; row < r.confusion.rows(); ++row) {
    diagonal += r.confusion.count(row, row);
    failed_total += r.confusion.failed(row);
    for (std::size_t c = 0; c < r.confusion.columns(); ++c) EXPECT_EQ(said[row][c], r.confusion.count(row, c));
  }
  EXPECT_EQ(scans, r.confusion.total());
  EXPECT_EQ(right, diagonal);
  EXPECT_EQ(failed, failed_total);
  const std::string html = eval::report_html(r);
  EXPECT_EQ(html.find("src="), std::string::npos) << "the report must not load anything";
  EXPECT_EQ(html.find("href="), std::string::npos) << "the report must not link anything";
}

TEST(Evaluate, RejectionCurvePointsAreTheListedPAndTheConfigs) {
  const std::vector<double> listed = eval::rejection_curve_p(0.999);
  ASSERT_EQ(listed.size(), 10u) << "0.9 ... 1 - 1e-10; 0.999 is one of them";
  EXPECT_EQ(listed[2], 0.999) << "the config's own value, not 1 - 1e-3";
  EXPECT_NEAR(listed.front(), 0.9, 1e-15);
  EXPECT_NEAR(listed.back(), 1.0 - 1e-10, 1e-20);
  const std::vector<double> other = eval::rejection_curve_p(0.995);
  ASSERT_EQ(other.size(), 11u);
  EXPECT_EQ(other[2], 0.995);  // between 0.99 and 0.999
  EXPECT_TRUE(std::is_sorted(other.begin(), other.end()));
}

// The curve of either rejection test: the point at the config's value repeats the table, and a
// higher threshold rejects a subset of what a lower one rejected.
void check_rejection_curve(const eval::EvalResult& r, const Config& config, std::size_t points) {
  ASSERT_EQ(r.rejection_curve.size(), points);
  std::size_t own = 0;
  for (std::size_t i = 0; i < r.rejection_curve.size(); ++i) {
    const eval::RejectionPoint& point = r.rejection_curve[i];
    ASSERT_EQ(point.confusion.total(), r.confusion.total());
    for (std::size_t row = 0; row < r.confusion.rows(); ++row)
      EXPECT_EQ(point.confusion.failed(row), r.confusion.failed(row)) << "the threshold does not change which scans fail";
    if (point.p == eval::rejection_parameter(config)) {
      ++own;
      for (std::size_t row = 0; row < r.confusion.rows(); ++row)
        for (std::size_t c = 0; c < r.confusion.columns(); ++c)
          EXPECT_EQ(point.confusion.count(row, c), r.confusion.count(row, c)) << "row " << row << " column " << c;
    }
    if (i == 0) continue;
    const eval::RejectionPoint& before = r.rejection_curve[i - 1];
    EXPECT_GT(point.p, before.p);
    EXPECT_GE(point.threshold, before.threshold);
    EXPECT_LE(point.summary.known_rejection, before.summary.known_rejection);
    EXPECT_LE(point.summary.unknown_rejection, before.summary.unknown_rejection);
    EXPECT_GE(point.summary.overall_accuracy, before.summary.overall_accuracy);
  }
  EXPECT_EQ(own, 1u);
  // The ends differ: the test's rejections depend on the parameter at all.
  EXPECT_GT(r.rejection_curve.front().summary.known_rejection + r.rejection_curve.front().summary.unknown_rejection,
            r.rejection_curve.back().summary.known_rejection + r.rejection_curve.back().summary.unknown_rejection);
}

TEST(Evaluate, RejectionCurveMatchesTheTableAtTheConfigsPAndRejectsLessAsPRises) {
  const io::Dataset known = io::list_dataset(data().known.string());
  const io::Dataset unknown = io::list_dataset(data().unknown.string());
  eval::EvalOptions options;
  options.rounds = 1;
  options.timed_scans = 5;
  const Config config = fast_config("paper");
  const eval::EvalResult r = eval::evaluate(known, &unknown, config, options);
  for (const eval::RejectionPoint& point : r.rejection_curve)
    EXPECT_DOUBLE_EQ(point.threshold, chi_squared_quantile(config.codebook.words - 1, point.p));
  check_rejection_curve(r, config, 10);
}

// Two rounds of the object protocol, a few scans timed: the default method's evaluations.
eval::EvalOptions two_object_rounds() {
  eval::EvalOptions options;
  options.rounds = 2;
  options.protocol = eval::Protocol::Object;
  options.timed_scans = 5;
  return options;
}

TEST(Evaluate, NeighbourRejectionCurveReadsEachRoundsThresholdsOffItsModel) {
  const io::Dataset known = io::list_dataset(data().known.string());
  const io::Dataset unknown = io::list_dataset(data().unknown.string());
  const eval::EvalOptions options = two_object_rounds();
  const Config config = fast_config("default");
  const eval::EvalResult r = eval::evaluate(known, &unknown, config, options);
  EXPECT_EQ(eval::rejection_curve_acceptance(0.8),
            (std::vector<double>{0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 0.99}));
  EXPECT_EQ(eval::rejection_curve_acceptance(0.82).size(), 10u);
  check_rejection_curve(r, config, 9);
  // With rejection on, the known classes' accuracy counts only the scans right and accepted.
  const eval::ConfusionSummary& s = r.summary;
  EXPECT_LE(s.overall_accuracy, 1.0 - s.known_rejection + 1e-12);
  EXPECT_GE(s.unknown_refusal, s.unknown_rejection);
}

// Separate training data: the held-out objects are tested on --data's scans, the training
// objects' scans come from the other set, so the same set given twice changes nothing, and a
// second rendering (other scans of the same objects) trains on exactly its own scans.
TEST(Evaluate, TrainDataTrainsOnItsScansOfTheTrainingObjectsAndTestsOnTheDataSet) {
  const io::Dataset known = io::list_dataset(data().known.string());
  const eval::EvalOptions options = two_object_rounds();
  const Config config = fast_config("default");
  const eval::EvalResult plain = eval::evaluate(known, nullptr, config, options);
  const eval::EvalResult same = eval::evaluate(known, nullptr, config, options, {}, &known);
  ASSERT_EQ(plain.rounds.size(), same.rounds.size());
  for (std::size_t r = 0; r < plain.rounds.size(); ++r)
    for (std::size_t row = 0; row < plain.confusion.rows(); ++row)
      for (std::size_t c = 0; c < plain.confusion.columns(); ++c)
        EXPECT_EQ(plain.rounds[r].confusion.count(row, c), same.rounds[r].confusion.count(row, c));
  EXPECT_EQ(same.train_data.root, known.root);
  EXPECT_TRUE(plain.train_data.root.empty());

  // Other scans of the same objects: 4 per object instead of 15.
  const fs::path other = data().dir / "other-scans";
  write_shapes(other, {sim::Shape::Box, sim::Shape::Sphere, sim::Shape::Table}, kObjects, 4, 99);
  const io::Dataset train_data = io::list_dataset(other.string());
  const eval::EvalResult r = eval::evaluate(known, nullptr, config, options, {}, &train_data);
  for (std::size_t i = 0; i < r.rounds.size(); ++i) {
    const auto& round = r.rounds[i];
    EXPECT_EQ(round.train_scans, round.train_objects * 4u) << "the other set's scans of the training objects";
    EXPECT_EQ(round.test_scans, plain.rounds[i].test_scans) << "the held-out objects' scans of the data set";
    EXPECT_EQ(round.confusion.total(), round.test_scans);
  }

  // Refusals: not the object protocol, other classes, an object missing.
  eval::EvalOptions random = options;
  random.protocol = eval::Protocol::Random;
  EXPECT_THROW(eval::evaluate(known, nullptr, config, random, {}, &train_data), InputError);
  io::Dataset fewer = train_data;
  std::erase_if(fewer.scans, [](const io::ScanEntry& e) { return e.object == "sphere/sphere-1"; });
  try {
    eval::evaluate(known, nullptr, config, options, {}, &fewer);
    ADD_FAILURE() << "an object without training scans was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sphere/sphere-1"), std::string::npos) << e.what();
  }
  io::Dataset renamed = train_data;
  renamed.classes[0] = "crate";
  EXPECT_THROW(eval::evaluate(known, nullptr, config, options, {}, &renamed), InputError);
}

// A background data set: its objects are split every round, pooled over its classes (the cone
// class holds one object); the training part trains, the held-out part is tested with
// rejection on and counted apart from the unknowns.
TEST(Evaluate, BackgroundTrainsOnPartOfItsObjectsAndTestsTheOthers) {
  const io::Dataset known = io::list_dataset(data().known.string());
  const io::Dataset unknown = io::list_dataset(data().unknown.string());
  const fs::path dir = data().dir / "background";
  write_shapes(dir, {sim::Shape::Cylinder}, 3, 6, 41);
  write_shapes(dir, {sim::Shape::Cone}, 1, 6, 42);
  const io::Dataset background = io::list_dataset(dir.string());
  const eval::EvalOptions options = two_object_rounds();
  const Config config = fast_config("default");
  const eval::EvalResult r = eval::evaluate(known, &unknown, config, options, {}, nullptr, &background);
  std::size_t tested = 0;
  for (const eval::RoundResult& round : r.rounds) {
    EXPECT_EQ(round.background_train_objects + round.background_test_objects, 4u);
    EXPECT_GE(round.background_test_objects, 1u);
    EXPECT_GE(round.background_train_objects, 1u);
    EXPECT_EQ(round.background_train_scans + round.background_test_scans, 24u);
    EXPECT_EQ(round.background.total(), round.background_test_scans);
    EXPECT_EQ(round.training.background_clouds + round.training.skipped_background, round.background_train_scans);
    EXPECT_EQ(round.unknown_scans, unknown.scans.size()) << "the unknowns are tested as without a background";
    tested += round.background_test_scans;
  }
  EXPECT_EQ(r.background.total(), tested);
  EXPECT_EQ(r.background_summary.unknown_scans + r.background_summary.failed, tested);
  EXPECT_EQ(r.background_data.root, background.root);
  EXPECT_EQ(r.background.row_names().back(), "cylinder");
  const std::string json = eval::to_json(r);
  EXPECT_NE(json.find("\"background\""), std::string::npos);
  const std::string html = eval::report_html(r);
  EXPECT_NE(html.find("Its held-out objects' scans refused"), std::string::npos);
  EXPECT_NE(html.find(" of " + std::to_string(tested) + "."), std::string::npos);

  // Without rejection the held-out part is not tested; the paper's kNN refuses a background.
  const eval::EvalResult closed = eval::evaluate(known, nullptr, config, options, {}, nullptr, &background);
  EXPECT_EQ(closed.background.total(), 0u);
  EXPECT_GT(closed.rounds[0].training.background_clouds, 0u);
  EXPECT_THROW(eval::evaluate(known, &unknown, fast_config("paper"), options, {}, nullptr, &background), InputError);
}

TEST(Evaluate, OneAgainstTheRestCountsEveryOtherAnswerAsRight) {
  eval::ConfusionMatrix m({"a", "b", "c"}, {"u"}, true);
  for (int i = 0; i < 8; ++i) m.add(0, 0);  // a: 8 right, 1 called b, 1 rejected
  m.add(0, 1), m.add(0, eval::kRejected);
  for (int i = 0; i < 6; ++i) m.add(1, 1);  // b: 6 right, 2 called a, 1 failed
  m.add(1, 0), m.add(1, 0), m.add(1, eval::kFailed);
  m.add(2, 2), m.add(2, 0);                 // c: 1 right, 1 called a
  m.add(3, eval::kRejected), m.add(3, 0), m.add(3, eval::kFailed);  // unknown rows do not count
  const eval::ConfusionSummary s = eval::summarise(m);
  ASSERT_EQ(s.one_vs_rest_accuracy.size(), 3u);
  // a against the rest: 8 a called a, 9 - 2 b not called a, 2 - 1 c not called a; of 21.
  EXPECT_DOUBLE_EQ(s.one_vs_rest_accuracy[0], (8.0 + 7.0 + 1.0) / 21.0);
  // b: 6 b called b; 10 - 1 a and 2 c not called b.
  EXPECT_DOUBLE_EQ(s.one_vs_rest_accuracy[1], (6.0 + 9.0 + 2.0) / 21.0);
  EXPECT_DOUBLE_EQ(s.unknown_rejection, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.unknown_refusal, 2.0 / 3.0);
}

TEST(Evaluate, CommandWritesJsonAndAReportChromiumRenders) {
  const fs::path json_path = data().dir / "eval.json", html_path = data().dir / "eval.html",
                 png_path = data().dir / "eval.png";
  const test::CommandResult run = test::run_command(
      test::cli_path().string() + " eval --quiet --protocol object --rounds " + std::to_string(kRounds) + " --data " +
      data().known.string() + " --unknown " + data().unknown.string() + " --config " + data().config.string() +
      " --timed-scans 10 --json " + json_path.string() + " --report " + html_path.string());
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("mean accuracy"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("rejection rate of unknowns"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("one thread"), std::string::npos) << run.out;

  const auto j = nlohmann::json::parse(test::read_file(json_path));
  EXPECT_EQ(j.at("protocol"), "object");
  EXPECT_TRUE(j.at("rejection").get<bool>());
  EXPECT_EQ(j.at("config").at("codebook").at("max_iterations"), 30);
  EXPECT_EQ(j.at("dataset").at("known").at("classes").size(), 3u);
  EXPECT_EQ(j.at("dataset").at("known").at("objects_per_class"), (std::vector<int>{kObjects, kObjects, kObjects}));
  EXPECT_FALSE(j.at("machine").at("cpu_model").get<std::string>().empty());
  EXPECT_GE(j.at("machine").at("threads_used").get<int>(), 1);
  ASSERT_EQ(j.at("rounds").size(), static_cast<std::size_t>(kRounds));
  std::size_t sum = 0;
  for (const auto& round : j.at("rounds")) {
    // object protocol, 3 objects per class: 2 train, 1 test -> 15 test scans per class + 20 unknown.
    EXPECT_EQ(round.at("test_objects"), 3);
    EXPECT_EQ(round.at("confusion").at("classifications"), 3 * kScansPerObject + 20);
    EXPECT_TRUE(round.at("training").contains("kmeans_iterations"));
    EXPECT_TRUE(round.at("classification_timing").at("mean_seconds").contains("ndt_map"));
    EXPECT_EQ(round.at("classification_timing").at("mean_seconds").size(), eval::kStages);
    sum += round.at("confusion").at("classifications").get<std::size_t>();
  }
  const auto& total = j.at("total");
  EXPECT_EQ(total.at("confusion").at("classifications").get<std::size_t>(), sum);
  EXPECT_EQ(total.at("confusion").at("columns").back(), "unknown");
  EXPECT_EQ(total.at("confusion").at("rows").size(), 4u);  // 3 known + torus
  for (const char* key : {"mean_accuracy", "class_accuracy", "unknown_rejection", "known_rejection"})
    EXPECT_TRUE(total.at("summary").contains(key)) << key;
  // Per object: the 2 torus objects are tested every round (10 scans each); an unknown object is
  // right when rejected, so its right count is its "unknown" column.
  EXPECT_NE(run.out.find("objects with the lowest accuracy"), std::string::npos) << run.out;
  std::size_t torus = 0, object_scans = 0;
  for (const auto& o : j.at("objects")) {
    object_scans += o.at("scans").get<std::size_t>();
    if (o.at("class") != "torus") continue;
    ++torus;
    EXPECT_EQ(o.at("scans"), kRounds * 10);
    EXPECT_EQ(o.at("right"), o.at("said").at("unknown"));
  }
  EXPECT_EQ(torus, 2u);
  EXPECT_EQ(object_scans, sum);
  // The rejection curve: every point has its matrix and summary; the config's acceptance is
  // marked and repeats the total.
  EXPECT_NE(run.out.find("at other values of outlier.acceptance"), std::string::npos) << run.out;
  EXPECT_EQ(run.out.find("human against everything else"), std::string::npos) << "no human class: not printed";
  const auto& curve = j.at("rejection_curve");
  ASSERT_EQ(curve.size(), 9u);
  std::size_t marked = 0;
  for (const auto& point : curve) {
    EXPECT_EQ(point.at("confusion").at("classifications").get<std::size_t>(), sum);
    EXPECT_EQ(point.at("parameter"), "acceptance");
    if (!point.at("config_p").get<bool>()) continue;
    ++marked;
    EXPECT_EQ(point.at("p"), 0.8);
    EXPECT_EQ(point.at("summary"), total.at("summary"));
  }
  EXPECT_EQ(marked, 1u);
  EXPECT_EQ(total.at("summary").at("one_vs_rest_accuracy").size(), 3u);
  const std::string html = test::read_file(html_path);
  EXPECT_NE(html.find("Rejection at other values of acceptance"), std::string::npos);
  EXPECT_NE(html.find("<tr style='font-weight:bold'><td>0.8</td>"), std::string::npos) << "the config's value in bold";

  const test::CommandResult render = test::run_command(std::string(IRONBAG_SOURCE_DIR) + "/scripts/check_report.sh " +
                                                       html_path.string() + " " + png_path.string());
  ASSERT_EQ(render.status, 0) << render.out << render.err;
  ASSERT_TRUE(fs::exists(png_path));
  EXPECT_GT(fs::file_size(png_path), 20000u) << "a rendered report is not a blank page";
  // Keep a copy for a look by hand when asked to (IRONBAG_KEEP_REPORT=dir).
  if (const char* keep = std::getenv("IRONBAG_KEEP_REPORT")) {
    fs::copy_file(png_path, fs::path(keep) / "eval.png", fs::copy_options::overwrite_existing);
    fs::copy_file(html_path, fs::path(keep) / "eval.html", fs::copy_options::overwrite_existing);
  }
}

}  // namespace
}  // namespace ironbag
