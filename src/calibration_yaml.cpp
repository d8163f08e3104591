// camera.yaml (OpenCV FileStorage, ROS camera_calibration, Kalibr camchain) and
// leds.yaml, read with yaml-cpp so every error can name its line.
#include <vlcloc/dataset.hpp>

#include "io_util.hpp"
#include "yaml_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <locale>
#include <sstream>
#include <string>
#include <vector>

namespace vlcloc {
namespace {

using detail::format_double;
using detail::parse_yaml_file;
using detail::YamlFile;

void set_distortion(const YamlFile& f, const YAML::Node& at, const std::string& field, const std::vector<double>& d,
                    Camera& cam) {
  const std::size_t n = d.size();
  if (n != 0 && n != 4 && n != 5 && n != 8)
    f.fail(at, field, "expected 0, 4, 5 or 8 coefficients (k1 k2 p1 p2 [k3 [k4 k5 k6]]), found " + std::to_string(n));
  cam.distortion.setZero();
  for (std::size_t i = 0; i < n; ++i) cam.distortion[static_cast<int>(i)] = d[i];
}

// The matrix K from a 3x3 matrix node (OpenCV/ROS layouts).
void set_camera_matrix(const YamlFile& f, const YAML::Node& n, const std::string& field, Camera& cam) {
  const YamlFile::Matrix m = f.matrix(n, field);
  if ((m.rows >= 0 && (m.rows != 3 || m.cols != 3)) || m.data.size() != 9)
    f.fail(n, field,
           m.rows >= 0 ? "must be 3x3, found " + std::to_string(m.rows) + "x" + std::to_string(m.cols)
                       : "must have 9 numbers (3x3, row-major), found " + std::to_string(m.data.size()));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) cam.K(r, c) = m.data[static_cast<std::size_t>(3 * r + c)];
}

std::vector<double> distortion_vector(const YamlFile& f, const YAML::Node& n, const std::string& field) {
  const YamlFile::Matrix m = f.matrix(n, field);
  if (m.rows >= 0 && m.rows != 1 && m.cols != 1 && !m.data.empty())
    f.fail(n, field, "must be 1xN or Nx1, found " + std::to_string(m.rows) + "x" + std::to_string(m.cols));
  return m.data;
}

void read_size(const YamlFile& f, const YAML::Node& map, Camera& cam) {
  const YAML::Node w = f.require(map, "image_width", "image_width");
  const YAML::Node h = f.require(map, "image_height", "image_height");
  cam.width = f.integer(w, "image_width");
  cam.height = f.integer(h, "image_height");
  if (cam.width <= 0) f.fail(w, "image_width", "must be > 0, found " + std::to_string(cam.width));
  if (cam.height <= 0) f.fail(h, "image_height", "must be > 0, found " + std::to_string(cam.height));
}

// line_time_s (required), readout and exposure_s, looked up in `primary` then
// `fallback`. `alias` is another name for line_time_s (Kalibr's rolling-shutter
// calibration writes cam0.line_delay, in seconds, the same quantity).
void read_rolling_shutter(const YamlFile& f, const YAML::Node& primary, const YAML::Node& fallback,
                          const std::string& prefix, const char* alias, Camera& cam) {
  // The key's value and its full name for messages (prefix only when found in `primary`).
  auto find = [&](const std::string& key, std::string* field = nullptr) {
    YAML::Node v = YamlFile::optional(primary, key);
    if (field) *field = prefix + key;
    if (!v.IsDefined() && fallback.IsDefined()) {
      v = YamlFile::optional(fallback, key);
      if (field) *field = key;
    }
    return v;
  };
  std::string lt_field;
  YAML::Node lt = find("line_time_s", &lt_field);
  if (!lt.IsDefined() && alias) {
    lt = YamlFile::optional(primary, alias);
    lt_field = prefix + alias;
  }
  if (!lt.IsDefined())
    f.fail(primary, prefix + "line_time_s",
           "missing key 'line_time_s' (the rolling-shutter line period in seconds; add it to the "
           "calibration file)");
  cam.line_time_s = f.number(lt, lt_field);
  if (!std::isfinite(cam.line_time_s) || cam.line_time_s < 0.0)
    f.fail(lt, lt_field, "must be a finite number >= 0, found '" + lt.Scalar() + "'");
  std::string field;
  if (const YAML::Node ro = find("readout", &field); ro.IsDefined()) {
    const std::string s = f.scalar(ro, field);
    if (s == "rows")
      cam.readout = Readout::kRows;
    else if (s == "columns")
      cam.readout = Readout::kColumns;
    else
      f.fail(ro, field, "expected 'rows' or 'columns', found '" + s + "'");
  }
  if (const YAML::Node ex = find("exposure_s", &field); ex.IsDefined()) {
    cam.exposure_s = f.number(ex, field);
    if (!std::isfinite(cam.exposure_s) || cam.exposure_s < 0.0)
      f.fail(ex, field, "must be a finite number >= 0, found '" + ex.Scalar() + "'");
  }
}

// Checks K with the line of the node it came from.
void check_intrinsics(const YamlFile& f, const YAML::Node& at, const std::string& field, const Camera& cam) {
  if (!(cam.fx() > 0.0) || !(cam.fy() > 0.0))
    f.fail(at, field,
           "focal length must be > 0, found fx = " + format_double(cam.fx()) + ", fy = " + format_double(cam.fy()));
  if (cam.K(1, 0) != 0.0 || cam.K(2, 0) != 0.0 || cam.K(2, 1) != 0.0 || cam.K(2, 2) != 1.0)
    f.fail(at, field, "must be [fx s cx; 0 fy cy; 0 0 1]");
}

CameraFile read_opencv(const YamlFile& f) {
  CameraFile out;
  out.format = CalibrationFormat::kOpenCV;
  Camera& cam = out.camera;
  read_size(f, f.root, cam);
  const YAML::Node K = f.require(f.root, "camera_matrix", "camera_matrix");
  set_camera_matrix(f, K, "camera_matrix", cam);
  check_intrinsics(f, K, "camera_matrix", cam);
  if (const YAML::Node d = YamlFile::optional(f.root, "distortion_coefficients"); d.IsDefined())
    set_distortion(f, d, "distortion_coefficients", distortion_vector(f, d, "distortion_coefficients"), cam);
  read_rolling_shutter(f, f.root, YAML::Node(YAML::NodeType::Undefined), "", nullptr, cam);
  return out;
}

CameraFile read_ros(const YamlFile& f) {
  CameraFile out;
  out.format = CalibrationFormat::kROS;
  Camera& cam = out.camera;
  read_size(f, f.root, cam);
  const YAML::Node K = f.require(f.root, "camera_matrix", "camera_matrix");
  set_camera_matrix(f, K, "camera_matrix", cam);
  check_intrinsics(f, K, "camera_matrix", cam);
  std::string model = "plumb_bob";
  const YAML::Node dm = YamlFile::optional(f.root, "distortion_model");
  if (dm.IsDefined()) model = f.scalar(dm, "distortion_model");
  if (model != "plumb_bob" && model != "rational_polynomial")
    f.fail(dm, "distortion_model", "'" + model + "' is not supported (plumb_bob and rational_polynomial are)");
  if (const YAML::Node d = YamlFile::optional(f.root, "distortion_coefficients"); d.IsDefined()) {
    const std::vector<double> v = distortion_vector(f, d, "distortion_coefficients");
    if (model == "rational_polynomial" && v.size() != 8 && !v.empty())
      f.fail(d, "distortion_coefficients",
             "rational_polynomial needs 8 coefficients, found " + std::to_string(v.size()));
    if (model == "plumb_bob" && v.size() > 5)
      f.fail(d, "distortion_coefficients", "plumb_bob has at most 5 coefficients, found " + std::to_string(v.size()));
    set_distortion(f, d, "distortion_coefficients", v, cam);
  }
  read_rolling_shutter(f, f.root, YAML::Node(YAML::NodeType::Undefined), "", nullptr, cam);
  return out;
}

CameraFile read_kalibr(const YamlFile& f) {
  CameraFile out;
  out.format = CalibrationFormat::kKalibr;
  Camera& cam = out.camera;
  const YAML::Node c = f.require(f.root, "cam0", "cam0");
  if (!c.IsMap()) f.fail(c, "cam0", "expected a map {camera_model, intrinsics, distortion_model, ...}");
  if (const YAML::Node cm = YamlFile::optional(c, "camera_model"); cm.IsDefined()) {
    const std::string s = f.scalar(cm, "cam0.camera_model");
    if (s != "pinhole") f.fail(cm, "cam0.camera_model", "'" + s + "' is not supported (pinhole is)");
  }
  const YAML::Node in = f.require(c, "intrinsics", "cam0.intrinsics");
  const std::vector<double> k = f.numbers(in, "cam0.intrinsics");
  if (k.size() != 4)
    f.fail(in, "cam0.intrinsics", "expected [fu, fv, pu, pv], found " + std::to_string(k.size()) + " numbers");
  cam.K << k[0], 0.0, k[2], 0.0, k[1], k[3], 0.0, 0.0, 1.0;
  check_intrinsics(f, in, "cam0.intrinsics", cam);
  const YAML::Node res = f.require(c, "resolution", "cam0.resolution");
  if (!res.IsSequence() || res.size() != 2) f.fail(res, "cam0.resolution", "expected [width, height]");
  cam.width = f.integer(res[0], "cam0.resolution[0]");
  cam.height = f.integer(res[1], "cam0.resolution[1]");
  if (cam.width <= 0 || cam.height <= 0) f.fail(res, "cam0.resolution", "width and height must be > 0");
  std::string model = "radtan";
  const YAML::Node dm = YamlFile::optional(c, "distortion_model");
  if (dm.IsDefined()) model = f.scalar(dm, "cam0.distortion_model");
  if (model != "radtan" && model != "none")
    f.fail(dm, "cam0.distortion_model", "'" + model + "' is not supported (radtan and none are)");
  if (const YAML::Node d = YamlFile::optional(c, "distortion_coeffs"); d.IsDefined()) {
    // Kalibr's radtan is [k1, k2, r1, r2] = OpenCV's (k1, k2, p1, p2).
    const std::vector<double> v = f.numbers(d, "cam0.distortion_coeffs");
    if (model == "radtan" && v.size() != 4)
      f.fail(d, "cam0.distortion_coeffs",
             "radtan needs [k1, k2, r1, r2], found " + std::to_string(v.size()) + " numbers");
    for (double x : v)
      if (model == "none" && x != 0.0)
        f.fail(d, "cam0.distortion_coeffs", "distortion_model none with non-zero coefficients");
    if (model == "radtan") set_distortion(f, d, "cam0.distortion_coeffs", v, cam);
  }
  read_rolling_shutter(f, c, f.root, "cam0.", "line_delay", cam);
  return out;
}

// Writes a double so that the reader gets exactly the same value.
std::string num(double v) { return format_double(v); }

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

// A degree value d with deg_to_rad(d) == rad exactly (a nearby double almost
// always has that property), the one with the shortest text among those, so that
// map_north round-trips bit-exactly and 30 degrees is written "30", not "29.999999999999996".
double degrees_for_exact_radians(double rad) {
  const double d0 = rad_to_deg(rad);
  double best = d0;
  std::size_t best_len = std::string::npos;
  double lo = d0, hi = d0;
  for (int i = 0; i <= 8; ++i) {
    for (const double c : {lo, hi}) {
      if (deg_to_rad(c) != rad) continue;
      const std::size_t len = format_double(c).size();
      if (best_len == std::string::npos || len < best_len) {
        best = c;
        best_len = len;
      }
    }
    lo = std::nextafter(lo, -HUGE_VAL);
    hi = std::nextafter(hi, HUGE_VAL);
  }
  return best;
}

}  // namespace

