// The model file (docs/model-format.md): bit-exact round trip, a layout another tool can read,
// every corruption / truncation / version problem detected, and atomic replacement.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "ironbag/bag/shape.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/core/version.hpp"
#include "ironbag/classify/model_file.hpp"
#include "support/paths.hpp"

namespace ironbag {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::TempDir;

constexpr std::size_t kHeaderOffset = 20;  // magic 8 + version 4 + header length 8
constexpr std::size_t kCrcBytes = 4;

// ---- an independent reader of the documented layout -------------------------------------------

/// Bitwise CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320), as zlib computes it.
std::uint32_t reference_crc32(const std::string& bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const char ch : bytes) {
    crc ^= static_cast<unsigned char>(ch);
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

template <class U>
U get_le(const std::string& bytes, std::size_t offset) {
  U value = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i)
    value |= static_cast<U>(static_cast<unsigned char>(bytes[offset + i])) << (8 * i);
  return value;
}

template <class U>
void put_le(std::string& bytes, std::size_t offset, U value) {
  for (std::size_t i = 0; i < sizeof(U); ++i) bytes[offset + i] = static_cast<char>((value >> (8 * i)) & 0xFF);
}

template <class U>
std::string le_bytes(U value) {
  std::string out(sizeof(U), '\0');
  put_le(out, 0, value);
  return out;
}

/// A model file taken apart: version, header, data area (between header and checksum).
struct Parts {
  std::uint32_t version = 0;
  json header;
  std::string header_text, data;
};

Parts split(const std::string& bytes) {
  Parts p;
  p.version = get_le<std::uint32_t>(bytes, 8);
  const auto header_length = get_le<std::uint64_t>(bytes, 12);
  p.header_text = bytes.substr(kHeaderOffset, header_length);
  p.header = json::parse(p.header_text);
  p.data = bytes.substr(kHeaderOffset + header_length, bytes.size() - kHeaderOffset - header_length - kCrcBytes);
  return p;
}

/// Recomputes the checksum of `bytes` (everything before the last four bytes).
void reseal(std::string& bytes) {
  put_le(bytes, bytes.size() - kCrcBytes, reference_crc32(bytes.substr(0, bytes.size() - kCrcBytes)));
}

/// A valid-looking file from its parts: preamble, header text, data, correct checksum.
std::string assemble(std::uint32_t version, const std::string& header_text, const std::string& data) {
  std::string bytes = "IRONBAGM" + le_bytes(version) + le_bytes<std::uint64_t>(header_text.size()) + header_text +
                      data + std::string(kCrcBytes, '\0');
  reseal(bytes);
  return bytes;
}

std::string assemble(const Parts& p) { return assemble(p.version, p.header.dump(2), p.data); }

json& section_entry(json& header, const std::string& name) {
  for (json& s : header["sections"])
    if (s["name"] == name) return s;
  throw std::runtime_error("no section " + name);
}

const json& section_entry(const json& header, const std::string& name) {
  for (const json& s : header.at("sections"))
    if (s.at("name") == name) return s;
  throw std::runtime_error("no section " + name);
}

// ---- a small hand-built model -------------------------------------------------------------------

RowMatrixf random_matrix(std::mt19937& rng, Eigen::Index rows, Eigen::Index cols) {
  std::normal_distribution<float> normal(0.0f, 1.0f);
  RowMatrixf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  return m;
}

VectorXf random_vector(std::mt19937& rng, Eigen::Index n) { return random_matrix(rng, n, 1).col(0); }

constexpr int kClasses = 3, kWords = 4, kWhitened = 5, kSignatures = 9;

/// 3 classes, IRON descriptor 2*1*3 = 6 values, 5 whitened dims, 4 words, 9 signatures; with
/// the default method's linear classifier and rejection table, or (preset "paper") without.
Model small_model(unsigned seed, const std::string& preset = "default", bool upright = true) {
  std::mt19937 rng(seed);
  Model m;
  m.config = preset_config(preset);
  m.config.shape.upright = m.config.shape.upright && upright;  // off: a model of version 2
  m.config.shape.cell_shapes = m.config.shape.cell_shapes && upright;
  m.config.iron.distance_bins = 1;
  m.config.iron.angle_bins = 3;
  m.config.codebook.words = kWords;
  m.config.ndt.cell_size_m = 0.1 / 3.0;
  m.config.seed = 0xDEADBEEFCAFEF00Dull;
  m.class_names = {"human", "chaise-\xC3\xA9", "table"};  // UTF-8 survives
  m.whitening.mean = random_vector(rng, m.config.iron.dimension());
  m.whitening.transform = random_matrix(rng, m.config.iron.dimension(), kWhitened);
  m.codebook = random_matrix(rng, kWords, kWhitened);
  m.signatures = random_matrix(rng, kSignatures, kWords);
  for (int i = 0; i < kSignatures; ++i) m.labels.push_back((i * 2 + 1) % kClasses);
  for (int c = 0; c < kClasses; ++c)
    m.gaussians.push_back({random_vector(rng, kWords), random_matrix(rng, kWords, kWords)});
  m.threshold = 16.266236196238129 + seed;  // ~ chi-squared(3) at 0.999
  if (m.config.uses_linear()) {
    const Eigen::Index f = kWords + ShapeFeatures::size(m.config.shape);
    m.scaler.mean = random_vector(rng, f);
    m.scaler.scale = random_vector(rng, f);
    m.linear.weights = random_matrix(rng, kClasses, f);
    m.linear.bias = random_vector(rng, kClasses);
  }
  if (m.config.uses_neighbour_rejection()) m.rejection_quantiles = random_vector(rng, 101);
  if (m.config.uses_linear() && m.config.classifier.recall > 0) m.recall_distance = 0.0123 * (1 + seed);
  return m;
}

template <class A, class B>
void expect_bit_equal(const A& a, const B& b, const std::string& what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  ASSERT_EQ(a.cols(), b.cols()) << what;
  if (a.size() == 0) return;  // an empty matrix may have no storage: memcmp of null is undefined
  EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(float) * static_cast<std::size_t>(a.size())), 0) << what;
}

