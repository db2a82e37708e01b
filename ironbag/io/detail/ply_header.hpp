#pragma once
// The header of a PLY file (Turk's polygon file format as in Paul Bourke's description):
// "ply", "format <ascii|binary_little_endian|binary_big_endian> 1.0", comment/obj_info lines,
// "element <name> <count>" each followed by its "property <type> <name>" or
// "property list <count type> <item type> <name>" lines, "end_header".
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "ironbag/io/detail/bytes.hpp"

namespace ironbag::io::detail {

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyProperty {
  std::string name;
  ScalarType type;          ///< the value's type (a list's item type)
  bool is_list = false;
  ScalarType count_type;    ///< a list's length type (integer)
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
  bool has_lists() const;
  /// Bytes of one instance when it has no list (binary); the minimum otherwise.
  std::size_t min_bytes() const;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;       ///< byte offset of the first data byte
  std::size_t data_line = 0;         ///< 1-based line number of end_header
  std::size_t vertex = 0;            ///< index of the vertex element
  std::array<std::size_t, 3> xyz{};  ///< indices of x y z among the vertex properties
};

/// Parses and checks the header at the start of `file`. Throws FormatError naming `path` and
/// the offending line.
PlyHeader parse_ply_header(std::string_view file, const std::string& path);

}  // namespace ironbag::io::detail
