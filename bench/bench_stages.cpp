// Per-stage micro-benchmarks on one thread (Google Benchmark), on generated shape scans.
// The k-d tree and the exact scan are timed side by side for the paper's K = 50.
// Run: build/bench/bench_stages   (scripts/bench.sh writes the figures to docs/benchmarks.md)
#include <benchmark/benchmark.h>

#include <random>

#include "ironbag/ironbag.hpp"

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
