#pragma once
// POSIX file plumbing the model file needs: an atomic replace, and a bounded read that checks a
// file's first bytes before it reads the rest. Private to the library.
#include <cstdint>
#include <string>
#include <string_view>

namespace ironbag::detail {

/// Writes `bytes` to a temporary file beside `path`, fsyncs it and renames it onto `path`
/// (atomic on POSIX): readers see the old file or the new one, never a part, also after a crash
/// or a kill. Throws IoError naming `path`; `what` names the file's kind in the message
/// ("cannot replace the model file: ...").
void write_file_atomically(const std::string& path, std::string_view bytes, const std::string& what = "file");

/// A regular file open for reading, closed on destruction. Failures are returned as text, so
/// that each caller throws its own error type.
class InputFile {
 public:
  InputFile() = default;
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  /// Opens `path`; false (with `problem` set) when it cannot be opened or is not a regular file.
  bool open(const std::string& path, std::string& problem);
  std::uint64_t size() const { return size_; }
  /// Reads into bytes[done, bytes.size()), advancing `done` (it stops short when the file ends
  /// first). False (with `problem`) on a read error.
  bool read_into(std::string& bytes, std::size_t& done, std::string& problem) const;

 private:
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

}  // namespace ironbag::detail
