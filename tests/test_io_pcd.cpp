// PCD reader/writer: hand-written files of every variant, round trips of every encoding,
// malformed files, and the six real Xtion frames of ../shared/data/iron-examples.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "support/paths.hpp"
#include "support/expect.hpp"

namespace {

using ironbag::Cloud;
using ironbag::FormatError;
using ironbag::IoError;
using ironbag::Point;
using ironbag::io::PcdEncoding;
using ironbag::io::read_pcd;
using ironbag::io::write_pcd;
using ironbag::test::TempDir;
using ironbag::test::error_of;
using ironbag::test::expect_contains;
using ironbag::test::expect_points;
using ironbag::test::write;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// Appends `value` little-endian (PCD binary byte order).
template <typename T>
void put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (std::endian::native != std::endian::little) std::reverse(bytes, bytes + sizeof(T));
  out.append(bytes, sizeof(T));
}





std::string header(const std::string& fields, const std::string& sizes, const std::string& types,
                   const std::string& counts, int width, int height, const std::string& data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + sizes +
         "\nTYPE " + types + "\nCOUNT " + counts + "\nWIDTH " + std::to_string(width) + "\nHEIGHT " +
         std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(width * height) +
         "\nDATA " + data + "\n";
}

const std::vector<Point> kThree = {{1.5f, -2.25f, 3.0f}, {0.125f, 0.0f, -7.5f}, {1e-3f, 2e3f, 0.5f}};

// ---- hand-written files --------------------------------------------------------------------

TEST(Pcd, AsciiXyz) {
  TempDir dir;
  const std::string path = write(dir, "a.pcd", header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, "ascii") +
                                                  "1.5 -2.25 3\n0.125 0 -7.5\n1e-3 2000 +0.5\n");
  expect_points(read_pcd(path), kThree);
}

TEST(Pcd, AsciiOtherFieldsAroundXyzWithCommentsAndCrlf) {
  TempDir dir;
  // rgb (U4), x (F4), normal (F4 x3), y (F8), z (F4): x y z at tokens 1, 5, 6.
  std::string text = header("rgb x normal y z", "4 4 4 8 4", "U F F F F", "1 1 3 1 1", 2, 1, "ascii");
  text.insert(text.find("VERSION"), "# a comment line\n");
  text += "4278190080 1.5 0 0 1 -2.25 3\r\n";
  text += "\r\n";  // blank lines in the data are ignored
  text += "12 0.125 0.1 0.2 0.3 0 -7.5\r\n";
  const std::string path = write(dir, "b.pcd", text);
  expect_points(read_pcd(path), {kThree[0], kThree[1]});
}

TEST(Pcd, BinaryFieldsInAnotherOrderWithOtherTypes) {
  TempDir dir;
  // FIELDS rgb x normal_x y z: U4, F4, F8 COUNT 2, F4, F8 -> 4 + 4 + 16 + 4 + 8 = 36 bytes a point.
  std::string text = header("rgb x normal_x y z", "4 4 8 4 8", "U F F F F", "1 1 2 1 1", 3, 1, "binary");
  for (std::uint32_t i = 0; i < 3; ++i) {
    put<std::uint32_t>(text, 0xff000000u + i);
    put<float>(text, kThree[i].x());
    put<double>(text, 0.25);
    put<double>(text, -0.5);
    put<float>(text, kThree[i].y());
    put<double>(text, kThree[i].z());
  }
  expect_points(read_pcd(write(dir, "c.pcd", text)), kThree);
}

TEST(Pcd, BinaryDoubleXyzNarrowedToFloat) {
  TempDir dir;
  std::string text = header("x y z", "8 8 8", "F F F", "1 1 1", 1, 1, "binary");
  put<double>(text, 0.1);
  put<double>(text, -1.0 / 3.0);
  put<double>(text, 1e10);
  expect_points(read_pcd(write(dir, "d.pcd", text)),
                {{static_cast<float>(0.1), static_cast<float>(-1.0 / 3.0), 1e10f}});
}

TEST(Pcd, AsciiDoubleXyz) {
  TempDir dir;
  const std::string text = header("x y z", "8 8 8", "F F F", "1 1 1", 1, 1, "ascii") +
                           "0.1 -0.333333333333333314829616256247 1e10\n";
  expect_points(read_pcd(write(dir, "d.pcd", text)),
                {{static_cast<float>(0.1), static_cast<float>(-1.0 / 3.0), 1e10f}});
}

