// PCD reading and writing (PCL's Point Cloud Data format v0.7): DATA ascii, binary (array of
// structs, little-endian) and binary_compressed (uint32 LE compressed size, uint32 LE
// uncompressed size, then LZF data holding the fields one after the other: struct of arrays).
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <limits>
#include <string_view>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/detail/bytes.hpp"
#include "ironbag/io/detail/decode.hpp"
#include "ironbag/io/detail/lzf.hpp"
#include "ironbag/io/detail/pcd_header.hpp"
#include "ironbag/io/detail/text.hpp"

namespace ironbag::io {

namespace {

using detail::PcdData;
using detail::PcdHeader;

constexpr std::endian kPcdByteOrder = std::endian::little;
constexpr std::size_t kCompressedPrefixBytes = 2 * sizeof(std::uint32_t);
constexpr std::size_t kXyzBytes = 3 * sizeof(float);  ///< one written point
/// Smallest text of one ascii value and its separator ("0 "), to bound reservations.
constexpr std::size_t kMinAsciiValueBytes = 2;

bool finite(const Point& p) { return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()); }

/// What a reader keeps of the points: the finite ones, or all of them in the file's order.
bool keep(const Point& p, bool all) { return all || finite(p); }

std::string truncated(std::uint64_t got, const PcdHeader& header, const std::string& what) {
  return "truncated: " + what + " holds " + std::to_string(got) + " of the " +
         std::to_string(header.points) + " points POINTS says";
}

/// Token position of each of x y z on an ascii data line.
std::array<std::size_t, 3> ascii_slots(const PcdHeader& header) {
  std::array<std::size_t, 3> slots{};
  for (std::size_t axis = 0; axis < 3; ++axis)
    for (std::size_t f = 0; f < header.xyz[axis]; ++f) slots[axis] += header.fields[f].count;
  return slots;
}

bool parse_coordinate(std::string_view token, std::size_t size, float& value) {
  if (size == sizeof(float)) return detail::parse_number(token, value);
  double wide = 0.0;
  if (!detail::parse_number(token, wide)) return false;
  value = static_cast<float>(wide);
  return true;
}

Cloud read_ascii(std::string_view file, const PcdHeader& header, const std::string& path, bool all) {
  const std::array<std::size_t, 3> slots = ascii_slots(header);
  const std::size_t remaining = file.size() - header.data_offset;
  Cloud cloud;
  cloud.reserve(std::min<std::uint64_t>(header.points,
                                        remaining / (kMinAsciiValueBytes * header.values_per_point) + 1));
  detail::LineReader lines(file, header.data_offset);
  std::vector<std::string_view> tokens;
  tokens.reserve(header.values_per_point + 1);
  std::string_view line;
  const auto line_number = [&] { return std::to_string(header.data_line + lines.line_number()); };
  std::uint64_t read = 0;
  for (; read < header.points && lines.next(line);) {
    detail::split(line, detail::kBlanks, tokens);
    if (tokens.empty()) continue;
    if (tokens.size() != header.values_per_point)
      throw FormatError(path, "line " + line_number() + ": expected " + std::to_string(header.values_per_point) +
                                  " values, found " + std::to_string(tokens.size()));
    Point p;
    for (std::size_t axis = 0; axis < 3; ++axis)
      if (!parse_coordinate(tokens[slots[axis]], header.fields[header.xyz[axis]].type.size, p[axis]))
        throw FormatError(path, "line " + line_number() + ": bad number '" + std::string(tokens[slots[axis]]) + "'");
    ++read;
    if (keep(p, all)) cloud.push_back(p);
  }
  if (read < header.points) throw FormatError(path, truncated(read, header, "ascii data"));
  while (lines.next(line))
    if (!detail::trim(line).empty())
      throw FormatError(path, "line " + line_number() + ": more data than POINTS " + std::to_string(header.points));
  return cloud;
}

/// Reads the points of binary data whose field f of point i sits at field_base[f] + i*stride[f].
Cloud read_strided(std::string_view data, const PcdHeader& header, const std::array<std::size_t, 3>& base,
                   const std::array<std::size_t, 3>& stride, bool all) {
  Cloud cloud;
  cloud.reserve(header.points);
  for (std::size_t i = 0; i < header.points; ++i) {
    Point p;
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const detail::ScalarType type = header.fields[header.xyz[axis]].type;
      p[axis] = detail::load_real(data.data() + base[axis] + i * stride[axis], type, kPcdByteOrder);
    }
    if (keep(p, all)) cloud.push_back(p);
  }
  return cloud;
}

