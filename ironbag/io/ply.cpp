// PLY reading and writing: the vertex element's x y z, every other property and element (faces,
// lists) skipped by its declared layout, in ascii or binary of either byte order.
#include <algorithm>
#include <bit>
#include <cmath>
#include <string_view>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/detail/bytes.hpp"
#include "ironbag/io/detail/decode.hpp"
#include "ironbag/io/detail/ply_header.hpp"
#include "ironbag/io/detail/text.hpp"

namespace ironbag::io {

namespace {

using detail::PlyElement;
using detail::PlyFormat;
using detail::PlyHeader;
using detail::PlyProperty;

/// Smallest text of one ascii value and its separator ("0 "), to bound reservations.
constexpr std::size_t kMinAsciiValueBytes = 2;
constexpr std::array<std::string_view, 3> kXyz = {"x", "y", "z"};

bool finite(const Point& p) { return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()); }

/// For each vertex property, the coordinate (0..2) it holds, or -1.
std::vector<int> vertex_axes(const PlyHeader& header) {
  std::vector<int> axes(header.elements[header.vertex].properties.size(), -1);
  for (std::size_t axis = 0; axis < 3; ++axis) axes[header.xyz[axis]] = static_cast<int>(axis);
  return axes;
}

std::string truncated(const PlyElement& element, std::uint64_t done) {
  return "truncated: element '" + element.name + "' ends after " + std::to_string(done) + " of " +
         std::to_string(element.count) + " entries";
}

// ---- binary -----------------------------------------------------------------------------------

class BinaryReader {
 public:
  BinaryReader(std::string_view data, std::endian order, const std::string& path, bool all)
      : data_(data), order_(order), path_(path), all_(all) {}

  Cloud read(const PlyHeader& header) {
    Cloud cloud;
    for (std::size_t e = 0; e < header.elements.size(); ++e) {
      const PlyElement& element = header.elements[e];
      if (e == header.vertex) read_vertices(element, vertex_axes(header), cloud);
      else if (!element.has_lists()) skip_fixed(element);
      else
        for (std::uint64_t i = 0; i < element.count; ++i) skip_instance(element, i);
    }
    return cloud;
  }

 private:
  std::size_t remaining() const { return data_.size() - pos_; }

  /// Bytes [pos, pos + n) of the data, or a truncation error for `element`'s entry `index`.
  const char* take(std::size_t n, const PlyElement& element, std::uint64_t index) {
    if (n > remaining()) throw FormatError(path_, truncated(element, index));
    const char* p = data_.data() + pos_;
    pos_ += n;
    return p;
  }

  void skip_property(const PlyProperty& property, const PlyElement& element, std::uint64_t index) {
    if (!property.is_list) {
      take(property.type.size, element, index);
      return;
    }
    std::uint64_t items = 0;
    if (!detail::load_count(take(property.count_type.size, element, index), property.count_type, order_, items))
      throw FormatError(path_, "element '" + element.name + "' entry " + std::to_string(index) +
                                   ": negative length of list '" + property.name + "'");
    if (items > remaining() / property.type.size)
      throw FormatError(path_, truncated(element, index) + ": list '" + property.name + "' says " +
                                   std::to_string(items) + " items of " + std::to_string(property.type.size) +
                                   " bytes, the file has " + std::to_string(remaining()) + " bytes left");
    take(static_cast<std::size_t>(items) * property.type.size, element, index);
  }

  void skip_instance(const PlyElement& element, std::uint64_t index) {
    for (const PlyProperty& property : element.properties) skip_property(property, element, index);
  }

  void skip_fixed(const PlyElement& element) {
    const std::size_t bytes = element.min_bytes();
    const std::uint64_t available = remaining() / bytes;
    if (available < element.count) throw FormatError(path_, truncated(element, available));
    pos_ += static_cast<std::size_t>(element.count) * bytes;
  }

  void read_vertices(const PlyElement& element, const std::vector<int>& axes, Cloud& cloud) {
    cloud.reserve(std::min<std::uint64_t>(element.count, remaining() / element.min_bytes()));
    for (std::uint64_t i = 0; i < element.count; ++i) {
      Point p;
      for (std::size_t k = 0; k < element.properties.size(); ++k) {
        const PlyProperty& property = element.properties[k];
        if (axes[k] < 0) skip_property(property, element, i);
        else p[axes[k]] = detail::load_real(take(property.type.size, element, i), property.type, order_);
      }
      if (all_ || finite(p)) cloud.push_back(p);
    }
  }

  std::string_view data_;
  std::size_t pos_ = 0;
  std::endian order_;
  const std::string& path_;
  bool all_;  ///< keep every vertex, non-finite ones too
};

// ---- ascii: one element entry per line ----------------------------------------------------------

class AsciiReader {
 public:
  AsciiReader(std::string_view file, const PlyHeader& header, const std::string& path, bool all)
      : lines_(file, header.data_offset), first_line_(header.data_line), path_(path), all_(all) {}

