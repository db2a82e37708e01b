// Writes the generated part of the fuzzers' seed corpus: small clouds in every encoding of every
// reader, a depth PNG, and model files (one built by hand, one trained on a few shape scans), into
// OUT/<target>/. The text seeds written by hand live in tests/fuzz/seeds/<target>/.
// Usage: fuzz_make_seeds OUT
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>

#include "ironbag/classify/model_file.hpp"
#include "ironbag/classify/outlier.hpp"
#include "ironbag/classify/trainer.hpp"
#include "ironbag/core/config.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/sim/shapes.hpp"

namespace fs = std::filesystem;
using namespace ironbag;

namespace {

/// Every `step`-th point of a shape scan: seeds stay small (a few hundred bytes to a few KB).
Cloud small_scan(sim::Shape shape, std::uint64_t seed, std::size_t step) {
  const Cloud full = sim::scan_shape(shape, seed);
  Cloud out;
  for (std::size_t i = 0; i < full.size(); i += step) out.push_back(full[i]);
  return out;
}

/// A consistent model of the smallest useful shape: F = 2 (one distance bin, one angle bin),
/// W = 2, K = 2, three signatures, two classes.
Model hand_model() {
  Model m;
  m.config.iron.distance_bins = 1;
  m.config.iron.angle_bins = 1;
  m.config.codebook.words = 2;
  m.class_names = {"a", "b"};
  m.whitening.mean = VectorXf::Constant(2, 0.5f);
  m.whitening.transform = RowMatrixf::Identity(2, 2);
  m.codebook.resize(2, 2);
  m.codebook << 1, 0, 0, 1;
  m.signatures.resize(3, 2);
  m.signatures << 0.9f, 0.1f, 0.2f, 0.8f, 0.5f, 0.5f;
  m.labels = {0, 1, 1};
  m.gaussians.resize(2);
  for (ClassGaussian& g : m.gaussians) {
    g.mean = VectorXf::Constant(2, 0.5f);
    g.inverse_cov = RowMatrixf::Identity(2, 2);
  }
  m.threshold = rejection_threshold(2, m.config.outlier.p);
  return m;
}

Model trained_model() {
  std::vector<Cloud> clouds;
  std::vector<int> labels;
  const std::vector<sim::Shape> shapes = {sim::Shape::Box, sim::Shape::Sphere};
  for (std::size_t c = 0; c < shapes.size(); ++c)
    for (std::uint64_t i = 0; i < 4; ++i) {
      clouds.push_back(sim::scan_shape(shapes[c], 100 * c + i));
      labels.push_back(static_cast<int>(c));
    }
  Config config;
  config.codebook.words = 3;
  config.codebook.seed_factor = 4;
  config.codebook.max_descriptors = 0;
  return train(InMemorySource(clouds, labels), {"box", "sphere"}, config);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT\n", argv[0]);
    return 2;
  }
  const fs::path out = argv[1];
  for (const char* target : {"pcd", "ply", "xyz", "depth_png", "model"}) fs::create_directories(out / target);
  const auto at = [&](const char* target, const std::string& name) { return (out / target / name).string(); };

  Cloud cloud = small_scan(sim::Shape::Chair, 7, 40);
  Cloud with_nan = cloud;
  with_nan.resize(std::min<std::size_t>(with_nan.size(), 12));
  with_nan.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.0f, 1.0f);
  with_nan.emplace_back(std::numeric_limits<float>::infinity(), 0.0f, 1.0f);
  io::write_pcd(at("pcd", "ascii.pcd"), cloud, io::PcdEncoding::Ascii);
  io::write_pcd(at("pcd", "binary.pcd"), cloud, io::PcdEncoding::Binary);
  io::write_pcd(at("pcd", "binary_compressed.pcd"), cloud, io::PcdEncoding::BinaryCompressed);
  io::write_pcd(at("pcd", "nan_binary.pcd"), with_nan, io::PcdEncoding::Binary);
  io::write_pcd(at("pcd", "nan_compressed.pcd"), with_nan, io::PcdEncoding::BinaryCompressed);
  io::write_pcd(at("pcd", "empty_binary.pcd"), {}, io::PcdEncoding::Binary);
  io::write_ply(at("ply", "ascii.ply"), cloud, io::PlyEncoding::Ascii);
  io::write_ply(at("ply", "binary_le.ply"), cloud, io::PlyEncoding::BinaryLittleEndian);
  io::write_ply(at("ply", "binary_be.ply"), cloud, io::PlyEncoding::BinaryBigEndian);
  io::write_ply(at("ply", "nan_be.ply"), with_nan, io::PlyEncoding::BinaryBigEndian);
  io::write_xyz(at("xyz", "shape.xyz"), cloud);
  io::write_xyz(at("xyz", "nan.xyz"), with_nan);

  io::DepthImage image;
  image.width = 16;
  image.height = 12;
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u)
      image.depth.push_back(static_cast<std::uint16_t>((u + v) % 5 == 0 ? 0 : 900 + 10 * u + v));
  io::write_depth_png(at("depth_png", "16x12.png"), image);
  image.width = 1;
  image.height = 1;
  image.depth = {1000};
  io::write_depth_png(at("depth_png", "1x1.png"), image);

  save_model(hand_model(), at("model", "hand.ibm"));
  save_model(trained_model(), at("model", "trained.ibm"));
  std::printf("seeds written to %s\n", out.c_str());
  return 0;
}