void expect_same_model(const Model& a, const Model& b) {
  EXPECT_EQ(config_to_json(a.config), config_to_json(b.config));
  EXPECT_EQ(a.class_names, b.class_names);
  EXPECT_EQ(std::memcmp(&a.threshold, &b.threshold, sizeof a.threshold), 0);
  EXPECT_EQ(std::memcmp(&a.recall_distance, &b.recall_distance, sizeof a.recall_distance), 0);
  expect_bit_equal(a.whitening.mean, b.whitening.mean, "whitening.mean");
  expect_bit_equal(a.whitening.transform, b.whitening.transform, "whitening.transform");
  expect_bit_equal(a.codebook, b.codebook, "codebook");
  expect_bit_equal(a.signatures, b.signatures, "signatures");
  EXPECT_EQ(a.labels, b.labels);
  ASSERT_EQ(a.gaussians.size(), b.gaussians.size());
  for (std::size_t c = 0; c < a.gaussians.size(); ++c) {
    expect_bit_equal(a.gaussians[c].mean, b.gaussians[c].mean, "gaussian mean " + std::to_string(c));
    expect_bit_equal(a.gaussians[c].inverse_cov, b.gaussians[c].inverse_cov, "gaussian inverse " + std::to_string(c));
  }
  expect_bit_equal(a.scaler.mean, b.scaler.mean, "features.mean");
  expect_bit_equal(a.scaler.scale, b.scaler.scale, "features.scale");
  expect_bit_equal(a.linear.weights, b.linear.weights, "linear.weights");
  expect_bit_equal(a.linear.bias, b.linear.bias, "linear.bias");
  expect_bit_equal(a.rejection_quantiles, b.rejection_quantiles, "rejection.quantiles");
}

/// The ModelFileError message of loading `path`, or a test failure.
std::string load_error(const fs::path& path) {
  try {
    load_model(path.string());
  } catch (const ModelFileError& e) {
    EXPECT_EQ(e.path(), path.string());
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a ModelFileError: " << e.what();
    return {};
  }
  ADD_FAILURE() << "loaded without error";
  return {};
}

std::string load_error_of(const TempDir& dir, const std::string& bytes) {
  const fs::path path = dir / "patched.ibm";
  test::write_file(path, bytes);
  return load_error(path);
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// ---- tests ---------------------------------------------------------------------------------------

TEST(ModelFile, ReferenceCrcIsZlibs) { EXPECT_EQ(reference_crc32("123456789"), 0xCBF43926u); }

TEST(ModelFile, SaveLoadIsBitExact) {
  TempDir dir;
  const Model model = small_model(1);
  const fs::path path = dir / "model.ibm";
  save_model(model, path.string());
  expect_same_model(load_model(path.string()), model);
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"model.ibm"});
}

