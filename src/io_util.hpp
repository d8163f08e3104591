// Internal helpers of the file I/O (not installed): exact float formatting,
// strict number parsing, whole-file reading and writing with DatasetError.
#pragma once

#include <vlcloc/dataset.hpp>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>

namespace vlcloc::detail {

// Numbers go through std::to_chars/from_chars: locale-independent (an application
// that sets a decimal-comma locale must not turn 0.075 into "0,075"), and
// to_chars' shortest form reads back to the same double, so a written file reads
// back bit-identical and stays readable (0.075, not 0.07499999999999999).
inline std::string format_double(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Fixed notation with `decimals` digits after the point (TUM output).
inline std::string format_fixed(double v, int decimals) {
  char buf[400];  // |v| up to 1e308 in fixed notation
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) return format_double(v);
  return std::string(buf, r.ptr);
}

inline std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// A whole string as a double (decimal or scientific, nan/inf, YAML's .nan/.inf);
// nullopt when it is not a number at all or out of double's range. NaN/Inf are
// returned: callers check.
inline std::optional<double> parse_double(const std::string& text) {
  std::string s = trim(text);
  if (s.empty()) return std::nullopt;
  // YAML spells them .nan/.inf in any case (OpenCV writes .Nan, .Inf).
  std::string lower = s;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == ".nan") return std::nan("");
  if (lower == ".inf" || lower == "+.inf") return HUGE_VAL;
  if (lower == "-.inf") return -HUGE_VAL;
  if (s[0] == '+') {  // from_chars takes no '+'
    s.erase(0, 1);
    if (s.empty() || s[0] == '+' || s[0] == '-') return std::nullopt;
  }
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v, std::chars_format::general);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

inline std::optional<std::int64_t> parse_int64(const std::string& text) {
  std::string s = trim(text);
  if (!s.empty() && s[0] == '+') {
    s.erase(0, 1);
    if (s.empty() || s[0] == '+' || s[0] == '-') return std::nullopt;
  }
  if (s.empty()) return std::nullopt;
  std::int64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v, 10);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

inline std::string read_text_file(const std::string& path, const std::string& field) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DatasetError(path, 0, field, "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw DatasetError(path, 0, field, "read error");
  return ss.str();
}

inline void write_text_file(const std::string& path, const std::string& text,
                            const std::string& field) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw DatasetError(path, 0, field, "cannot create file");
  out << text;
  out.flush();
  if (!out) throw DatasetError(path, 0, field, "write error");
}

}  // namespace vlcloc::detail
