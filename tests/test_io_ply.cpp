// PLY reader/writer: ascii and both binary byte orders, float and double coordinates among
// other properties, list properties and other elements (faces before or after the vertices),
// round trips, malformed files.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "support/paths.hpp"
#include "support/expect.hpp"

namespace {

using ironbag::Cloud;
using ironbag::FormatError;
using ironbag::Point;
using ironbag::io::PlyEncoding;
using ironbag::io::read_ply;
using ironbag::io::write_ply;
using ironbag::test::TempDir;
using ironbag::test::error_of;
using ironbag::test::expect_contains;
using ironbag::test::expect_points;
using ironbag::test::write;

/// Appends `value` in byte order `order`.
template <typename T>
void put(std::string& out, T value, std::endian order) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (order != std::endian::native) std::reverse(bytes, bytes + sizeof(T));
  out.append(bytes, sizeof(T));
}





const std::vector<Point> kThree = {{1.5f, -2.25f, 3.0f}, {0.125f, 0.0f, -7.5f}, {1e-3f, 2e3f, 0.5f}};

TEST(Ply, AsciiWithExtraPropertiesAndFacesAfterVertices) {
  TempDir dir;
  const std::string text =
      "ply\nformat ascii 1.0\ncomment made by hand\nobj_info none\n"
      "element vertex 3\nproperty uchar red\nproperty float x\nproperty float nx\nproperty float y\n"
      "property float z\nproperty list uchar float weights\n"
      "element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\n"
      "end_header\n"
      "255 1.5 0 -2.25 3 2 0.5 0.5\n"
      "0 0.125 1 0 -7.5 0\n"
      "7 1e-3 0 2000 0.5 1 1\n"
      "3 0 1 2 9\n"
      "4 0 1 2 0 9\n";
  expect_points(read_ply(write(dir, "a.ply", text)), kThree);
}

/// A binary PLY whose face element (lists of 3 and 4 ints) comes before or after the vertices;
/// vertex properties: x (float), intensity (ushort), y (float), label (char), z (float).
std::string binary_with_faces(std::endian order, bool faces_first) {
  const char* format = order == std::endian::little ? "binary_little_endian" : "binary_big_endian";
  const std::string vertex_decl =
      "element vertex 3\nproperty float x\nproperty ushort intensity\nproperty float y\nproperty char label\n"
      "property float z\n";
  const std::string face_decl = "element face 2\nproperty list uchar int vertex_indices\n";
  std::string text = std::string("ply\nformat ") + format + " 1.0\n" +
                     (faces_first ? face_decl + vertex_decl : vertex_decl + face_decl) + "end_header\n";
  std::string faces;
  put<std::uint8_t>(faces, 3, order);
  for (int i : {0, 1, 2}) put<std::int32_t>(faces, i, order);
  put<std::uint8_t>(faces, 4, order);
  for (int i : {0, 1, 2, 0}) put<std::int32_t>(faces, i, order);
  std::string vertices;
  for (const Point& p : kThree) {
    put<float>(vertices, p.x(), order);
    put<std::uint16_t>(vertices, 0xabcd, order);
    put<float>(vertices, p.y(), order);
    put<std::int8_t>(vertices, -3, order);
    put<float>(vertices, p.z(), order);
  }
  return text + (faces_first ? faces + vertices : vertices + faces);
}

TEST(Ply, BinaryLittleEndianFacesBeforeVertices) {
  TempDir dir;
  expect_points(read_ply(write(dir, "le_first.ply", binary_with_faces(std::endian::little, true))), kThree);
}

TEST(Ply, BinaryLittleEndianFacesAfterVertices) {
  TempDir dir;
  expect_points(read_ply(write(dir, "le_after.ply", binary_with_faces(std::endian::little, false))), kThree);
}

TEST(Ply, BinaryBigEndianFacesBeforeVertices) {
  TempDir dir;
  expect_points(read_ply(write(dir, "be_first.ply", binary_with_faces(std::endian::big, true))), kThree);
}

TEST(Ply, BinaryBigEndianDoubleCoordinatesWithVertexListAndOtherElements) {
  TempDir dir;
  const std::endian be = std::endian::big;
  std::string text =
      "ply\nformat binary_big_endian 1.0\n"
      "element material 2\nproperty uint id\nproperty double shininess\n"
      "element vertex 2\nproperty double z\nproperty list ushort uint neighbours\nproperty float64 x\n"
      "property float64 y\n"
      "element edge 1\nproperty int vertex1\nproperty int vertex2\n"
      "end_header\n";
  for (std::uint32_t id : {1u, 2u}) {
    put<std::uint32_t>(text, id, be);
    put<double>(text, 0.5, be);
  }
  const std::vector<std::array<double, 3>> xyz = {{0.1, -1.0 / 3.0, 1e10}, {-2.0, 4.5, 0.0}};
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    put<double>(text, xyz[i][2], be);
    put<std::uint16_t>(text, static_cast<std::uint16_t>(i + 1), be);  // lists of 1 and 2 neighbours
    for (std::size_t k = 0; k <= i; ++k) put<std::uint32_t>(text, 7, be);
    put<double>(text, xyz[i][0], be);
    put<double>(text, xyz[i][1], be);
  }
  put<std::int32_t>(text, 0, be);
  put<std::int32_t>(text, 1, be);
  const Cloud cloud = read_ply(write(dir, "be_double.ply", text));
  expect_points(cloud, {{static_cast<float>(0.1), static_cast<float>(-1.0 / 3.0), 1e10f}, {-2.0f, 4.5f, 0.0f}});
}

TEST(Ply, NonFiniteVerticesAreSkipped) {
  TempDir dir;
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
      "1 2 3\nnan 0 0\n4 5 inf\n";
  expect_points(read_ply(write(dir, "nan.ply", text)), {{1, 2, 3}});
}

