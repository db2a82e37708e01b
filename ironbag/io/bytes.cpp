#include "ironbag/io/detail/bytes.hpp"

#include <cerrno>
#include <cstdio>
#include <memory>
#include <system_error>

#include "ironbag/core/error.hpp"

namespace ironbag::io::detail {

namespace {

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

std::string errno_text() { return std::generic_category().message(errno); }

template <typename Signed, typename Unsigned>
bool load_integer(const char* p, ScalarType type, std::endian order, std::uint64_t& count) {
  if (type.kind == ScalarKind::Unsigned) {
    count = load<Unsigned>(p, order);
    return true;
  }
  const Signed value = load<Signed>(p, order);
  if (value < 0) return false;
  count = static_cast<std::uint64_t>(value);
  return true;
}

}  // namespace

std::string read_whole_file(const std::string& path) {
  errno = 0;
  FilePtr file(std::fopen(path.c_str(), "rb"));
  if (!file) throw IoError(path, "cannot open for reading: " + errno_text());
  std::string bytes;
  constexpr std::size_t kChunkBytes = 1 << 20;
  std::size_t used = 0;
  while (true) {
    bytes.resize(used + kChunkBytes);
    const std::size_t got = std::fread(bytes.data() + used, 1, kChunkBytes, file.get());
    used += got;
    if (got < kChunkBytes) break;
  }
  if (std::ferror(file.get())) throw IoError(path, "read error: " + errno_text());
  bytes.resize(used);
  return bytes;
}

void write_whole_file(const std::string& path, std::string_view bytes) {
  errno = 0;
  FilePtr file(std::fopen(path.c_str(), "wb"));
  if (!file) throw IoError(path, "cannot open for writing: " + errno_text());
  if (std::fwrite(bytes.data(), 1, bytes.size(), file.get()) != bytes.size())
    throw IoError(path, "write error: " + errno_text());
  if (std::fclose(file.release()) != 0) throw IoError(path, "write error: " + errno_text());
}

bool load_count(const char* p, ScalarType type, std::endian order, std::uint64_t& count) {
  if (type.kind == ScalarKind::Float) return false;
  switch (type.size) {
    case 1: return load_integer<std::int8_t, std::uint8_t>(p, type, order, count);
    case 2: return load_integer<std::int16_t, std::uint16_t>(p, type, order, count);
    case 4: return load_integer<std::int32_t, std::uint32_t>(p, type, order, count);
    case 8: return load_integer<std::int64_t, std::uint64_t>(p, type, order, count);
    default: return false;
  }
}

}  // namespace ironbag::io::detail