  Cloud read(const PlyHeader& header) {
    Cloud cloud;
    const std::vector<int> vertex = vertex_axes(header), none;
    for (std::size_t e = 0; e < header.elements.size(); ++e) {
      const PlyElement& element = header.elements[e];
      const bool is_vertex = e == header.vertex;
      if (is_vertex) reserve(cloud, element);
      for (std::uint64_t i = 0; i < element.count; ++i) {
        if (!next_entry()) throw FormatError(path_, truncated(element, i));
        Point p;
        read_entry(element, is_vertex ? vertex : none, p);
        if (is_vertex && (all_ || finite(p))) cloud.push_back(p);
      }
    }
    std::string_view line;
    while (lines_.next(line))
      if (!detail::trim(line).empty()) fail("data after the last element");
    return cloud;
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    throw FormatError(path_, "line " + std::to_string(first_line_ + lines_.line_number()) + ": " + problem);
  }

  void reserve(Cloud& cloud, const PlyElement& element) const {
    const std::size_t left = lines_.text_size() - lines_.offset();
    cloud.reserve(std::min<std::uint64_t>(element.count,
                                          left / (kMinAsciiValueBytes * element.properties.size()) + 1));
  }

  /// Tokens of the next non-blank line; false at the end of the file.
  bool next_entry() {
    std::string_view line;
    while (lines_.next(line)) {
      detail::split(line, detail::kBlanks, tokens_);
      if (!tokens_.empty()) return true;
    }
    return false;
  }

  /// Walks the entry's tokens by the element's layout; fills p's coordinates named in `axes`.
  void read_entry(const PlyElement& element, const std::vector<int>& axes, Point& p) {
    std::size_t pos = 0;
    for (std::size_t k = 0; k < element.properties.size(); ++k) {
      const PlyProperty& property = element.properties[k];
      if (pos >= tokens_.size()) fail("too few values for element '" + element.name + "'");
      if (property.is_list) {
        std::uint64_t items = 0;
        if (!detail::parse_number(tokens_[pos], items))
          fail("bad list length '" + std::string(tokens_[pos]) + "' of '" + property.name + "'");
        if (items > tokens_.size() - pos - 1)
          fail("list '" + property.name + "' of element '" + element.name + "' says " + std::to_string(items) +
               " items, the line has " + std::to_string(tokens_.size() - pos - 1) + " values left");
        pos += 1 + static_cast<std::size_t>(items);
        continue;
      }
      if (!axes.empty() && axes[k] >= 0) parse_coordinate(tokens_[pos], property, p[axes[k]]);
      ++pos;
    }
    if (pos != tokens_.size())
      fail("expected " + std::to_string(pos) + " values for element '" + element.name + "', found " +
           std::to_string(tokens_.size()));
  }

  void parse_coordinate(std::string_view token, const PlyProperty& property, float& value) const {
    double wide = 0.0;
    const bool ok = property.type.size == sizeof(float) ? detail::parse_number(token, value)
                                                        : detail::parse_number(token, wide);
    if (!ok) fail("bad number '" + std::string(token) + "' for vertex property '" + property.name + "'");
    if (property.type.size != sizeof(float)) value = static_cast<float>(wide);
  }

  detail::LineReader lines_;
  std::size_t first_line_;
  const std::string& path_;
  bool all_;  ///< keep every vertex, non-finite ones too
  std::vector<std::string_view> tokens_;
};

std::string ply_header_text(std::size_t points, PlyEncoding encoding) {
  const char* format = encoding == PlyEncoding::Ascii                ? "ascii"
                       : encoding == PlyEncoding::BinaryLittleEndian ? "binary_little_endian"
                                                                     : "binary_big_endian";
  std::string text = std::string("ply\nformat ") + format + " 1.0\ncomment written by ironbag\nelement vertex " +
                     std::to_string(points) + "\n";
  for (const std::string_view axis : kXyz) text += "property float " + std::string(axis) + "\n";
  return text + "end_header\n";
}

}  // namespace

Cloud read_ply(const std::string& path) { return detail::decode_ply(detail::read_whole_file(path), path, false).points; }

Frame detail::decode_ply(std::string_view file, const std::string& name, bool all) {
  if (file.empty()) throw FormatError(name, "empty file");
  const PlyHeader header = detail::parse_ply_header(file, name);
  const std::string_view data = file.substr(header.data_offset);
  Frame frame;
  switch (header.format) {
    case PlyFormat::Ascii: frame.points = AsciiReader(file, header, name, all).read(header); break;
    case PlyFormat::BinaryLittleEndian:
      frame.points = BinaryReader(data, std::endian::little, name, all).read(header);
      break;
    case PlyFormat::BinaryBigEndian: frame.points = BinaryReader(data, std::endian::big, name, all).read(header); break;
  }
  frame.set_size(frame.points.size(), 1, name);
  return frame;
}

void write_ply(const std::string& path, const Cloud& cloud, PlyEncoding encoding) {
  std::string out = ply_header_text(cloud.size(), encoding);
  const std::endian order = encoding == PlyEncoding::BinaryBigEndian ? std::endian::big : std::endian::little;
  for (const Point& p : cloud) {
    for (std::size_t axis = 0; axis < 3; ++axis) {
      if (encoding != PlyEncoding::Ascii) {
        detail::store(out, p[axis], order);
        continue;
      }
      if (axis > 0) out.push_back(' ');
      detail::append_number(out, p[axis]);
    }
    if (encoding == PlyEncoding::Ascii) out.push_back('\n');
  }
  detail::write_whole_file(path, out);
}

}  // namespace ironbag::io