TEST(ModelFile, LayoutIsSelfDescribing) {
  TempDir dir;
  const Model model = small_model(2);
  const fs::path path = dir / "model.ibm";
  save_model(model, path.string());
  const std::string bytes = test::read_file(path);

  ASSERT_GT(bytes.size(), kHeaderOffset + kCrcBytes);
  EXPECT_EQ(bytes.substr(0, 8), "IRONBAGM");
  EXPECT_EQ(get_le<std::uint32_t>(bytes, bytes.size() - kCrcBytes),
            reference_crc32(bytes.substr(0, bytes.size() - kCrcBytes)));
  const Parts p = split(bytes);
  EXPECT_EQ(p.version, 3u);
  const json& h = p.header;
  EXPECT_EQ(h["format"], "ironbag-model");
  EXPECT_EQ(h["version"], 3);
  EXPECT_EQ(h["library_version"], ironbag::version());
  EXPECT_TRUE(std::regex_match(h["created"].get<std::string>(), std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")))
      << h["created"];
  EXPECT_EQ(h["config"], json::parse(config_to_json(model.config)));
  EXPECT_EQ(h["classes"].get<std::vector<std::string>>(), model.class_names);
  EXPECT_EQ(h["threshold"].get<double>(), model.threshold);
  EXPECT_EQ(h["recall_distance"].get<double>(), model.recall_distance);
  EXPECT_EQ(h["whitened_dim"], kWhitened);
  EXPECT_EQ(h["words"], kWords);
  EXPECT_EQ(h["training_signatures"], kSignatures);

  const std::vector<std::string> expected_names = {"whitening.mean",
                                                   "whitening.transform",
                                                   "codebook",
                                                   "signatures",
                                                   "labels",
                                                   "gaussian.0.mean",
                                                   "gaussian.0.inverse_cov",
                                                   "gaussian.1.mean",
                                                   "gaussian.1.inverse_cov",
                                                   "gaussian.2.mean",
                                                   "gaussian.2.inverse_cov",
                                                   "features.mean",
                                                   "features.scale",
                                                   "linear.weights",
                                                   "linear.bias",
                                                   "rejection.quantiles"};
  std::vector<std::string> names;
  std::uint64_t end = 0;
  for (const json& s : h["sections"]) {
    names.push_back(s["name"].get<std::string>());
    EXPECT_EQ(s["offset"].get<std::uint64_t>(), end) << s;
    EXPECT_EQ(s["bytes"].get<std::uint64_t>(), 4 * s["rows"].get<std::uint64_t>() * s["cols"].get<std::uint64_t>());
    EXPECT_EQ(s["dtype"], s["name"] == "labels" ? "i32" : "f32");
    end += s["bytes"].get<std::uint64_t>();
  }
  EXPECT_EQ(names, expected_names);
  EXPECT_EQ(end, p.data.size());

  // Read two sections as another tool would: offset, rows, cols, little-endian elements.
  const auto read_floats = [&](const std::string& name) {
    const json& e = section_entry(p.header, name);
    RowMatrixf m(e["rows"].get<Eigen::Index>(), e["cols"].get<Eigen::Index>());
    for (Eigen::Index i = 0; i < m.size(); ++i) {
      const auto raw = get_le<std::uint32_t>(p.data, e["offset"].get<std::size_t>() + 4 * static_cast<std::size_t>(i));
      std::memcpy(m.data() + i, &raw, sizeof raw);
    }
    return m;
  };
  expect_bit_equal(read_floats("codebook"), model.codebook, "codebook");
  expect_bit_equal(read_floats("gaussian.2.inverse_cov"), model.gaussians[2].inverse_cov, "gaussian.2.inverse_cov");
  expect_bit_equal(read_floats("linear.weights"), model.linear.weights, "linear.weights");
  const json& labels = section_entry(h, "labels");
  for (int i = 0; i < kSignatures; ++i)
    EXPECT_EQ(static_cast<int>(get_le<std::uint32_t>(p.data, labels["offset"].get<std::size_t>() + 4 * i)),
              model.labels[i]);
}

TEST(ModelFile, EveryFlippedByteIsDetected) {
  TempDir dir;
  const fs::path path = dir / "model.ibm";
  save_model(small_model(3), path.string());
  const std::string good = test::read_file(path);
  ASSERT_LT(good.size(), 10000u) << "keep the model small: every byte is tried";
  const fs::path patched = dir / "flipped.ibm";
  test::write_file(patched, good);
  // Patched in place: rewriting a whole file thousands of times is slow on ext4 (a truncating
  // rewrite forces a flush).
  std::fstream file(patched, std::ios::in | std::ios::out | std::ios::binary);
  const auto put_byte = [&](std::size_t i, char value) {
    file.seekp(static_cast<std::streamoff>(i));
    file.put(value);
    file.flush();
    ASSERT_TRUE(file.good());
  };
  int detected = 0;
  for (std::size_t i = 0; i < good.size(); ++i) {
    for (const unsigned char mask : {0x01, 0x80, 0xFF}) {
      put_byte(i, static_cast<char>(static_cast<unsigned char>(good[i]) ^ mask));
      try {
        load_model(patched.string());
        ADD_FAILURE() << "byte " << i << " ^ " << int(mask) << " not detected";
      } catch (const ModelFileError& e) {
        ++detected;
        if (i >= kHeaderOffset && !contains(e.what(), "truncated")) {
          // Past the preamble a flip is the checksum's to catch.
          EXPECT_TRUE(contains(e.what(), "checksum mismatch: the file is corrupt")) << i << ": " << e.what();
        }
      }
    }
    put_byte(i, good[i]);
  }
  EXPECT_EQ(test::read_file(patched), good);
  EXPECT_EQ(detected, static_cast<int>(3 * good.size()));
  expect_same_model(load_model(path.string()), small_model(3));  // the original still loads
}

TEST(ModelFile, TruncationIsDetected) {
  TempDir dir;
  const fs::path path = dir / "model.ibm";
  save_model(small_model(4), path.string());
  const std::string good = test::read_file(path);
  const std::size_t header_end = kHeaderOffset + split(good).header_text.size();
  for (const std::size_t cut : {std::size_t{0}, std::size_t{5}, std::size_t{8}, std::size_t{19}, std::size_t{23}}) {
    EXPECT_TRUE(contains(load_error_of(dir, good.substr(0, cut)), "too short")) << cut;
  }
  for (const std::size_t cut : {std::size_t{24}, std::size_t{100}, header_end - 1, header_end + 3}) {
    const std::string message = load_error_of(dir, good.substr(0, cut));
    EXPECT_TRUE(contains(message, "truncated: expected ")) << cut << ": " << message;
    EXPECT_TRUE(contains(message, "found " + std::to_string(cut))) << cut << ": " << message;
  }
  // Cut inside the sections or the checksum: the header says how long the file should be.
  for (const std::size_t cut : {header_end + 4, header_end + 50, good.size() - 5, good.size() - 4, good.size() - 1}) {
    EXPECT_TRUE(contains(load_error_of(dir, good.substr(0, cut)),
                         "truncated: expected " + std::to_string(good.size()) + " bytes, found " + std::to_string(cut)))
        << cut;
  }
}

TEST(ModelFile, FutureVersionAsksForAnUpgrade) {
  TempDir dir;
  const fs::path path = dir / "model.ibm";
  save_model(small_model(5), path.string());
  std::string bytes = test::read_file(path);
  put_le<std::uint32_t>(bytes, 8, 4);
  reseal(bytes);
  EXPECT_TRUE(contains(load_error_of(dir, bytes),
                       "model format version 4 is newer than this ironbag supports (3); upgrade ironbag"));
  put_le<std::uint32_t>(bytes, 8, 0);
  reseal(bytes);
  EXPECT_TRUE(contains(load_error_of(dir, bytes), "unknown model format version 0"));
}

// `model` as a writer that did not know `section`.`key` yet saved it (the key missing from the
// header's config), loaded again.
Model loaded_without_key(const TempDir& dir, const Model& model, const std::string& section, const std::string& key) {
  const fs::path path = dir / "with-key.ibm";
  save_model(model, path.string());
  Parts p = split(test::read_file(path));
  p.header["config"][section].erase(key);
  const fs::path old_path = dir / "without-key.ibm";
  test::write_file(old_path, assemble(p));
  return load_model(old_path.string());
}

TEST(ModelFile, ModelsWrittenBeforeWhiteningEpsilonReadAsExactWhitening) {
  // Files written before whitening.epsilon existed were whitened exactly; the loader must not
  // give them today's default, while a file that names the value keeps it.
  TempDir dir;
  Model model = small_model(6);
  model.config.whitening.epsilon = 0.75;
  const fs::path path = dir / "model.ibm";
  save_model(model, path.string());
  ASSERT_EQ(split(test::read_file(path)).header["config"]["whitening"]["epsilon"], 0.75);
  EXPECT_EQ(load_model(path.string()).config.whitening.epsilon, 0.75);

  const Model old = loaded_without_key(dir, model, "whitening", "epsilon");
  EXPECT_EQ(old.config.whitening.epsilon, 0.0);
  Model expected = model;
  expected.config.whitening.epsilon = 0.0;
  expect_same_model(old, expected);
  ASSERT_NE(Config{}.whitening.epsilon, 0.0);  // the case above differs from the default
}

TEST(ModelFile, AVersion3FileWithoutCellShapesLoadsWithoutThem) {
  TempDir dir;
  Model model = small_model(9);
  model.config.shape.cell_shapes = false;  // as a writer before the cell shapes trained it
  const Eigen::Index f = kWords + ShapeFeatures::size(model.config.shape);
  model.scaler.mean = model.scaler.mean.head(f).eval();
  model.scaler.scale = model.scaler.scale.head(f).eval();
  model.linear.weights = model.linear.weights.leftCols(f).eval();
  // That writer's header had no cell_shapes key: today's default (on) must not be taken.
  ASSERT_TRUE(Config{}.shape.cell_shapes);
  expect_same_model(loaded_without_key(dir, model, "shape", "cell_shapes"), model);
}

// Writers before classifier.grid_copies and cut_copies existed fitted the linear classifier on the
// clouds alone: a file without either key loads as such, whatever today's defaults.
TEST(ModelFile, AFileWithoutACopyKeyLoadsAsFittedWithoutThoseCopies) {
  TempDir dir;
  Model model = small_model(9);
  model.config.classifier.grid_copies = 3;
  model.config.classifier.cut_copies = 2;
  const fs::path path = dir / "model.ibm";
  save_model(model, path.string());
  expect_same_model(load_model(path.string()), model);
  Model no_grid = model, no_cut = model;
  no_grid.config.classifier.grid_copies = 1;
  no_cut.config.classifier.cut_copies = 0;
  expect_same_model(loaded_without_key(dir, model, "classifier", "grid_copies"), no_grid);
  expect_same_model(loaded_without_key(dir, model, "classifier", "cut_copies"), no_cut);
}

TEST(ModelFile, RecallDistanceRoundTripsAndOlderVersionsLoadWithoutRecall) {
  TempDir dir;
  Model model = small_model(9, "default", false);  // version 2 had no upright shape features
  model.config.classifier.recall = 0.05;
  model.recall_distance = 0.0421;
  const fs::path path = dir / "model.ibm";
  save_model(model, path.string());
  expect_same_model(load_model(path.string()), model);
  // The same file as version 2 wrote it (no recall distance): recall is off, whatever the
  // config's key says or today's default is.
  Parts p = split(test::read_file(path));
  p.version = 2;
  p.header["version"] = 2;
  p.header.erase("recall_distance");
  const fs::path old_path = dir / "v2.ibm";
  test::write_file(old_path, assemble(p));
  const Model old = load_model(old_path.string());
  EXPECT_FALSE(old.config.shape.upright);
  EXPECT_FALSE(old.config.shape.cell_shapes);
  EXPECT_EQ(old.recall_distance, 0.0);
  EXPECT_EQ(old.config.classifier.recall, 0.0);
  Model expected = model;
  expected.config.classifier.recall = 0.0;
  expected.recall_distance = 0.0;
  expect_same_model(old, expected);
}

TEST(ModelFile, NotAModel) {
  TempDir dir;
  EXPECT_TRUE(contains(load_error_of(dir, "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"),
                       "not an ironbag model"));
  EXPECT_TRUE(contains(load_error(dir / "missing.ibm"), "cannot open: No such file or directory"));
  EXPECT_TRUE(contains(load_error(dir.path()), "not a regular file"));
}

TEST(ModelFile, HostileHeadersNeverEscapeAsOtherErrors) {
  TempDir dir;
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  for (const std::string& header : {std::string(R"({"threshold": 1e999})"), deep, std::string("\xFF\xFE"),
                                    std::string(R"({"sections": [{"offset": 18446744073709551615, "bytes": 9}]})")}) {
    std::string bytes = assemble(1, header, "");
    EXPECT_TRUE(contains(load_error_of(dir, bytes), "invalid header")) << header.substr(0, 40);
    bytes[bytes.size() - 1] ^= 0x5A;  // now the checksum fails first
    EXPECT_TRUE(contains(load_error_of(dir, bytes), "checksum mismatch")) << header.substr(0, 40);
  }
}

/// Files with a correct checksum whose header or data lie.
TEST(ModelFile, ResealedButInconsistentFilesAreRejected) {
  TempDir dir;
  const fs::path path = dir / "model.ibm";
  save_model(small_model(6), path.string());
  const Parts good = split(test::read_file(path));
  ASSERT_NO_THROW(load_model(path.string()));

  struct Case {
    std::string what, expected;
    std::function<void(Parts&)> spoil;
  };
  const std::vector<Case> cases = {
      {"header not JSON", "invalid header JSON", [](Parts& p) { p.header_text = "{\"format\": "; }},
      {"header an array", "not a JSON object", [](Parts& p) { p.header_text = "[1]"; }},
      {"wrong format name", "'format'", [](Parts& p) { p.header["format"] = "other"; }},
      {"header version differs", "'version'", [](Parts& p) { p.header["version"] = 1; }},
      {"threshold missing", "'threshold' is missing", [](Parts& p) { p.header.erase("threshold"); }},
      {"threshold a string", "'threshold' must be a number", [](Parts& p) { p.header["threshold"] = "16"; }},
      {"recall distance missing", "'recall_distance' is missing", [](Parts& p) { p.header.erase("recall_distance"); }},
      {"recall distance negative", "the recall distance must be finite and >= 0",
       [](Parts& p) { p.header["recall_distance"] = -0.5; }},
      {"recall distance without recall", "a recall distance needs",
       [](Parts& p) {
         p.header["recall_distance"] = 0.5;
         p.header["config"]["classifier"]["recall"] = 0.0;
       }},
      {"background not a boolean", "'background' must be true or false",
       [](Parts& p) { p.header["background"] = "yes"; }},
      {"background without its row", "one for the background", [](Parts& p) { p.header["background"] = true; }},
      {"config invalid", "ndt.cell_size_m must be > 0",
       [](Parts& p) { p.header["config"]["ndt"]["cell_size_m"] = -1; }},
      {"config unknown key", "unknown key 'iron.radius'", [](Parts& p) { p.header["config"]["iron"]["radius"] = 1; }},
      {"config changes the descriptor length", "IRON descriptor length",
       [](Parts& p) { p.header["config"]["iron"]["angle_bins"] = 4; }},
      {"classes not strings", "'classes'",
       [](Parts& p) {
         p.header["classes"] = {1, 2, 3};
       }},
      {"duplicate class names", "distinct",
       [](Parts& p) {
         p.header["classes"] = {"a", "a", "b"};
       }},
      {"one class fewer", "unexpected section 'gaussian.2.",
       [](Parts& p) {
         p.header["classes"] = {"a", "b"};
       }},
      {"whitened_dim wrong", "'whitened_dim'", [](Parts& p) { p.header["whitened_dim"] = 4; }},
      {"words wrong", "'words'", [](Parts& p) { p.header["words"] = 5; }},
      {"rows do not match bytes", "size does not match",
       [](Parts& p) { section_entry(p.header, "codebook")["rows"] = 5; }},
      {"rows and bytes grown together", "truncated",
       [](Parts& p) {
         json& s = p.header["sections"].back();  // rejection.quantiles, 101 x 1
         s["rows"] = 1000;
         s["bytes"] = 1000 * 4;
       }},
      {"huge section", "truncated",
       [](Parts& p) {
         json& s = p.header["sections"].back();
         s["rows"] = std::uint64_t{1} << 28;
         s["cols"] = std::uint64_t{1} << 30;
         s["bytes"] = std::uint64_t{1} << 60;
       }},
      {"overflowing section size", "size does not match",
       [](Parts& p) {
         json& s = section_entry(p.header, "codebook");
         s["rows"] = std::uint64_t{1} << 62;
         s["cols"] = 8;
         s["bytes"] = 0;
       }},
      {"offset beyond the data", "starts at",
       [](Parts& p) { section_entry(p.header, "signatures")["offset"] = std::uint64_t{1} << 40; }},
      {"negative offset", "'offset' must be a non-negative integer",
       [](Parts& p) { section_entry(p.header, "labels")["offset"] = -4; }},
      {"wrong dtype", "must have dtype f32", [](Parts& p) { section_entry(p.header, "codebook")["dtype"] = "i32"; }},
      {"unknown dtype", "unknown dtype 'f64'", [](Parts& p) { section_entry(p.header, "codebook")["dtype"] = "f64"; }},
      {"section renamed", "section 'codebook' is missing",
       [](Parts& p) { section_entry(p.header, "codebook")["name"] = "code_book"; }},
      {"section listed twice", "appears twice",
       [](Parts& p) { section_entry(p.header, "labels")["name"] = "signatures"; }},
      {"empty section", "is empty",
       [](Parts& p) {
         json& s = section_entry(p.header, "labels");
         s["rows"] = 0;
         s["bytes"] = 0;
       }},
      {"trailing bytes", "unexpected bytes after the last section", [](Parts& p) { p.data += "12345678"; }},
      {"label out of range", "label 3 is not a class index",
       [](Parts& p) {
         const std::size_t offset = section_entry(p.header, "labels")["offset"];
         put_le<std::uint32_t>(p.data, offset + 4, 3);
       }},
      {"negative label", "label -1 is not a class index",
       [](Parts& p) {
         const std::size_t offset = section_entry(p.header, "labels")["offset"];
         put_le<std::uint32_t>(p.data, offset, 0xFFFFFFFFu);
       }},
      {"linear classifier missing", "section 'linear.weights' is missing",
       [](Parts& p) { section_entry(p.header, "linear.weights")["name"] = "linear.w"; }},
      {"linear weights of another size", "one row of weights and one bias per class",
       [](Parts& p) {
         json& s = section_entry(p.header, "linear.weights");
         s["rows"] = 1;
         s["cols"] = 3 * s["cols"].get<int>();
       }},
      {"config without the linear classifier", "unexpected section 'features.mean'",
       [](Parts& p) { p.header["config"]["classifier"]["method"] = "knn"; }},
      {"NaN in the code book", "NaN",
       [](Parts& p) {
         const std::size_t offset = section_entry(p.header, "codebook")["offset"];
         put_le<std::uint32_t>(p.data, offset + 8, 0x7FC00000u);
       }},
  };
  for (const Case& c : cases) {
    Parts p = good;
    c.spoil(p);
    const bool header_replaced = p.header_text != good.header_text;
    const std::string bytes = header_replaced ? assemble(p.version, p.header_text, p.data) : assemble(p);
    const std::string message = load_error_of(dir, bytes);
    EXPECT_TRUE(contains(message, c.expected)) << c.what << ": " << message;
  }
  // The untouched parts reassemble into a loadable model (the cases above fail for their reason).
  test::write_file(dir / "again.ibm", assemble(good));
  expect_same_model(load_model((dir / "again.ibm").string()), small_model(6));
}

TEST(ModelFile, SaveRejectsInconsistentModels) {
  TempDir dir;
  const fs::path path = dir / "model.ibm";
  const std::vector<std::pair<std::string, std::function<void(Model&)>>> cases = {
      {"label out of range", [](Model& m) { m.labels[2] = kClasses; }},
      {"one label missing", [](Model& m) { m.labels.pop_back(); }},
      {"a gaussian missing", [](Model& m) { m.gaussians.pop_back(); }},
      {"gaussian of the wrong size", [](Model& m) { m.gaussians[1].mean.resize(kWords + 1); }},
      {"code book of the wrong width", [](Model& m) { m.codebook.conservativeResize(kWords, kWhitened - 1); }},
      {"signatures of the wrong width", [](Model& m) { m.signatures.conservativeResize(kSignatures, kWords + 1); }},
      {"mean not the descriptor length", [](Model& m) { m.config.iron.angle_bins = 4; }},
      {"a NaN", [](Model& m) { m.whitening.transform(1, 1) = std::numeric_limits<float>::quiet_NaN(); }},
      {"infinite threshold", [](Model& m) { m.threshold = std::numeric_limits<double>::infinity(); }},
      {"NaN recall distance", [](Model& m) { m.recall_distance = std::numeric_limits<double>::quiet_NaN(); }},
      {"recall distance without recall",
       [](Model& m) {
         m.config.classifier.recall = 0.0;
         m.recall_distance = 0.01;
       }},
      {"duplicate class names", [](Model& m) { m.class_names[2] = m.class_names[0]; }},
      {"no classes", [](Model& m) { m.class_names.clear(); }},
      {"one word",
       [](Model& m) {
         m.codebook.conservativeResize(1, kWhitened);
         m.signatures.conservativeResize(kSignatures, 1);
         for (ClassGaussian& g : m.gaussians) {
           g.mean.conservativeResize(1);
           g.inverse_cov.conservativeResize(1, 1);
         }
       }},
  };
  for (const auto& [what, spoil] : cases) {
    Model m = small_model(7);
    spoil(m);
    EXPECT_THROW(save_model(m, path.string()), InputError) << what;
    EXPECT_TRUE(entries(dir.path()).empty()) << what;
  }
  Model bad_config = small_model(7);
  bad_config.config.knn.neighbours = 0;
  EXPECT_THROW(save_model(bad_config, path.string()), ConfigError);
  EXPECT_TRUE(entries(dir.path()).empty());
}

TEST(ModelFile, SavingReplacesTheOldModelAndLeavesNoTemporaryFile) {
  TempDir dir;
  const fs::path path = dir / "model.ibm";
  save_model(small_model(8), path.string());
  save_model(small_model(9), path.string());
  expect_same_model(load_model(path.string()), small_model(9));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"model.ibm"});
}

