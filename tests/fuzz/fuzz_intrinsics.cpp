// Fuzz target: the depth PNG's JSON intrinsics sidecar (io::parse_intrinsics).
// Invariants: the parsed intrinsics validate (focal lengths and scale finite and > 0, centre
// finite), and keys the text does not set keep their defaults' values.
#include <cstddef>
#include <cstdint>

#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ironbag;
  const CameraIntrinsics defaults = CameraIntrinsics::qvga();
  try {
    const CameraIntrinsics c = io::parse_intrinsics(fuzz::as_text(data, size), defaults, fuzz::kName);
    c.validate();  // throws ConfigError, caught below as a failed invariant
    IRONBAG_FUZZ_CHECK(c.width == defaults.width && c.height == defaults.height, "the sidecar changed the image size");
  } catch (const ConfigError& e) {
    fuzz::invariant_failed("parsed intrinsics validate", __FILE__, __LINE__, e.what());
  } catch (const Error& e) {
    fuzz::check_reader_error(e);
  }
  return 0;
}
