// The scene data set (scene_dataset, scene_output) and its ground truth (io/scene_truth): the
// folder layout, frames that io::read_frame reads, truth that agrees with them, determinism with
// any thread count, the reader's checks, and the command `ironbag dataset scenes`.
#include <gtest/gtest.h>

#include <zip.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/scene_truth.hpp"
#include "ironbag/sim/scene_dataset.hpp"
#include "support/paths.hpp"

namespace ironbag::sim {
namespace {
namespace fs = std::filesystem;

const char* kCubeObj =
    "mtllib cube.mtl\n"
    "v -1 0 -1\nv 1 0 -1\nv 1 2 -1\nv -1 2 -1\nv -1 0 1\nv 1 0 1\nv 1 2 1\nv -1 2 1\n"
    "usemtl m\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

// A small .sh3f: a cube with its MTL, and a model that is not an OBJ at all.
void write_archive(const fs::path& path) {
  int error = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  ASSERT_NE(z, nullptr);
  const std::pair<const char*, std::string> entries[] = {
      {"lib/cube/cube.obj", kCubeObj}, {"lib/cube/cube.mtl", "newmtl m\nKd 1 1 1\n"},
      {"lib/broken/broken.obj", std::string("\x01\x02\x03 not an obj")}};
  for (const auto& [name, text] : entries) {
    zip_source_t* src = zip_source_buffer(z, text.data(), text.size(), 0);
    ASSERT_GE(zip_file_add(z, name, src, ZIP_FL_OVERWRITE), 0);
  }
  ASSERT_EQ(zip_close(z), 0);  // copies the buffers, which are still alive here
}

const std::string kHeader = "archive\tentry\tid\tname\tclass\tinstance\tmodel\twidth_cm\tdepth_cm\theight_cm\tmodel_rotation\tlicense_or_creator\n";

// Boxes of the catalog's sizes: a person, a chair, a table, a toy; and a model that cannot be read.
std::string catalog_text() {
  return kHeader +
         "T.sh3f\t1\tT#1\tCube\thuman\thuman-01\tlib/cube/cube.obj\t47\t46\t166\t\tCC0\n"
         "T.sh3f\t2\tT#2\tCube\tchair\tchair-01\tlib/cube/cube.obj\t50\t55\t90\t\tCC0\n"
         "T.sh3f\t3\tT#3\tCube\ttable\ttable-01\tlib/cube/cube.obj\t120\t80\t75\t\tCC0\n"
         "T.sh3f\t4\tT#4\tCube\ttoy\ttoy-01\tlib/cube/cube.obj\t20\t20\t20\t\tCC0\n"
         "T.sh3f\t5\tT#5\tBroken\tchair\tchair-02\tlib/broken/broken.obj\t40\t40\t80\t\tCC0\n";
}

struct Fixture {
  test::TempDir dir;
  std::vector<CatalogEntry> catalog;
  SceneDatasetOptions options;
  Fixture() {
    fs::create_directories(dir / "furniture");
    write_archive(dir / "furniture" / "T.sh3f");
    test::write_file(dir / "catalog.tsv", catalog_text());
    std::istringstream in(catalog_text());
    catalog = parse_catalog(in, "test.tsv");
    options.furniture_dir = (dir / "furniture").string();
    options.out_dir = (dir / "out").string();
    options.scenes = 3;
    options.poses = 2;
    options.min_objects = 2;
    options.max_objects = 4;
    options.layout.walls = true;
    options.sensor.intrinsics = CameraIntrinsics::qvga();
    options.seed = 7;
  }
};

std::vector<std::string> files_under(const fs::path& root) {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) files.push_back(fs::relative(e.path(), root).string());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(SimSceneDataset, FramesSitBesideTheirTruth) {
  Fixture f;
  std::vector<std::string> warnings;
  const SceneDatasetSummary s = build_scene_dataset(f.catalog, f.options, [&](const DatasetProgress& p) {
    if (!p.message.empty()) warnings.push_back(p.message);
  });
  EXPECT_EQ(s.scenes, 3);
  EXPECT_EQ(s.frames, 6u);
  ASSERT_EQ(s.skipped.size(), 1u);
  EXPECT_EQ(s.skipped[0].instance, "chair-02");
  EXPECT_EQ(warnings.size(), 1u);
  const fs::path out = f.options.out_dir;
  ASSERT_TRUE(fs::exists(out / "scenes.json"));
  for (int scene = 0; scene < 3; ++scene) {
    const fs::path folder = out / ("scene-000" + std::to_string(scene));
    std::set<std::string> pngs;  // what a tool reading the folder's PNGs (not recursing) gets
    for (const auto& e : fs::directory_iterator(folder))
      if (e.path().extension() == ".png") pngs.insert(e.path().filename().string());
    EXPECT_EQ(pngs, (std::set<std::string>{"frame-00.png", "frame-01.png"}));
    for (const std::string& name : pngs) {
      const std::string png = (folder / name).string();
      const auto sidecar = nlohmann::json::parse(test::read_file(fs::path(png).replace_extension(".json")));
      std::set<std::string> keys;
      for (const auto& [k, v] : sidecar.items()) keys.insert(k);
      EXPECT_EQ(keys, (std::set<std::string>{"fx", "fy", "cx", "cy", "depth_scale_m"}));
      const io::Frame frame = io::read_frame(png);
      ASSERT_EQ(frame.width, 320);
      ASSERT_EQ(frame.height, 240);
      const io::SceneTruth t = io::read_scene_truth(png);
      EXPECT_EQ(t.frame, name);
      EXPECT_EQ(t.scene, folder.filename().string());
      ASSERT_EQ(t.labels.size(), frame.points.size());
      ASSERT_GE(t.objects.size(), 1u);
      std::size_t object_pixels = 0;
      double floor_error = 0.0;
      for (std::size_t i = 0; i < t.labels.size(); ++i) {
        ASSERT_EQ(std::isfinite(frame.points[i].z()), t.labels[i] != io::kLabelNone) << png << " pixel " << i;
        if (t.labels[i] == io::kLabelFloor) floor_error += std::abs(t.floor_camera.distance(frame.points[i]));
        if (const io::TruthObject* o = t.object_of(t.labels[i])) {
          EXPECT_EQ(o->label(), t.labels[i]);
          ++object_pixels;
        }
      }
      EXPECT_GT(object_pixels, 0u);
      EXPECT_LT(floor_error / static_cast<double>(t.floor_pixels), 0.02);  // sensor noise, not a wrong plane
      // The floor plane is the world's z = 0 seen from the camera pose.
      EXPECT_TRUE(t.floor_camera.normal.isApprox(t.camera_to_world.linear().transpose() * Eigen::Vector3d::UnitZ(), 1e-9));
      EXPECT_NEAR(t.floor_camera.offset, t.camera_to_world.translation().z(), 1e-9);
      for (const io::TruthObject& o : t.objects) {
        EXPECT_LE(o.visible_pixels, o.unoccluded_pixels);
        EXPECT_EQ(o.known, o.class_name != "toy") << o.class_name;
        EXPECT_NE(o.instance, "chair-02");  // the broken model is never drawn
        const auto entry = std::find_if(f.catalog.begin(), f.catalog.end(), [&](const CatalogEntry& e) { return e.instance == o.instance; });
        ASSERT_NE(entry, f.catalog.end());
        EXPECT_TRUE(o.size_m.isApprox(entry->size_cm * 0.01, 1e-6)) << o.instance;
        EXPECT_EQ(o.class_name, entry->class_name);
      }
      std::size_t wall_pixels = 0;
      for (const io::TruthWall& w : t.walls) {
        EXPECT_GT(w.plane_camera.offset, 0.0);  // the camera is on the room side
        wall_pixels += w.pixels;
      }
      EXPECT_EQ(wall_pixels, t.wall_pixels);
    }
  }
  const auto summary = nlohmann::json::parse(test::read_file(out / "scenes.json"));
  EXPECT_EQ(summary.at("format"), "ironbag-scenes");
  EXPECT_EQ(summary.at("scene_list").size(), 3u);
  EXPECT_EQ(summary.at("scene_list")[0].at("frames").size(), 2u);
  EXPECT_EQ(summary.at("sensor").at("width"), 320);
}

TEST(SimSceneDataset, SameSeedSameBytesWhateverTheThreads) {
  Fixture a, b, c;
  a.options.threads = 1;
  b.options.threads = 2;
  b.options.furniture_dir = a.options.furniture_dir;  // the summary names a skipped model's archive
  c.options.seed = 8;
  c.options.scenes = 1;
  build_scene_dataset(a.catalog, a.options);
  build_scene_dataset(b.catalog, b.options);
  build_scene_dataset(c.catalog, c.options);
  const std::vector<std::string> files = files_under(a.options.out_dir);
  ASSERT_EQ(files, files_under(b.options.out_dir));
  EXPECT_EQ(files.size(), 1u + 3u * 2u * 4u);  // scenes.json; per frame: PNG, sidecar, labels, truth
  for (const std::string& file : files)
    EXPECT_EQ(test::read_file(fs::path(a.options.out_dir) / file), test::read_file(fs::path(b.options.out_dir) / file)) << file;
  const std::string frame = "scene-0000/frame-00.png";
  EXPECT_NE(test::read_file(fs::path(a.options.out_dir) / frame), test::read_file(fs::path(c.options.out_dir) / frame));
}

TEST(SimSceneDataset, BadOptionsFailBeforeAnyFileIsWritten) {
  Fixture f;
  auto refused = [&](auto change) {
    SceneDatasetOptions o = f.options;
    change(o);
    EXPECT_ANY_THROW(build_scene_dataset(f.catalog, o));
    EXPECT_FALSE(fs::exists(o.out_dir));
  };
  refused([](SceneDatasetOptions& o) { o.scenes = 0; });
  refused([](SceneDatasetOptions& o) { o.min_objects = 3, o.max_objects = 2; });
  refused([](SceneDatasetOptions& o) { o.poses = 0; });
  refused([](SceneDatasetOptions& o) { o.layout.max_far_m = 0.1; });
  refused([](SceneDatasetOptions& o) { o.classes = {"sofa"}; });
  SceneDatasetOptions o = f.options;
  o.furniture_dir = (f.dir / "nowhere").string();
  try {
    build_scene_dataset(f.catalog, o);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("nowhere"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("apt-get install sweethome3d-furniture"), std::string::npos);
  }
}

// The reader checks what it reads, naming the file and the problem.
TEST(SimSceneTruth, ReaderRefusesBrokenTruth) {
  Fixture f;
  f.options.scenes = 1;
  f.options.poses = 1;
  build_scene_dataset(f.catalog, f.options);
  const std::string png = (fs::path(f.options.out_dir) / "scene-0000" / "frame-00.png").string();
  const std::string json_path = io::scene_truth_json_path(png);
  EXPECT_EQ(json_path, (fs::path(f.options.out_dir) / "scene-0000" / "truth" / "frame-00.json").string());
  const std::string good = test::read_file(json_path);
  auto refused = [&](const std::string& text, const std::string& message) {
    test::write_file(json_path, text);
    try {
      io::read_scene_truth(png);
      ADD_FAILURE() << "accepted: " << message;
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(json_path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  nlohmann::json j = nlohmann::json::parse(good);
  j.erase("objects");
  refused(j.dump(), "missing field 'objects'");
  j = nlohmann::json::parse(good);
  j["version"] = io::kSceneTruthVersion + 1;
  refused(j.dump(), "newer than this reader");
  j = nlohmann::json::parse(good);
  j["objects"][0]["visible_pixels"] = j["objects"][0]["visible_pixels"].get<std::size_t>() + 1;
  refused(j.dump(), "visible_pixels");
  j = nlohmann::json::parse(good);
  j["objects"].erase(j["objects"].size() - 1);  // the labels then hold a label of no object
  refused(j.dump(), "label");
  refused("{not json", "invalid JSON");
  test::write_file(json_path, good);
  EXPECT_NO_THROW(io::read_scene_truth(png));
  fs::remove(io::scene_truth_labels_path(png));
  EXPECT_THROW(io::read_scene_truth(png), IoError);
}

std::string command(const Fixture& f, const std::string& options, const std::string& furniture = "furniture") {
  return test::cli_path().string() + " dataset scenes --catalog " + (f.dir / "catalog.tsv").string() + " --furniture-dir " +
         (f.dir / furniture).string() + " --out " + (f.dir / "cli").string() + " " + options;
}

TEST(SimCli, DatasetScenesWritesTheLayout) {
  Fixture f;
  const auto r = test::run_command(command(f, "--scenes 2 --poses 2 --objects 2-3 --walls --resolution qvga --seed 4"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("scenes: 2, frames: 4"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("rendered 4/4 frames"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("warning: skipping chair-02"), std::string::npos) << r.err;
  const fs::path out = f.dir / "cli";
  const auto summary = nlohmann::json::parse(test::read_file(out / "scenes.json"));
  EXPECT_EQ(summary.at("scenes"), 2);
  EXPECT_EQ(summary.at("frames"), 4);
  EXPECT_EQ(summary.at("scene_list")[1].at("folder"), "scene-0001");
  const auto truth = nlohmann::json::parse(test::read_file(out / "scene-0001" / "truth" / "frame-01.json"));
  for (const char* key : {"format", "version", "scene", "frame", "labels", "seed", "label_values", "camera", "floor",
                          "wall_pixels", "walls", "objects"})
    EXPECT_TRUE(truth.contains(key)) << key;
  EXPECT_EQ(truth.at("labels"), "frame-01.ids.png");
  EXPECT_FALSE(truth.at("walls").empty());  // --walls
  for (const auto& o : truth.at("objects"))
    for (const char* key : {"index", "label", "class", "known", "instance", "archive", "model", "size_m", "position_m",
                            "yaw_rad", "placement", "visible_pixels", "unoccluded_pixels", "visible_fraction"})
      EXPECT_TRUE(o.contains(key)) << key;
  EXPECT_TRUE(fs::exists(out / "scene-0001" / "truth" / "frame-01.ids.png"));
  EXPECT_EQ(io::read_frame((out / "scene-0001" / "frame-01.png").string()).width, 320);
}

TEST(SimCli, DatasetScenesRefusesBadOptionsClearly) {
  Fixture f;
  const auto objects = test::run_command(command(f, "--scenes 1 --objects 5-2"));
  EXPECT_NE(objects.status, 0);
  EXPECT_NE(objects.err.find("--objects must be N or MIN-MAX"), std::string::npos) << objects.err;
  const auto zero = test::run_command(command(f, "--scenes 0"));
  EXPECT_NE(zero.status, 0);
  EXPECT_NE(zero.err.find("--scenes"), std::string::npos) << zero.err;
  const auto resolution = test::run_command(command(f, "--scenes 1 --resolution xga"));
  EXPECT_NE(resolution.status, 0);
  EXPECT_NE(resolution.err.find("--resolution"), std::string::npos) << resolution.err;
  const auto furniture = test::run_command(command(f, "--scenes 1", "nowhere"));
  EXPECT_NE(furniture.status, 0);
  EXPECT_NE(furniture.err.find((f.dir / "nowhere").string()), std::string::npos) << furniture.err;
  EXPECT_NE(furniture.err.find("apt-get install sweethome3d-furniture"), std::string::npos) << furniture.err;
  const auto catalog = test::run_command(test::cli_path().string() + " dataset scenes --catalog " + (f.dir / "none.tsv").string() +
                                         " --out " + (f.dir / "cli").string() + " --scenes 1");
  EXPECT_NE(catalog.status, 0);
  EXPECT_NE(catalog.err.find((f.dir / "none.tsv").string() + ": no such catalog file"), std::string::npos) << catalog.err;
  EXPECT_FALSE(fs::exists(f.dir / "cli"));
  const auto help = test::run_command(test::cli_path().string() + " dataset scenes --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("--objects TEXT=2-6"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--poses INT:POSITIVE=3"), std::string::npos) << help.out;
}

// A room of two real catalog models (a person and a chair), if the package is installed.
TEST(SimCli, DatasetScenesRendersRealModels) {
  if (!fs::exists(kDefaultFurnitureDir)) GTEST_SKIP() << "sweethome3d-furniture is not installed";
  const test::TempDir dir;
  std::string two = kHeader;
  std::ifstream in(test::shared_dir() / "data" / "sweethome3d-classes.tsv");
  for (std::string line; std::getline(in, line);)
    if (line.find("\tchair-46\t") != std::string::npos || line.find("\thuman-01\t") != std::string::npos) two += line + "\n";
  test::write_file(dir / "two.tsv", two);
  const auto r = test::run_command(test::cli_path().string() + " dataset scenes --catalog " + (dir / "two.tsv").string() +
                                   " --out " + (dir / "out").string() + " --scenes 1 --poses 1 --objects 2 --resolution qvga --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const io::SceneTruth t = io::read_scene_truth((dir / "out" / "scene-0000" / "frame-00.png").string());
  ASSERT_EQ(t.objects.size(), 2u);
  std::size_t visible = 0;
  for (const auto& o : t.objects) visible += o.visible_pixels;
  EXPECT_GT(visible, 200u);
}

}  // namespace
}  // namespace ironbag::sim
