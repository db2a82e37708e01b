// The `ironbag` command end to end: dataset -> train -> classify -> bench, and clear failures on
// bad input (non-zero exit, a message naming the file, never a crash).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "ironbag/io/cloud_io.hpp"
#include "ironbag/sim/shapes.hpp"
#include "support/paths.hpp"

namespace ironbag {
namespace {

namespace fs = std::filesystem;
using test::run_command;

std::string cli() { return test::cli_path().string(); }

// One small data set and model shared by the tests of this file.
class CliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir("ironbag-cli");
    const auto made = run_command(cli() + " dataset shapes --out " + data().string() + " --unknown-out " +
                                  unknown().string() + " --shapes box,sphere,table --unknown-shapes torus " +
                                  "--scans-per-class 40 --seed 5 --quiet");
    ASSERT_EQ(made.status, 0) << made.err;
    const fs::path config = *dir_ / "config.json";
    test::write_file(config, R"({"codebook": {"words": 20, "max_iterations": 50}})");
    const auto trained = run_command(cli() + " train --data " + data().string() + " --out " + model().string() +
                                     " --config " + config.string() + " --threads 2");
    ASSERT_EQ(trained.status, 0) << trained.err;
    train_out_ = new std::string(trained.out);
    train_err_ = new std::string(trained.err);
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete train_out_;
    delete train_err_;
  }
  static fs::path data() { return *dir_ / "data"; }
  static fs::path unknown() { return *dir_ / "unknown"; }
  static fs::path model() { return *dir_ / "model.ibm"; }
  static fs::path first_scan(const fs::path& root, const std::string& cls) {
    fs::path best;
    for (const auto& e : fs::recursive_directory_iterator(root / cls))
      if (e.path().extension() == ".pcd" && (best.empty() || e.path() < best)) best = e.path();
    return best;
  }
  static test::TempDir* dir_;
  static std::string* train_out_;
  static std::string* train_err_;
};
test::TempDir* CliTest::dir_ = nullptr;
std::string* CliTest::train_out_ = nullptr;
std::string* CliTest::train_err_ = nullptr;

TEST_F(CliTest, TrainPrintsProgressAndSummary) {
  EXPECT_NE(train_err_->find("descriptors: 120/120"), std::string::npos) << *train_err_;
  EXPECT_NE(train_err_->find("k-means: iteration"), std::string::npos);
  EXPECT_NE(train_out_->find("box"), std::string::npos);
  EXPECT_NE(train_out_->find("40 scans"), std::string::npos) << *train_out_;
  EXPECT_NE(train_out_->find("time: descriptors"), std::string::npos);
  EXPECT_TRUE(fs::exists(model()));
}