/// Byte offset of field f inside one point (binary) or, times POINTS, inside the data
/// (binary_compressed).
std::array<std::size_t, 3> field_offsets(const PcdHeader& header) {
  std::array<std::size_t, 3> offsets{};
  for (std::size_t axis = 0; axis < 3; ++axis)
    for (std::size_t f = 0; f < header.xyz[axis]; ++f) offsets[axis] += header.fields[f].bytes();
  return offsets;
}

Cloud read_binary(std::string_view file, const PcdHeader& header, const std::string& path, bool all) {
  const std::string_view data = file.substr(header.data_offset);
  const std::uint64_t available = data.size() / header.point_bytes;
  if (available < header.points)
    throw FormatError(path, truncated(available, header, "binary data") + " (" + std::to_string(data.size()) +
                                " bytes, " + std::to_string(header.point_bytes) + " per point)");
  const std::size_t step = header.point_bytes;
  return read_strided(data, header, field_offsets(header), {step, step, step}, all);
}

Cloud read_compressed(std::string_view file, const PcdHeader& header, const std::string& path, bool all) {
  const std::string_view data = file.substr(header.data_offset);
  if (data.size() < kCompressedPrefixBytes)
    throw FormatError(path, "truncated: binary_compressed data has no size prefix (" + std::to_string(data.size()) +
                                " bytes)");
  const std::uint32_t packed = detail::load<std::uint32_t>(data.data(), kPcdByteOrder);
  const std::uint32_t unpacked = detail::load<std::uint32_t>(data.data() + sizeof(std::uint32_t), kPcdByteOrder);
  const std::string_view body = data.substr(kCompressedPrefixBytes);
  if (body.size() < packed)
    throw FormatError(path, "truncated: binary_compressed data holds " + std::to_string(body.size()) + " of " +
                                std::to_string(packed) + " compressed bytes");
  if (header.points > std::numeric_limits<std::uint32_t>::max() / header.point_bytes ||
      unpacked != header.points * header.point_bytes)
    throw FormatError(path, "binary_compressed uncompressed size " + std::to_string(unpacked) +
                                " differs from POINTS " + std::to_string(header.points) + " * " +
                                std::to_string(header.point_bytes) + " bytes per point");
  if (unpacked / detail::kLzfMaxExpansion > packed)
    throw FormatError(path, "binary_compressed uncompressed size " + std::to_string(unpacked) + " is more than " +
                                std::to_string(packed) + " compressed bytes can hold (LZF expands at most " +
                                std::to_string(detail::kLzfMaxExpansion) + " times)");
  const std::optional<std::string> plain = detail::lzf_decode(body.substr(0, packed), unpacked);
  if (!plain) throw FormatError(path, "corrupt LZF data in binary_compressed DATA");
  std::array<std::size_t, 3> base = field_offsets(header), stride{};
  for (std::size_t axis = 0; axis < 3; ++axis) {
    base[axis] *= header.points;
    stride[axis] = header.fields[header.xyz[axis]].type.size;
  }
  return read_strided(*plain, header, base, stride, all);
}

std::string pcd_header_text(std::size_t points, PcdEncoding encoding) {
  const std::string n = std::to_string(points);
  const char* data = encoding == PcdEncoding::Ascii    ? "ascii"
                     : encoding == PcdEncoding::Binary ? "binary"
                                                       : "binary_compressed";
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
         "COUNT 1 1 1\nWIDTH " + n + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\nDATA " + data + "\n";
}

// The 7 VIEWPOINT numbers, each in the shortest form that reads back to the same double.
std::string viewpoint_text(const std::array<double, 7>& viewpoint) {
  std::string text;
  for (const double v : viewpoint) {
    char buffer[32];
    const auto end = std::to_chars(buffer, buffer + sizeof buffer, v).ptr;
    if (!text.empty()) text += ' ';
    text.append(buffer, end);
  }
  return text;
}

void append_ascii(std::string& out, const Cloud& cloud) {
  for (const Point& p : cloud) {
    detail::append_number(out, p.x());
    out.push_back(' ');
    detail::append_number(out, p.y());
    out.push_back(' ');
    detail::append_number(out, p.z());
    out.push_back('\n');
  }
}

