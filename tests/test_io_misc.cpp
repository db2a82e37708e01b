// XYZ text clouds, 16-bit depth PNGs (+ intrinsics sidecar, back-projection) and read_cloud's
// dispatch by extension.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "support/paths.hpp"
#include "support/expect.hpp"

namespace {

using ironbag::CameraIntrinsics;
using ironbag::Cloud;
using ironbag::ConfigError;
using ironbag::FormatError;
using ironbag::InputError;
using ironbag::IoError;
using ironbag::Point;
using namespace ironbag::io;
using ironbag::test::TempDir;
using ironbag::test::error_of;
using ironbag::test::expect_contains;
using ironbag::test::expect_points;
using ironbag::test::write;





// ---- XYZ -----------------------------------------------------------------------------------

TEST(Xyz, BlanksCommasCommentsAndExtraColumns) {
  TempDir dir;
  const std::string text =
      "# x y z r g b\n"
      "1.5 -2.25 3\n"
      "\n"
      "0.125,0,-7.5   # trailing comment\r\n"
      "  1e-3\t2000 , 0.5 255 0 0\n"
      "nan 1 2\n";  // non-finite: skipped
  expect_points(read_xyz(write(dir, "a.xyz", text)), {{1.5f, -2.25f, 3.0f}, {0.125f, 0.0f, -7.5f}, {1e-3f, 2e3f, 0.5f}});
}

TEST(Xyz, RoundTripIsBitExactIncludingEmpty) {
  TempDir dir;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> coord(-5.0f, 5.0f);
  Cloud cloud;
  for (int i = 0; i < 500; ++i) cloud.emplace_back(coord(rng), coord(rng), coord(rng));
  const std::string path = (dir / "rt.xyz").string();
  write_xyz(path, cloud);
  expect_points(read_xyz(path), std::vector<Point>(cloud.begin(), cloud.end()));
  write_xyz(path, Cloud());
  EXPECT_TRUE(read_xyz(path).empty());
}

TEST(Xyz, MalformedLinesThrowFormatErrorWithLineNumber) {
  TempDir dir;
  const std::string empty = write(dir, "empty.xyz", "");
  expect_contains(error_of<FormatError>([&] { read_xyz(empty); }), {empty, "empty file"});
  const std::string two = write(dir, "two.xyz", "1 2 3\n# c\n4 5\n");
  expect_contains(error_of<FormatError>([&] { read_xyz(two); }), {two, "line 3", "found 2 values"});
  const std::string word = write(dir, "word.xyz", "1 2 3\n4 y 6\n");
  expect_contains(error_of<FormatError>([&] { read_xyz(word); }), {word, "line 2", "'y'"});
}

// ---- depth PNG -----------------------------------------------------------------------------

// A minimal PNG encoder written here from the PNG spec (stored deflate blocks, CRC-32, Adler-32)
// so that the reader is checked against bytes libpng did not produce.
std::uint32_t crc32(const std::string& bytes) {
  std::uint32_t crc = 0xffffffffu;
  for (const char c : bytes) {
    crc ^= static_cast<unsigned char>(c);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

std::uint32_t adler32(const std::string& bytes) {
  std::uint32_t a = 1, b = 0;
  for (const char c : bytes) {
    a = (a + static_cast<unsigned char>(c)) % 65521u;
    b = (b + a) % 65521u;
  }
  return b << 16 | a;
}

void put_be32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>(v >> shift & 0xff));
}

std::string chunk(const std::string& type, const std::string& data) {
  std::string out;
  put_be32(out, static_cast<std::uint32_t>(data.size()));
  out += type + data;
  put_be32(out, crc32(type + data));
  return out;
}

/// PNG of `rows` (each row: filter byte 0 then the samples, big-endian for 16 bits).
std::string png_bytes(std::uint32_t width, std::uint32_t height, int bit_depth, int colour_type,
                      const std::string& rows) {
  std::string ihdr;
  put_be32(ihdr, width);
  put_be32(ihdr, height);
  ihdr += {static_cast<char>(bit_depth), static_cast<char>(colour_type), 0, 0, 0};
  std::string zlib = "\x78\x01";
  constexpr std::size_t kStoredMax = 65535;
  for (std::size_t pos = 0; pos == 0 || pos < rows.size(); pos += kStoredMax) {
    const std::size_t n = std::min(kStoredMax, rows.size() - pos);
    zlib.push_back(pos + n >= rows.size() ? 1 : 0);  // BFINAL, BTYPE = stored
    zlib += {static_cast<char>(n & 0xff), static_cast<char>(n >> 8), static_cast<char>(~n & 0xff),
             static_cast<char>((~n >> 8) & 0xff)};
    zlib += rows.substr(pos, n);
  }
  put_be32(zlib, adler32(rows));
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", zlib) + chunk("IEND", "");
}

std::string grey16_rows(const std::vector<std::vector<std::uint16_t>>& depth) {
  std::string rows;
  for (const auto& row : depth) {
    rows.push_back(0);
    for (const std::uint16_t d : row) rows += {static_cast<char>(d >> 8), static_cast<char>(d & 0xff)};
  }
  return rows;
}

TEST(DepthPng, ReadsHandMadeSixteenBitGreyBigEndian) {
  TempDir dir;
  const std::vector<std::vector<std::uint16_t>> depth = {{0, 2000, 65535}, {1, 256, 0x1234}};
  const std::string path = write(dir, "hand.png", png_bytes(3, 2, 16, 0, grey16_rows(depth)));
  const DepthImage image = read_depth_png(path);
  EXPECT_EQ(image.width, 3);
  EXPECT_EQ(image.height, 2);
  EXPECT_EQ(image.depth, (std::vector<std::uint16_t>{0, 2000, 65535, 1, 256, 0x1234}));
}

TEST(DepthPng, WriteReadRoundTrip) {
  TempDir dir;
  DepthImage image;
  image.width = 640;
  image.height = 480;
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> value(0, 65535);
  for (int i = 0; i < image.width * image.height; ++i) image.depth.push_back(i % 5 == 0 ? 0 : static_cast<std::uint16_t>(value(rng)));
  const std::string path = (dir / "rt.png").string();
  write_depth_png(path, image);
  const DepthImage back = read_depth_png(path);
  EXPECT_EQ(back.width, image.width);
  EXPECT_EQ(back.height, image.height);
  EXPECT_EQ(back.depth, image.depth);
}

/// The back-projection of a whole depth image (core/camera.hpp).
Cloud back_projected(const DepthImage& image, const CameraIntrinsics& k = {}) {
  return back_project(image.depth, image.width, image.height, k);
}

DepthImage two_pixel_image() {
  DepthImage image;
  image.width = 640;
  image.height = 480;
  image.depth.assign(640 * 480, 0);
  image.depth[0] = 1000;                // u = 0, v = 0, 1 m
  image.depth[239 * 640 + 419] = 2000;  // u = 419, v = 239, 2 m
  return image;
}

TEST(DepthPng, BackProjectionOfKnownPixelsByHand) {
  const Cloud cloud = back_projected(two_pixel_image());
  ASSERT_EQ(cloud.size(), 2u);  // zeros are "no measurement"
  // X = (u - cx) z / fx, Y = (v - cy) z / fy with fx = fy = 525, cx = 319.5, cy = 239.5.
  EXPECT_FLOAT_EQ(cloud[0].x(), -319.5f / 525.0f);
  EXPECT_FLOAT_EQ(cloud[0].y(), -239.5f / 525.0f);
  EXPECT_FLOAT_EQ(cloud[0].z(), 1.0f);
  EXPECT_FLOAT_EQ(cloud[1].x(), 0.37904762f);   // (419 - 319.5) * 2 / 525
  EXPECT_FLOAT_EQ(cloud[1].y(), -0.0019047619f);  // (239 - 239.5) * 2 / 525
  EXPECT_FLOAT_EQ(cloud[1].z(), 2.0f);
}

TEST(DepthPng, ReadCloudUsesSidecarIntrinsicsWhenPresent) {
  TempDir dir;
  const std::string path = (dir / "frame.png").string();
  write_depth_png(path, two_pixel_image());
  const Cloud plain = read_cloud(path);
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_FLOAT_EQ(plain[1].x(), 0.37904762f);

  CameraIntrinsics defaults;
  defaults.fx = 600.0;
  EXPECT_EQ(intrinsics_for(path, defaults).fx, 600.0);  // no sidecar: the defaults given

  write(dir, "frame.json", R"({"fx": 500, "cx": 320.5, "depth_scale_m": 0.0001})");
  const CameraIntrinsics k = intrinsics_for(path, defaults);
  EXPECT_EQ(k.fx, 500.0);
  EXPECT_EQ(k.fy, 525.0);  // not in the sidecar: from `defaults`
  EXPECT_EQ(k.cx, 320.5);
  EXPECT_EQ(k.cy, 239.5);
  EXPECT_EQ(k.depth_scale_m, 0.0001);
  const Cloud scaled = read_cloud(path);
  ASSERT_EQ(scaled.size(), 2u);
  EXPECT_FLOAT_EQ(scaled[1].z(), 0.2f);                              // 2000 * 0.1 mm
  EXPECT_FLOAT_EQ(scaled[1].x(), (419.0f - 320.5f) * 0.2f / 500.0f);
  EXPECT_FLOAT_EQ(scaled[1].y(), (239.0f - 239.5f) * 0.2f / 525.0f);
}

TEST(DepthPng, BadSidecarsThrowFormatErrorNamingTheSidecar) {
  TempDir dir;
  const std::string png = (dir / "f.png").string();
  const std::string sidecar = (dir / "f.json").string();
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {R"({"fx": 500, "fz": 1})", {"unknown key 'fz'"}},
      {R"({"fx": "500"})", {"'fx'", "number"}},
      {R"({"fy": null})", {"'fy'", "number"}},
      {R"({"fx": 0})", {"'fx'", "> 0"}},
      {R"([500, 500])", {"JSON object"}},
      {R"({"fx": 500,)", {"invalid JSON"}},
  };
  for (const auto& [json, parts] : cases) {
    SCOPED_TRACE(json);
    write(dir, "f.json", json);
    std::vector<std::string> expected = parts;
    expected.push_back(sidecar);
    expect_contains(error_of<FormatError>([&] { intrinsics_for(png); }), expected);
  }
}

