#pragma once
// Where the tests find things, and scratch folders that clean up after themselves.
#include <filesystem>
#include <string>

namespace ironbag::test {

/// ../shared of the project (read-only data: the real Xtion frames, the catalog).
std::filesystem::path shared_dir();
/// The built `ironbag` command.
std::filesystem::path cli_path();

/// A fresh empty folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  explicit TempDir(const std::string& tag = "ironbag-test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// Result of running a shell command: exit status and what it printed.
struct CommandResult {
  int status = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};
/// Runs `command` through /bin/sh, capturing stdout and stderr.
CommandResult run_command(const std::string& command);

/// Writes `text` to `path` (binary).
void write_file(const std::filesystem::path& path, const std::string& text);
std::string read_file(const std::filesystem::path& path);

}  // namespace ironbag::test
