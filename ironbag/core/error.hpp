#pragma once
// Typed errors. The library never prints and never exits: it throws one of these, and the
// message names the file (when there is one) and the problem.
#include <stdexcept>
#include <string>

namespace ironbag {

/// Base of every ironbag error.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file could not be opened, read or written, or its content is malformed.
class IoError : public Error {
 public:
  IoError(const std::string& path, const std::string& problem)
      : Error(path + ": " + problem), path_(path) {}
  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
};

/// A file's content breaks its format (bad header, truncated data, wrong field).
class FormatError : public IoError {
 public:
  using IoError::IoError;
};

/// A model file that is corrupt, truncated, of a future version or not a model at all.
class ModelFileError : public IoError {
 public:
  using IoError::IoError;
};

/// Input that is valid as a file but cannot be processed (too few points for one NDT cell,
/// no descriptors, a class without training data, ...).
class InputError : public Error {
 public:
  using Error::Error;
};

/// A configuration value out of its range; the message names the field.
class ConfigError : public Error {
 public:
  using Error::Error;
};

}  // namespace ironbag
