// Mesh loading (assimp), placement from a catalog size, and models read out of .sh3f archives.
#include <gtest/gtest.h>

#include <filesystem>

#include "ironbag/core/error.hpp"
#include "ironbag/sim/catalog.hpp"
#include "ironbag/sim/catalog_dataset.hpp"
#include "ironbag/sim/mesh.hpp"
#include "ironbag/sim/sh3f.hpp"
#include "support/paths.hpp"

namespace ironbag::sim {
namespace {
namespace fs = std::filesystem;

// A unit-ish box as an OBJ with quads, a line element and an unused vertex far away (the
// pitfalls of sweethome3d-classes.md), x in [0, 2], y (up) in [0, 1], z in [0, 4].
const char* kQuadBoxObj =
    "mtllib box.mtl\n"
    "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nv 0 0 4\nv 2 0 4\nv 2 1 4\nv 0 1 4\n"
    "v 100 100 100\n"
    "usemtl grey\n"
    "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 4 8 5 1\n"
    "l 1 9\n";

TEST(SimMesh, ObjWithQuadsLinesAndUnusedVerticesLoads) {
  const test::TempDir dir;
  test::write_file(dir / "box.obj", kQuadBoxObj);
  test::write_file(dir / "box.mtl", "newmtl grey\nKd 0.5 0.5 0.5\n");
  const Mesh m = load_mesh((dir / "box.obj").string());
  EXPECT_EQ(m.triangles.size(), 12u);  // 6 quads, the line dropped
  const Box b = bounding_box(m);       // the far vertex 9 is used by no face
  EXPECT_TRUE(b.min.isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(b.max.isApprox(Eigen::Vector3d(2, 1, 4)));
}

TEST(SimMesh, PlacementFitsEveryAxisToTheCatalogSize) {
  const test::TempDir dir;
  test::write_file(dir / "box.obj", kQuadBoxObj);
  Placement p;  // y up: width = x, height = y, depth = z (Sweet Home 3D)
  p.size_m = Eigen::Vector3d(0.5, 0.8, 1.2);  // width, depth, height
  const Mesh m = place(load_mesh((dir / "box.obj").string()), p);
  const Box b = bounding_box(m);
  EXPECT_NEAR(b.size().x(), 0.5, 1e-6);
  EXPECT_NEAR(b.size().y(), 0.8, 1e-6);
  EXPECT_NEAR(b.size().z(), 1.2, 1e-6);
  EXPECT_NEAR(b.min.z(), 0.0, 1e-6);  // stands on the floor
  EXPECT_NEAR(b.centre().x(), 0.0, 1e-6);
  EXPECT_NEAR(b.centre().y(), 0.0, 1e-6);
}

TEST(SimMesh, RotationIsAppliedBeforeFitting) {
  const test::TempDir dir;
  test::write_file(dir / "box.obj", kQuadBoxObj);
  Placement p;
  // Model x -> -z, z -> x (a quarter turn about y): the 4-long axis becomes the width.
  p.rotation << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  const Box b = bounding_box(place(load_mesh((dir / "box.obj").string()), p));  // no size: metres kept
  EXPECT_NEAR(b.size().x(), 4.0, 1e-6);
  EXPECT_NEAR(b.size().y(), 2.0, 1e-6);
  EXPECT_NEAR(b.size().z(), 1.0, 1e-6);
}

TEST(SimMesh, KeepProportionsFitsTheHeightOnly) {
  const test::TempDir dir;
  test::write_file(dir / "box.obj", kQuadBoxObj);
  Placement p;
  p.size_m = Eigen::Vector3d(9, 9, 0.5);
  p.keep_proportions = true;
  const Box b = bounding_box(place(load_mesh((dir / "box.obj").string()), p));
  EXPECT_NEAR(b.size().z(), 0.5, 1e-6);
  EXPECT_NEAR(b.size().x(), 1.0, 1e-6);
  EXPECT_NEAR(b.size().y(), 2.0, 1e-6);
}

TEST(SimMesh, UnreadableFilesThrowFormatError) {
  const test::TempDir dir;
  test::write_file(dir / "empty.obj", "# nothing\n");
  // (A truncated binary PLY is not tested: assimp 5.2's PLY reader loops forever on one.)
  test::write_file(dir / "junk.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 1 2\n");
  EXPECT_THROW(load_mesh((dir / "empty.obj").string()), FormatError);
  EXPECT_THROW(load_mesh((dir / "junk.stl").string()), FormatError);
  EXPECT_THROW(load_mesh((dir / "missing.obj").string()), FormatError);
  EXPECT_THROW(up_axis_from_string("x"), InputError);
}

// The shared catalog's models, read from the package's archives: the placed bounding box is
// the catalog size within 1 %. A few small ones, including rotated ones.
TEST(SimMesh, CatalogModelsScaleToTheirCatalogSize) {
  if (!fs::exists(kDefaultFurnitureDir)) GTEST_SKIP() << "sweethome3d-furniture is not installed";
  const auto catalog = read_catalog((test::shared_dir() / "data" / "sweethome3d-classes.tsv").string());
  int checked = 0;
  for (const auto& e : catalog) {
    if (e.instance != "chair-46" && e.instance != "table-20" && e.instance != "chair-08" && e.instance != "human-01")
      continue;
    Placement p;
    if (e.rotation) p.rotation = *e.rotation;
    p.size_m = e.size_cm / 100.0;
    const Box b = bounding_box(place(load_sh3f_model(std::string(kDefaultFurnitureDir) + "/" + e.archive, e.model), p));
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(b.size()[a], (*p.size_m)[a], 0.01 * (*p.size_m)[a]) << e.instance << " axis " << a;
    ++checked;
  }
  EXPECT_EQ(checked, 4);
}

TEST(SimMesh, MissingArchiveOrEntryIsAnIoError) {
  const test::TempDir dir;
  EXPECT_THROW(load_sh3f_model((dir / "none.sh3f").string(), "a/b.obj"), IoError);
  test::write_file(dir / "not-a-zip.sh3f", "hello");
  EXPECT_THROW(load_sh3f_model((dir / "not-a-zip.sh3f").string(), "a/b.obj"), IoError);
}

}  // namespace
}  // namespace ironbag::sim
