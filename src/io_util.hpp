// Internal helpers of the file I/O (not installed): exact float formatting,
// strict number parsing, whole-file reading and writing with DatasetError.
#pragma once

#include <vlcloc/dataset.hpp>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

namespace vlcloc::detail {

// The shortest of %.15g/%.16g/%.17g that reads back to the same double, so a
// written file reads back bit-identical and stays readable (0.075, not 0.0749999...).
inline std::string format_double(double v) {
  char buf[40];
  for (int prec = 15; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

inline std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// A whole string as a double (strtod syntax plus YAML's .inf/.nan spellings);
// nullopt when it is not a number at all. NaN/Inf are returned: callers check.
inline std::optional<double> parse_double(const std::string& text) {
  const std::string s = trim(text);
  if (s.empty()) return std::nullopt;
  // YAML spells them .nan/.inf in any case (OpenCV writes .Nan, .Inf).
  std::string lower = s;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == ".nan") return std::nan("");
  if (lower == ".inf" || lower == "+.inf") return HUGE_VAL;
  if (lower == "-.inf") return -HUGE_VAL;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return std::nullopt;
  // strtod also takes hex floats; accept them, they are exact.
  return v;
}

inline std::optional<std::int64_t> parse_int64(const std::string& text) {
  const std::string s = trim(text);
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size() || errno == ERANGE) return std::nullopt;
  return static_cast<std::int64_t>(v);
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