TEST(Pcd, OrganizedCloudSkipsNonFinitePoints) {
  TempDir dir;
  // WIDTH 3 HEIGHT 2: row-major, three missing pixels (NaN / inf) among six.
  const std::vector<Point> all = {{1, 2, 3}, {kNaN, kNaN, kNaN}, {4, 5, 6},
                                  {7, kNaN, 9}, {10, 11, 12}, {0, 0, std::numeric_limits<float>::infinity()}};
  const std::vector<Point> finite = {all[0], all[2], all[4]};
  std::string ascii = header("x y z", "4 4 4", "F F F", "1 1 1", 3, 2, "ascii");
  ascii += "1 2 3\nnan nan nan\n4 5 6\n7 nan 9\n10 11 12\n0 0 inf\n";
  expect_points(read_pcd(write(dir, "o_ascii.pcd", ascii)), finite);

  std::string binary = header("x y z", "4 4 4", "F F F", "1 1 1", 3, 2, "binary");
  for (const Point& p : all)
    for (int axis = 0; axis < 3; ++axis) put<float>(binary, p[axis]);
  expect_points(read_pcd(write(dir, "o_binary.pcd", binary)), finite);
}

// A frame keeps its file's VIEWPOINT (the sensor's pose, not applied to the points) and
// write_pcd writes it back to the digit; a frame of no PCD writes the identity.
TEST(Pcd, FrameKeepsTheViewpointAndWritesItBack) {
  TempDir dir;
  std::string text = header("x y z", "4 4 4", "F F F", "1 1 1", 2, 2, "ascii");
  const std::string pose = "-1.8392 0.1 1e-07 0.7071067811865476 0 -0.7071067811865476 0";
  text.replace(text.find("VIEWPOINT 0 0 0 1 0 0 0"), 23, "VIEWPOINT " + pose);
  text += "1 2 3\nnan nan nan\n4 5 6\n7 8 9\n";
  const ironbag::io::Frame frame = ironbag::io::read_frame(write(dir, "pose.pcd", text));
  const std::array<double, 7> expected = {-1.8392, 0.1, 1e-07, 0.7071067811865476, 0, -0.7071067811865476, 0};
  EXPECT_EQ(frame.viewpoint, expected);
  const std::vector<int> label = {0, -1, 2, 3};
  const std::string out = (dir / "out.pcd").string();
  write_pcd(out, frame, {{"label", &label}});
  EXPECT_NE(ironbag::test::read_file(out).find("\nVIEWPOINT " + pose + "\n"), std::string::npos);
  const ironbag::io::Frame back = ironbag::io::read_frame(out);
  EXPECT_EQ(back.viewpoint, expected);
  EXPECT_EQ(back.width, 2);
  EXPECT_EQ(back.height, 2);
  EXPECT_TRUE(std::isnan(back.points[1].x()));
  EXPECT_EQ(back.points[3], Point(7, 8, 9));

  ironbag::io::Frame plain;
  plain.points = {Point(1, 2, 3)};
  plain.width = plain.height = 1;
  write_pcd(out, plain, {});
  EXPECT_NE(ironbag::test::read_file(out).find("\nVIEWPOINT 0 0 0 1 0 0 0\n"), std::string::npos);
}

// LZF by hand (liblzf's stream format): a literal run is a control byte n-1 (n <= 32) and
// n bytes; a back reference of length L (3..8) at distance d is ((L-2) << 5 | (d-1) >> 8),
// (d-1) & 0xff; longer ones put 7 in the top bits and L-9 in an extra byte.
void lzf_literals(std::string& out, const std::string& bytes) {
  for (std::size_t pos = 0; pos < bytes.size(); pos += 32) {
    const std::size_t run = std::min<std::size_t>(32, bytes.size() - pos);
    out.push_back(static_cast<char>(run - 1));
    out += bytes.substr(pos, run);
  }
}
void lzf_backref(std::string& out, std::size_t length, std::size_t distance) {
  const std::size_t stored = length - 2, d = distance - 1;
  if (stored < 7) {
    out.push_back(static_cast<char>(stored << 5 | d >> 8));
  } else {
    out.push_back(static_cast<char>(7 << 5 | d >> 8));
    out.push_back(static_cast<char>(stored - 7));
  }
  out.push_back(static_cast<char>(d & 0xff));
}
/// `count` copies of `value`: one literal float, then back references of distance 4.
void lzf_repeated(std::string& out, float value, std::size_t count) {
  std::string one;
  put<float>(one, value);
  lzf_literals(out, one);
  std::size_t left = (count - 1) * sizeof(float);
  constexpr std::size_t kLongest = 264;
  while (left > 0) {
    const std::size_t length = std::min(left, kLongest);
    lzf_backref(out, length, sizeof(float));
    left -= length;
  }
}

