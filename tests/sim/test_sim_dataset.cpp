// The catalog data set: layout, balance, manifests, skipped models, determinism; and the CLI.
#include <gtest/gtest.h>

#include <zip.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/dataset.hpp"
#include "ironbag/sim/catalog_dataset.hpp"
#include "support/paths.hpp"

namespace ironbag::sim {
namespace {
namespace fs = std::filesystem;

const char* kCubeObj =
    "mtllib cube.mtl\n"
    "v -1 0 -1\nv 1 0 -1\nv 1 2 -1\nv -1 2 -1\nv -1 0 1\nv 1 0 1\nv 1 2 1\nv -1 2 1\n"
    "usemtl m\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

// A small .sh3f: a good cube with its MTL, and a model that is not an OBJ at all.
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

std::string catalog_text() {
  return kHeader +
         "T.sh3f\t1\tT#1\tCube\tbox\tbox-01\tlib/cube/cube.obj\t40\t30\t80\t\tCC0\n"
         "T.sh3f\t2\tT#2\tCube\tbox\tbox-02\tlib/cube/cube.obj\t60\t60\t60\t\tCC0\n"
         "T.sh3f\t3\tT#3\tBroken\tbox\tbox-03\tlib/broken/broken.obj\t40\t40\t40\t\tCC0\n"
         "T.sh3f\t4\tT#4\tGone\tbox\tbox-04\tlib/gone/gone.obj\t40\t40\t40\t\tCC0\n"
         "Missing.sh3f\t1\tM#1\tNone\tball\tball-01\tx/x.obj\t40\t40\t40\t\tCC0\n"
         "T.sh3f\t5\tT#5\tCube\ttoy\ttoy-01\tlib/cube/cube.obj\t20\t20\t20\t\tCC0\n";
}

struct Fixture {
  test::TempDir dir;
  std::vector<CatalogEntry> catalog;
  DatasetOptions options;
  Fixture() {
    fs::create_directories(dir / "furniture");
    write_archive(dir / "furniture" / "T.sh3f");
    std::istringstream in(catalog_text());
    catalog = parse_catalog(in, "test.tsv");
    options.furniture_dir = (dir / "furniture").string();
    options.out_dir = (dir / "known").string();
    options.unknown_out_dir = (dir / "unknown").string();
    options.scans_per_class = 5;
    options.unknown_scans_per_class = 2;
    options.scan.sensor.intrinsics = CameraIntrinsics::qvga();
  }
};

TEST(SimDataset, BrokenAndMissingModelsAreSkippedCountedAndWarned) {
  Fixture f;
  std::vector<std::string> warnings;
  const DatasetSummary s = build_catalog_dataset(f.catalog, f.options, [&](const DatasetProgress& p) {
    if (!p.message.empty()) warnings.push_back(p.message);
  });
  ASSERT_EQ(s.skipped.size(), 3u);  // broken model, missing entry, missing archive
  EXPECT_EQ(warnings.size(), 3u);
  std::set<std::string> skipped;
  for (const auto& k : s.skipped) skipped.insert(k.instance);
  EXPECT_EQ(skipped, (std::set<std::string>{"box-03", "box-04", "ball-01"}));
  EXPECT_EQ(s.objects, 3);
  // Balanced: the 5 box scans spread over the two loaded cubes (3 + 2), the toy gets 2.
  EXPECT_EQ(s.scans + static_cast<std::size_t>(s.dropped_views), 7u);
  const io::Dataset known = io::list_dataset(f.options.out_dir);
  EXPECT_EQ(known.classes, (std::vector<std::string>{"box"}));
  std::size_t box01 = 0;
  for (const auto& scan : known.scans) box01 += scan.object == "box/box-01" ? 1 : 0;
  EXPECT_EQ(box01 + static_cast<std::size_t>(s.dropped_views), 3u);
  EXPECT_TRUE(fs::exists(f.dir / "unknown" / "toy" / "toy-01" / "manifest.json"));
  EXPECT_FALSE(fs::exists(f.dir / "known" / "toy"));
}

// --objects-per-class: a class keeps that many of its loaded objects (never a broken one), all
// its scans go to them, the draw follows the seed, and unknown classes keep every object.
TEST(SimDataset, ObjectsPerClassDrawsAmongLoadedObjectsWithTheSeed) {
  std::set<std::string> drawn;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    Fixture f;
    f.options.objects_per_class = 1;
    f.options.seed = seed;
    f.options.scans_per_class = 2;
    const DatasetSummary s = build_catalog_dataset(f.catalog, f.options);
    ASSERT_EQ(s.classes.size(), 3u);  // box, ball (no object loads), toy
    EXPECT_EQ(s.objects, 2);          // one box and the toy
    for (const auto& c : s.classes) EXPECT_EQ(c.objects, c.name == "ball" ? 0 : 1) << c.name;
    const io::Dataset known = io::list_dataset(f.options.out_dir);
    std::set<std::string> objects;
    for (const auto& scan : known.scans) objects.insert(scan.object);
    ASSERT_EQ(objects.size(), 1u);
    EXPECT_EQ(known.scans.size() + static_cast<std::size_t>(s.dropped_views), 2u);  // all the class's scans
    drawn.insert(*objects.begin());
    EXPECT_TRUE(fs::exists(f.dir / "unknown" / "toy" / "toy-01" / "manifest.json"));
  }
  // Only the two cubes load; over twelve seeds both are drawn.
  EXPECT_EQ(drawn, (std::set<std::string>{"box/box-01", "box/box-02"}));
  Fixture f;
  f.options.objects_per_class = -1;
  EXPECT_THROW(build_catalog_dataset(f.catalog, f.options), InputError);
}

TEST(SimDataset, BadRegionMarginFailsBeforeAnyFileIsWritten) {
  Fixture f;
  f.options.scan.region_margin_m = -0.05;
  EXPECT_THROW(build_catalog_dataset(f.catalog, f.options), ConfigError);
  EXPECT_FALSE(fs::exists(f.options.out_dir));
  EXPECT_FALSE(fs::exists(f.options.unknown_out_dir));
}

TEST(SimDataset, ManifestRecordsPosesSensorAndPoints) {
  Fixture f;
  f.options.unknown_out_dir.clear();  // unknown classes are then not rendered
  const DatasetSummary s = build_catalog_dataset(f.catalog, f.options);
  EXPECT_EQ(s.objects, 2);
  std::ifstream in(f.dir / "known" / "box" / "box-01" / "manifest.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["class"], "box");
  EXPECT_EQ(j["sensor"]["fx"], 262.5);
  EXPECT_EQ(j["region_of_interest"]["margin_m"], 0.10);
  ASSERT_FALSE(j["scans"].empty());
  for (const auto& scan : j["scans"]) {
    const Cloud c = io::read_pcd((f.dir / "known" / "box" / "box-01" / scan["file"].get<std::string>()).string());
    EXPECT_EQ(c.size(), scan["points"].get<std::size_t>());
    EXPECT_EQ(c.size(), scan["object_points_kept"].get<std::size_t>() + scan["floor_points_left"].get<std::size_t>());
    EXPECT_TRUE(scan["outside_region_removed"].is_number_unsigned());
    EXPECT_EQ(scan["camera_to_world"]["position_m"].size(), 3u);
    const double height = scan["camera_to_world"]["position_m"][2];
    EXPECT_GE(height, 0.3);
    EXPECT_LE(height, 1.8);
    // up_camera: the world's z in the camera frame, R^T z of the pose's rotation.
    const auto& q = scan["camera_to_world"]["rotation_wxyz"];
    const Eigen::Vector3d up = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix().transpose() *
                               Eigen::Vector3d::UnitZ();
    ASSERT_EQ(scan["up_camera"].size(), 3u);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(scan["up_camera"][static_cast<std::size_t>(k)].get<double>(), up[k], 1e-9);
  }
  // The data set gives every scan that up.
  const io::Dataset listed = io::list_dataset((f.dir / "known").string());
  ASSERT_FALSE(listed.scans.empty());
  for (const io::ScanEntry& scan : listed.scans) EXPECT_TRUE(scan.up.has_value()) << scan.path;
}

// Shape variants: each known object's scans are split into one block per variant, recorded in
// the manifest; unknown objects are rendered as modelled.
TEST(SimDataset, VariantsSplitEachKnownObjectsScansIntoBlocksAndSkipTheUnknown) {
  Fixture f;
  f.options.scans_per_class = 8;  // two cubes load: 4 views each
  f.options.variation.variants = 2;
  f.options.variation.scale = 0.3;
  const DatasetSummary s = build_catalog_dataset(f.catalog, f.options);
  EXPECT_EQ(s.objects, 3);
  std::ifstream in(f.dir / "known" / "box" / "box-01" / "manifest.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["variants"]["transforms"].size(), 2u);
  EXPECT_EQ(j["variants"]["transforms"][0]["scale"], (std::vector<double>{1.0, 1.0, 1.0}));
  EXPECT_EQ(j["variants"]["transforms"][0]["mirrored"], false);
  EXPECT_EQ(j["variants"]["transforms"][1]["mirrored"], true);
  const std::vector<double> scale1 = j["variants"]["transforms"][1]["scale"];
  EXPECT_NE(scale1, (std::vector<double>{1.0, 1.0, 1.0}));
  const std::vector<double> size = j["size_m"];
  EXPECT_NEAR(size[2], 0.8, 1e-6) << "the manifest's size is the model's";
  for (const auto& scan : j["scans"]) {
    const int index = std::stoi(scan["file"].get<std::string>().substr(5, 5));
    EXPECT_EQ(scan["variant"], index < 2 ? 0 : 1) << scan["file"];
  }
  std::ifstream unknown(f.dir / "unknown" / "toy" / "toy-01" / "manifest.json");
  const auto u = nlohmann::json::parse(unknown);
  EXPECT_FALSE(u.contains("variants"));
  for (const auto& scan : u["scans"]) EXPECT_FALSE(scan.contains("variant"));
  // The first block is the model as without variants: the same view, the same file.
  Fixture plain;
  plain.options.scans_per_class = 8;
  build_catalog_dataset(plain.catalog, plain.options);
  const auto first = fs::path("known") / "box" / "box-01" / "scan-00000.pcd";
  const auto last = fs::path("known") / "box" / "box-01" / "scan-00003.pcd";
  ASSERT_TRUE(fs::exists(f.dir / first) && fs::exists(plain.dir / first));
  EXPECT_EQ(test::read_file(f.dir / first), test::read_file(plain.dir / first));
  ASSERT_TRUE(fs::exists(f.dir / last) && fs::exists(plain.dir / last));
  EXPECT_NE(test::read_file(f.dir / last), test::read_file(plain.dir / last)) << "the mirrored, rescaled variant";
}

TEST(SimDataset, SameSeedSameScansWhateverTheThreads) {
  Fixture a, b;
  a.options.threads = 1;
  b.options.threads = 2;
  build_catalog_dataset(a.catalog, a.options);
  build_catalog_dataset(b.catalog, b.options);
  const auto file = fs::path("known") / "box" / "box-02" / "scan-00001.pcd";
  ASSERT_TRUE(fs::exists(a.dir / file));
  EXPECT_EQ(test::read_file(a.dir / file), test::read_file(b.dir / file));
}

TEST(SimDataset, MissingFurnitureSaysHowToInstallIt) {
  Fixture f;
  f.options.furniture_dir = (f.dir / "nowhere").string();
  try {
    build_catalog_dataset(f.catalog, f.options);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("apt-get install sweethome3d-furniture"), std::string::npos);
  }
  f.options.furniture_dir = (f.dir / "furniture").string();
  f.options.classes = {"sofa"};
  EXPECT_THROW(build_catalog_dataset(f.catalog, f.options), InputError);
}

// End to end through the command: a few views of one real catalog model.
TEST(SimCli, DatasetSweethome3dRendersARealModel) {
  if (!fs::exists(kDefaultFurnitureDir)) GTEST_SKIP() << "sweethome3d-furniture is not installed";
  const test::TempDir dir;
  const auto catalog = read_catalog((test::shared_dir() / "data" / "sweethome3d-classes.tsv").string());
  std::string one = kHeader;
  std::ifstream in(test::shared_dir() / "data" / "sweethome3d-classes.tsv");
  for (std::string line; std::getline(in, line);)
    if (line.find("\tchair-46\t") != std::string::npos) one += line + "\n";
  test::write_file(dir / "one.tsv", one);
  const auto r = test::run_command(test::cli_path().string() + " dataset sweethome3d --catalog " + (dir / "one.tsv").string() +
                                   " --out " + (dir / "out").string() + " --scans-per-class 3 --seed 5");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("objects: 1, scans: 3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("points per scan: min"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("rendered 3/3"), std::string::npos) << r.err;
  const io::Dataset d = io::list_dataset((dir / "out").string());
  ASSERT_EQ(d.scans.size(), 3u);
  EXPECT_EQ(d.scans[0].object, "chair/chair-46");
  EXPECT_GT(io::read_cloud(d.scans[0].path).size(), 50u);
}

// The paper preset writes VGA depth PNGs unless --format says otherwise.
TEST(SimCli, DatasetPaperPresetWritesVgaPngAndFormatOverridesIt) {
  if (!fs::exists(kDefaultFurnitureDir)) GTEST_SKIP() << "sweethome3d-furniture is not installed";
  const test::TempDir dir;
  std::string one = kHeader;
  std::ifstream in(test::shared_dir() / "data" / "sweethome3d-classes.tsv");
  for (std::string line; std::getline(in, line);)
    if (line.find("\tchair-46\t") != std::string::npos) one += line + "\n";
  test::write_file(dir / "one.tsv", one);
  const std::string command = test::cli_path().string() + " dataset sweethome3d --catalog " + (dir / "one.tsv").string() +
                              " --preset paper --scans-per-class 2 --quiet --out ";
  const auto png = test::run_command(command + (dir / "png").string());
  ASSERT_EQ(png.status, 0) << png.err;
  const io::Dataset d = io::list_dataset((dir / "png").string());
  ASSERT_EQ(d.scans.size(), 2u);
  EXPECT_EQ(d.scans[0].path.substr(d.scans[0].path.size() - 4), ".png");
  const nlohmann::json sidecar = nlohmann::json::parse(test::read_file(fs::path(d.scans[0].path).replace_extension(".json")));
  EXPECT_EQ(sidecar.at("fx").get<double>(), CameraIntrinsics::vga().fx);
  EXPECT_GT(io::read_cloud(d.scans[0].path).size(), 50u);

  const auto pcd = test::run_command(command + (dir / "pcd").string() + " --format pcd");
  ASSERT_EQ(pcd.status, 0) << pcd.err;
  const io::Dataset p = io::list_dataset((dir / "pcd").string());
  ASSERT_EQ(p.scans.size(), 2u);
  EXPECT_EQ(p.scans[0].path.substr(p.scans[0].path.size() - 4), ".pcd");
  // Same views, same depths: the PNG's millimetres are the PCD's depths rounded.
  const Cloud a = io::read_cloud(d.scans[0].path), b = io::read_cloud(p.scans[0].path);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); i += 97) EXPECT_NEAR(a[i].z(), b[i].z(), 0.0005 + 1e-6) << i;

  const auto bad = test::run_command(command + (dir / "bad").string() + " --format ply");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("--format"), std::string::npos) << bad.err;
}