TEST_F(CliTest, ClassifyPrintsOneLinePerFile) {
  const fs::path box = first_scan(data(), "box"), table = first_scan(data(), "table");
  const auto r = run_command(cli() + " classify --model " + model().string() + " " + box.string() + " " + table.string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream lines(r.out);
  std::string first, second;
  std::getline(lines, first);
  std::getline(lines, second);
  EXPECT_EQ(first.rfind(box.string() + "\t", 0), 0u) << first;
  EXPECT_NE(first.find("neighbour="), std::string::npos) << "the default rejection prints its score";
  EXPECT_NE(first.find("threshold="), std::string::npos);
  EXPECT_NE(first.find("sphere="), std::string::npos);
  EXPECT_EQ(second.rfind(table.string() + "\t", 0), 0u) << second;
}

TEST_F(CliTest, ClassifyJsonHasTheDocumentedFields) {
  const fs::path box = first_scan(data(), "box");
  const auto r = run_command(cli() + " classify --json --no-reject --model " + model().string() + " " + box.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["path"], box.string());
  EXPECT_EQ(j["label"], "box");  // a training scan is its own nearest neighbour
  EXPECT_EQ(j["weights"].size(), 3u);
  EXPECT_TRUE(j["d2"].is_number());
  EXPECT_TRUE(j["score"].is_number());
  EXPECT_TRUE(j["threshold"].is_number());
  EXPECT_EQ(j["rejected"], false);
}

// train --background: the tori learned as background; classify then reports the background's
// probability, and a torus it was trained on is refused as one.
TEST_F(CliTest, TrainWithABackgroundRefusesThingsLikeIt) {
  const fs::path with_background = *dir_ / "background.ibm";
  const auto trained = run_command(cli() + " train --data " + data().string() + " --background " + unknown().string() +
                                   " --out " + with_background.string() + " --config " + (*dir_ / "config.json").string());
  ASSERT_EQ(trained.status, 0) << trained.err;
  EXPECT_NE(trained.out.find("(background)"), std::string::npos) << trained.out;
  EXPECT_NE(trained.err.find("background: "), std::string::npos) << "progress of the background stage";
  const fs::path torus = first_scan(unknown(), "torus");
  const auto r = run_command(cli() + " classify --json --model " + with_background.string() + " " + torus.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["label"], "unknown");
  EXPECT_EQ(j["background_rejected"], true);
  EXPECT_GE(j["background"].get<double>(), 0.5);
  EXPECT_EQ(j["weights"].size(), 3u) << "the known classes' weights alone";
  const auto plain = run_command(cli() + " classify --json --model " + model().string() + " " + torus.string());
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_FALSE(nlohmann::json::parse(plain.out).contains("background")) << "a model without one reports none";
  const auto paper = run_command(cli() + " train --preset paper --data " + data().string() + " --background " +
                                 unknown().string() + " --out " + (*dir_ / "paper-background.ibm").string());
  EXPECT_NE(paper.status, 0);
  EXPECT_NE(paper.err.find("linear"), std::string::npos) << paper.err;
}

// Without --up, classify takes a scan's up from the manifest.json beside it, as list_dataset does.
TEST_F(CliTest, ClassifyTakesTheUpOfTheManifestBesideTheFile) {
  const fs::path box = first_scan(data(), "box");
  const fs::path plain = *dir_ / "up" / "plain", listed = *dir_ / "up" / "listed";
  fs::create_directories(plain);
  fs::create_directories(listed);
  fs::copy_file(box, plain / "s.pcd", fs::copy_options::overwrite_existing);
  fs::copy_file(box, listed / "s.pcd", fs::copy_options::overwrite_existing);
  test::write_file(listed / "manifest.json", R"({"scans": [{"file": "s.pcd", "up_camera": [0.8, -0.6, 0]}]})");
  const auto weights = [&](const fs::path& file, const std::string& flags) {
    const auto r = run_command(cli() + " classify --json --no-reject --model " + model().string() + flags + " " +
                               file.string());
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out)["weights"];
  };
  const auto from_manifest = weights(listed / "s.pcd", "");
  EXPECT_EQ(from_manifest, weights(plain / "s.pcd", " --up 0.8 -0.6 0"));
  EXPECT_NE(from_manifest, weights(plain / "s.pcd", "")) << "the tilted up changes the upright features";
  EXPECT_EQ(weights(listed / "s.pcd", " --up 0 -1 0"), weights(plain / "s.pcd", "")) << "--up comes first";
}

TEST_F(CliTest, UnknownShapeIsUsuallyRejected) {
  int rejected = 0, total = 0;
  for (const auto& e : fs::recursive_directory_iterator(unknown()))
    if (e.path().extension() == ".pcd" && total < 10) {
      const auto r = run_command(cli() + " classify --json --model " + model().string() + " " + e.path().string());
      ASSERT_EQ(r.status, 0) << r.err;
      rejected += nlohmann::json::parse(r.out)["label"] == "unknown" ? 1 : 0;
      ++total;
    }
  EXPECT_GE(rejected * 2, total) << rejected << " of " << total;
}

TEST_F(CliTest, BenchReportsStagesAndRate) {
  const auto r = run_command(cli() + " bench --json --repeat 2 --limit 20 --model " + model().string() + " --data " +
                             data().string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["classifications_per_second"].get<double>(), 0.0);
  EXPECT_EQ(j["stages"].size(), 8u);
  EXPECT_EQ(j["classifications"], 20);
  for (const char* index : {"scan", "kdtree"}) {
    const auto t = run_command(cli() + " bench --limit 5 --repeat 1 --index " + index + " --model " + model().string() +
                               " --data " + data().string());
    EXPECT_EQ(t.status, 0) << t.err;
    EXPECT_NE(t.out.find("classifications per second per core"), std::string::npos);
  }
}

TEST_F(CliTest, EveryCommandHasHelp) {
  for (const char* cmd : {"train", "classify", "bench", "dataset", "dataset shapes", "dataset scenes", "scan", "eval",
                          "scene", "eval-scenes"}) {
    const auto r = run_command(cli() + " " + cmd + " --help");
    EXPECT_EQ(r.status, 0) << cmd;
    EXPECT_NE(r.out.find("--"), std::string::npos) << cmd;
  }
}

// ---- whole frames -------------------------------------------------------------------------