TEST(Pcd, BinaryCompressedStructOfArraysWithBackReferences) {
  TempDir dir;
  constexpr int kPoints = 100;
  // FIELDS intensity x y z (U2 F4 F4 F4): all intensities, then all x, then all y, then all z.
  std::string intensity, x, lzf;
  std::vector<Point> expected;
  for (int i = 0; i < kPoints; ++i) {
    put<std::uint16_t>(intensity, static_cast<std::uint16_t>(i * 7));
    put<float>(x, 0.01f * i);
    expected.emplace_back(0.01f * i, -1.5f, 2.5f);
  }
  lzf_literals(lzf, intensity);
  lzf_literals(lzf, x);
  lzf_repeated(lzf, -1.5f, kPoints);  // back references of 264 + 132 bytes: the long form
  lzf_repeated(lzf, 2.5f, kPoints);
  std::string text = header("intensity x y z", "2 4 4 4", "U F F F", "1 1 1 1", kPoints, 1, "binary_compressed");
  put<std::uint32_t>(text, static_cast<std::uint32_t>(lzf.size()));
  put<std::uint32_t>(text, kPoints * 14);
  text += lzf;
  expect_points(read_pcd(write(dir, "comp.pcd", text)), expected);
}

TEST(Pcd, BinaryCompressedShortBackReferenceAndOrganizedNaN) {
  TempDir dir;
  // 3 x 1 organized cloud, x y z: x = 1 1 1 (literal + 8-byte reference), y = 2 NaN 2, z = 3 3 3.
  std::string lzf, y;
  std::string one;
  put<float>(one, 1.0f);
  lzf_literals(lzf, one);
  lzf_backref(lzf, 8, 4);
  put<float>(y, 2.0f);
  put<float>(y, kNaN);
  put<float>(y, 2.0f);
  lzf_literals(lzf, y);
  lzf_repeated(lzf, 3.0f, 3);
  std::string text = header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, "binary_compressed");
  put<std::uint32_t>(text, static_cast<std::uint32_t>(lzf.size()));
  put<std::uint32_t>(text, 36);
  text += lzf;
  expect_points(read_pcd(write(dir, "c2.pcd", text)), {{1, 2, 3}, {1, 2, 3}});
}

TEST(Pcd, EmptyCloudIsValid) {
  TempDir dir;
  EXPECT_TRUE(read_pcd(write(dir, "e.pcd", header("x y z", "4 4 4", "F F F", "1 1 1", 0, 1, "ascii"))).empty());
  EXPECT_TRUE(read_pcd(write(dir, "eb.pcd", header("x y z", "4 4 4", "F F F", "1 1 1", 0, 1, "binary"))).empty());
}

// ---- round trips ---------------------------------------------------------------------------

Cloud random_cloud(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-5.0f, 5.0f);
  Cloud cloud;
  for (std::size_t i = 0; i < n; ++i) cloud.emplace_back(coord(rng), coord(rng), coord(rng));
  return cloud;
}

class PcdRoundTrip : public ::testing::TestWithParam<PcdEncoding> {};

TEST_P(PcdRoundTrip, PointsComeBackBitExactAndNonFiniteAreDropped) {
  TempDir dir;
  const std::string path = (dir / "rt.pcd").string();
  Cloud cloud = random_cloud(2000, 42);
  cloud.emplace_back(1e-38f, -3.4e38f, 123456.789f);  // extremes of the float range
  Cloud with_nan = cloud;
  with_nan.insert(with_nan.begin() + 10, Point(kNaN, 0, 0));
  write_pcd(path, with_nan, GetParam());
  const Cloud back = read_pcd(path);
  ASSERT_EQ(back.size(), cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) ASSERT_EQ(back[i], cloud[i]) << "point " << i;
}

TEST_P(PcdRoundTrip, RepetitiveAndEmptyClouds) {
  TempDir dir;
  const std::string path = (dir / "rep.pcd").string();
  const Cloud same(5000, Point(0.5f, -0.25f, 2.0f));  // what LZF back references compress
  write_pcd(path, same, GetParam());
  const Cloud back = read_pcd(path);
  ASSERT_EQ(back.size(), same.size());
  EXPECT_TRUE(std::all_of(back.begin(), back.end(), [&](const Point& p) { return p == same[0]; }));
  write_pcd(path, Cloud(), GetParam());
  EXPECT_TRUE(read_pcd(path).empty());
}