TEST(DepthPng, NotSixteenBitGreyIsRejected) {
  TempDir dir;
  const std::string grey8 = write(dir, "grey8.png", png_bytes(2, 1, 8, 0, std::string("\0\x10\x20", 3)));
  expect_contains(error_of<FormatError>([&] { read_depth_png(grey8); }),
                  {grey8, "expected 16-bit single-channel depth", "8-bit grey"});
  const std::string rgb16 = write(dir, "rgb16.png", png_bytes(1, 1, 16, 2, std::string(7, '\x01')));
  expect_contains(error_of<FormatError>([&] { read_depth_png(rgb16); }),
                  {rgb16, "expected 16-bit single-channel depth", "RGB"});
}

TEST(DepthPng, BrokenFilesThrowFormatErrorNotCrash) {
  TempDir dir;
  const std::string empty = write(dir, "empty.png", "");
  expect_contains(error_of<FormatError>([&] { read_depth_png(empty); }), {empty, "empty file"});
  const std::string text = write(dir, "text.png", "this is not an image at all");
  expect_contains(error_of<FormatError>([&] { read_depth_png(text); }), {text, "not a PNG"});

  std::string good = png_bytes(3, 2, 16, 0, grey16_rows({{1, 2, 3}, {4, 5, 6}}));
  std::string bad_crc = good;
  bad_crc[30] ^= 0x40;  // inside the IHDR data: its CRC no longer matches
  const std::string crc = write(dir, "crc.png", bad_crc);
  expect_contains(error_of<FormatError>([&] { read_depth_png(crc); }), {crc, "bad PNG"});

  DepthImage image = two_pixel_image();
  const std::string full_path = (dir / "full.png").string();
  write_depth_png(full_path, image);
  const std::string full = ironbag::test::read_file(full_path);
  for (std::size_t cut = 1; cut < full.size(); cut += std::max<std::size_t>(1, full.size() / 97)) {
    const std::string path = write(dir, "cut.png", full.substr(0, cut));
    expect_contains(error_of<FormatError>([&] { read_depth_png(path); }), {path});
  }
}

