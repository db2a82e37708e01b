#pragma once
// Private helpers of the io module for text formats (PCD/PLY headers, ascii data, XYZ):
// line iteration over a buffer read whole, tokenising without allocation, and number parsing
// with std::from_chars (locale-independent and much faster than iostreams).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ironbag::io::detail {

inline constexpr std::string_view kBlanks = " \t\r\f\v";

/// Iterates the lines of a buffer. A line excludes its '\n' and a trailing '\r'.
class LineReader {
 public:
  explicit LineReader(std::string_view text, std::size_t offset = 0) : text_(text), pos_(offset) {}
  /// Next line into `line`; false at the end of the buffer.
  bool next(std::string_view& line);
  /// 1-based number of the line last returned (counted from `offset` of the constructor).
  std::size_t line_number() const { return line_number_; }
  /// Byte offset just past the line last returned (its '\n' included).
  std::size_t offset() const { return pos_; }
  /// Size of the whole buffer.
  std::size_t text_size() const { return text_.size(); }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_number_ = 0;
};

/// `text` without leading and trailing blanks.
std::string_view trim(std::string_view text);

/// Splits `text` at any character of `separators`, dropping empty tokens. `tokens` is cleared
/// first and reused so a loop over lines does not allocate.
void split(std::string_view text, std::string_view separators, std::vector<std::string_view>& tokens);

std::string to_lower(std::string_view text);

/// Parses the whole of `token` as a number ("nan" and "inf" included, a leading '+' accepted).
/// False when it is not exactly one number of that type.
bool parse_number(std::string_view token, float& value);
bool parse_number(std::string_view token, double& value);
bool parse_number(std::string_view token, std::uint64_t& value);

/// Appends the shortest text that reads back to exactly `value`.
void append_number(std::string& out, float value);

}  // namespace ironbag::io::detail
