// The threading contract (classify/model.hpp, classifier.hpp, segment/scene.hpp): a Model is
// shared read-only by any number of threads, each with its own Classifier or ScenePipeline, and
// every thread gets exactly the single-thread results; training gives the same model on any
// number of threads. Run under ThreadSanitizer by `make test-tsan` (docs/reliability.md).
#include <gtest/gtest.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "ironbag/classify/classifier.hpp"
#include "ironbag/classify/model_file.hpp"
#include "ironbag/classify/trainer.hpp"
#include "ironbag/core/parallel.hpp"
#include "ironbag/segment/scene.hpp"
#include "support/shapes_data.hpp"

namespace {

using namespace ironbag;

const std::vector<sim::Shape> kShapes{sim::Shape::Box, sim::Shape::Sphere, sim::Shape::Cylinder};

Config small_config() {
  Config config;
  config.codebook.words = 12;
  config.codebook.seed_factor = 10;
  config.codebook.max_iterations = 50;
  return config;
}

const test::ShapeSet& training_set() {
  static const test::ShapeSet set = test::make_shape_set(kShapes, 12, 31);
  return set;
}

const Model& shared_model() {
  static const Model model = [] {
    TrainOptions options;
    options.threads = 2;
    return train(InMemorySource(training_set().clouds, training_set().labels), training_set().names, small_config(),
                 options);
  }();
  return model;
}

const std::vector<Cloud>& queries() {
  static const std::vector<Cloud> clouds = test::make_shape_set(kShapes, 6, 77).clouds;
  return clouds;
}

/// Everything a classification reports but its timings, bit for bit.
bool same(const Classification& a, const Classification& b) {
  return a.label == b.label && a.nearest_class == b.nearest_class && a.rejected == b.rejected &&
         a.weights == b.weights && std::memcmp(&a.d2, &b.d2, sizeof a.d2) == 0 && a.cells == b.cells &&
         a.descriptors == b.descriptors && a.signature.size() == b.signature.size() &&
         std::memcmp(a.signature.data(), b.signature.data(), sizeof(float) * static_cast<std::size_t>(a.signature.size())) == 0;
}

std::vector<Classification> single_thread(const Model& model) {
  Classifier classifier(model);
  std::vector<Classification> out;
  for (const Cloud& cloud : queries()) out.push_back(classifier.classify(cloud));
  return out;
}

TEST(Threads, OneClassifierPerThreadOverASharedModelGivesTheSingleThreadResults) {
  const Model& model = shared_model();
  const std::vector<Classification> expected = single_thread(model);
  constexpr int kThreads = 4;
  const std::size_t n = queries().size();
  std::vector<std::vector<Classification>> got(kThreads, std::vector<Classification>(n));
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      Classifier classifier(model);  // each thread its own; the Model is shared
      for (std::size_t k = 0; k < n; ++k) {
        const std::size_t i = (k + static_cast<std::size_t>(t) * 5) % n;  // each thread its own order
        got[static_cast<std::size_t>(t)][i] = classifier.classify(queries()[i]);
      }
    });
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < kThreads; ++t)
    for (std::size_t i = 0; i < n; ++i) EXPECT_TRUE(same(got[static_cast<std::size_t>(t)][i], expected[i])) << "thread " << t << " cloud " << i;
}

// The pattern of the Python module's classify_many (python/src/classify.cpp): a TBB loop over the
// clouds, each worker thread with a Classifier of its own made on its first cloud.
TEST(Threads, ThreadLocalClassifiersInATbbLoopGiveTheSingleThreadResults) {
  const Model& model = shared_model();
  const std::vector<Classification> expected = single_thread(model);
  tbb::enumerable_thread_specific<std::unique_ptr<Classifier>> workers;
  std::vector<Classification> got(queries().size());
  with_threads(2, [&] {
    tbb::parallel_for(std::size_t{0}, queries().size(), [&](std::size_t i) {
      std::unique_ptr<Classifier>& mine = workers.local();
      if (!mine) mine = std::make_unique<Classifier>(model);
      got[i] = mine->classify(queries()[i]);
    });
  });
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(same(got[i], expected[i])) << "cloud " << i;
}

TEST(Threads, OneScenePipelinePerThreadGivesTheSingleThreadResults) {
  const Model& model = shared_model();
  // Frames: two query shapes side by side, 1.5 m apart.
  std::vector<Cloud> frames;
  for (std::size_t i = 0; i + 1 < queries().size(); i += 2) {
    Cloud frame = queries()[i];
    for (const Point& p : queries()[i + 1]) frame.push_back(p + Point(1.5f, 0.0f, 0.0f));
    frames.push_back(frame);
  }
  SceneConfig config;
  config.remove_floor = false;
  const auto run = [&](ScenePipeline& pipeline, const Cloud& frame) {
    const SceneResult& r = pipeline.process(frame);
    std::vector<int> summary = r.point_label;
    for (const SceneObject& object : r.objects) summary.push_back(object.classification.label);
    return summary;
  };
  std::vector<std::vector<int>> expected;
  {
    ScenePipeline pipeline(model, config);
    for (const Cloud& frame : frames) expected.push_back(run(pipeline, frame));
  }
  constexpr int kThreads = 3;
  std::vector<std::vector<std::vector<int>>> got(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      ScenePipeline pipeline(model, config);
      for (const Cloud& frame : frames) got[static_cast<std::size_t>(t)].push_back(run(pipeline, frame));
    });
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(got[static_cast<std::size_t>(t)], expected) << "thread " << t;
}

TEST(Threads, TrainingGivesTheSameModelOnOneAndOnTwoThreads) {
  TrainOptions one;
  one.threads = 1;
  const Model alone = train(InMemorySource(training_set().clouds, training_set().labels), training_set().names,
                            small_config(), one);
  // The files may differ only in the header's creation time and in the checksum over it.
  const auto without_time = [](std::string file) {
    const std::string key = "\"created\": \"";
    const std::size_t at = file.find(key);
    EXPECT_NE(at, std::string::npos);
    if (at != std::string::npos) file.replace(at + key.size(), sizeof "YYYY-MM-DDTHH:MM:SSZ" - 1, "(time)");
    return file.substr(0, file.size() - sizeof(std::uint32_t));
  };
  const std::string a = save_model_to_memory(alone), b = save_model_to_memory(shared_model());
  EXPECT_EQ(a.size(), b.size());
  EXPECT_EQ(without_time(a), without_time(b));
  EXPECT_EQ(alone.signatures, shared_model().signatures);
  EXPECT_EQ(alone.codebook, shared_model().codebook);
}

}  // namespace