std::string_view to_string(CalibrationFormat f) noexcept {
  switch (f) {
    case CalibrationFormat::kOpenCV:
      return "OpenCV FileStorage";
    case CalibrationFormat::kROS:
      return "ROS camera_calibration";
    case CalibrationFormat::kKalibr:
      return "Kalibr camchain";
  }
  return "unknown";
}

CameraFile load_camera_file(const std::string& path) {
  const YamlFile f = parse_yaml_file(path, "camera");
  CameraFile out;
  // Detect the layout by its keys: Kalibr nests everything under cam0; ROS's
  // camera_calibration writes distortion_model and the rectification/projection matrices.
  if (f.root["cam0"].IsDefined())
    out = read_kalibr(f);
  else if (f.root["distortion_model"].IsDefined() || f.root["projection_matrix"].IsDefined() ||
           f.root["rectification_matrix"].IsDefined() || f.root["camera_name"].IsDefined())
    out = read_ros(f);
  else
    out = read_opencv(f);
  if (const auto why = validate(out.camera)) throw DatasetError(path, 0, "camera", std::string(*why));
  return out;
}

void save_camera(const Camera& cam, const std::string& path) {
  if (const auto why = validate(cam)) throw DatasetError(path, 0, "camera", std::string(*why));
  // 5 coefficients as OpenCV's calibrateCamera writes; 8 when the rational part is used.
  const int n = (cam.distortion.tail<3>().isZero(0.0)) ? 5 : 8;
  std::ostringstream os;
  os.imbue(std::locale::classic());  // ints without digit grouping, whatever the global locale
  os << "%YAML:1.0\n---\n";
  os << "image_width: " << cam.width << "\n";
  os << "image_height: " << cam.height << "\n";
  os << "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ ";
  for (int i = 0; i < 9; ++i) os << (i ? ", " : "") << num(cam.K(i / 3, i % 3));
  os << " ]\n";
  os << "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: " << n << "\n   dt: d\n   data: [ ";
  for (int i = 0; i < n; ++i) os << (i ? ", " : "") << num(cam.distortion[i]);
  os << " ]\n";
  os << "line_time_s: " << num(cam.line_time_s) << "\n";
  os << "readout: " << (cam.readout == Readout::kRows ? "rows" : "columns") << "\n";
  os << "exposure_s: " << num(cam.exposure_s) << "\n";
  detail::write_text_file(path, os.str(), "camera");
}