class PlyRoundTrip : public ::testing::TestWithParam<PlyEncoding> {};

TEST_P(PlyRoundTrip, PointsComeBackBitExact) {
  TempDir dir;
  const std::string path = (dir / "rt.ply").string();
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> coord(-5.0f, 5.0f);
  Cloud cloud;
  for (int i = 0; i < 1000; ++i) cloud.emplace_back(coord(rng), coord(rng), coord(rng));
  cloud.emplace_back(1e-38f, -3.4e38f, 123456.789f);
  write_ply(path, cloud, GetParam());
  const Cloud back = read_ply(path);
  ASSERT_EQ(back.size(), cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) ASSERT_EQ(back[i], cloud[i]) << "point " << i;
  write_ply(path, Cloud(), GetParam());
  EXPECT_TRUE(read_ply(path).empty());
}

INSTANTIATE_TEST_SUITE_P(Encodings, PlyRoundTrip,
                         ::testing::Values(PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian,
                                           PlyEncoding::BinaryBigEndian));

struct BadFile {
  std::string name, content;
  std::vector<std::string> expected;
};

std::vector<BadFile> bad_files() {
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  const std::string ascii3 = "ply\nformat ascii 1.0\nelement vertex 3\n" + xyz + "end_header\n";
  std::string le_short = "ply\nformat binary_little_endian 1.0\nelement vertex 2\n" + xyz + "end_header\n";
  for (int i = 0; i < 4; ++i) put<float>(le_short, 1.0f, std::endian::little);  // 1 of 2 vertices
  std::string face_short = binary_with_faces(std::endian::little, false);
  face_short.resize(face_short.size() - 3);  // the last list cut short
  std::string negative = "ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list char int v\n"
                         "element vertex 0\n" + xyz + "end_header\n";
  put<std::int8_t>(negative, -1, std::endian::little);
  std::string huge_list = "ply\nformat binary_little_endian 1.0\nelement vertex 1\n" + xyz +
                          "property list uint float w\nend_header\n";
  for (int i = 0; i < 3; ++i) put<float>(huge_list, 1.0f, std::endian::little);
  put<std::uint32_t>(huge_list, 0xffffffffu, std::endian::little);
  return {
      {"empty.ply", "", {"empty file"}},
      {"not_ply.ply", "solid cube\n", {"not a PLY file"}},
      {"format.ply", "ply\nformat binary_middle_endian 1.0\n", {"line 2", "binary_middle_endian"}},
      {"version.ply", "ply\nformat ascii 2.0\n", {"version", "2.0"}},
      {"no_format.ply", "ply\nelement vertex 1\n", {"line 2", "before the format line"}},
      {"keyword.ply", "ply\nformat ascii 1.0\nelemnt vertex 1\n", {"line 3", "elemnt"}},
      {"orphan.ply", "ply\nformat ascii 1.0\nproperty float x\n", {"line 3", "property before any element"}},
      {"type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\n", {"line 4", "float128"}},
      {"float_count.ply", "ply\nformat ascii 1.0\nelement face 1\nproperty list float int v\n",
       {"line 4", "count type"}},
      {"no_end.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + xyz, {"ends before end_header"}},
      {"no_vertex.ply", "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int v\nend_header\n",
       {"no element 'vertex'"}},
      {"missing_z.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n",
       {"no property 'z'"}},
      {"int_x.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty int x\nproperty float y\nproperty float z\n"
                    "end_header\n1 2 3\n",
       {"'x'", "float"}},
      {"ascii_short.ply", ascii3 + "1 2 3\n4 5 6\n", {"truncated", "'vertex'", "2 of 3"}},
      {"ascii_columns.ply", ascii3 + "1 2 3\n4 5\n7 8 9\n", {"line 9", "too few values"}},
      {"ascii_extra.ply", ascii3 + "1 2 3\n4 5 6 7\n7 8 9\n", {"line 9", "expected 3 values", "found 4"}},
      {"ascii_number.ply", ascii3 + "1 2 3\n4 five 6\n7 8 9\n", {"line 9", "'five'"}},
      {"ascii_after.ply", ascii3 + "1 2 3\n4 5 6\n7 8 9\n10 11 12\n", {"line 11", "after the last element"}},
      {"binary_short.ply", le_short, {"truncated", "'vertex'", "1 of 2"}},
      {"face_short.ply", face_short, {"truncated", "'face'", "1 of 2"}},
      {"negative_list.ply", negative, {"negative length", "'v'"}},
      {"huge_list.ply", huge_list, {"truncated", "'vertex'", "0 of 1"}},
  };
}

TEST(Ply, MalformedFilesThrowFormatErrorNamingFileAndProblem) {
  TempDir dir;
  for (const BadFile& bad : bad_files()) {
    SCOPED_TRACE(bad.name);
    const std::string path = write(dir, bad.name, bad.content);
    std::vector<std::string> parts = bad.expected;
    parts.push_back(path);
    expect_contains(error_of<FormatError>([&] { read_ply(path); }), parts);
  }
}

TEST(Ply, EveryTruncationOfABinaryFileIsAnErrorNotACrash) {
  TempDir dir;
  for (const bool faces_first : {true, false}) {
    const std::string full = binary_with_faces(std::endian::big, faces_first);
    const std::size_t data_start = full.find("end_header\n") + 11;
    for (std::size_t cut = data_start; cut < full.size(); ++cut) {
      const std::string path = write(dir, "cut.ply", full.substr(0, cut));
      expect_contains(error_of<FormatError>([&] { read_ply(path); }), {path, "truncated"});
    }
  }
}

}  // namespace
