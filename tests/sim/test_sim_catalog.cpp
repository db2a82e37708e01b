// The model catalog: columns by header name, every bad line reported with its number.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>

#include "ironbag/core/error.hpp"
#include "ironbag/sim/catalog.hpp"
#include "ironbag/sim/catalog_models.hpp"
#include "support/paths.hpp"

namespace ironbag::sim {
namespace {

namespace fs = std::filesystem;

const std::string kHeader =
    "archive\tentry\tid\tname\tclass\tinstance\tmodel\twidth_cm\tdepth_cm\theight_cm\tmodel_rotation\tlicense_or_creator\n";

std::vector<CatalogEntry> parse(const std::string& text) {
  std::istringstream in(text);
  return parse_catalog(in, "test.tsv");
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(SimCatalog, ParsesSizesRotationAndOptionalColumns) {
  const auto c = parse(kHeader +
                       "A.sh3f\t1\tA#x\tX\tchair\tchair-01\ta/x.obj\t42.0\t47.4\t88\t0 0 -1 0 1 0 1 0 0\tCC0\n"
                       "A.sh3f\t2\tA#y\tY\ttable\ttable-01\ta/y.obj\t100\t50\t75\t\tCC-BY\n");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].class_name, "chair");
  EXPECT_EQ(c[0].instance, "chair-01");
  EXPECT_TRUE(c[0].size_cm.isApprox(Eigen::Vector3d(42.0, 47.4, 88)));
  ASSERT_TRUE(c[0].rotation.has_value());
  EXPECT_EQ((*c[0].rotation)(0, 2), -1.0);  // row-major
  EXPECT_EQ((*c[0].rotation)(2, 0), 1.0);
  EXPECT_FALSE(c[1].rotation.has_value());
  EXPECT_EQ(c[1].line, 3);
}

TEST(SimCatalog, BadSizeIsReportedWithItsLineNumber) {
  const std::string good = "A.sh3f\t1\tA#x\tX\tchair\tchair-01\ta/x.obj\t42\t47\t88\t\tCC0\n";
  const std::string msg = error_of(kHeader + good + "A.sh3f\t2\tA#y\tY\tchair\tchair-02\ta/y.obj\t42\tabc\t88\t\tCC0\n");
  EXPECT_NE(msg.find("test.tsv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("depth_cm"), std::string::npos) << msg;
  EXPECT_NE(error_of(kHeader + "A.sh3f\t2\tA#y\tY\tchair\tc\ta/y.obj\t-4\t4\t88\t\tCC0\n").find("line 2"), std::string::npos);
  EXPECT_NE(error_of(kHeader + "A.sh3f\t2\tA#y\tY\tchair\tc\ta/y.obj\t4\t4\t0\t\tCC0\n").find("height_cm"), std::string::npos);
  EXPECT_NE(error_of(kHeader + "A.sh3f\t2\tA#y\tY\tchair\tc\ta/y.obj\t4\t4\tnan\t\tCC0\n").find("line 2"), std::string::npos);
}

TEST(SimCatalog, OtherBadLinesAreReported) {
  const std::string row = "A.sh3f\t1\tA#x\tX\tchair\tchair-01\ta/x.obj\t42\t47\t88\t";
  EXPECT_NE(error_of(kHeader + row + "1 0 0 0 1 0 0 0\tCC0\n").find("9 numbers"), std::string::npos);
  EXPECT_NE(error_of(kHeader + row + "\tCC0\n" + row + "\tCC0\n").find("duplicate instance"), std::string::npos);
  EXPECT_NE(error_of(kHeader + "A.sh3f\t1\tA#x\tX\tchair\t../evil\ta/x.obj\t42\t47\t88\t\t\n").find("bad instance"),
            std::string::npos);
  EXPECT_NE(error_of(kHeader + "A.sh3f\t1\tA#x\n").find("line 2: missing column"), std::string::npos);
  EXPECT_NE(error_of("archive\tclass\n").find("header lacks column"), std::string::npos);
  EXPECT_NE(error_of("").find("empty catalog"), std::string::npos);
}

TEST(SimCatalog, SharedCatalogReads) {
  const auto c = read_catalog((test::shared_dir() / "data" / "sweethome3d-classes.tsv").string());
  EXPECT_EQ(c.size(), 124u);  // sweethome3d-classes.md: 124 objects
  int humans = 0;
  for (const auto& e : c) humans += e.class_name == "human" ? 1 : 0;
  EXPECT_EQ(humans, 19);
  EXPECT_THROW(read_catalog("/nonexistent/catalog.tsv"), IoError);
}

// data/beyond-catalog.tsv (scripts/beyond_catalog.py): floor-standing models the shared catalog
// leaves out, none of its classes, sized by the script's rule; and the script writes it again.
TEST(SimCatalog, BeyondCatalogHoldsOnlyModelsTheSharedCatalogLeavesOut) {
  const fs::path committed = fs::path(IRONBAG_SOURCE_DIR) / "data" / "beyond-catalog.tsv";
  const auto beyond = read_catalog(committed.string());
  const auto shared = read_catalog((test::shared_dir() / "data" / "sweethome3d-classes.tsv").string());
  EXPECT_EQ(beyond.size(), 47u);
  std::set<std::string> shared_classes, shared_models;
  for (const auto& e : shared) {
    shared_classes.insert(e.class_name);
    shared_models.insert(e.archive + "/" + e.model);
  }
  for (const auto& e : beyond) {
    EXPECT_FALSE(shared_classes.contains(e.class_name)) << e.instance;
    EXPECT_FALSE(shared_models.contains(e.archive + "/" + e.model)) << e.instance;
    EXPECT_GE(e.size_cm.z(), 60.0) << e.instance;
    EXPECT_LE(e.size_cm.z(), 200.0) << e.instance;
    EXPECT_LE(std::max(e.size_cm.x(), e.size_cm.y()), 150.0) << e.instance;
  }
  const test::TempDir dir;
  const std::string script = "python3 " + (fs::path(IRONBAG_SOURCE_DIR) / "scripts" / "beyond_catalog.py").string();
  test::write_file(dir / "bad.tsv", "name\tclass\nChair\tchair\n");  // a catalog it cannot exclude from
  const auto bad =
      test::run_command(script + " --out " + (dir / "x.tsv").string() + " --catalog " + (dir / "bad.tsv").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("bad.tsv: the header lacks the columns archive and entry"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "x.tsv"));
  if (!fs::exists(kDefaultFurnitureDir)) GTEST_SKIP() << "sweethome3d-furniture is not installed";
  const auto r = test::run_command(script + " --out " + (dir / "beyond.tsv").string() + " --catalog " +
                                   (test::shared_dir() / "data" / "sweethome3d-classes.tsv").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("47 objects"), std::string::npos) << r.out;
  EXPECT_TRUE(test::read_file(dir / "beyond.tsv") == test::read_file(committed))
      << "the script writes another catalog than " << committed << ": run scripts/beyond_catalog.py";
}

}  // namespace
}  // namespace ironbag::sim
