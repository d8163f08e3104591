// One reader for every YAML file vlcloc reads (camera.yaml, leds.yaml, simulator
// scenes): yaml-cpp for the structure, io_util.hpp's locale-independent parsers for
// the numbers, and DatasetError with file, line and field for every mistake.
// Internal to src/.
#pragma once

#include <vlcloc/dataset.hpp>

#include "io_util.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace vlcloc::detail {

// A parsed YAML file and the path it came from, for error messages.
struct YamlFile {
  std::string path;
  YAML::Node root;

  static int line_of(const YAML::Node& n) {
    if (!n.IsDefined()) return 0;
    const YAML::Mark m = n.Mark();
    return m.is_null() ? 0 : m.line + 1;
  }
  [[noreturn]] void fail(const YAML::Node& at, const std::string& field, const std::string& msg) const {
    throw DatasetError(path, line_of(at), field, msg);
  }

  // A key of a map that must be there; `field` is its full name for messages.
  YAML::Node require(const YAML::Node& map, const std::string& key, const std::string& field) const {
    if (!map.IsMap()) fail(map, field, "expected a map containing '" + key + "'");
    const YAML::Node v = map[key];
    if (!v.IsDefined()) fail(map, field, "missing key '" + key + "'");
    if (v.IsNull()) fail(v, field, "has no value");
    return v;
  }
  static YAML::Node optional(const YAML::Node& map, const std::string& key) {
    if (!map.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node v = map[key];
    if (!v.IsDefined() || v.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
    return v;
  }

  std::string scalar(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(n, field, "expected a single value");
    return n.Scalar();
  }
  // Any number, NaN/Inf included (callers say what range is allowed).
  double number(const YAML::Node& n, const std::string& field) const {
    const std::string s = scalar(n, field);
    const auto v = parse_double(s);
    if (!v) fail(n, field, "not a number: '" + s + "'");
    return *v;
  }
  double finite_number(const YAML::Node& n, const std::string& field) const {
    const double v = number(n, field);
    if (!std::isfinite(v)) fail(n, field, "must be a finite number, found '" + n.Scalar() + "'");
    return v;
  }
  int integer(const YAML::Node& n, const std::string& field) const {
    const std::string s = scalar(n, field);
    const auto v = parse_int64(s);
    if (!v || *v < INT32_MIN || *v > INT32_MAX) fail(n, field, "expected an integer, found '" + s + "'");
    return static_cast<int>(*v);
  }
  std::vector<double> numbers(const YAML::Node& seq, const std::string& field) const {
    if (!seq.IsSequence()) fail(seq, field, "expected a sequence of numbers [a, b, ...]");
    std::vector<double> out;
    for (std::size_t i = 0; i < seq.size(); ++i) {
      const std::string fi = field + "[" + std::to_string(i) + "]";
      const YAML::Node e = seq[i];
      if (e.IsSequence()) {  // nested rows [[a, b, c], [d, e, f], ...]
        for (std::size_t j = 0; j < e.size(); ++j)
          out.push_back(finite_number(e[j], fi + "[" + std::to_string(j) + "]"));
      } else {
        out.push_back(finite_number(e, fi));
      }
    }
    return out;
  }

  // The scene files' shorthands: an optional finite number with a default, a
  // required one, a fixed-size vector, a boolean, a 64-bit seed.
  double finite_or(const YAML::Node& map, const std::string& key, const std::string& path, double def) const {
    const YAML::Node v = optional(map, key);
    return v.IsDefined() ? finite_number(v, path + key) : def;
  }
  double required_finite(const YAML::Node& map, const std::string& key, const std::string& path) const {
    return finite_number(require(map, key, path + key), path + key);
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vector(const YAML::Node& n, const std::string& field) const {
    if (!n.IsSequence() || n.size() != N) fail(n, field, "must be a sequence of " + std::to_string(N) + " numbers");
    const std::vector<double> v = numbers(n, field);
    if (v.size() != static_cast<std::size_t>(N))
      fail(n, field, "must be a sequence of " + std::to_string(N) + " numbers");
    return Eigen::Map<const Eigen::Matrix<double, N, 1>>(v.data());
  }
  bool boolean(const YAML::Node& n, const std::string& field) const {
    bool b = false;  // YAML 1.1's words (true/false, yes/no, on/off), as yaml-cpp reads them
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, b))
      fail(n, field, "expected true or false, found '" + (n.IsScalar() ? n.Scalar() : std::string()) + "'");
    return b;
  }
  std::uint64_t unsigned64(const YAML::Node& n, const std::string& field) const {
    const std::string s = trim(scalar(n, field));
    std::uint64_t v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v, 10);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
      fail(n, field, "expected an integer in [0, 2^64), found '" + s + "'");
    return v;
  }

