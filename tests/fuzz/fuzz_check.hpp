#pragma once
// What every fuzz target shares: an invariant check that stops the program (so libFuzzer, and the
// regression runner built with the normal compiler, report it), and the checks of a decoded
// cloud. A target catches ironbag::Error only: the readers' typed refusals are the expected
// outcome of a bad input; any other exception escaping a reader is a defect and ends the run.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"

namespace ironbag::fuzz {

[[noreturn]] inline void invariant_failed(const char* condition, const char* file, int line, const std::string& detail) {
  std::fprintf(stderr, "%s:%d: invariant failed: %s %s\n", file, line, condition, detail.c_str());
  std::abort();
}

#define IRONBAG_FUZZ_CHECK(condition, detail) \
  ((condition) ? void() : ::ironbag::fuzz::invariant_failed(#condition, __FILE__, __LINE__, (detail)))

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// The name a target gives its input in messages; every error must start with it.
inline const std::string kName = "fuzz-input";

/// A reader's error names the file: an IoError (FormatError) whose path is `name`.
inline void check_reader_error(const ironbag::Error& e, const std::string& name = kName) {
  const auto* io = dynamic_cast<const IoError*>(&e);
  IRONBAG_FUZZ_CHECK(io != nullptr, std::string("a reader threw a non-file error: ") + e.what());
  IRONBAG_FUZZ_CHECK(io->path() == name, std::string("the error names another file: ") + e.what());
  IRONBAG_FUZZ_CHECK(std::string_view(e.what()).starts_with(name + ": "), e.what());
}

inline bool finite(const Point& p) { return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()); }

/// decode_cloud and decode_frame of one input agree: both refuse it, or the cloud holds only
/// finite points, the frame width*height points, and the cloud is the frame's finite points in order.
inline void check_cloud_decoders(std::string_view bytes, io::CloudFormat format) {
  bool cloud_ok = false, frame_ok = false;
  Cloud cloud;
  io::Frame frame;
  try {
    cloud = io::decode_cloud(bytes, format, kName);
    cloud_ok = true;
  } catch (const ironbag::Error& e) {
    check_reader_error(e);
  }
  try {
    frame = io::decode_frame(bytes, format, kName);
    frame_ok = true;
  } catch (const ironbag::Error& e) {
    check_reader_error(e);
  }
  IRONBAG_FUZZ_CHECK(cloud_ok == frame_ok, "decode_cloud and decode_frame disagree on whether the input is valid");
  if (!cloud_ok) return;
  for (const Point& p : cloud) IRONBAG_FUZZ_CHECK(finite(p), "decode_cloud kept a non-finite point");
  IRONBAG_FUZZ_CHECK(frame.width >= 0 && frame.height >= 0, "negative frame size");
  IRONBAG_FUZZ_CHECK(static_cast<std::uint64_t>(frame.width) * static_cast<std::uint64_t>(frame.height) ==
                         frame.points.size(),
                     "frame width*height differs from its points");
  std::size_t k = 0;
  for (const Point& p : frame.points) {
    if (!finite(p)) continue;
    IRONBAG_FUZZ_CHECK(k < cloud.size() && cloud[k] == p, "the cloud is not the frame's finite points in order");
    ++k;
  }
  IRONBAG_FUZZ_CHECK(k == cloud.size(), "the cloud holds more points than the frame's finite ones");
}

}  // namespace ironbag::fuzz