void append_binary(std::string& out, const Cloud& cloud) {
  for (const Point& p : cloud)
    for (std::size_t axis = 0; axis < 3; ++axis) detail::store(out, p[axis], kPcdByteOrder);
}

void append_compressed(std::string& out, const Cloud& cloud, const std::string& path) {
  if (cloud.size() > std::numeric_limits<std::uint32_t>::max() / kXyzBytes)
    throw IoError(path, "too many points for binary_compressed PCD (sizes are 32-bit)");
  std::string plain;
  plain.reserve(cloud.size() * kXyzBytes);
  for (std::size_t axis = 0; axis < 3; ++axis)  // struct of arrays: all x, then all y, then all z
    for (const Point& p : cloud) detail::store(plain, p[axis], kPcdByteOrder);
  const std::string packed = detail::lzf_encode(plain);
  if (packed.size() > std::numeric_limits<std::uint32_t>::max())
    throw IoError(path, "compressed data too large for binary_compressed PCD");
  detail::store(out, static_cast<std::uint32_t>(packed.size()), kPcdByteOrder);
  detail::store(out, static_cast<std::uint32_t>(plain.size()), kPcdByteOrder);
  out += packed;
}

}  // namespace

Cloud read_pcd(const std::string& path) { return detail::decode_pcd(detail::read_whole_file(path), path, false).points; }

Frame detail::decode_pcd(std::string_view file, const std::string& name, bool all) {
  if (file.empty()) throw FormatError(name, "empty file");
  const PcdHeader header = detail::parse_pcd_header(file, name);
  Frame frame;
  switch (header.data) {
    case PcdData::Ascii: frame.points = read_ascii(file, header, name, all); break;
    case PcdData::Binary: frame.points = read_binary(file, header, name, all); break;
    case PcdData::BinaryCompressed: frame.points = read_compressed(file, header, name, all); break;
  }
  // Every point kept: the header's WIDTH x HEIGHT (the header check makes it POINTS, and the
  // data holds them all).
  if (all) frame.set_size(header.width, header.height, name);
  else frame.set_size(frame.points.size(), 1, name);
  frame.viewpoint = header.viewpoint;
  return frame;
}

void write_pcd(const std::string& path, const Cloud& cloud, PcdEncoding encoding) {
  std::string out = pcd_header_text(cloud.size(), encoding);
  switch (encoding) {
    case PcdEncoding::Ascii: append_ascii(out, cloud); break;
    case PcdEncoding::Binary: append_binary(out, cloud); break;
    case PcdEncoding::BinaryCompressed: append_compressed(out, cloud, path); break;
  }
  detail::write_whole_file(path, out);
}

void write_pcd(const std::string& path, const Frame& frame, const std::vector<PcdIntField>& fields) {
  const std::size_t n = frame.points.size();
  if (static_cast<std::uint64_t>(frame.width) * static_cast<std::uint64_t>(frame.height) != n)
    throw InputError("cannot write " + path + ": a frame of " + std::to_string(frame.width) + " x " +
                     std::to_string(frame.height) + " holds " + std::to_string(n) + " points");
  std::string names = "x y z", sizes = "4 4 4", types = "F F F", counts = "1 1 1";
  for (const PcdIntField& f : fields) {
    if (f.values == nullptr || f.values->size() != n || f.name.empty() || f.name == "x" || f.name == "y" ||
        f.name == "z" || f.name.find_first_of(" \t\n") != std::string::npos)
      throw InputError("cannot write " + path + ": field '" + f.name + "' needs a name other than x y z and " +
                       std::to_string(n) + " values");
    names += " " + f.name, sizes += " 4", types += " I", counts += " 1";
  }
  std::string out = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + names + "\nSIZE " + sizes +
                    "\nTYPE " + types + "\nCOUNT " + counts + "\nWIDTH " + std::to_string(frame.width) +
                    "\nHEIGHT " + std::to_string(frame.height) + "\nVIEWPOINT " + viewpoint_text(frame.viewpoint) +
                    "\nPOINTS " + std::to_string(n) + "\nDATA binary\n";
  out.reserve(out.size() + n * (kXyzBytes + 4 * fields.size()));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t axis = 0; axis < 3; ++axis) detail::store(out, frame.points[i][static_cast<int>(axis)], kPcdByteOrder);
    for (const PcdIntField& f : fields) detail::store(out, static_cast<std::int32_t>((*f.values)[i]), kPcdByteOrder);
  }
  detail::write_whole_file(path, out);
}

}  // namespace ironbag::io