/// Lowers the file size limit for the current process (works as root too) and ignores the
/// SIGXFSZ that writing past it raises, so write() fails with EFBIG instead.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved_);
    previous_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limit = saved_;
    limit.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, previous_handler_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;

 private:
  rlimit saved_{};
  void (*previous_handler_)(int) = nullptr;
};

TEST(ModelFile, FailedWriteLeavesTheOldModelUntouched) {
  TempDir dir;
  const fs::path path = dir / "model.ibm";
  save_model(small_model(10), path.string());
  const std::string before = test::read_file(path);
  std::string message;
  {
    const FileSizeLimit limit(before.size() / 2);  // the new model's write fails halfway
    try {
      save_model(small_model(11), path.string());
    } catch (const IoError& e) {
      message = e.what();
    }
  }
  ASSERT_FALSE(message.empty()) << "the save did not fail";
  EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << message;
  EXPECT_TRUE(contains(message, "File too large")) << message;
  EXPECT_EQ(test::read_file(path), before);
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"model.ibm"});
}

TEST(ModelFile, TargetThatCannotBeReplacedGivesIoError) {
  TempDir dir;
  const fs::path target = dir / "model.ibm";
  fs::create_directory(target);
  test::write_file(target / "keep.txt", "x");
  try {
    save_model(small_model(12), target.string());
    ADD_FAILURE() << "saved over a directory";
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), target.string());
    EXPECT_TRUE(contains(e.what(), "cannot replace the model file: ")) << e.what();
  }
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"model.ibm"});
  EXPECT_EQ(entries(target), std::vector<std::string>{"keep.txt"});

  const fs::path orphan = dir / "no-such-dir" / "model.ibm";
  try {
    save_model(small_model(12), orphan.string());
    ADD_FAILURE() << "saved into a missing directory";
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), orphan.string());
    EXPECT_TRUE(contains(e.what(), "No such file or directory")) << e.what();
  }
}