// A frame: a floor 1.2 m below the camera (y down) with 3 mm of noise, a box and a sphere scan of
// the data set standing on it 1.5 m apart, NaN in every 7th point; organized as rows of 200.
io::Frame shapes_frame(const fs::path& box, const fs::path& sphere) {
  io::Frame frame;
  std::mt19937 rng(4);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  for (float z = 1.0f; z < 5.0f; z += 0.02f)
    for (float x = -1.5f; x < 1.5f; x += 0.015f) frame.points.emplace_back(x, 1.2f + noise(rng), z);
  const std::pair<fs::path, float> shapes[] = {{box, -0.75f}, {sphere, 0.75f}};
  for (const auto& [path, x] : shapes) {
    const Cloud scan = io::read_cloud(path.string());
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo;
    for (const Point& p : scan) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const Eigen::Vector3f shift(x - (lo.x() + hi.x()) / 2, 1.15f - hi.y(), 2.5f - (lo.z() + hi.z()) / 2);
    for (const Point& p : scan) frame.points.push_back(p + shift);
  }
  for (std::size_t i = 0; i < frame.points.size(); i += 7) frame.points[i].setConstant(std::nanf(""));
  while (frame.points.size() % 200 != 0) frame.points.emplace_back(Point::Constant(std::nanf("")));
  frame.set_size(200, frame.points.size() / 200, "frame");
  return frame;
}

// The binary PCD `scene --out` writes: x y z as float, cluster and label as int32 per point.
struct ScenePcd {
  std::string header;
  std::vector<std::array<float, 3>> xyz;
  std::vector<std::int32_t> cluster, label;
};

ScenePcd read_scene_pcd(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ScenePcd pcd;
  const std::size_t data = bytes.find("DATA binary\n");
  if (data == std::string::npos) return pcd;
  pcd.header = bytes.substr(0, data);
  const std::size_t record = 5 * 4, first = data + 12, n = (bytes.size() - first) / record;
  for (std::size_t i = 0; i < n; ++i) {
    std::array<float, 3> p;
    std::int32_t c, l;
    std::memcpy(p.data(), bytes.data() + first + i * record, 12);
    std::memcpy(&c, bytes.data() + first + i * record + 12, 4);
    std::memcpy(&l, bytes.data() + first + i * record + 16, 4);
    pcd.xyz.push_back(p), pcd.cluster.push_back(c), pcd.label.push_back(l);
  }
  return pcd;
}

