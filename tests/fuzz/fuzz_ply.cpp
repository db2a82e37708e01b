// Fuzz target: the PLY (ascii, binary little and big endian) reader on bytes in memory (io::decode_cloud / decode_frame).
// Invariants: fuzz_check.hpp check_cloud_decoders.
#include <cstddef>
#include <cstdint>

#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ironbag::fuzz::check_cloud_decoders(ironbag::fuzz::as_text(data, size), ironbag::io::CloudFormat::Ply);
  return 0;
}
