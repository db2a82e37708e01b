#pragma once
// Private helpers of the io module: whole-file reading/writing and the scalar types of PCD
// fields and PLY properties (loads and stores in either byte order: core/detail/bytes.hpp).
#include <bit>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "ironbag/core/detail/bytes.hpp"

namespace ironbag::io::detail {

/// The whole content of `path`. Throws IoError when it cannot be opened or read.
std::string read_whole_file(const std::string& path);

/// Writes `bytes` to `path`, replacing it. Throws IoError when it cannot be written.
void write_whole_file(const std::string& path, std::string_view bytes);

/// Kind of a fixed-size scalar of a PCD field or PLY property.
enum class ScalarKind { Signed, Unsigned, Float };

struct ScalarType {
  ScalarKind kind = ScalarKind::Float;
  std::size_t size = 4;  ///< bytes
};

/// True for the types x y z may have: 4- or 8-byte floating point.
inline bool is_real(ScalarType type) {
  return type.kind == ScalarKind::Float && (type.size == 4 || type.size == 8);
}

using ironbag::detail::load;
using ironbag::detail::store;

/// Loads a coordinate of a real type (precondition: is_real(type)) as float.
inline float load_real(const char* p, ScalarType type, std::endian order) {
  return type.size == sizeof(double) ? static_cast<float>(load<double>(p, order))
                                     : load<float>(p, order);
}

/// Loads an integer of `type` (1, 2, 4 or 8 bytes) as a count. False when it is negative or
/// `type` is not an integer type.
bool load_count(const char* p, ScalarType type, std::endian order, std::uint64_t& count);

}  // namespace ironbag::io::detail
