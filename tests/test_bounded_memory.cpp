// The memory a reader or a stage uses is bounded by its input, not by what a header claims
// (docs/reliability.md): files whose headers announce billions of points, a 2^31-item list or a
// 60,000 x 60,000 image, and clouds whose extent would make a grid explode, are refused with a
// message naming the file (or the stage), the field and the limit. Each case runs in a child
// process whose address space is limited (setrlimit RLIMIT_AS) to what it already uses plus
// kHeadroom: an allocation sized by the header would fail there with std::bad_alloc (exit code 3)
// instead of being refused. Under AddressSanitizer or ThreadSanitizer, whose shadow memory takes
// terabytes of address space, the limit is left out and the refusals alone are checked.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <boost/crc.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <new>
#include <string>

#include "ironbag/classify/classifier.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/iron/descriptor.hpp"
#include "ironbag/ndt/ndt_map.hpp"
#include "ironbag/segment/dbscan.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define IRONBAG_SHADOW_MEMORY 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define IRONBAG_SHADOW_MEMORY 1
#endif
#endif

namespace {

using namespace ironbag;

/// What a case may allocate beyond the address space the test program already has.
constexpr std::size_t kHeadroom = std::size_t{128} << 20;

#ifndef IRONBAG_SHADOW_MEMORY  // the sanitizers' shadow memory rules out an address-space limit
std::size_t address_space_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0;
  statm >> pages;
  return pages * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}
#endif

/// Runs `fn` in a child with the address space limited; the child prints the ironbag::Error's
/// message and exits 0, or exits 3 on bad_alloc and 1 when nothing is thrown.
template <class Fn>
[[noreturn]] void run_limited(Fn&& fn) {
#ifndef IRONBAG_SHADOW_MEMORY
  const rlim_t limit = address_space_bytes() + kHeadroom;
  const rlimit rl{limit, limit};
  if (setrlimit(RLIMIT_AS, &rl) != 0) std::_Exit(4);
#endif
  try {
    fn();
  } catch (const std::bad_alloc&) {
    std::fputs("bad_alloc: the input made the code allocate beyond the bound\n", stderr);
    std::_Exit(3);
  } catch (const Error& e) {
    std::fprintf(stderr, "refused: %s\n", e.what());
    std::_Exit(0);
  }
  std::fputs("accepted\n", stderr);
  std::_Exit(1);
}

#define EXPECT_REFUSED_WITHIN_BOUND(statement, message_regex) \
  EXPECT_EXIT(run_limited([&] { statement; }), ::testing::ExitedWithCode(0), message_regex)

std::string pcd_header(const std::string& points, const std::string& data) {
  return "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " + points +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points + "\nDATA " + data + "\n";
}

/// `header` followed by zero bytes up to 1 KB in all.
std::string one_kilobyte(std::string header) {
  header.resize(std::max<std::size_t>(header.size(), 1024), '\0');
  return header;
}

Cloud decode(const std::string& bytes, io::CloudFormat format, const std::string& name) {
  return io::decode_cloud(bytes, format, name);
}

TEST(BoundedMemory, TheLimitStopsALargeAllocation) {
#ifdef IRONBAG_SHADOW_MEMORY
  GTEST_SKIP() << "no address-space limit under a sanitizer";
#else
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(run_limited([] {
                std::vector<char> large(kHeadroom + (std::size_t{64} << 20), 'x');
                std::fprintf(stderr, "%c", large.back());
              }),
              ::testing::ExitedWithCode(3), "bad_alloc");
#endif
}

