#include "ironbag/io/detail/pcd_header.hpp"

#include <algorithm>

#include "ironbag/core/error.hpp"
#include "ironbag/io/detail/text.hpp"

namespace ironbag::io::detail {

namespace {

// PCD v0.7 header keys in the order the format prescribes (PCL io/pcd_io.cpp).
constexpr std::array<std::string_view, 10> kKeys = {"VERSION", "FIELDS", "SIZE",      "TYPE",
                                                     "COUNT",   "WIDTH",  "HEIGHT",    "VIEWPOINT",
                                                     "POINTS",  "DATA"};
enum Key : std::size_t { kVersion, kFields, kSize, kType, kCount, kWidth, kHeight, kViewpoint,
                         kPoints, kData };
constexpr std::array<Key, 6> kRequiredKeys = {kFields, kSize, kType, kWidth, kPoints, kData};
constexpr std::size_t kViewpointValues = 7;  // translation (3) + quaternion (4)
constexpr std::array<std::size_t, 4> kValidSizes = {1, 2, 4, 8};
/// Bound on COUNT so that point sizes cannot overflow (far above any real descriptor field).
constexpr std::uint64_t kMaxCount = 1u << 20;
constexpr std::array<std::string_view, 3> kXyz = {"x", "y", "z"};

class HeaderParser {
 public:
  HeaderParser(std::string_view file, const std::string& path) : lines_(file), path_(path) {}
  PcdHeader parse();

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    throw FormatError(path_, "PCD header line " + std::to_string(lines_.line_number()) + ": " + problem);
  }
  [[noreturn]] void fail_header(const std::string& problem) const {
    throw FormatError(path_, "PCD header: " + problem);
  }
  Key key_of(std::string_view name) const;
  void expect_per_field(std::string_view key) const;
  std::uint64_t parse_unsigned(std::string_view key, std::string_view token) const;
  void handle(Key key);
  void parse_sizes();
  void parse_types();
  void parse_counts();
  void parse_viewpoint();
  void parse_data();
  void finish();

