// The one JSON string writer the apps and the replay report share.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace vlcloc {

// s as a quoted JSON string, with quotes, backslashes and control characters escaped.
inline std::string json_string(std::string_view s) {
  std::string o = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          o += b;
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}

}  // namespace vlcloc
