// list_dataset: DIR/<class>/<object>/<scan> and DIR/<class>/<scan> layouts, sorting, hidden
// entries, unknown extensions, errors naming the root.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "ironbag/core/error.hpp"
#include "ironbag/io/dataset.hpp"
#include "support/paths.hpp"

namespace {

namespace fs = std::filesystem;
using ironbag::IoError;
using ironbag::io::Dataset;
using ironbag::io::list_dataset;
using ironbag::test::TempDir;

void touch(const fs::path& path) {
  fs::create_directories(path.parent_path());
  ironbag::test::write_file(path, "1 2 3\n");
}

std::string error_of(const std::string& root) {
  try {
    list_dataset(root);
  } catch (const IoError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no IoError for " << root;
  return {};
}

TEST(Dataset, BothLayoutsSortedWithHiddenAndUnknownFilesIgnored) {
  TempDir dir;
  const fs::path root = dir / "data";
  // Created out of order on purpose: the listing must not depend on creation or readdir order.
  touch(root / "person" / "p_b.pcd");
  touch(root / "chair" / "office" / "s2.PLY");
  touch(root / "chair" / "office" / "s1.pcd");
  touch(root / "chair" / "kitchen" / "s1.xyz");
  touch(root / "person" / "p_a.png");
  fs::create_directories(root / "chair" / "office");
  ironbag::test::write_file(root / "chair" / "office" / "manifest.json", "{}");  // not a cloud
  touch(root / "chair" / "office" / ".s0.pcd");        // hidden file
  touch(root / "chair" / ".cache" / "s.pcd");          // hidden object folder
  touch(root / ".trash" / "x" / "s.pcd");              // hidden class folder
  touch(root / "chair" / "office" / "deeper" / "s.pcd");  // below the layout
  touch(root / "table" / "README.md");                  // a folder without scans is no class
  touch(root / "loose.pcd");                            // no class
  fs::create_directories(root / "person" / "folder.pcd");  // a folder, not a scan

  const Dataset dataset = list_dataset(root.string());
  EXPECT_EQ(dataset.root, root.string());
  EXPECT_EQ(dataset.classes, (std::vector<std::string>{"chair", "person"}));
  const std::vector<std::string> paths = {
      (root / "chair" / "kitchen" / "s1.xyz").string(), (root / "chair" / "office" / "s1.pcd").string(),
      (root / "chair" / "office" / "s2.PLY").string(), (root / "person" / "p_a.png").string(),
      (root / "person" / "p_b.pcd").string()};
  const std::vector<std::string> objects = {"chair/kitchen", "chair/office", "chair/office", "person/person",
                                            "person/person"};
  const std::vector<int> classes = {0, 0, 0, 1, 1};
  ASSERT_EQ(dataset.scans.size(), paths.size());
  for (std::size_t i = 0; i < paths.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(dataset.scans[i].path, paths[i]);
    EXPECT_EQ(dataset.scans[i].object, objects[i]);
    EXPECT_EQ(dataset.scans[i].class_index, classes[i]);
  }
  EXPECT_EQ(dataset.scans_per_class(), (std::vector<std::size_t>{3, 2}));
}

TEST(Dataset, ScansAreSortedByPathAndClassesByName) {
  TempDir dir;
  const fs::path root = dir / "d";
  // "a-b" sorts after "a" as a class name but its paths sort before "a/..." ('-' < '/').
  touch(root / "a" / "s.pcd");
  touch(root / "a-b" / "s.pcd");
  const Dataset dataset = list_dataset(root.string());
  EXPECT_EQ(dataset.classes, (std::vector<std::string>{"a", "a-b"}));
  ASSERT_EQ(dataset.scans.size(), 2u);
  EXPECT_EQ(dataset.scans[0].path, (root / "a-b" / "s.pcd").string());
  EXPECT_EQ(dataset.scans[0].class_index, 1);
  EXPECT_EQ(dataset.scans[0].object, "a-b/a-b");
  EXPECT_EQ(dataset.scans[1].class_index, 0);
}

// A folder's manifest.json gives scans their up: as up_camera, or from the camera's pose in a
// world whose z is up.
TEST(Dataset, ManifestGivesEachScanItsUp) {
  TempDir dir;
  const fs::path root = dir / "d";
  for (const char* name : {"s1.pcd", "s2.pcd", "s3.pcd"}) touch(root / "chair" / "office" / name);
  touch(root / "chair" / "kitchen" / "s1.pcd");  // no manifest
  // s2: the camera turned -120 degrees about its x axis (level, then pitched 30 degrees down):
  // R^T z = the third row of R_x(-120 deg) = (0, sin(-120 deg), cos(-120 deg)).
  const double half = -std::acos(-1.0) / 3.0;  // half of -120 degrees
  ironbag::test::write_file(root / "chair" / "office" / "manifest.json",
                            R"({"scans": [{"file": "s1.pcd", "up_camera": [0, -2, 0]},
                                          {"file": "s2.pcd", "camera_to_world": {"position_m": [0, 0, 1],
                                           "rotation_wxyz": [)" + std::to_string(std::cos(half)) + ", " +
                                std::to_string(std::sin(half)) + R"(, 0, 0]}},
                                          {"file": "other.pcd", "up_camera": [1, 0, 0]}]})");
  const Dataset dataset = list_dataset(root.string());
  ASSERT_EQ(dataset.scans.size(), 4u);
  EXPECT_FALSE(dataset.scans[0].up.has_value()) << dataset.scans[0].path;  // kitchen/s1
  ASSERT_TRUE(dataset.scans[1].up.has_value());
  EXPECT_NEAR((*dataset.scans[1].up - Eigen::Vector3d(0, -1, 0)).norm(), 0.0, 1e-12) << "unit length";
  ASSERT_TRUE(dataset.scans[2].up.has_value());
  EXPECT_NEAR((*dataset.scans[2].up - Eigen::Vector3d(0, -std::sqrt(3.0) / 2, -0.5)).norm(), 0.0, 1e-6);
  EXPECT_FALSE(dataset.scans[3].up.has_value());  // s3: not listed
  const ironbag::io::DatasetSource source(dataset);
  EXPECT_EQ(source.up(1), dataset.scans[1].up);

  // A manifest that is not JSON, or gives a zero up, is refused by name.
  for (const char* bad : {"{not json", R"({"scans": [{"file": "s1.pcd", "up_camera": [0, 0, 0]}]})",
                          R"({"scans": [{"file": "s1.pcd", "up_camera": [0, 1]}]})"}) {
    ironbag::test::write_file(root / "chair" / "office" / "manifest.json", bad);
    try {
      list_dataset(root.string());
      ADD_FAILURE() << bad << " was accepted";
    } catch (const ironbag::FormatError& e) {
      EXPECT_NE(std::string(e.what()).find("manifest.json"), std::string::npos) << e.what();
    }
  }
}

TEST(Dataset, ErrorsNameTheRoot) {
  TempDir dir;
  const std::string missing = (dir / "missing").string();
  EXPECT_NE(error_of(missing).find(missing + ": not a directory"), std::string::npos);
  const fs::path file = dir / "file.pcd";
  touch(file);
  EXPECT_NE(error_of(file.string()).find(file.string() + ": not a directory"), std::string::npos);
  const fs::path empty = dir / "empty";
  touch(empty / "chair" / "notes.md");
  touch(empty / "loose.pcd");
  EXPECT_NE(error_of(empty.string()).find(empty.string() + ": no scans"), std::string::npos);
}

}  // namespace
