// Per-stage micro-benchmarks on one thread (Google Benchmark), on generated shape scans.
// The k-d tree and the exact scan are timed side by side for the paper's K = 50.
// Run: build/bench/bench_stages   (scripts/bench.sh writes the figures to docs/benchmarks.md)
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "ironbag/ironbag.hpp"
#include "ironbag/sim/shapes.hpp"

namespace {

using namespace ironbag;

const Cloud& sample_cloud() {
  static const Cloud cloud = sim::scan_shape(sim::Shape::Chair, 7);
  return cloud;
}

// A random matrix of `n` signatures of `k` values summing to one.
RowMatrixf random_signatures(Eigen::Index n, Eigen::Index k, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::gamma_distribution<float> g(1.0f, 1.0f);
  RowMatrixf s(n, k);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < k; ++j) s(i, j) = g(rng);
    s.row(i) /= s.row(i).sum();
  }
  return s;
}

void BM_NdtMap(benchmark::State& state) {
  NdtBuilder builder;
  NdtMap map;
  for (auto _ : state) {
    builder.build(sample_cloud(), map);
    benchmark::DoNotOptimize(map.cells.data());
  }
  state.counters["points"] = static_cast<double>(sample_cloud().size());
  state.counters["cells"] = static_cast<double>(map.cells.size());
}
BENCHMARK(BM_NdtMap);

void BM_IronDescriptors(benchmark::State& state) {
  const NdtMap map = NdtBuilder().build(sample_cloud());
  IronExtractor extractor;
  Descriptors d;
  for (auto _ : state) {
    extractor.compute(map, d);
    benchmark::DoNotOptimize(d.values.data());
  }
  state.counters["descriptors"] = d.rows();
}
BENCHMARK(BM_IronDescriptors);

void BM_Signature(benchmark::State& state) {
  const Eigen::Index rows = state.range(0), dim = 46, words = 50;
  const RowMatrixf x = RowMatrixf::Random(rows, dim), codebook = RowMatrixf::Random(words, dim) * 3.0f;
  SignatureEncoder encoder(codebook, SignatureConfig{});
  VectorXf s(words);
  for (auto _ : state) {
    encoder.encode(x, s);
    benchmark::DoNotOptimize(s.data());
  }
}
BENCHMARK(BM_Signature)->Arg(100)->Arg(300)->Arg(1000);

// A VGA depth frame like a rendered object scan: a 140-pixel disc of depths about 1.5 m (15,400
// measured pixels, with millimetre noise) in a frame of zeros, written as PNG once.
const std::string& depth_png_file() {
  static const std::string path = [] {
    io::DepthImage image{640, 480, std::vector<std::uint16_t>(640 * 480, 0)};
    std::mt19937_64 rng(3);
    std::uniform_int_distribution<int> noise(-3, 3);
    for (int v = 0; v < image.height; ++v)
      for (int u = 0; u < image.width; ++u)
        if ((u - 320) * (u - 320) + (v - 240) * (v - 240) <= 70 * 70)
          image.depth[static_cast<std::size_t>(v) * image.width + u] = static_cast<std::uint16_t>(1500 + u / 4 + noise(rng));
    const std::string file = (std::filesystem::temp_directory_path() / "ironbag-bench-depth.png").string();
    io::write_depth_png(file, image);
    return file;
  }();
  return path;
}

void BM_ReadDepthPng(benchmark::State& state) {
  std::size_t points = 0;
  for (auto _ : state) {
    const Cloud cloud = io::read_cloud(depth_png_file());
    points = cloud.size();
    benchmark::DoNotOptimize(cloud.data());
  }
  state.counters["points"] = static_cast<double>(points);
}
BENCHMARK(BM_ReadDepthPng);

void BM_WriteDepthPng(benchmark::State& state) {
  const io::DepthImage image = io::read_depth_png(depth_png_file());
  const std::string file = depth_png_file() + ".write.png";
  for (auto _ : state) io::write_depth_png(file, image);
  std::filesystem::remove(file);
}
BENCHMARK(BM_WriteDepthPng);

void BM_Knn(benchmark::State& state, IndexKind kind) {
  const Eigen::Index n = state.range(0), k = 50;
  const RowMatrixf points = random_signatures(n, k, 1);
  const RowMatrixf queries = random_signatures(256, k, 2);
  const auto index = make_index(points, kind);
  Neighbours nb;
  Eigen::Index q = 0;
  for (auto _ : state) {
    index->query(queries.row(q).transpose(), 18, nb);
    q = (q + 1) % queries.rows();
    benchmark::DoNotOptimize(nb.index.data());
  }
}
BENCHMARK_CAPTURE(BM_Knn, scan, IndexKind::Scan)->Arg(1000)->Arg(17500);
BENCHMARK_CAPTURE(BM_Knn, kdtree, IndexKind::KdTree)->Arg(1000)->Arg(17500);

}  // namespace

BENCHMARK_MAIN();
