// Fuzz target: the 16-bit depth PNG reader on bytes in memory (io::decode_depth_png, and the same
// through decode_cloud / decode_frame with the default intrinsics).
// Invariants: a decoded image is 1..16384 pixels a side, at most 2^24 pixels, and holds width*height
// values; an image reused for a second decode gives the same result; the cloud decoders agree
// (fuzz_check.hpp).
#include <cstddef>
#include <cstdint>

#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ironbag;
  const std::string_view bytes = fuzz::as_text(data, size);
  io::DepthImage image;
  bool ok = false;
  try {
    io::decode_depth_png(bytes, fuzz::kName, image);
    ok = true;
  } catch (const Error& e) {
    fuzz::check_reader_error(e);
  }
  if (ok) {
    IRONBAG_FUZZ_CHECK(image.width >= 1 && image.height >= 1 && image.width <= (1 << 14) && image.height <= (1 << 14),
                       std::to_string(image.width) + " x " + std::to_string(image.height));
    IRONBAG_FUZZ_CHECK(static_cast<std::uint64_t>(image.width) * static_cast<std::uint64_t>(image.height) <= (1u << 24),
                       "more pixels than the limit");
    IRONBAG_FUZZ_CHECK(image.depth.size() == static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height),
                       "the image does not hold width*height values");
    // Decoding again into the same (reused) image gives the same pixels.
    io::DepthImage again = image;
    io::decode_depth_png(bytes, fuzz::kName, again);
    IRONBAG_FUZZ_CHECK(again.width == image.width && again.height == image.height && again.depth == image.depth,
                       "a second decode differs");
  }
  fuzz::check_cloud_decoders(bytes, io::CloudFormat::DepthPng);
  return 0;
}