LedMap load_led_map(const std::string& path) {
  const YamlFile f = parse_yaml_file(path, "leds");
  LedMap map;
  if (const YAML::Node mn = YamlFile::optional(f.root, "map_north_deg"); mn.IsDefined())
    map.map_north_rad = deg_to_rad(f.finite_number(mn, "map_north_deg"));
  const YAML::Node leds = f.require(f.root, "leds", "leds");
  if (!leds.IsSequence()) f.fail(leds, "leds", "expected a sequence of lamps (- { id: ..., position: [...], ... })");
  if (leds.size() == 0) f.fail(leds, "leds", "no lamps");
  std::vector<int> lines;
  for (std::size_t i = 0; i < leds.size(); ++i) {
    const YAML::Node e = leds[i];
    const std::string p = "leds[" + std::to_string(i) + "]";
    if (!e.IsMap()) f.fail(e, p, "expected a map { id, position, radius, frequency_hz, duty_cycle }");
    Lamp l;
    const YAML::Node id = f.require(e, "id", p + ".id");
    l.id = f.scalar(id, p + ".id");
    if (l.id.empty()) f.fail(id, p + ".id", "is empty");
    for (std::size_t j = 0; j < map.lamps.size(); ++j)
      if (map.lamps[j].id == l.id)
        f.fail(id, p + ".id", "duplicate id '" + l.id + "' (first at line " + std::to_string(lines[j]) + ")");
    const YAML::Node pos = f.require(e, "position", p + ".position");
    const std::vector<double> xyz = f.numbers(pos, p + ".position");
    if (xyz.size() != 3)
      f.fail(pos, p + ".position", "expected [x, y, z], found " + std::to_string(xyz.size()) + " numbers");
    l.position_m = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    const YAML::Node r = f.require(e, "radius", p + ".radius");
    l.radius_m = f.finite_number(r, p + ".radius");
    if (!(l.radius_m > 0.0)) f.fail(r, p + ".radius", "must be > 0, found " + r.Scalar());
    const YAML::Node fr = f.require(e, "frequency_hz", p + ".frequency_hz");
    l.frequency_hz = f.finite_number(fr, p + ".frequency_hz");
    if (!(l.frequency_hz > 0.0)) f.fail(fr, p + ".frequency_hz", "must be > 0, found " + fr.Scalar());
    const YAML::Node du = f.require(e, "duty_cycle", p + ".duty_cycle");
    l.duty_cycle = f.finite_number(du, p + ".duty_cycle");
    if (!(l.duty_cycle > 0.0 && l.duty_cycle < 1.0))
      f.fail(du, p + ".duty_cycle", "must be in (0, 1), found " + du.Scalar());
    if (const YAML::Node sv = YamlFile::optional(e, "surveyed"); sv.IsDefined()) {
      const std::string v = f.scalar(sv, p + ".surveyed");
      if (v == "true" || v == "True" || v == "TRUE")
        l.surveyed = true;
      else if (v == "false" || v == "False" || v == "FALSE")
        l.surveyed = false;
      else
        f.fail(sv, p + ".surveyed", "expected true or false, found '" + v + "'");
    }
    map.lamps.push_back(std::move(l));
    lines.push_back(YamlFile::line_of(id));
  }
  if (const auto why = validate(map)) throw DatasetError(path, 0, "leds", *why);
  return map;
}

void save_led_map(const LedMap& map, const std::string& path) {
  if (const auto why = validate(map)) throw DatasetError(path, 0, "leds", *why);
  if (map.lamps.empty()) throw DatasetError(path, 0, "leds", "no lamps");
  std::ostringstream os;
  os.imbue(std::locale::classic());  // ints without digit grouping, whatever the global locale
  os << "%YAML:1.0\n---\n";
  os << "map_north_deg: " << num(degrees_for_exact_radians(map.map_north_rad)) << "\n";
  os << "leds:\n";
  for (const Lamp& l : map.lamps) {
    os << "  - { id: " << quoted(l.id) << ", position: [ " << num(l.position_m.x()) << ", " << num(l.position_m.y())
       << ", " << num(l.position_m.z()) << " ], radius: " << num(l.radius_m)
       << ", frequency_hz: " << num(l.frequency_hz) << ", duty_cycle: " << num(l.duty_cycle)
       << (l.surveyed ? "" : ", surveyed: false") << " }\n";  // the key's default is true
  }
  detail::write_text_file(path, os.str(), "leds");
}

}  // namespace vlcloc
