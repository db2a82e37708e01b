// Train on generated shapes and classify held-out ones, through the installed library and its
// virtual sensor (ironbag::sim).
#include <cstdio>
#include <ironbag/ironbag.hpp>
#include <ironbag/sim/shapes.hpp>

int main() {
  using namespace ironbag;
  const std::vector<sim::Shape> shapes{sim::Shape::Box, sim::Shape::Sphere, sim::Shape::Table};
  std::vector<Cloud> clouds;
  std::vector<int> labels;
  std::vector<std::string> names;
  for (std::size_t c = 0; c < shapes.size(); ++c) {
    names.push_back(sim::to_string(shapes[c]));
    for (int i = 0; i < 25; ++i) {
      clouds.push_back(sim::scan_shape(shapes[c], 1000 * c + i));
      labels.push_back(static_cast<int>(c));
    }
  }
  Config config;
  config.codebook.words = 20;
  const Model model = train(InMemorySource(clouds, labels), names, config);
  Classifier classifier(model);
  int correct = 0, total = 0;
  for (std::size_t c = 0; c < shapes.size(); ++c)
    for (int i = 0; i < 5; ++i, ++total)
      correct += classifier.classify(sim::scan_shape(shapes[c], 99000 + 1000 * c + i), {.reject = false}).label ==
                 static_cast<int>(c);
  std::printf("ironbag %s: accuracy %g (%d of %d)\n", version(), double(correct) / total, correct, total);
  return correct * 10 >= total * 8 ? 0 : 1;
}