TEST(BoundedMemory, PcdClaimingFourBillionPointsInOneKilobyte) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const std::string binary = one_kilobyte(pcd_header("4000000000", "binary"));
  EXPECT_REFUSED_WITHIN_BOUND(decode(binary, io::CloudFormat::Pcd, "big.pcd"),
                              "big.pcd: truncated: binary data holds [0-9]+ of the 4000000000 points POINTS says");
  std::string ascii = pcd_header("4000000000", "ascii");
  for (int i = 0; i < 100; ++i) ascii += "0 0 1\n";
  EXPECT_REFUSED_WITHIN_BOUND(decode(ascii, io::CloudFormat::Pcd, "big.pcd"),
                              "big.pcd: truncated: ascii data holds 100 of the 4000000000 points POINTS says");
  // binary_compressed: 4e8 points * 12 bytes = 4.8e9 > 2^32 uncompressed bytes; and 1e8 points
  // (1.2e9 bytes) from 16 compressed bytes is beyond LZF's expansion.
  std::string packed = pcd_header("400000000", "binary_compressed");
  EXPECT_REFUSED_WITHIN_BOUND(decode(one_kilobyte(packed), io::CloudFormat::Pcd, "big.pcd"),
                              "big.pcd: binary_compressed uncompressed size 0 differs from POINTS 400000000");
  packed = pcd_header("100000000", "binary_compressed");
  const std::uint32_t sizes[2] = {16, 1200000000u};
  packed.append(reinterpret_cast<const char*>(sizes), sizeof sizes);
  packed.append(16, '\0');
  EXPECT_REFUSED_WITHIN_BOUND(decode(packed, io::CloudFormat::Pcd, "big.pcd"),
                              "big.pcd: binary_compressed uncompressed size 1200000000 is more than 16 compressed "
                              "bytes can hold \\(LZF expands at most 88 times\\)");
  // The organized form keeps every point: the same bound.
  EXPECT_REFUSED_WITHIN_BOUND(io::decode_frame(binary, io::CloudFormat::Pcd, "big.pcd"), "big.pcd: truncated");
}

TEST(BoundedMemory, PlyWithATwoToTheThirtyOneItemList) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const std::string head = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                           "property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n";
  std::string binary = head;
  binary.append(12, '\0');                          // the vertex
  const std::uint32_t items = 1u << 31;
  binary.append(reinterpret_cast<const char*>(&items), sizeof items);
  binary.append(16, '\0');
  EXPECT_REFUSED_WITHIN_BOUND(decode(binary, io::CloudFormat::Ply, "list.ply"),
                              "list.ply: truncated: element 'face' ends after 0 of 1 entries: list 'vertex_indices' "
                              "says 2147483648 items of 4 bytes, the file has 16 bytes left");
  const std::string ascii = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                            "property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n"
                            "0 0 1\n2147483648 0 1 2\n";
  EXPECT_REFUSED_WITHIN_BOUND(decode(ascii, io::CloudFormat::Ply, "list.ply"),
                              "list.ply: line 11: list 'vertex_indices' of element 'face' says 2147483648 items, the "
                              "line has 3 values left");
  // A vertex count of 2^40 in a small file.
  std::string many = "ply\nformat binary_big_endian 1.0\nelement vertex 1099511627776\nproperty double x\n"
                     "property double y\nproperty double z\nend_header\n";
  EXPECT_REFUSED_WITHIN_BOUND(decode(one_kilobyte(many), io::CloudFormat::Ply, "many.ply"),
                              "many.ply: truncated: element 'vertex' ends after [0-9]+ of 1099511627776 entries");
}

/// A PNG's signature and IHDR chunk (16-bit grey) for `width` x `height`, with a right CRC, then
/// `idat_bytes` of an IDAT chunk and IEND.
std::string png_declaring(std::uint32_t width, std::uint32_t height, std::size_t idat_bytes = 8) {
  const auto be32 = [](std::string& out, std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>((v >> shift) & 0xff));
  };
  const auto chunk = [&](std::string& out, const std::string& type, const std::string& data) {
    be32(out, static_cast<std::uint32_t>(data.size()));
    boost::crc_32_type crc;
    const std::string body = type + data;
    crc.process_bytes(body.data(), body.size());
    out += body;
    be32(out, crc.checksum());
  };
  std::string png = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  be32(ihdr, width);
  be32(ihdr, height);
  ihdr += std::string("\x10\x00\x00\x00\x00", 5);  // 16 bits, grey, deflate, no filter, no interlace
  chunk(png, "IHDR", ihdr);
  chunk(png, "IDAT", std::string(idat_bytes, '\0'));
  chunk(png, "IEND", "");
  return png;
}