INSTANTIATE_TEST_SUITE_P(Encodings, PcdRoundTrip,
                         ::testing::Values(PcdEncoding::Ascii, PcdEncoding::Binary, PcdEncoding::BinaryCompressed));

TEST(Pcd, WriterWritesTheV07HeaderAndTwelveBytesAPoint) {
  TempDir dir;
  const std::string path = (dir / "h.pcd").string();
  write_pcd(path, Cloud(kThree.begin(), kThree.end()), PcdEncoding::Binary);
  const std::string text = ironbag::test::read_file(path);
  const std::string expected_header = header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, "binary");
  ASSERT_EQ(text.size(), expected_header.size() + 3 * 12);
  EXPECT_EQ(text.substr(0, expected_header.size()), expected_header);
}

TEST(Pcd, WriteToUnwritablePathThrowsIoError) {
  TempDir dir;
  const std::string path = (dir / "missing-dir" / "x.pcd").string();
  expect_contains(error_of<IoError>([&] { write_pcd(path, Cloud(kThree.begin(), kThree.end())); }), {path});
}

// ---- malformed files: FormatError naming the file and the problem ------------------------------

struct BadFile {
  std::string name, content;
  std::vector<std::string> expected;  ///< parts of what() besides the path
};

std::string ascii_body(const std::string& head) { return head + "1 2 3\n"; }

std::vector<BadFile> bad_files() {
  const std::string ok_head = header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "ascii");
  std::string short_binary = header("x y z", "4 4 4", "F F F", "1 1 1", 4, 1, "binary");
  for (int i = 0; i < 3 * 3; ++i) put<float>(short_binary, 1.0f);  // 3 of 4 points
  std::string short_compressed = header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "binary_compressed");
  put<std::uint32_t>(short_compressed, 13);
  put<std::uint32_t>(short_compressed, 12);
  short_compressed += std::string("\x0b", 1) + "12345";  // 6 of 13 bytes
  std::string bad_reference = header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "binary_compressed");
  put<std::uint32_t>(bad_reference, 3);
  put<std::uint32_t>(bad_reference, 12);
  bad_reference += std::string("\xe0\x05\x00", 3);  // a back reference before the first byte
  std::string wrong_unpacked = header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, "binary_compressed");
  put<std::uint32_t>(wrong_unpacked, 13);
  put<std::uint32_t>(wrong_unpacked, 12);  // POINTS 2 needs 24
  wrong_unpacked += std::string("\x0b", 1) + std::string(12, '\0');
  std::string reordered = ok_head;
  reordered.replace(reordered.find("SIZE 4 4 4\nTYPE F F F"), 21, "TYPE F F F\nSIZE 4 4 4");
  return {
      {"empty.pcd", "", {"empty file"}},
      {"unknown_key.pcd", "VERSION 0.7\nFIELDS x y z\nCOLOUR red\n", {"line 3", "COLOUR"}},
      {"reordered.pcd", reordered, {"SIZE", "out of order"}},
      {"repeated.pcd", "VERSION 0.7\nVERSION 0.7\n", {"line 2", "VERSION"}},
      {"size_count.pcd", "FIELDS x y z\nSIZE 4 4\n", {"line 2", "SIZE has 2 values for 3 FIELDS"}},
      {"bad_size.pcd", "FIELDS x y z\nSIZE 4 4 3\n", {"SIZE", "'z'"}},
      {"bad_type.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\n", {"TYPE", "'Q'"}},
      {"int_x.pcd", ascii_body(header("x y z", "4 4 4", "I F F", "1 1 1", 1, 1, "ascii")), {"'x'", "TYPE F"}},
      {"missing_z.pcd", ascii_body(header("x y w", "4 4 4", "F F F", "1 1 1", 1, 1, "ascii")), {"no field 'z'"}},
      {"points.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n",
       {"POINTS 3", "WIDTH*HEIGHT"}},
      {"no_data.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\n", {"ends before DATA"}},
      {"no_points_key.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
       {"missing key POINTS"}},
      {"data_mode.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA zipped\n", {"DATA", "zipped"}},
      {"viewpoint.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nVIEWPOINT 0 0 0\n", {"VIEWPOINT"}},
      {"bad_width.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH -4\n", {"WIDTH", "'-4'"}},
      {"ascii_short.pcd", header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, "ascii") + "1 2 3\n4 5 6\n",
       {"truncated", "2 of the 3 points"}},
      {"ascii_long.pcd", ok_head + "1 2 3\n4 5 6\n", {"more data than POINTS 1"}},
      {"ascii_columns.pcd", ok_head + "1 2\n", {"line 12", "expected 3 values, found 2"}},
      {"ascii_number.pcd", ok_head + "1 2 three\n", {"line 12", "'three'"}},
      {"binary_short.pcd", short_binary, {"truncated", "3 of the 4 points"}},
      {"comp_short.pcd", short_compressed, {"truncated", "6 of 13"}},
      {"comp_no_prefix.pcd", header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "binary_compressed") + "ab",
       {"truncated", "size prefix"}},
      {"comp_reference.pcd", bad_reference, {"corrupt LZF"}},
      {"comp_size.pcd", wrong_unpacked, {"uncompressed size 12", "POINTS 2"}},
  };
}

