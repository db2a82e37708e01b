// Per-stage micro-benchmarks on one thread (Google Benchmark), on generated shape scans.
// The k-d tree and the exact scan are timed side by side for the paper's K = 50.
// Run: build/bench/bench_stages   (scripts/bench.sh writes the figures to docs/benchmarks.md)
#include <benchmark/benchmark.h>

#include <array>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>

#include "ironbag/ironbag.hpp"
#include "ironbag/core/camera.hpp"
#include "ironbag/segment/scene.hpp"
#include "ironbag/sim/depth_sensor.hpp"
#include "ironbag/sim/multi_scene.hpp"
#include "ironbag/sim/raycaster.hpp"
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

// ---- whole frames ------------------------------------------------------------------------------

sim::Mesh box_mesh(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, sim::Mesh m = {}) {
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (int c = 0; c < 8; ++c)
    m.vertices.emplace_back((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
  const std::uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({base + q[0], base + q[1], base + q[2]});
    m.triangles.push_back({base + q[0], base + q[2], base + q[3]});
  }
  return m;
}

// A VGA frame of a room: a person-sized post, a table (top on four legs) and two crates on the
// floor, 1.5-3.5 m from a camera 1.2 m high pitched down 17 degrees; with walls, a wall 0.5 m
// behind them and one at a right angle. Rendered with the sensor's full noise, and a model
// trained on the generated shapes (the model's classes do not matter for the time).
struct Room {
  std::vector<std::unique_ptr<sim::Raycaster>> casters;
  Cloud frame;
  explicit Room(bool walls) {
    sim::Mesh table = box_mesh({-0.5F, -0.35F, 0.68F}, {0.5F, 0.35F, 0.72F});
    for (const float x : {-0.45F, 0.4F})
      for (const float y : {-0.3F, 0.25F}) table = box_mesh({x, y, 0.0F}, {x + 0.05F, y + 0.05F, 0.68F}, table);
    const sim::Mesh meshes[] = {box_mesh({-0.2F, -0.15F, 0.0F}, {0.2F, 0.15F, 1.7F}), table,
                                box_mesh({-0.3F, -0.2F, 0.0F}, {0.3F, 0.2F, 0.45F})};
    for (const sim::Mesh& m : meshes) casters.push_back(std::make_unique<sim::Raycaster>(m));
    sim::MultiScene room;
    const std::pair<std::size_t, Eigen::Vector2d> placed[] = {{0, {0.3, 1.5}}, {1, {-1.0, 2.8}}, {2, {1.0, 2.5}}, {2, {-0.2, 3.5}}};
    for (const auto& [k, at] : placed) room.objects.push_back({casters[k].get(), sim::bounding_box(meshes[k]), at, 0.3});
    if (walls) room.walls = {sim::Wall{{-4.0, 4.5}, {4.0, 4.5}, 2.5}, sim::Wall{{2.5, 0.0}, {2.5, 5.0}, 2.5}};
    const sim::Pose pose = sim::look_at({0.0, 0.0, 1.2}, {0.0, 2.6, 0.4}, Eigen::Vector3d::UnitZ(), 0.05);
    sim::SensorConfig sensor;
    const sim::SceneFrame f = sim::render_scene(room, pose, sensor, 5);
    frame = back_project_organized_m(f.depth, f.width, f.height, sensor.intrinsics);
  }
  // One point per pixel, NaN where there is no depth: a frame as a sensor driver delivers it.
  static Cloud back_project_organized_m(const std::vector<float>& depth, int width, int height,
                                        const CameraIntrinsics& k) {
    std::vector<std::uint32_t> pixels;
    const Cloud measured = back_project(std::span<const float>(depth), width, height, k, &pixels);
    Cloud organized(depth.size(), Point::Constant(std::numeric_limits<float>::quiet_NaN()));
    for (std::size_t i = 0; i < measured.size(); ++i) organized[pixels[i]] = measured[i];
    return organized;
  }
};

const Model& shapes_model() {
  static const Model model = [] {
    std::vector<Cloud> clouds;
    std::vector<int> labels;
    const sim::Shape shapes[] = {sim::Shape::Box, sim::Shape::Sphere, sim::Shape::Chair, sim::Shape::Table};
    for (int c = 0; c < 4; ++c)
      for (int i = 0; i < 60; ++i) {
        clouds.push_back(sim::scan_shape(shapes[c], 100 * static_cast<std::uint64_t>(c) + static_cast<std::uint64_t>(i)));
        labels.push_back(c);
      }
    Config config;
    config.codebook.max_iterations = 100;
    return train(InMemorySource(clouds, labels), {"box", "sphere", "chair", "table"}, config);
  }();
  return model;
}

// One frame through the reused pipeline (floor and walls, NDT map, DBSCAN, every object
// classified); the counters are each stage's mean time per frame [ms].
void BM_ScenePipeline(benchmark::State& state) {
  const Room room(state.range(0) != 0);
  ScenePipeline pipeline(shapes_model());
  std::array<double, static_cast<std::size_t>(SceneStage::Count)> seconds{};
  std::size_t objects = 0;
  for (auto _ : state) {
    const SceneResult& r = pipeline.process(room.frame);
    for (std::size_t s = 0; s < seconds.size(); ++s) seconds[s] += r.seconds[s];
    objects = r.objects.size();
  }
  for (std::size_t s = 0; s < seconds.size(); ++s)
    state.counters[std::string(to_string(static_cast<SceneStage>(s))) + "_ms"] = 1e3 * seconds[s] / static_cast<double>(state.iterations());
  state.counters["objects"] = static_cast<double>(objects);
  state.counters["finite_points"] = static_cast<double>(pipeline.process(room.frame).finite_points);
}
BENCHMARK(BM_ScenePipeline)->ArgName("walls")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
