#include "ironbag/sim/sh3f.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <memory>

#include <assimp/IOSystem.hpp>
#include <assimp/MemoryIOWrapper.h>
#include <zip.h>

#include "ironbag/core/error.hpp"

namespace ironbag::sim {
namespace {
constexpr zip_uint64_t kMaxEntryBytes = 1ULL << 30;  // no model file of the package is near 1 GiB
constexpr zip_uint64_t kMaxDeflateRatio = 1032;      // zlib's technical notes

struct ZipCloser {
  void operator()(zip_t* z) const { zip_discard(z); }
};
using ZipHandle = std::unique_ptr<zip_t, ZipCloser>;
struct ZipFileCloser {
  void operator()(zip_file_t* f) const { zip_fclose(f); }
};

ZipHandle open_archive(const std::string& path) {
  int code = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_RDONLY, &code);
  if (z == nullptr) {
    zip_error_t error;
    zip_error_init_with_code(&error, code);
    const std::string message = zip_error_strerror(&error);
    zip_error_fini(&error);
    throw IoError(path, "cannot open the archive: " + message);
  }
  return ZipHandle(z);
}

std::vector<std::uint8_t> read_entry(zip_t* z, zip_uint64_t index, const std::string& archive, const std::string& name) {
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_stat_index(z, index, 0, &st) != 0 || (st.valid & ZIP_STAT_SIZE) == 0)
    throw IoError(archive, "cannot stat entry " + name);
  if (st.size > kMaxEntryBytes)
    throw FormatError(archive, "entry " + name + " says " + std::to_string(st.size) + " bytes, more than the limit of " +
                                   std::to_string(kMaxEntryBytes));
  // The buffer is sized by the entry's declared size: it must fit what its compressed bytes can
  // hold (deflate: at most 1032 bytes per byte; stored: the same size), so that a small archive
  // cannot make it allocate a gigabyte.
  const bool deflated = (st.valid & ZIP_STAT_COMP_METHOD) != 0 && st.comp_method == ZIP_CM_DEFLATE;
  const bool stored = (st.valid & ZIP_STAT_COMP_METHOD) != 0 && st.comp_method == ZIP_CM_STORE;
  if ((st.valid & ZIP_STAT_COMP_SIZE) != 0 && ((deflated && st.size / kMaxDeflateRatio > st.comp_size) ||
                                               (stored && st.size > st.comp_size)))
    throw FormatError(archive, "entry " + name + " says " + std::to_string(st.size) + " bytes, more than its " +
                                   std::to_string(st.comp_size) + " compressed bytes can hold");
  std::unique_ptr<zip_file_t, ZipFileCloser> file(zip_fopen_index(z, index, 0));
  if (!file) throw IoError(archive, "cannot open entry " + name + ": " + zip_strerror(z));
  std::vector<std::uint8_t> bytes(st.size);
  zip_uint64_t done = 0;
  while (done < st.size) {
    const zip_int64_t got = zip_fread(file.get(), bytes.data() + done, st.size - done);
    if (got <= 0) throw FormatError(archive, "entry " + name + " is truncated or corrupt");
    done += static_cast<zip_uint64_t>(got);
  }
  return bytes;
}

// "a\\b/./c/../d" -> "a/b/d": OBJ files written on Windows name their MTL with backslashes.
std::string normalise(const std::string& path) {
  std::string p = path;
  std::replace(p.begin(), p.end(), '\\', '/');
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= p.size()) {
    const std::size_t end = std::min(p.find('/', start), p.size());
    const std::string part = p.substr(start, end - start);
    if (part == "..") { if (!parts.empty()) parts.pop_back(); }
    else if (!part.empty() && part != ".") parts.push_back(part);
    start = end + 1;
  }
  std::string out;
  for (const auto& part : parts) out += (out.empty() ? "" : "/") + part;
  return out;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Serves assimp the entries of one archive (the OBJ and its MTL), read on first use.
class ZipIOSystem : public Assimp::IOSystem {
 public:
  ZipIOSystem(zip_t* z, std::string archive) : zip_(z), archive_(std::move(archive)) {
    const zip_int64_t n = zip_get_num_entries(z, 0);
    for (zip_int64_t i = 0; i < n; ++i) {
      const char* name = zip_get_name(z, static_cast<zip_uint64_t>(i), 0);
      if (name == nullptr) continue;
      index_[normalise(name)] = static_cast<zip_uint64_t>(i);
      lower_index_.emplace(lower(normalise(name)), static_cast<zip_uint64_t>(i));
    }
  }
  bool Exists(const char* file) const override { return find(file) != nullptr; }
  char getOsSeparator() const override { return '/'; }
  Assimp::IOStream* Open(const char* file, const char* mode) override {
    if (mode != nullptr && std::string(mode).find_first_of("wa+") != std::string::npos) return nullptr;
    const zip_uint64_t* index = find(file);
    if (index == nullptr) return nullptr;
    auto& bytes = cache_[*index];
    try {  // assimp is not exception-safe: a failed read is a missing file to it
      if (bytes.empty()) bytes = read_entry(zip_, *index, archive_, file);
    } catch (const Error&) {
      return nullptr;
    }
    return new Assimp::MemoryIOStream(bytes.data(), bytes.size(), false);
  }
  void Close(Assimp::IOStream* stream) override { delete stream; }

 private:
  const zip_uint64_t* find(const char* file) const {
    if (file == nullptr) return nullptr;
    const std::string key = normalise(file);
    if (auto it = index_.find(key); it != index_.end()) return &it->second;
    if (auto it = lower_index_.find(lower(key)); it != lower_index_.end()) return &it->second;
    return nullptr;
  }
  zip_t* zip_;
  std::string archive_;
  std::map<std::string, zip_uint64_t> index_, lower_index_;
  std::map<zip_uint64_t, std::vector<std::uint8_t>> cache_;
};
}  // namespace

Mesh load_sh3f_model(const std::string& archive_path, const std::string& model_path) {
  const ZipHandle zip = open_archive(archive_path);
  ZipIOSystem io(zip.get(), archive_path);
  const std::string entry = normalise(model_path);
  if (!io.Exists(entry.c_str())) throw IoError(archive_path, "no entry " + model_path);
  try {
    return load_mesh(entry, &io);
  } catch (const FormatError& e) {
    throw FormatError(archive_path, e.what());
  }
}

std::vector<std::string> list_sh3f_entries(const std::string& archive_path) {
  const ZipHandle zip = open_archive(archive_path);
  std::vector<std::string> names;
  const zip_int64_t n = zip_get_num_entries(zip.get(), 0);
  for (zip_int64_t i = 0; i < n; ++i)
    if (const char* name = zip_get_name(zip.get(), static_cast<zip_uint64_t>(i), 0)) names.emplace_back(name);
  return names;
}

}  // namespace ironbag::sim