TEST(ModelFile, PaperMethodModelsHaveNoSectionsOfTheDefaultMethod) {
  TempDir dir;
  const Model model = small_model(7, "paper");
  const fs::path path = dir / "model.ibm";
  save_model(model, path.string());
  const Parts p = split(test::read_file(path));
  EXPECT_EQ(p.header["sections"].size(), 11u);  // whitening, code book, signatures, labels, 3 x 2 Gaussians
  expect_same_model(load_model(path.string()), model);
}

TEST(ModelFile, VersionOneFilesLoadAsThePapersMethod) {
  // A version-1 file knows nothing of the classifier, shape and outlier.method fields: it was
  // trained with the paper's method and must load so, not with today's defaults.
  TempDir dir;
  const Model model = small_model(8, "paper");
  const fs::path path = dir / "model.ibm";
  save_model(model, path.string());
  Parts p = split(test::read_file(path));
  p.version = 1;
  p.header["version"] = 1;
  json& config = p.header["config"];
  config.erase("shape"), config.erase("classifier");
  for (const char* key : {"method", "neighbour_rank", "acceptance"}) config["outlier"].erase(key);
  const fs::path old_path = dir / "v1.ibm";
  test::write_file(old_path, assemble(p));
  const Model old = load_model(old_path.string());
  EXPECT_EQ(old.config.classifier.method, "knn");
  EXPECT_EQ(old.config.outlier.method, "chi_squared");
  EXPECT_FALSE(old.config.shape.enabled);
  expect_same_model(old, model);
  // The same file claiming version 2 takes today's defaults for the missing fields, and then
  // lacks the sections they need.
  p.version = 2;
  p.header["version"] = 2;
  EXPECT_TRUE(contains(load_error_of(dir, assemble(p)), "section 'features.mean' is missing"));
}

}  // namespace
}  // namespace ironbag
