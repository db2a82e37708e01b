// The `ironbag` command end to end: dataset -> train -> classify -> bench, and clear failures on
// bad input (non-zero exit, a message naming the file, never a crash).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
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
  for (const char* cmd : {"train", "classify", "bench", "dataset", "dataset shapes", "scan", "eval"}) {
    const auto r = run_command(cli() + " " + cmd + " --help");
    EXPECT_EQ(r.status, 0) << cmd;
    EXPECT_NE(r.out.find("--"), std::string::npos) << cmd;
  }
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
