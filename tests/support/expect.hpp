#pragma once
// Assertion helpers shared by the reader and model-file tests.
#include <gtest/gtest.h>

#include <exception>
#include <string>
#include <vector>

#include "ironbag/core/types.hpp"
#include "support/paths.hpp"

namespace ironbag::test {

/// Writes `content` to dir/name and returns the path.
inline std::string write(const TempDir& dir, const std::string& name, const std::string& content) {
  const std::string path = (dir / name).string();
  write_file(path, content);
  return path;
}

/// what() of the E that `f` throws; a test failure when it throws nothing or something else.
template <typename E, typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
    return {};
  }
  ADD_FAILURE() << "no exception";
  return {};
}

inline void expect_contains(const std::string& text, const std::vector<std::string>& parts) {
  for (const std::string& part : parts)
    EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in: " << text;
}

inline void expect_points(const Cloud& cloud, const std::vector<Point>& expected) {
  ASSERT_EQ(cloud.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(cloud[i], expected[i]) << "point " << i;
}

}  // namespace ironbag::test