TEST(Pcd, MalformedFilesThrowFormatErrorNamingFileAndProblem) {
  TempDir dir;
  for (const BadFile& bad : bad_files()) {
    SCOPED_TRACE(bad.name);
    const std::string path = write(dir, bad.name, bad.content);
    std::vector<std::string> parts = bad.expected;
    parts.push_back(path);
    expect_contains(error_of<FormatError>([&] { read_pcd(path); }), parts);
  }
}

TEST(Pcd, EveryTruncationOfABinaryFileIsAnErrorNotACrash) {
  TempDir dir;
  for (const PcdEncoding encoding : {PcdEncoding::Binary, PcdEncoding::BinaryCompressed}) {
    const std::string full_path = (dir / "full.pcd").string();
    write_pcd(full_path, random_cloud(50, 3), encoding);
    const std::string full = ironbag::test::read_file(full_path);
    const std::size_t data_start = full.find("DATA") + 5;
    for (std::size_t cut = data_start; cut < full.size(); cut += 7) {
      const std::string path = write(dir, "cut.pcd", full.substr(0, cut));
      expect_contains(error_of<FormatError>([&] { read_pcd(path); }), {path});
    }
  }
}

TEST(Pcd, MissingFileIsIoError) {
  const std::string path = "/nonexistent/ironbag/none.pcd";
  expect_contains(error_of<IoError>([&] { read_pcd(path); }), {path, "cannot open"});
}

// ---- the six real Xtion frames --------------------------------------------------------------

struct FrameFacts {
  std::size_t points = 0, non_finite_lines = 0, data_lines = 0;
  Point first = Point::Zero();
};

/// Reads the frame's POINTS and data lines independently of the library (they are ascii).
FrameFacts frame_facts(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  FrameFacts facts;
  bool in_data = false, have_first = false;
  while (std::getline(in, line)) {
    if (!in_data) {
      if (line.rfind("POINTS ", 0) == 0) facts.points = std::stoul(line.substr(7));
      in_data = line.rfind("DATA ascii", 0) == 0;
      continue;
    }
    ++facts.data_lines;
    std::istringstream values(line);
    std::string token;
    Point p;
    for (int axis = 0; axis < 3 && values >> token; ++axis) p[axis] = std::strtof(token.c_str(), nullptr);
    if (!p.allFinite()) ++facts.non_finite_lines;
    else if (!have_first) facts.first = p, have_first = true;
  }
  return facts;
}

TEST(Pcd, RealXtionFramesLoadWithEveryFinitePoint) {
  const auto dir = ironbag::test::shared_dir() / "data" / "iron-examples";
  const std::vector<std::string> names = {"example1_cloud1", "example1_cloud2", "example3_cloud1",
                                          "example3_cloud2", "example4_cloud1", "example4_cloud2"};
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const std::string path = (dir / (name + ".pcd")).string();
    const FrameFacts facts = frame_facts(path);
    ASSERT_GT(facts.points, 100000u);
    ASSERT_EQ(facts.data_lines, facts.points);
    const Cloud cloud = read_pcd(path);
    EXPECT_EQ(cloud.size(), facts.points - facts.non_finite_lines);
    EXPECT_TRUE(std::all_of(cloud.begin(), cloud.end(), [](const Point& p) { return p.allFinite(); }));
    EXPECT_EQ(cloud.front(), facts.first);
  }
}

}  // namespace
