#pragma once
// Text helpers of the HTML reports (report_html.cpp, scene_report.cpp). Private to the library.
#include <cstdio>
#include <string>

namespace ironbag::eval::detail {

/// One number through a printf format ("%.2f%%").
inline std::string fmt(const char* format, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

/// `text` with & < > " escaped, for element content and attribute values.
inline std::string escape(const std::string& text) {
  std::string out;
  for (char ch : text) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += ch;
    }
  }
  return out;
}

}  // namespace ironbag::eval::detail
