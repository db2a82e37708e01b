#include "ironbag/core/detail/file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <filesystem>
#include <system_error>

#include "ironbag/core/error.hpp"

namespace ironbag::detail {
namespace {

constexpr mode_t kNewFileMode = 0666;  // rw for everyone, less the umask, like any new file

std::string errno_text(int error) { return std::error_code(error, std::generic_category()).message(); }

std::string temp_path_for(const std::string& target) {
  static std::atomic<unsigned long long> counter{0};
  return target + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

/// Removes the temporary file on scope exit unless the rename made it the target.
class TempFileGuard {
 public:
  explicit TempFileGuard(std::string path) : path_(std::move(path)) {}
  ~TempFileGuard() {
    if (!committed_) ::unlink(path_.c_str());
  }
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;
  void commit() { committed_ = true; }

 private:
  std::string path_;
  bool committed_ = false;
};

/// 0 on success, else the errno of the failing write.
int write_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t written = ::write(fd, bytes.data(), bytes.size());
    if (written < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    bytes.remove_prefix(static_cast<std::size_t>(written));
  }
  return 0;
}

/// Makes the rename itself durable. Best effort: the new file is already in place, and a
/// failure here only matters after a power loss, so it cannot be reported as a failed save.
void sync_parent_directory(const std::string& path) {
  std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (parent.empty()) parent = ".";
  const int fd = ::open(parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_file_atomically(const std::string& path, std::string_view bytes, const std::string& what) {
  const std::string temp = temp_path_for(path);
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, kNewFileMode);
  if (fd < 0) throw IoError(path, "cannot create the temporary file " + temp + ": " + errno_text(errno));
  TempFileGuard guard(temp);
  int error = write_all(fd, bytes);
  if (error == 0 && ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0) throw IoError(path, "cannot write the temporary file " + temp + ": " + errno_text(error));
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) throw IoError(path, "cannot replace the " + what + ": " + ec.message());
  guard.commit();
  sync_parent_directory(path);
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

bool InputFile::open(const std::string& path, std::string& problem) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) {
    problem = "cannot open: " + errno_text(errno);
    return false;
  }
  struct stat info {};
  if (::fstat(fd_, &info) != 0) {
    problem = "cannot open: " + errno_text(errno);
    return false;
  }
  if (!S_ISREG(info.st_mode)) {
    problem = "cannot open: not a regular file";
    return false;
  }
  size_ = static_cast<std::uint64_t>(info.st_size);
  return true;
}

bool InputFile::read_into(std::string& bytes, std::size_t& done, std::string& problem) const {
  while (done < bytes.size()) {
    const ssize_t got = ::read(fd_, bytes.data() + done, bytes.size() - done);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      problem = "cannot read: " + errno_text(errno);
      return false;
    }
    if (got == 0) break;
    done += static_cast<std::size_t>(got);
  }
  return true;
}

}  // namespace ironbag::detail
