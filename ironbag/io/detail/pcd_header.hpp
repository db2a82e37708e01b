#pragma once
// The header of a PCD file (PCL's "Point Cloud Data" format, v0.7): keys VERSION FIELDS SIZE
// TYPE COUNT WIDTH HEIGHT VIEWPOINT POINTS DATA in that order, '#' comment lines.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "ironbag/io/detail/bytes.hpp"

namespace ironbag::io::detail {

struct PcdField {
  std::string name;
  ScalarType type;
  std::size_t count = 1;  ///< values of this field per point
  std::size_t bytes() const { return type.size * count; }
};

enum class PcdData { Ascii, Binary, BinaryCompressed };

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint64_t width = 0, height = 1, points = 0;
  PcdData data = PcdData::Ascii;
  std::size_t data_offset = 0;         ///< byte offset of the first data byte in the file
  std::size_t data_line = 0;           ///< 1-based line number of the DATA key
  std::array<std::size_t, 3> xyz{};    ///< indices into `fields` of x, y, z
  std::size_t point_bytes = 0;         ///< sum of field bytes (binary point step)
  std::size_t values_per_point = 0;    ///< sum of counts (ascii tokens per line)
  /// VIEWPOINT: the sensor's translation x y z and orientation quaternion w x y z (PCL's meaning).
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};
};

/// Parses and checks the header at the start of `file` (the whole file content). Throws
/// FormatError naming `path` and the offending line or key.
PcdHeader parse_pcd_header(std::string_view file, const std::string& path);

}  // namespace ironbag::io::detail