// The reader skips zlib's Adler-32; the CRC-32 of the IDAT chunk still catches a changed byte.
TEST(DepthPng, AChangedImageDataByteIsCaughtByTheChunkCrc) {
  TempDir dir;
  const std::string path = (dir / "full.png").string();
  write_depth_png(path, two_pixel_image());
  std::string bytes = ironbag::test::read_file(path);
  const std::size_t idat = bytes.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  bytes[idat + 4 + 10] ^= 0x01;  // a byte of the compressed data
  const std::string bad = write(dir, "idat.png", bytes);
  expect_contains(error_of<FormatError>([&] { read_depth_png(bad); }), {bad, "bad PNG"});
  expect_contains(error_of<FormatError>([&] { read_cloud(bad); }), {bad, "bad PNG"});
}

// read_cloud decodes into one buffer per thread: frames of other sizes, and a broken frame in
// between, must not leave anything of one frame in the next.
TEST(DepthPng, ReadCloudGivesEachFrameItsOwnPointsWhateverCameBefore) {
  TempDir dir;
  const std::string big = (dir / "big.png").string();
  write_depth_png(big, two_pixel_image());
  const std::string small = write(dir, "small.png", png_bytes(3, 2, 16, 0, grey16_rows({{0, 1000, 0}, {2000, 0, 3000}})));
  const std::string cut = write(dir, "cut.png", ironbag::test::read_file(big).substr(0, 60));
  const Cloud first = read_cloud(big);
  ASSERT_EQ(first.size(), 2u);
  const Cloud s = read_cloud(small);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_FLOAT_EQ(s[0].z(), 1.0f);
  EXPECT_FLOAT_EQ(s[1].z(), 2.0f);
  EXPECT_FLOAT_EQ(s[2].z(), 3.0f);
  EXPECT_FLOAT_EQ(s[2].x(), (2 - 319.5f) * 3.0f / 525.0f);
  EXPECT_THROW(read_cloud(cut), FormatError);
  EXPECT_EQ(read_cloud(big), first);
  EXPECT_EQ(read_cloud(small), s);
  EXPECT_EQ(read_cloud(big), back_projected(read_depth_png(big)));
}