  struct Matrix {
    int rows = -1, cols = -1;  // -1: a plain sequence, shape not stated
    std::vector<double> data;
  };
  // A matrix as OpenCV writes it (!!opencv-matrix {rows, cols, dt, data}), as ROS
  // writes it ({rows, cols, data}) or a plain sequence of numbers (row-major).
  Matrix matrix(const YAML::Node& n, const std::string& field) const {
    Matrix m;
    if (n.IsSequence()) {
      m.data = numbers(n, field);
      if (n.size() > 0 && n[0].IsSequence()) {
        m.rows = static_cast<int>(n.size());
        m.cols = static_cast<int>(n[0].size());
        if (static_cast<std::size_t>(m.rows) * m.cols != m.data.size()) fail(n, field, "rows of different lengths");
      }
      return m;
    }
    if (!n.IsMap())
      fail(n, field, "expected a matrix: !!opencv-matrix {rows, cols, dt, data} or a sequence of numbers");
    m.rows = integer(require(n, "rows", field + ".rows"), field + ".rows");
    m.cols = integer(require(n, "cols", field + ".cols"), field + ".cols");
    if (m.rows < 0 || m.cols < 0) fail(n, field, "rows and cols must be >= 0");
    if (const YAML::Node dt = optional(n, "dt"); dt.IsDefined()) {
      const std::string t = scalar(dt, field + ".dt");
      if (t != "d" && t != "f") fail(dt, field + ".dt", "expected 'd' or 'f' (a real matrix), found '" + t + "'");
    }
    const YAML::Node data = require(n, "data", field + ".data");
    m.data = numbers(data, field + ".data");
    if (m.data.size() != static_cast<std::size_t>(m.rows) * static_cast<std::size_t>(m.cols))
      fail(data, field + ".data",
           "has " + std::to_string(m.data.size()) + " numbers, rows x cols = " + std::to_string(m.rows) + " x " +
               std::to_string(m.cols));
    return m;
  }
};

// yaml-cpp keeps the first of two equal keys silently; YAML forbids them, and a
// doubled key in a calibration file is a mistake worth naming.
// `budget` bounds the walk: aliases can make a small file expand exponentially.
inline void check_unique_keys(const YamlFile& f, const YAML::Node& n, const std::string& where, long& budget) {
  if (--budget < 0) f.fail(n, "yaml", "file too large or its aliases expand too far");
  if (n.IsMap()) {
    std::vector<std::string> keys;
    for (const auto& kv : n) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
      const std::string field = where.empty() ? k : where + "." + k;
      if (!k.empty() && std::find(keys.begin(), keys.end(), k) != keys.end())
        f.fail(kv.first, field, "duplicate key '" + k + "'");
      keys.push_back(k);
      check_unique_keys(f, kv.second, field, budget);
    }
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i)
      check_unique_keys(f, n[i], where + "[" + std::to_string(i) + "]", budget);
  }
}

// OpenCV's FileStorage writes "%YAML:1.0", which is not a YAML directive
// yaml-cpp accepts; blank that line (keeping line numbers) before parsing.
inline YamlFile parse_yaml_file(const std::string& path, const std::string& what) {
  std::string text = read_text_file(path, what);
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);  // UTF-8 BOM
  if (text.compare(0, 6, "%YAML:") == 0) {
    const auto eol = text.find('\n');
    text.erase(0, eol == std::string::npos ? text.size() : eol);
  }
  YamlFile f;
  f.path = path;
  try {
    f.root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? 0 : e.mark.line + 1;
    std::string msg = "unparsable YAML: " + e.msg;
    if (!e.mark.is_null()) msg += " (column " + std::to_string(e.mark.column + 1) + ")";
    throw DatasetError(path, line, "yaml", msg);
  }
  if (!f.root.IsMap())
    throw DatasetError(
        path, YamlFile::line_of(f.root), "yaml",
        f.root.IsNull() || !f.root.IsDefined() ? "file is empty" : "expected a map of keys at the top level");
  long budget = 1'000'000;  // nodes; a calibration file has a few hundred
  check_unique_keys(f, f.root, "", budget);
  return f;
}

}  // namespace vlcloc::detail