TEST_F(CliTest, SceneFindsTheObjectsAndWritesTheFrameBackInOrder) {
  io::Frame frame = shapes_frame(first_scan(data(), "box"), first_scan(data(), "sphere"));
  frame.viewpoint = {0.5, -1.25, 2.0, 0.5, 0.5, -0.5, 0.5};  // a recording's sensor pose, kept
  const fs::path in = *dir_ / "frames" / "room.pcd", out = *dir_ / "scene-out";
  fs::create_directories(in.parent_path());
  io::write_pcd(in.string(), frame, {});
  const auto r = run_command(cli() + " scene --json --no-reject --model " + model().string() + " --out " +
                             out.string() + " " + in.parent_path().string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["path"], in.string());
  EXPECT_EQ(j["points"], frame.points.size());
  ASSERT_TRUE(j["floor"].is_object());
  ASSERT_EQ(j["objects"].size(), 2u) << r.out;
  std::vector<std::string> labels;
  for (const auto& o : j["objects"]) {
    for (const char* key : {"id", "label", "weights", "d2", "threshold", "centroid", "box_min", "box_max",
                            "height_above_floor_m", "cells", "points"})
      EXPECT_TRUE(o.contains(key)) << key;
    labels.push_back(o["label"]);
  }
  std::sort(labels.begin(), labels.end());
  EXPECT_EQ(labels, (std::vector<std::string>{"box", "sphere"}));
  for (const char* stage : {"floor", "ndt_map", "dbscan", "descriptors", "classify"})
    EXPECT_TRUE(j["seconds"].contains(stage)) << stage;

  // The frame comes back point for point (NaN stays NaN), organized as it was, with its VIEWPOINT
  // and each point's cluster and label: the objects' points carry their cluster and class, every
  // other point -2.
  const io::Frame back = io::read_frame((out / "room.scene.pcd").string());  // the project's own reader
  EXPECT_EQ(back.viewpoint, frame.viewpoint);
  EXPECT_EQ(back.width, frame.width);
  EXPECT_EQ(back.height, frame.height);
  ASSERT_EQ(back.points.size(), frame.points.size());
  for (std::size_t i = 0; i < frame.points.size(); ++i)
    ASSERT_TRUE(frame.points[i].allFinite() ? back.points[i] == frame.points[i] : !back.points[i].allFinite()) << i;
  const ScenePcd pcd = read_scene_pcd(out / "room.scene.pcd");
  EXPECT_NE(pcd.header.find("FIELDS x y z cluster label"), std::string::npos) << pcd.header;
  EXPECT_NE(pcd.header.find("WIDTH 200\nHEIGHT " + std::to_string(frame.height) + "\n"), std::string::npos) << pcd.header;
  ASSERT_EQ(pcd.xyz.size(), frame.points.size());
  std::map<int, std::size_t> points_of;
  for (std::size_t i = 0; i < frame.points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const float expected = frame.points[i][a], got = pcd.xyz[i][static_cast<std::size_t>(a)];
      ASSERT_TRUE(std::isnan(expected) ? std::isnan(got) : got == expected) << "point " << i;
    }
    if (pcd.cluster[i] >= 0) ++points_of[pcd.cluster[i]];
    else EXPECT_EQ(pcd.label[i], -2) << "point " << i;
  }
  for (const auto& o : j["objects"]) {
    const int id = o["id"];
    EXPECT_EQ(points_of[id], o["points"].get<std::size_t>()) << "object " << id;
    const std::string name = o["label"];
    const int expected_label = name == "box" ? 0 : name == "sphere" ? 1 : 2;
    for (std::size_t i = 0; i < frame.points.size(); ++i)
      if (pcd.cluster[i] == id) {
        ASSERT_EQ(pcd.label[i], expected_label) << "point " << i;
      }
  }
  const fs::path picture = out / "room.scene.png";
  ASSERT_TRUE(fs::exists(picture));
  std::ifstream png(picture, std::ios::binary);
  std::string head(24, '\0');
  png.read(head.data(), 24);
  EXPECT_EQ(head.substr(1, 3), "PNG");
  const auto be32 = [&](std::size_t at) {
    return (std::uint32_t(std::uint8_t(head[at])) << 24) | (std::uint32_t(std::uint8_t(head[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(head[at + 2])) << 8) | std::uint32_t(std::uint8_t(head[at + 3]));
  };
  EXPECT_EQ(be32(16), 200u);  // an organized frame's picture has its size
  EXPECT_EQ(be32(20), static_cast<std::uint32_t>(frame.height));
}

TEST_F(CliTest, SceneNamesTheFrameItCannotRead) {
  const fs::path bad = *dir_ / "bad-frame.pcd";
  test::write_file(bad, "VERSION .7\nFIELDS x y z\nPOINTS 3\nDATA ascii\n1 2\n");
  const auto r = run_command(cli() + " scene --model " + model().string() + " " + bad.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
  const auto empty = run_command(cli() + " scene --model " + model().string() + " " + (*dir_ / "frames-none").string());
  EXPECT_NE(empty.status, 0);
}

// ---- bad input ---------------------------------------------------------------------------

struct BadInput {
  const char* name;
  std::string content;
  const char* expect;  // part of the message
};

TEST_F(CliTest, BadCloudFilesFailClearly) {
  test::TempDir bad("ironbag-bad");
  Cloud tiny{Point(0, 0, 1), Point(0.01f, 0, 1), Point(0, 0.01f, 1)};
  io::write_pcd((bad / "tiny.pcd").string(), tiny, io::PcdEncoding::Ascii);
  const std::string header =
      "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 100\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS 100\nDATA binary\n";
  const std::vector<BadInput> cases{
      {"empty.pcd", "", "empty"},
      {"header.pcd", "VERSION .7\nFIELDS a b c\nGARBAGE\n", "header.pcd"},
      {"truncated.pcd", header + std::string(100, '\0'), "truncated"},
  };
  for (const auto& c : cases) test::write_file(bad / c.name, c.content);
  const fs::path good = first_scan(data(), "sphere");
  for (const auto& c : cases) {
    const auto r = run_command(cli() + " classify --model " + model().string() + " " + good.string() + " " +
                               (bad / c.name).string());
    EXPECT_EQ(r.status, 1) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find((bad / c.name).string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_EQ(r.out.rfind(good.string(), 0), 0u) << "the good file is still classified";
  }
  const auto r = run_command(cli() + " classify --model " + model().string() + " " + (bad / "tiny.pcd").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("tiny.pcd"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no IRON descriptor"), std::string::npos) << r.err;
}

TEST_F(CliTest, CorruptModelFailsWithItsName) {
  test::TempDir bad("ironbag-model");
  std::string bytes = test::read_file(model());
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);
  test::write_file(bad / "flipped.ibm", bytes);
  const auto r = run_command(cli() + " classify --model " + (bad / "flipped.ibm").string() + " " +
                             first_scan(data(), "box").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("flipped.ibm"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("unexpected"), std::string::npos) << r.err;
  const auto missing = run_command(cli() + " classify --model " + (bad / "none.ibm").string() + " x.pcd");
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.err.find("none.ibm"), std::string::npos) << missing.err;
}

TEST_F(CliTest, BadConfigNamesTheKey) {
  test::TempDir bad("ironbag-config");
  test::write_file(bad / "c.json", R"({"iron": {"radius": 0.4}})");
  const auto r = run_command(cli() + " train --data " + data().string() + " --out " + (bad / "m.ibm").string() +
                             " --config " + (bad / "c.json").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("radius"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(bad / "m.ibm"));
}

}  // namespace
}  // namespace ironbag
