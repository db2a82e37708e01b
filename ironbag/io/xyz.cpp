// Plain-text point lists: "x y z" a line (blanks or commas between values), further columns
// ignored, '#' starts a comment.
#include <cmath>
#include <string_view>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/detail/bytes.hpp"
#include "ironbag/io/detail/decode.hpp"
#include "ironbag/io/detail/text.hpp"

namespace ironbag::io {

namespace {

constexpr std::string_view kSeparators = " \t\r\f\v,";
constexpr char kComment = '#';
constexpr std::size_t kCoordinates = 3;
/// Smallest text of one point ("0 0 0\n"), to bound reservations.
constexpr std::size_t kMinPointBytes = 6;

bool finite(const Point& p) { return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()); }

std::string_view strip_comment(std::string_view line) {
  const std::size_t hash = line.find(kComment);
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

}  // namespace

Cloud read_xyz(const std::string& path) { return detail::decode_xyz(detail::read_whole_file(path), path, false).points; }

Frame detail::decode_xyz(std::string_view file, const std::string& name, bool all) {
  if (file.empty()) throw FormatError(name, "empty file");
  Cloud cloud;
  cloud.reserve(file.size() / kMinPointBytes + 1);
  detail::LineReader lines(file);
  std::vector<std::string_view> tokens;
  std::string_view line;
  while (lines.next(line)) {
    detail::split(strip_comment(line), kSeparators, tokens);
    if (tokens.empty()) continue;
    const auto where = [&] { return "line " + std::to_string(lines.line_number()) + ": "; };
    if (tokens.size() < kCoordinates)
      throw FormatError(name, where() + "expected x y z, found " + std::to_string(tokens.size()) + " values");
    Point p;
    for (std::size_t axis = 0; axis < kCoordinates; ++axis)
      if (!detail::parse_number(tokens[axis], p[axis]))
        throw FormatError(name, where() + "bad number '" + std::string(tokens[axis]) + "'");
    if (all || finite(p)) cloud.push_back(p);
  }
  Frame frame;
  frame.points = std::move(cloud);
  frame.set_size(frame.points.size(), 1, name);
  return frame;
}

void write_xyz(const std::string& path, const Cloud& cloud) {
  std::string out = "# x y z\n";  // a header comment, so that an empty cloud is not an empty file
  for (const Point& p : cloud) {
    for (std::size_t axis = 0; axis < kCoordinates; ++axis) {
      if (axis > 0) out.push_back(' ');
      detail::append_number(out, p[axis]);
    }
    out.push_back('\n');
  }
  detail::write_whole_file(path, out);
}

}  // namespace ironbag::io
