// Train on clouds made here (the surfaces of boxes and of spheres, in several sizes) and classify
// held-out ones, then a frame of a box and a sphere standing on a floor split into its two
// objects, through the installed core library alone.
#include <cmath>
#include <cstdio>
#include <random>
#include <ironbag/classify/classifier.hpp>
#include <ironbag/classify/trainer.hpp>
#include <ironbag/core/version.hpp>
#include <ironbag/segment/scene.hpp>

namespace {
// Points on the surface of a box (shape 0) or a sphere (shape 1) about `size` metres across,
// as a depth camera 2 m away sees its front half, with 2 mm of noise.
ironbag::Cloud surface(int shape, double size, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  const float h = static_cast<float>(size / 2);
  ironbag::Cloud cloud;
  while (cloud.size() < 6000) {
    Eigen::Vector3f p(u(rng), u(rng), u(rng));
    if (shape == 0) p[static_cast<int>(rng() % 3)] = (rng() % 2) ? 1.0f : -1.0f;  // a face of the cube
    else if (p.norm() > 1e-3f) p.normalize();
    else continue;
    if (p.z() > 0.2f) continue;  // the back is hidden
    p *= h;
    cloud.push_back(p + Eigen::Vector3f(noise(rng), noise(rng), 2.0f + noise(rng)));
  }
  return cloud;
}
}  // namespace

int main() {
  std::mt19937 rng(7);
  std::vector<ironbag::Cloud> clouds;
  std::vector<int> labels;
  for (int i = 0; i < 60; ++i) {
    clouds.push_back(surface(i % 2, 0.6 + 0.02 * (i % 10), rng));
    labels.push_back(i % 2);
  }
  ironbag::Config config;
  config.codebook.words = 10;
  const ironbag::Model model = ironbag::train(ironbag::InMemorySource(clouds, labels), {"box", "sphere"}, config);
  ironbag::Classifier classifier(model);
  int correct = 0;
  const int total = 20;
  for (int i = 0; i < total; ++i)
    correct += classifier.classify(surface(i % 2, 0.65 + 0.01 * i, rng), {.reject = false}).label == i % 2;
  std::printf("ironbag %s: accuracy %g (%d of %d)\n", ironbag::version(), double(correct) / total, correct, total);

  // A floor 1 m below the camera (y down) and the two shapes 1 m apart, standing on it.
  ironbag::Cloud frame;
  for (float z = 1.0f; z < 4.0f; z += 0.02f)
    for (float x = -1.5f; x < 1.5f; x += 0.02f) frame.emplace_back(x, 1.0f, z);
  for (int shape = 0; shape < 2; ++shape)
    for (const ironbag::Point& p : surface(shape, 0.6, rng))
      frame.push_back(p + Eigen::Vector3f(shape == 0 ? -0.5f : 0.5f, 0.65f, 0.0f));
  ironbag::SceneConfig scene;
  scene.reject = false;
  ironbag::ScenePipeline pipeline(model, scene);
  const ironbag::SceneResult& r = pipeline.process(frame);
  std::printf("frame: %zu objects, floor %s\n", r.objects.size(), r.floor ? "found" : "not found");
  return correct * 10 >= total * 8 && r.objects.size() == 2 && r.floor ? 0 : 1;
}
