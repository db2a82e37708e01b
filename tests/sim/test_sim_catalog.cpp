// The model catalog: columns by header name, every bad line reported with its number.
#include <gtest/gtest.h>

#include <sstream>

#include "ironbag/core/error.hpp"
#include "ironbag/sim/catalog.hpp"
#include "support/paths.hpp"

namespace ironbag::sim {
namespace {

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

}  // namespace
}  // namespace ironbag::sim
