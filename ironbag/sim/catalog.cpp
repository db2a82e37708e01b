#include "ironbag/sim/catalog.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "ironbag/core/error.hpp"

namespace ironbag::sim {
namespace {
constexpr int kRotationValues = 9;
const char* const kRequired[] = {"archive", "class", "instance", "model", "width_cm", "depth_cm", "height_cm"};

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t tab = line.find('\t', start);
    fields.push_back(line.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
    if (tab == std::string::npos) return fields;
    start = tab + 1;
  }
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \r\n") - b + 1);
}

std::optional<double> to_number(const std::string& text) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

// Folder names: letters, digits, '-', '_', '.'; not "." or "..".
bool is_slug(const std::string& s) {
  if (s.empty() || s == "." || s == "..") return false;
  for (unsigned char c : s)
    if (!(std::isalnum(c) || c == '-' || c == '_' || c == '.')) return false;
  return true;
}

class LineParser {
 public:
  LineParser(const std::map<std::string, std::size_t>& columns, std::string source, int line)
      : columns_(columns), source_(std::move(source)), line_(line) {}

  [[noreturn]] void fail(const std::string& problem) const {
    throw FormatError(source_, "line " + std::to_string(line_) + ": " + problem);
  }
  std::string field(const std::vector<std::string>& f, const std::string& name, bool required = true) const {
    const auto it = columns_.find(name);
    if (it == columns_.end()) return "";
    if (it->second >= f.size()) {
      if (required) fail("missing column " + name);
      return "";
    }
    return trim(f[it->second]);
  }
  double size(const std::vector<std::string>& f, const std::string& name) const {
    const std::string text = field(f, name);
    const auto v = to_number(text);
    if (!v || *v <= 0.0) fail("bad " + name + " '" + text + "' (a positive number of centimetres)");
    return *v;
  }
  std::optional<Eigen::Matrix3d> rotation(const std::vector<std::string>& f) const {
    const std::string text = field(f, "model_rotation", false);
    if (text.empty()) return std::nullopt;
    std::istringstream in(text);
    std::vector<double> values;
    for (std::string word; in >> word;) {
      const auto v = to_number(word);
      if (!v) fail("bad model_rotation value '" + word + "'");
      values.push_back(*v);
    }
    if (values.size() != kRotationValues) fail("model_rotation needs 9 numbers, got " + std::to_string(values.size()));
    Eigen::Matrix3d m;
    for (int i = 0; i < kRotationValues; ++i) m(i / 3, i % 3) = values[i];  // row-major in the file
    return m;
  }
  CatalogEntry entry(const std::vector<std::string>& f) const {
    CatalogEntry e;
    e.line = line_;
    e.archive = field(f, "archive");
    e.id = field(f, "id", false);
    e.name = field(f, "name", false);
    e.class_name = field(f, "class");
    e.instance = field(f, "instance");
    e.model = field(f, "model");
    e.license = field(f, "license_or_creator", false);
    if (e.archive.empty() || e.model.empty()) fail("empty archive or model");
    if (!is_slug(e.class_name)) fail("bad class '" + e.class_name + "' (letters, digits, - _ .)");
    if (!is_slug(e.instance)) fail("bad instance '" + e.instance + "' (letters, digits, - _ .)");
    e.size_cm = {size(f, "width_cm"), size(f, "depth_cm"), size(f, "height_cm")};
    e.rotation = rotation(f);
    return e;
  }

 private:
  const std::map<std::string, std::size_t>& columns_;
  std::string source_;
  int line_;
};
}  // namespace

std::vector<CatalogEntry> parse_catalog(std::istream& in, const std::string& source) {
  std::string header;
  if (!std::getline(in, header)) throw FormatError(source, "empty catalog (no header line)");
  std::map<std::string, std::size_t> columns;
  const auto names = split_tabs(header);
  for (std::size_t i = 0; i < names.size(); ++i) columns[trim(names[i])] = i;
  for (const char* required : kRequired)
    if (!columns.count(required)) throw FormatError(source, "line 1: header lacks column " + std::string(required));
  std::vector<CatalogEntry> entries;
  std::set<std::string> instances;
  int number = 1;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (trim(line).empty() || line[0] == '#') continue;
    const LineParser parser(columns, source, number);
    CatalogEntry e = parser.entry(split_tabs(line));
    if (!instances.insert(e.instance).second) parser.fail("duplicate instance '" + e.instance + "'");
    entries.push_back(std::move(e));
  }
  return entries;
}

std::vector<CatalogEntry> read_catalog(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot open the catalog");
  return parse_catalog(in, path);
}

}  // namespace ironbag::sim