TEST(BoundedMemory, PngWhoseHeaderSaysSixtyThousandPixelsASide) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  io::DepthImage image;
  EXPECT_REFUSED_WITHIN_BOUND(io::decode_depth_png(png_declaring(60000, 60000), "huge.png", image),
                              "huge.png: IHDR width 60000 is larger than the limit of 16384 pixels");
  EXPECT_REFUSED_WITHIN_BOUND(io::decode_depth_png(png_declaring(100, 60000), "huge.png", image),
                              "huge.png: IHDR height 60000 is larger than the limit of 16384 pixels");
  EXPECT_REFUSED_WITHIN_BOUND(io::decode_depth_png(png_declaring(16384, 16384), "huge.png", image),
                              "huge.png: IHDR size 16384 x 16384 is larger than the limit of 16777216 pixels");
  // Within the limits, but far more than a 69-byte file can hold: refused before the 32 MB buffer.
  EXPECT_REFUSED_WITHIN_BOUND(io::decode_depth_png(png_declaring(4096, 4096), "huge.png", image),
                              "huge.png: IHDR size 4096 x 4096 needs 33554432 bytes of image data, more than a PNG of "
                              "[0-9]+ bytes holds \\(at most 1032 per byte\\)");
  EXPECT_REFUSED_WITHIN_BOUND(io::decode_frame(png_declaring(4096, 4096), io::CloudFormat::DepthPng, "huge.png"),
                              "huge.png: IHDR size 4096 x 4096 needs");
}

TEST(BoundedMemory, ExtentsThatWouldMakeAGridExplode) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  // A patch of points and one point at 1e30: beyond the NDT grid's key range.
  Cloud far;
  for (int i = 0; i < 100; ++i) far.emplace_back(0.001f * static_cast<float>(i % 10), 0.001f * static_cast<float>(i / 10), 1.0f);
  far.emplace_back(1e30f, 0.0f, 1.0f);
  EXPECT_REFUSED_WITHIN_BOUND(NdtBuilder().build(far), "refused: point 100 lies too far from the origin for the NDT grid");

  // A 1 km-wide scan: dense patches at three far corners of a 1 km cube. The NDT map is sparse
  // (one cell per patch), the IRON buckets would be a dense 2000^3 grid: refused, naming it.
  Cloud wide;
  // (Corners 1 cm inside their NDT cells, so that each patch is one cell.)
  for (const Point& corner : {Point(0.01f, 0.01f, 1.01f), Point(1000.01f, 0.01f, 1.01f), Point(0.01f, 1000.01f, 1000.01f)})
    for (int i = 0; i < 400; ++i)
      wide.push_back(corner + Point(0.002f * static_cast<float>(i % 20), 0.002f * static_cast<float>(i / 20),
                                    0.0004f * static_cast<float>(i % 7)));
  const NdtMap wide_map = NdtBuilder().build(wide);
  EXPECT_EQ(wide_map.cells.size(), 3u);
  IronConfig loose;
  loose.min_neighbours = 1;
  loose.max_planarity_ratio = 1.0;
  loose.min_linearity_ratio = 0.0;
  EXPECT_REFUSED_WITHIN_BOUND(IronExtractor(loose).compute(wide_map),
                              "refused: the cloud spans 2001 x 2001 x 1999 IRON neighbour buckets of iron.radius_m = "
                              "0.5 m, more than the limit of 16777216");
  // A tiny radius puts the bucket coordinates beyond an int: refused, not undefined behaviour.
  IronConfig tiny = loose;
  tiny.radius_m = 1e-12;
  EXPECT_REFUSED_WITHIN_BOUND(IronExtractor(tiny).compute(wide_map), "refused: a cell mean lies .* IRON radii");

  // DBSCAN: an extent of 1e9 eps, and 8,000 points within eps of each other (6.4e7 pairs).
  std::vector<Eigen::Vector3d> spread = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1e8, 0, 0)};
  EXPECT_REFUSED_WITHIN_BOUND(Dbscan().run(spread), "refused: the points span .* DBSCAN buckets");
  std::vector<Eigen::Vector3d> crowd(8000, Eigen::Vector3d(1, 2, 3));
  EXPECT_REFUSED_WITHIN_BOUND(Dbscan().run(crowd), "refused: DBSCAN: the points have more than 16777216 "
                                                   "neighbours within eps = 0.100000 m in all");
}

}  // namespace