  LineReader lines_;
  const std::string& path_;
  std::vector<std::string_view> tokens_;
  std::array<bool, kKeys.size()> seen_{};
  std::size_t last_key_ = 0;
  bool any_key_ = false;
  PcdHeader header_;
};

Key HeaderParser::key_of(std::string_view name) const {
  const auto it = std::find(kKeys.begin(), kKeys.end(), name);
  if (it == kKeys.end()) fail("unknown key '" + std::string(name) + "'");
  return static_cast<Key>(it - kKeys.begin());
}

void HeaderParser::expect_per_field(std::string_view key) const {
  if (!seen_[kFields]) fail(std::string(key) + " before FIELDS");
  const std::size_t given = tokens_.size() - 1, fields = header_.fields.size();
  if (given != fields)
    fail(std::string(key) + " has " + std::to_string(given) + " values for " + std::to_string(fields) +
         " FIELDS");
}

std::uint64_t HeaderParser::parse_unsigned(std::string_view key, std::string_view token) const {
  std::uint64_t value = 0;
  if (!parse_number(token, value))
    fail("bad " + std::string(key) + " value '" + std::string(token) + "'");
  return value;
}

void HeaderParser::parse_sizes() {
  expect_per_field("SIZE");
  for (std::size_t i = 0; i < header_.fields.size(); ++i) {
    const std::uint64_t size = parse_unsigned("SIZE", tokens_[i + 1]);
    if (std::find(kValidSizes.begin(), kValidSizes.end(), size) == kValidSizes.end())
      fail("SIZE of field '" + header_.fields[i].name + "' is " + std::to_string(size) +
           " (must be 1, 2, 4 or 8)");
    header_.fields[i].type.size = static_cast<std::size_t>(size);
  }
}

void HeaderParser::parse_types() {
  expect_per_field("TYPE");
  for (std::size_t i = 0; i < header_.fields.size(); ++i) {
    const std::string_view type = tokens_[i + 1];
    if (type == "F") header_.fields[i].type.kind = ScalarKind::Float;
    else if (type == "I") header_.fields[i].type.kind = ScalarKind::Signed;
    else if (type == "U") header_.fields[i].type.kind = ScalarKind::Unsigned;
    else fail("TYPE of field '" + header_.fields[i].name + "' is '" + std::string(type) + "' (must be F, I or U)");
  }
}

void HeaderParser::parse_counts() {
  expect_per_field("COUNT");
  for (std::size_t i = 0; i < header_.fields.size(); ++i) {
    const std::uint64_t count = parse_unsigned("COUNT", tokens_[i + 1]);
    if (count == 0 || count > kMaxCount)
      fail("COUNT of field '" + header_.fields[i].name + "' is " + std::to_string(count) +
           " (must be 1.." + std::to_string(kMaxCount) + ")");
    header_.fields[i].count = static_cast<std::size_t>(count);
  }
}

void HeaderParser::parse_viewpoint() {
  // The sensor pose is kept but not applied: like PCL, the points are returned as stored.
  if (tokens_.size() - 1 != kViewpointValues)
    fail("VIEWPOINT needs " + std::to_string(kViewpointValues) + " numbers, found " +
         std::to_string(tokens_.size() - 1));
  for (std::size_t i = 1; i < tokens_.size(); ++i) {
    double value = 0.0;
    if (!parse_number(tokens_[i], value)) fail("bad VIEWPOINT value '" + std::string(tokens_[i]) + "'");
    header_.viewpoint[i - 1] = value;
  }
}

void HeaderParser::parse_data() {
  const std::string mode = to_lower(tokens_[1]);
  if (mode == "ascii") header_.data = PcdData::Ascii;
  else if (mode == "binary") header_.data = PcdData::Binary;
  else if (mode == "binary_compressed") header_.data = PcdData::BinaryCompressed;
  else fail("unknown DATA '" + std::string(tokens_[1]) + "' (ascii, binary or binary_compressed)");
  header_.data_offset = lines_.offset();
  header_.data_line = lines_.line_number();
}

void HeaderParser::handle(Key key) {
  const std::string name(kKeys[key]);
  const bool one_value = key == kVersion || key == kWidth || key == kHeight || key == kPoints || key == kData;
  if (one_value && tokens_.size() != 2) fail(name + " needs exactly one value");
  switch (key) {
    case kVersion: break;
    case kFields:
      if (tokens_.size() < 2) fail("FIELDS is empty");
      for (std::size_t i = 1; i < tokens_.size(); ++i) header_.fields.push_back({std::string(tokens_[i]), {}, 1});
      break;
    case kSize: parse_sizes(); break;
    case kType: parse_types(); break;
    case kCount: parse_counts(); break;
    case kWidth: header_.width = parse_unsigned(name, tokens_[1]); break;
    case kHeight: header_.height = parse_unsigned(name, tokens_[1]); break;
    case kViewpoint: parse_viewpoint(); break;
    case kPoints: header_.points = parse_unsigned(name, tokens_[1]); break;
    case kData: parse_data(); break;
  }
}

void HeaderParser::finish() {
  for (const Key key : kRequiredKeys)
    if (!seen_[key]) fail_header("missing key " + std::string(kKeys[key]));
  for (std::size_t axis = 0; axis < kXyz.size(); ++axis) {
    const auto& fields = header_.fields;
    const auto is_axis = [&](const PcdField& f) { return f.name == kXyz[axis]; };
    const auto it = std::find_if(fields.begin(), fields.end(), is_axis);
    if (it == fields.end()) fail_header("no field '" + std::string(kXyz[axis]) + "' (x y z are required)");
    if (std::count_if(fields.begin(), fields.end(), is_axis) > 1)
      fail_header("field '" + std::string(kXyz[axis]) + "' appears twice");
    if (!is_real(it->type) || it->count != 1)
      fail_header("field '" + it->name + "' must be TYPE F, SIZE 4 or 8, COUNT 1");
    header_.xyz[axis] = static_cast<std::size_t>(it - fields.begin());
  }
  for (const PcdField& field : header_.fields) {
    header_.point_bytes += field.bytes();
    header_.values_per_point += field.count;
  }
  const std::uint64_t w = header_.width, h = header_.height;
  if (h != 0 && w > UINT64_MAX / h) fail_header("WIDTH*HEIGHT overflows");
  if (header_.points != w * h)
    fail_header("POINTS " + std::to_string(header_.points) + " differs from WIDTH*HEIGHT = " +
                std::to_string(w) + "*" + std::to_string(h));
}

PcdHeader HeaderParser::parse() {
  std::string_view line;
  while (lines_.next(line)) {
    line = trim(line);
    if (line.empty() || line.front() == '#') continue;
    split(line, kBlanks, tokens_);
    const Key key = key_of(tokens_[0]);
    if (seen_[key] || (any_key_ && key < last_key_))
      fail("key " + std::string(kKeys[key]) + " repeated or out of order (PCD keys come in the order "
           "VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT VIEWPOINT POINTS DATA)");
    seen_[key] = true;
    any_key_ = true;
    last_key_ = key;
    handle(key);
    if (key == kData) {
      finish();
      return header_;
    }
  }
  fail_header("ends before DATA (after line " + std::to_string(lines_.line_number()) + ")");
}

}  // namespace

PcdHeader parse_pcd_header(std::string_view file, const std::string& path) {
  return HeaderParser(file, path).parse();
}

}  // namespace ironbag::io::detail