TEST(DepthPng, InconsistentImagesAndIntrinsicsAreRejected) {
  DepthImage wrong;
  wrong.width = 4;
  wrong.height = 4;
  wrong.depth.assign(15, 1);
  expect_contains(error_of<InputError>([&] { back_projected(wrong); }), {"4 x 4", "15"});
  TempDir dir;
  EXPECT_THROW(write_depth_png((dir / "w.png").string(), wrong), InputError);
  CameraIntrinsics bad;
  bad.fy = 0.0;
  expect_contains(error_of<ConfigError>([&] { back_projected(two_pixel_image(), bad); }), {"fy"});
  const std::string unwritable = (dir / "no-such-dir" / "x.png").string();
  expect_contains(error_of<IoError>([&] { write_depth_png(unwritable, two_pixel_image()); }), {unwritable});
}

// ---- read_cloud dispatch -------------------------------------------------------------------

TEST(ReadCloud, DispatchesByExtensionCaseInsensitively) {
  TempDir dir;
  const Cloud cloud = {Point(1, 2, 3), Point(-4, 5.5f, 6)};
  write_pcd((dir / "a.PCD").string(), cloud, PcdEncoding::BinaryCompressed);
  write_ply((dir / "b.Ply").string(), cloud, PlyEncoding::BinaryBigEndian);
  write_xyz((dir / "c.XYZ").string(), cloud);
  write_xyz((dir / "d.txt").string(), cloud);
  for (const std::string name : {"a.PCD", "b.Ply", "c.XYZ", "d.txt"}) {
    SCOPED_TRACE(name);
    expect_points(read_cloud((dir / name).string()), std::vector<Point>(cloud.begin(), cloud.end()));
  }
  write_depth_png((dir / "e.PNG").string(), two_pixel_image());
  EXPECT_EQ(read_cloud((dir / "e.PNG").string()).size(), 2u);
  // The extension picks the reader: a PLY named .pcd is a PCD error, not silently a PLY.
  write_ply((dir / "f.pcd").string(), cloud, PlyEncoding::Ascii);
  expect_contains(error_of<FormatError>([&] { read_cloud((dir / "f.pcd").string()); }), {"f.pcd", "PCD header"});
}

TEST(ReadCloud, UnknownExtensionIsFormatError) {
  TempDir dir;
  const std::string path = write(dir, "mesh.obj", "v 1 2 3\n");
  expect_contains(error_of<FormatError>([&] { read_cloud(path); }), {path, "'.obj'"});
  const std::string none = write(dir, "noext", "1 2 3\n");
  expect_contains(error_of<FormatError>([&] { read_cloud(none); }), {none, "extension"});
}

TEST(ReadCloud, IsCloudFile) {
  for (const char* yes : {"a.pcd", "dir/B.PLY", "c.xyz", "d.Txt", "e.png", "/abs/f.PnG"}) EXPECT_TRUE(is_cloud_file(yes)) << yes;
  for (const char* no : {"a.json", "manifest.json", "noext", "x.pcd.bak", "dir.pcd/readme", ".pcd", "a.pcdx"})
    EXPECT_FALSE(is_cloud_file(no)) << no;
}

}  // namespace
