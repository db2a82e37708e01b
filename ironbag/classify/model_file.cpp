#include "ironbag/classify/model_file.hpp"

// The layout is specified in docs/model-format.md: preamble (magic, version, header length),
// JSON header, binary sections, CRC-32. Every size read from a file is checked against the
// file's real size before anything is allocated from it.
#include <algorithm>
#include <bit>
#include <boost/crc.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string_view>
#include <utility>
#include <vector>

#include "ironbag/core/detail/bytes.hpp"
#include "ironbag/core/detail/file.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/core/version.hpp"

namespace ironbag {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

// ---- layout (docs/model-format.md) ----------------------------------------------------------
constexpr std::string_view kMagic = "IRONBAGM";
constexpr std::size_t kVersionOffset = kMagic.size();                                // uint32 LE
constexpr std::size_t kHeaderLengthOffset = kVersionOffset + sizeof(std::uint32_t);  // uint64 LE
constexpr std::size_t kHeaderOffset = kHeaderLengthOffset + sizeof(std::uint64_t);   // JSON header
constexpr std::size_t kCrcBytes = sizeof(std::uint32_t);                             // trailing uint32 LE
constexpr std::size_t kMinFileBytes = kHeaderOffset + kCrcBytes;
constexpr std::uint64_t kElementBytes = 4;  // f32 and i32
constexpr const char* kFormatName = "ironbag-model";
constexpr int kHeaderIndent = 2;  // the header is meant to be read by people too

static_assert(sizeof(float) == kElementBytes && std::numeric_limits<float>::is_iec559);
static_assert(sizeof(int) == kElementBytes);

// ---- little-endian scalars, whatever the host ------------------------------------------------

template <class U>
void append_le(std::string& out, U value) {
  detail::store(out, value, std::endian::little);
}

/// Reads a U at `offset`; the caller has checked that sizeof(U) bytes are there.
template <class U>
U read_le(std::string_view bytes, std::size_t offset) {
  return detail::load<U>(bytes.data() + offset, std::endian::little);
}

std::uint32_t crc32(std::string_view bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

// ---- sections ---------------------------------------------------------------------------------

enum class DType { F32, I32 };
const char* dtype_name(DType dtype) { return dtype == DType::F32 ? "f32" : "i32"; }

/// One binary section as the header describes it; offset is within the data area.
struct Section {
  std::string name;
  DType dtype = DType::F32;
  std::uint64_t rows = 0, cols = 0, offset = 0, bytes = 0;
};

/// Visits every matrix of the model with its section name, in file order. `M` is Model or
/// const Model; `visit(name, matrix)` is called with a RowMatrixf, VectorXf or std::vector<int>.
template <class M, class Visitor>
void for_each_section(M& model, Visitor& visit) {
  visit("whitening.mean", model.whitening.mean);
  visit("whitening.transform", model.whitening.transform);
  visit("codebook", model.codebook);
  visit("signatures", model.signatures);
  visit("labels", model.labels);
  for (std::size_t c = 0; c < model.gaussians.size(); ++c) {
    const std::string prefix = "gaussian." + std::to_string(c);
    visit(prefix + ".mean", model.gaussians[c].mean);
    visit(prefix + ".inverse_cov", model.gaussians[c].inverse_cov);
  }
  // Version 2: present when the config uses them (the config is read before the sections).
  if (model.config.uses_linear()) {
    visit("features.mean", model.scaler.mean);
    visit("features.scale", model.scaler.scale);
    visit("linear.weights", model.linear.weights);
    visit("linear.bias", model.linear.bias);
  }
  if (model.config.uses_neighbour_rejection()) visit("rejection.quantiles", model.rejection_quantiles);
}

/// Appends each matrix as little-endian rows and records its section.
class SectionWriter {
 public:
  void operator()(const std::string& name, const RowMatrixf& m) { add_floats(name, m.data(), m.rows(), m.cols()); }
  void operator()(const std::string& name, const VectorXf& v) { add_floats(name, v.data(), v.size(), 1); }
  void operator()(const std::string& name, const std::vector<int>& v) {
    begin(name, DType::I32, v.size(), 1);
    for (const int value : v) append_le(data_, static_cast<std::uint32_t>(value));
  }
  const std::vector<Section>& sections() const { return sections_; }
  const std::string& data() const { return data_; }

 private:
  void begin(const std::string& name, DType dtype, std::uint64_t rows, std::uint64_t cols) {
    sections_.push_back({name, dtype, rows, cols, data_.size(), rows * cols * kElementBytes});
  }
  void add_floats(const std::string& name, const float* values, Eigen::Index rows, Eigen::Index cols) {
    begin(name, DType::F32, static_cast<std::uint64_t>(rows), static_cast<std::uint64_t>(cols));
    for (Eigen::Index i = 0; i < rows * cols; ++i) append_le(data_, std::bit_cast<std::uint32_t>(values[i]));
  }
  std::vector<Section> sections_;
  std::string data_;
};

/// Fills each matrix from its section (sizes already checked against the file).
class SectionReader {
 public:
  SectionReader(std::string_view data, const std::map<std::string, Section>& sections, const std::string& path)
      : data_(data), sections_(sections), path_(path) {}

  void operator()(const std::string& name, RowMatrixf& m) {
    const Section& s = find(name, DType::F32);
    m.resize(static_cast<Eigen::Index>(s.rows), static_cast<Eigen::Index>(s.cols));
    read_floats(s, m.data());
  }
  void operator()(const std::string& name, VectorXf& v) {
    const Section& s = find_column(name, DType::F32);
    v.resize(static_cast<Eigen::Index>(s.rows));
    read_floats(s, v.data());
  }
  void operator()(const std::string& name, std::vector<int>& v) {
    const Section& s = find_column(name, DType::I32);
    v.resize(s.rows);
    for (std::size_t i = 0; i < v.size(); ++i)
      v[i] = static_cast<std::int32_t>(read_le<std::uint32_t>(data_, s.offset + i * kElementBytes));
  }
  /// Throws when the file holds a section the model has no place for.
  void check_all_used() const {
    for (const auto& [name, section] : sections_)
      if (used_.count(name) == 0) throw ModelFileError(path_, "unexpected section '" + name + "'");
  }

 private:
  const Section& find(const std::string& name, DType dtype) {
    const auto it = sections_.find(name);
    if (it == sections_.end()) throw ModelFileError(path_, "section '" + name + "' is missing");
    if (it->second.dtype != dtype)
      throw ModelFileError(path_, "section '" + name + "' must have dtype " + dtype_name(dtype));
    used_.insert(name);
    return it->second;
  }
  const Section& find_column(const std::string& name, DType dtype) {
    const Section& s = find(name, dtype);
    if (s.cols != 1)
      throw ModelFileError(path_, "section '" + name + "' must have 1 column, has " + std::to_string(s.cols));
    return s;
  }
  void read_floats(const Section& s, float* out) const {
    for (std::uint64_t i = 0; i < s.rows * s.cols; ++i)
      out[i] = std::bit_cast<float>(read_le<std::uint32_t>(data_, s.offset + i * kElementBytes));
  }
  std::string_view data_;
  const std::map<std::string, Section>& sections_;
  const std::string& path_;
  std::set<std::string> used_;
};

// ---- writing ----------------------------------------------------------------------------------

std::string utc_now_iso8601() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[sizeof "YYYY-MM-DDTHH:MM:SSZ"];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

std::string header_text(const Model& m, const std::vector<Section>& sections) {
  ordered_json header;
  header["format"] = kFormatName;
  header["version"] = kModelFormatVersion;
  header["library_version"] = ironbag::version();
  header["created"] = utc_now_iso8601();
  header["config"] = ordered_json::parse(config_to_json(m.config));
  header["classes"] = m.class_names;
  header["threshold"] = m.threshold;
  header["recall_distance"] = m.recall_distance;
  if (m.background) header["background"] = true;  // the linear classifier's last class (Model::background)
  header["whitened_dim"] = m.whitening.output_dim();
  header["words"] = m.codebook.rows();
  header["training_signatures"] = m.signatures.rows();
  header["sections"] = ordered_json::array();
  for (const Section& s : sections)
    header["sections"].push_back({{"name", s.name},
                                  {"dtype", dtype_name(s.dtype)},
                                  {"rows", s.rows},
                                  {"cols", s.cols},
                                  {"offset", s.offset},
                                  {"bytes", s.bytes}});
  try {
    return header.dump(kHeaderIndent);
  } catch (const json::type_error& e) {  // a class name that is not UTF-8
    throw InputError(std::string("model class names must be valid UTF-8: ") + e.what());
  }
}

std::string encode_model(const Model& m) {
  SectionWriter writer;
  for_each_section(m, writer);
  const std::string header = header_text(m, writer.sections());
  std::string file(kMagic);
  append_le(file, static_cast<std::uint32_t>(kModelFormatVersion));
  append_le(file, static_cast<std::uint64_t>(header.size()));
  file += header;
  file += writer.data();
  append_le(file, crc32(file));
  return file;
}

// ---- reading: preamble and checksum -----------------------------------------------------------

/// Size, magic and version: all that can be checked before the file is read whole. `start`
/// holds the first kHeaderOffset bytes (at least) of a file of `file_size` bytes.
void check_start(std::string_view start, std::uint64_t file_size, const std::string& path) {
  if (file_size < kMinFileBytes)
    throw ModelFileError(path, "too short to be an ironbag model (" + std::to_string(file_size) + " bytes, at least " +
                                   std::to_string(kMinFileBytes) + " needed)");
  if (start.substr(0, kMagic.size()) != kMagic) throw ModelFileError(path, "not an ironbag model (wrong magic bytes)");
  const auto version = read_le<std::uint32_t>(start, kVersionOffset);
  if (version > static_cast<std::uint32_t>(kModelFormatVersion))
    throw ModelFileError(path, "model format version " + std::to_string(version) +
                                   " is newer than this ironbag supports (" + std::to_string(kModelFormatVersion) +
                                   "); upgrade ironbag");
  if (version < static_cast<std::uint32_t>(kOldestModelFormatVersion))
    throw ModelFileError(path, "unknown model format version " + std::to_string(version));
}

/// The whole file, read only once its first bytes look like a model: a large file of another
/// kind is never loaded into memory.
std::string read_model_bytes(const std::string& path) {
  detail::InputFile file;
  std::string problem;
  if (!file.open(path, problem)) throw ModelFileError(path, problem);
  std::string bytes(std::min<std::uint64_t>(file.size(), kHeaderOffset), '\0');
  std::size_t done = 0;
  if (!file.read_into(bytes, done, problem)) throw ModelFileError(path, problem);
  bytes.resize(done);
  check_start(bytes, bytes.size() < kHeaderOffset ? bytes.size() : file.size(), path);  // shrank: too short
  bytes.resize(static_cast<std::size_t>(file.size()));
  if (!file.read_into(bytes, done, problem)) throw ModelFileError(path, problem);
  bytes.resize(done);
  return bytes;
}

std::string truncated(std::uint64_t expected, std::size_t found) {
  return "truncated: expected " + std::to_string(expected) + " bytes, found " + std::to_string(found);
}

/// Checks the preamble of the whole file; returns the header length.
std::uint64_t check_preamble(std::string_view bytes, const std::string& path) {
  check_start(bytes, bytes.size(), path);  // again: the file may have shrunk while being read
  const auto header_length = read_le<std::uint64_t>(bytes, kHeaderLengthOffset);
  if (header_length > bytes.size() - kMinFileBytes) {
    if (header_length > std::numeric_limits<std::uint64_t>::max() - kMinFileBytes)
      throw ModelFileError(path, "checksum mismatch: the file is corrupt (impossible header length)");
    throw ModelFileError(path, truncated(kMinFileBytes + header_length, bytes.size()));
  }
  return header_length;
}

/// The size the (unverified) header declares for the whole file, if it can be read at all.
/// Only used to tell a truncated file from a corrupt one after the checksum failed.
std::optional<std::uint64_t> declared_file_size(std::string_view bytes, std::uint64_t header_length) {
  const std::string_view text = bytes.substr(kHeaderOffset, header_length);
  const json header = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (!header.is_object() || !header.contains("sections") || !header["sections"].is_array()) return std::nullopt;
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t data_end = 0;
  for (const json& s : header["sections"]) {
    if (!s.is_object() || !s.contains("offset") || !s.contains("bytes")) return std::nullopt;
    if (!s["offset"].is_number_unsigned() || !s["bytes"].is_number_unsigned()) return std::nullopt;
    const auto offset = s["offset"].get<std::uint64_t>(), size = s["bytes"].get<std::uint64_t>();
    if (size > kMax - offset) return std::nullopt;
    data_end = std::max(data_end, offset + size);
  }
  const std::uint64_t fixed = kMinFileBytes + header_length;
  if (data_end > kMax - fixed) return std::nullopt;
  return fixed + data_end;
}

void check_crc(std::string_view bytes, std::uint64_t header_length, const std::string& path) {
  const std::size_t body = bytes.size() - kCrcBytes;
  if (crc32(bytes.substr(0, body)) == read_le<std::uint32_t>(bytes, body)) return;
  const auto declared = declared_file_size(bytes, header_length);
  if (declared && *declared > bytes.size()) throw ModelFileError(path, truncated(*declared, bytes.size()));
  throw ModelFileError(path, "checksum mismatch: the file is corrupt");
}

// ---- reading: the header ----------------------------------------------------------------------

/// Typed access to the header's members; every problem becomes a ModelFileError.
class HeaderReader {
 public:
  HeaderReader(const json& header, const std::string& path) : header_(header), path_(path) {}

  [[noreturn]] void fail(const std::string& problem) const {
    throw ModelFileError(path_, "invalid header: " + problem);
  }

  const json& member(const json& object, const std::string& key) const {
    const auto it = object.find(key);
    if (it == object.end()) fail("'" + key + "' is missing");
    return *it;
  }
  std::uint64_t count(const json& object, const std::string& key) const {
    const json& node = member(object, key);
    if (!node.is_number_unsigned()) fail("'" + key + "' must be a non-negative integer");
    return node.get<std::uint64_t>();
  }
  std::string text(const json& object, const std::string& key) const {
    const json& node = member(object, key);
    if (!node.is_string()) fail("'" + key + "' must be a string");
    return node.get<std::string>();
  }
  double number(const json& object, const std::string& key) const {
    const json& node = member(object, key);
    if (!node.is_number()) fail("'" + key + "' must be a number");
    return node.get<double>();
  }
  const json& root() const { return header_; }
  const std::string& path() const { return path_; }

 private:
  const json& header_;
  const std::string& path_;
};

json parse_header(std::string_view bytes, std::uint64_t header_length, const std::string& path) {
  const std::string_view text = bytes.substr(kHeaderOffset, header_length);
  json header;
  try {
    header = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {  // a syntax error, or a number too large for a double
    throw ModelFileError(path, std::string("invalid header JSON: ") + e.what());
  }
  if (!header.is_object()) throw ModelFileError(path, "invalid header: not a JSON object");
  return header;
}

void check_identity(const HeaderReader& h, std::uint32_t version) {
  if (h.text(h.root(), "format") != kFormatName) h.fail("'format' must be \"" + std::string(kFormatName) + "\"");
  if (h.count(h.root(), "version") != version)
    h.fail("'version' differs from the format version of the preamble");
  h.text(h.root(), "library_version");
  h.text(h.root(), "created");
}

Config read_config(const HeaderReader& h, std::uint32_t version) {
  const json& node = h.member(h.root(), "config");
  if (!node.is_object()) h.fail("'config' must be an object");
  try {
    // Version 1 knew only the paper's method: the fields it lacks take the paper preset's
    // values (kNN, chi-squared, no shape features), not today's defaults.
    const Config base = version < 2 ? preset_config("paper") : Config{};
    Config config = config_from_json(node.dump(), "invalid config in the header", base);
    // Whether the writer knew no `section`.`key` (it came later): such a key must not take
    // today's default, or the model would misreport how it was trained.
    auto lacks = [&](const char* section, const char* key) {
      const auto s = node.find(section);
      return s == node.end() || (s->is_object() && !s->contains(key));
    };
    // Writers before whitening.epsilon existed whitened exactly (epsilon 0).
    if (lacks("whitening", "epsilon")) config.whitening.epsilon = 0.0;
    // Versions before 3 had no recall and no upright shape features: they stay off, whatever
    // today's defaults.
    if (version < 3) config.classifier.recall = 0.0, config.shape.upright = false;
    // Files of writers before shape.cell_shapes existed (every version 1 and 2 file, and the
    // earlier version 3 ones) have no such features.
    if (lacks("shape", "cell_shapes")) config.shape.cell_shapes = false;
    // Writers before classifier.grid_copies or cut_copies existed fitted the linear classifier
    // without such copies.
    if (lacks("classifier", "grid_copies")) config.classifier.grid_copies = 1;
    if (lacks("classifier", "cut_copies")) config.classifier.cut_copies = 0;
    return config;
  } catch (const ConfigError& e) {
    throw ModelFileError(h.path(), e.what());
  }
}

std::vector<std::string> read_classes(const HeaderReader& h) {
  const json& node = h.member(h.root(), "classes");
  if (!node.is_array()) h.fail("'classes' must be an array of names");
  std::vector<std::string> names;
  for (const json& name : node) {
    if (!name.is_string()) h.fail("'classes' must be an array of names");
    names.push_back(name.get<std::string>());
  }
  return names;
}

Section read_section_entry(const HeaderReader& h, const json& entry) {
  if (!entry.is_object()) h.fail("every entry of 'sections' must be an object");
  Section s;
  s.name = h.text(entry, "name");
  const std::string dtype = h.text(entry, "dtype");
  if (dtype != dtype_name(DType::F32) && dtype != dtype_name(DType::I32))
    h.fail("section '" + s.name + "' has unknown dtype '" + dtype + "'");
  s.dtype = dtype == dtype_name(DType::F32) ? DType::F32 : DType::I32;
  s.rows = h.count(entry, "rows");
  s.cols = h.count(entry, "cols");
  s.offset = h.count(entry, "offset");
  s.bytes = h.count(entry, "bytes");
  if (s.rows == 0 || s.cols == 0) h.fail("section '" + s.name + "' is empty");
  const std::uint64_t max_elements = std::numeric_limits<std::uint64_t>::max() / kElementBytes;
  if (s.rows > max_elements / s.cols || s.bytes != s.rows * s.cols * kElementBytes)
    h.fail("section '" + s.name + "' size does not match its rows and columns");
  return s;
}

/// The section table: entries contiguous from offset 0 in order, exactly filling the
/// `data_bytes` between header and checksum.
std::map<std::string, Section> read_sections(const HeaderReader& h, std::uint64_t data_bytes, std::uint64_t data_offset,
                                             std::size_t file_size) {
  const json& node = h.member(h.root(), "sections");
  if (!node.is_array()) h.fail("'sections' must be an array");
  std::map<std::string, Section> sections;
  std::uint64_t end = 0;
  for (const json& entry : node) {
    Section s = read_section_entry(h, entry);
    if (s.offset != end)
      h.fail("section '" + s.name + "' starts at " + std::to_string(s.offset) + ", expected " + std::to_string(end));
    if (s.bytes > data_bytes - end)
      throw ModelFileError(h.path(), truncated(data_offset + end + s.bytes + kCrcBytes, file_size));
    end += s.bytes;
    const std::string name = s.name;
    if (!sections.emplace(name, std::move(s)).second) h.fail("section '" + name + "' appears twice");
  }
  if (end != data_bytes) h.fail(std::to_string(data_bytes - end) + " unexpected bytes after the last section");
  return sections;
}

void check_declared_dims(const HeaderReader& h, const Model& m) {
  if (h.count(h.root(), "whitened_dim") != static_cast<std::uint64_t>(m.whitening.output_dim()))
    h.fail("'whitened_dim' differs from the whitening transform");
  if (h.count(h.root(), "words") != static_cast<std::uint64_t>(m.codebook.rows()))
    h.fail("'words' differs from the code book");
  if (h.count(h.root(), "training_signatures") != static_cast<std::uint64_t>(m.signatures.rows()))
    h.fail("'training_signatures' differs from the signatures section");
}

Model decode_model(std::string_view bytes, std::uint64_t header_length, const std::string& path) {
  const json header = parse_header(bytes, header_length, path);
  const HeaderReader h(header, path);
  const auto version = read_le<std::uint32_t>(bytes, kVersionOffset);
  check_identity(h, version);
  Model model;
  model.config = read_config(h, version);
  model.class_names = read_classes(h);
  model.threshold = h.number(header, "threshold");
  if (version >= 3) model.recall_distance = h.number(header, "recall_distance");  // checked with the model
  if (const auto it = header.find("background"); it != header.end()) {  // absent: none
    if (!it->is_boolean()) h.fail("'background' must be true or false");
    model.background = it->get<bool>();
  }
  const std::uint64_t data_offset = kHeaderOffset + header_length;
  const std::uint64_t data_bytes = bytes.size() - kCrcBytes - data_offset;
  const auto sections = read_sections(h, data_bytes, data_offset, bytes.size());
  model.gaussians.resize(model.class_names.size());  // bounded: each name took header bytes
  SectionReader reader(bytes.substr(data_offset, data_bytes), sections, path);
  for_each_section(model, reader);
  reader.check_all_used();
  check_declared_dims(h, model);
  if (const std::string problem = find_inconsistency(model); !problem.empty())
    throw ModelFileError(path, "inconsistent model: " + problem);
  return model;
}

}  // namespace

void save_model(const Model& model, const std::string& path) {
  model.config.validate();
  if (const std::string problem = find_inconsistency(model); !problem.empty())
    throw InputError("cannot save the model to " + path + ": " + problem);
  detail::write_file_atomically(path, encode_model(model), "model file");
}

std::string save_model_to_memory(const Model& model) {
  model.config.validate();
  if (const std::string problem = find_inconsistency(model); !problem.empty())
    throw InputError("cannot save the model: " + problem);
  return encode_model(model);
}

Model load_model(const std::string& path) { return load_model_from_memory(read_model_bytes(path), path); }

Model load_model_from_memory(std::string_view bytes, const std::string& name) {
  const std::uint64_t header_length = check_preamble(bytes, name);
  check_crc(bytes, header_length, name);  // before the header is trusted (docs/model-format.md)
  return decode_model(bytes, header_length, name);
}

}  // namespace ironbag