TEST(SimCli, ScanWritesPngWithIntrinsicsAndManifest) {
  const test::TempDir dir;
  test::write_file(dir / "cube.obj", kCubeObj);
  const auto r = test::run_command(test::cli_path().string() + " scan --mesh " + (dir / "cube.obj").string() + " --out " +
                                   (dir / "scans").string() + " --views 2 --size-cm 50 50 90 --format png --seed 3");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("0.500 x 0.500 x 0.900 m"), std::string::npos) << r.out;
  for (const char* f : {"scan-00000.png", "scan-00000.json", "scan-00001.png", "manifest.json"})
    EXPECT_TRUE(fs::exists(dir / "scans" / f)) << f;
  const Cloud c = io::read_cloud((dir / "scans" / "scan-00000.png").string());
  std::ifstream in(dir / "scans" / "manifest.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(c.size(), j["scans"][0]["points"].get<std::size_t>());
  const auto bad = test::run_command(test::cli_path().string() + " scan --mesh " + (dir / "cube.obj").string() + " --out " +
                                     (dir / "x").string() + " --views 2 --up w");
  EXPECT_NE(bad.status, 0);
}

TEST(SimCli, ScanRegionOptions) {
  const test::TempDir dir;
  test::write_file(dir / "cube.obj", kCubeObj);
  const std::string scan = test::cli_path().string() + " scan --mesh " + (dir / "cube.obj").string() +
                           " --views 2 --size-cm 50 50 90 --seed 3 --quiet --out ";
  const auto off = test::run_command(scan + (dir / "off").string() + " --no-region");
  ASSERT_EQ(off.status, 0) << off.err;
  const auto margin = test::run_command(scan + (dir / "m").string() + " --region-margin 0.05");
  ASSERT_EQ(margin.status, 0) << margin.err;
  std::ifstream off_in(dir / "off" / "manifest.json"), margin_in(dir / "m" / "manifest.json");
  const auto j_off = nlohmann::json::parse(off_in), j_margin = nlohmann::json::parse(margin_in);
  EXPECT_TRUE(j_off["region_of_interest"].is_null());
  EXPECT_EQ(j_margin["region_of_interest"]["margin_m"], 0.05);
  for (std::size_t i = 0; i < 2; ++i) {  // same views: the region only removes points
    const auto& a = j_margin["scans"][i];
    const auto& b = j_off["scans"][i];
    EXPECT_EQ(b["outside_region_removed"], 0);
    EXPECT_EQ(a["points"].get<std::size_t>() + a["outside_region_removed"].get<std::size_t>(), b["points"].get<std::size_t>());
  }
  for (const char* wrong : {" --region-margin -0.1", " --region-margin 0.1 --no-region"}) {
    const auto r = test::run_command(scan + (dir / "x").string() + wrong);
    EXPECT_NE(r.status, 0) << wrong;
    EXPECT_NE(r.err.find("region"), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace ironbag::sim
