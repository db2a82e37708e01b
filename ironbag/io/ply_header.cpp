#include "ironbag/io/detail/ply_header.hpp"

#include <algorithm>
#include <optional>

#include "ironbag/core/error.hpp"
#include "ironbag/io/detail/text.hpp"

namespace ironbag::io::detail {

namespace {

struct NamedType {
  std::string_view name;
  ScalarType type;
};
// The PLY scalar types under their old and their sized names.
constexpr std::array<NamedType, 16> kTypes = {{
    {"char", {ScalarKind::Signed, 1}},    {"int8", {ScalarKind::Signed, 1}},
    {"uchar", {ScalarKind::Unsigned, 1}}, {"uint8", {ScalarKind::Unsigned, 1}},
    {"short", {ScalarKind::Signed, 2}},   {"int16", {ScalarKind::Signed, 2}},
    {"ushort", {ScalarKind::Unsigned, 2}}, {"uint16", {ScalarKind::Unsigned, 2}},
    {"int", {ScalarKind::Signed, 4}},     {"int32", {ScalarKind::Signed, 4}},
    {"uint", {ScalarKind::Unsigned, 4}},  {"uint32", {ScalarKind::Unsigned, 4}},
    {"float", {ScalarKind::Float, 4}},    {"float32", {ScalarKind::Float, 4}},
    {"double", {ScalarKind::Float, 8}},   {"float64", {ScalarKind::Float, 8}},
}};
constexpr std::array<std::string_view, 3> kXyz = {"x", "y", "z"};
constexpr std::string_view kVertex = "vertex";
constexpr std::string_view kVersion = "1.0";
constexpr std::size_t kElementTokens = 3, kScalarPropertyTokens = 3, kListPropertyTokens = 5;

class HeaderParser {
 public:
  HeaderParser(std::string_view file, const std::string& path) : lines_(file), path_(path) {}
  PlyHeader parse();

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    throw FormatError(path_, "PLY header line " + std::to_string(lines_.line_number()) + ": " + problem);
  }
  [[noreturn]] void fail_header(const std::string& problem) const {
    throw FormatError(path_, "PLY header: " + problem);
  }
  ScalarType type_of(std::string_view name) const;
  void parse_format();
  void parse_element();
  void parse_property();
  void finish();

  LineReader lines_;
  const std::string& path_;
  std::vector<std::string_view> tokens_;
  bool have_format_ = false;
  PlyHeader header_;
};

ScalarType HeaderParser::type_of(std::string_view name) const {
  const auto it = std::find_if(kTypes.begin(), kTypes.end(), [&](const NamedType& t) { return t.name == name; });
  if (it == kTypes.end()) fail("unknown property type '" + std::string(name) + "'");
  return it->type;
}

void HeaderParser::parse_format() {
  if (have_format_) fail("second format line");
  if (tokens_.size() != 3) fail("format needs an encoding and a version");
  if (tokens_[1] == "ascii") header_.format = PlyFormat::Ascii;
  else if (tokens_[1] == "binary_little_endian") header_.format = PlyFormat::BinaryLittleEndian;
  else if (tokens_[1] == "binary_big_endian") header_.format = PlyFormat::BinaryBigEndian;
  else fail("unknown format '" + std::string(tokens_[1]) + "'");
  if (tokens_[2] != kVersion) fail("unsupported PLY version '" + std::string(tokens_[2]) + "'");
  have_format_ = true;
}

void HeaderParser::parse_element() {
  if (tokens_.size() != kElementTokens) fail("element needs a name and a count");
  PlyElement element;
  element.name = std::string(tokens_[1]);
  if (!parse_number(tokens_[2], element.count)) fail("bad element count '" + std::string(tokens_[2]) + "'");
  for (const PlyElement& other : header_.elements)
    if (other.name == element.name) fail("element '" + element.name + "' declared twice");
  header_.elements.push_back(std::move(element));
}

void HeaderParser::parse_property() {
  if (header_.elements.empty()) fail("property before any element");
  PlyProperty property;
  if (tokens_.size() >= 2 && tokens_[1] == "list") {
    if (tokens_.size() != kListPropertyTokens) fail("property list needs a count type, an item type and a name");
    property.is_list = true;
    property.count_type = type_of(tokens_[2]);
    if (property.count_type.kind == ScalarKind::Float) fail("list count type must be an integer type");
    property.type = type_of(tokens_[3]);
    property.name = std::string(tokens_[4]);
  } else {
    if (tokens_.size() != kScalarPropertyTokens) fail("property needs a type and a name");
    property.type = type_of(tokens_[1]);
    property.name = std::string(tokens_[2]);
  }
  auto& properties = header_.elements.back().properties;
  for (const PlyProperty& other : properties)
    if (other.name == property.name) fail("property '" + property.name + "' declared twice");
  properties.push_back(std::move(property));
}

void HeaderParser::finish() {
  if (!have_format_) fail_header("no format line");
  const auto& elements = header_.elements;
  for (const PlyElement& element : elements)
    if (element.properties.empty()) fail_header("element '" + element.name + "' has no properties");
  const auto vertex = std::find_if(elements.begin(), elements.end(), [](const PlyElement& e) { return e.name == kVertex; });
  if (vertex == elements.end()) fail_header("no element 'vertex'");
  header_.vertex = static_cast<std::size_t>(vertex - elements.begin());
  const auto& properties = vertex->properties;
  for (std::size_t axis = 0; axis < kXyz.size(); ++axis) {
    const auto it = std::find_if(properties.begin(), properties.end(),
                                 [&](const PlyProperty& p) { return p.name == kXyz[axis]; });
    if (it == properties.end()) fail_header("element vertex has no property '" + std::string(kXyz[axis]) + "'");
    if (it->is_list || !is_real(it->type))
      fail_header("vertex property '" + it->name + "' must be float/float32/double/float64");
    header_.xyz[axis] = static_cast<std::size_t>(it - properties.begin());
  }
}

PlyHeader HeaderParser::parse() {
  std::string_view line;
  if (!lines_.next(line) || trim(line) != "ply") fail("not a PLY file (the first line must be 'ply')");
  while (lines_.next(line)) {
    split(line, kBlanks, tokens_);
    if (tokens_.empty()) continue;
    const std::string_view keyword = tokens_[0];
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") parse_format();
    else if (!have_format_) fail("'" + std::string(keyword) + "' before the format line");
    else if (keyword == "element") parse_element();
    else if (keyword == "property") parse_property();
    else if (keyword == "end_header") {
      if (tokens_.size() != 1) fail("text after end_header");
      header_.data_offset = lines_.offset();
      header_.data_line = lines_.line_number();
      finish();
      return header_;
    } else fail("unknown keyword '" + std::string(keyword) + "'");
  }
  fail_header("ends before end_header (after line " + std::to_string(lines_.line_number()) + ")");
}

}  // namespace

bool PlyElement::has_lists() const {
  return std::any_of(properties.begin(), properties.end(), [](const PlyProperty& p) { return p.is_list; });
}

std::size_t PlyElement::min_bytes() const {
  std::size_t bytes = 0;
  for (const PlyProperty& p : properties) bytes += p.is_list ? p.count_type.size : p.type.size;
  return bytes;
}

PlyHeader parse_ply_header(std::string_view file, const std::string& path) {
  return HeaderParser(file, path).parse();
}

}  // namespace ironbag::io::detail
