// The dataset folder: CSV index files, reading/writing the whole folder,
// attitude interpolation, ground-truth lookup and TUM output.
#include <vlcloc/dataset.hpp>

#include <vlcloc/video.hpp>

#include "io_util.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace fs = std::filesystem;

namespace vlcloc {

DatasetError::DatasetError(std::string file_, int line_, std::string field_, const std::string& message_)
    : std::runtime_error(file_ + ":" + std::to_string(line_) + ": " + field_ + ": " + message_),
      file(std::move(file_)),
      line(line_),
      field(std::move(field_)),
      message(message_) {}

std::string Dataset::frame_path(std::size_t i) const {
  return (fs::path(root) / "frames" / frames.at(i).filename).string();
}

namespace {

using detail::format_double;

// --- A small strict CSV reader --------------------------------------------------
// Comma-separated, no quoting (the contract's fields never need it), a fixed
// header, blank lines ignored, CRLF accepted.
struct CsvRow {
  int line = 0;  // 1-based
  std::vector<std::string> cells;
};

struct CsvFile {
  std::string path;
  std::vector<std::string> columns;
  std::vector<CsvRow> rows;

  [[noreturn]] void fail(int line, const std::string& field, const std::string& msg) const {
    throw DatasetError(path, line, field, msg);
  }
  std::int64_t timestamp(const CsvRow& r, std::size_t col) const {
    const auto v = detail::parse_int64(r.cells[col]);
    if (!v) fail(r.line, columns[col], "not an integer (nanoseconds): '" + detail::trim(r.cells[col]) + "'");
    return *v;
  }
  double number(const CsvRow& r, std::size_t col) const {
    const auto v = detail::parse_double(r.cells[col]);
    if (!v) fail(r.line, columns[col], "not a number: '" + detail::trim(r.cells[col]) + "'");
    if (!std::isfinite(*v)) fail(r.line, columns[col], "must be finite, found '" + detail::trim(r.cells[col]) + "'");
    return *v;
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
  return s;
}

CsvFile read_csv(const std::string& path, const std::vector<std::string>& header) {
  const std::string text = detail::read_text_file(path, "file");
  CsvFile f;
  f.path = path;
  f.columns = header;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (lineno == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (detail::trim(line).empty()) continue;
    std::vector<std::string> cells = split(line);
    if (!have_header) {
      std::vector<std::string> got;
      for (const auto& c : cells) got.push_back(detail::trim(c));
      if (got != header)
        f.fail(lineno, "header", "expected '" + join(header) + "', found '" + detail::trim(line) + "'");
      have_header = true;
      continue;
    }
    if (cells.size() != header.size())
      f.fail(lineno, "columns",
             "expected " + std::to_string(header.size()) + " columns (" + join(header) + "), found " +
                 std::to_string(cells.size()));
    f.rows.push_back({lineno, std::move(cells)});
  }
  if (!have_header) f.fail(lineno > 0 ? 1 : 0, "header", "file is empty; expected the header '" + join(header) + "'");
  return f;
}

void check_increasing(const CsvFile& f, const CsvRow& r, std::int64_t prev, std::int64_t t, bool first) {
  if (!first && !(t > prev))
    f.fail(r.line, "timestamp_ns",
           "not increasing (" + std::to_string(t) + " after " + std::to_string(prev) + ")");
}

// Reads qw,qx,qy,qz at columns c..c+3; |q| must be 1 within 1e-3 (writers with
// 6 decimals or float precision), renormalised when it is off by more than rounding.
Eigen::Quaterniond quaternion(const CsvFile& f, const CsvRow& r, std::size_t c) {
  Eigen::Quaterniond q(f.number(r, c), f.number(r, c + 1), f.number(r, c + 2), f.number(r, c + 3));
  const double n = q.norm();
  if (!(std::abs(n - 1.0) <= 1e-3))
    f.fail(r.line, "qw,qx,qy,qz", "quaternion is not unit (norm " + format_double(n) + ")");
  if (std::abs(n - 1.0) > 1e-12) q.coeffs() /= n;
  return q;
}

const std::vector<std::string> kFramesHeader = {"timestamp_ns", "filename"};
const std::vector<std::string> kImuHeader = {"timestamp_ns", "qw", "qx", "qy", "qz"};
const std::vector<std::string> kGroundTruthHeader = {"timestamp_ns", "x", "y", "z", "qw", "qx", "qy", "qz"};

std::vector<FrameRecord> read_frames(const std::string& path) {
  const CsvFile f = read_csv(path, kFramesHeader);
  if (f.rows.empty()) f.fail(2, "frames", "no frames (only the header)");
  std::vector<FrameRecord> out;
  out.reserve(f.rows.size());
  for (const CsvRow& r : f.rows) {
    FrameRecord fr;
    fr.timestamp_ns = f.timestamp(r, 0);
    check_increasing(f, r, out.empty() ? 0 : out.back().timestamp_ns, fr.timestamp_ns, out.empty());
    fr.filename = detail::trim(r.cells[1]);
    fr.line = r.line;
    if (fr.filename.empty()) f.fail(r.line, "filename", "is empty");
    // NAME#INDEX: a video frame (video.hpp). Digits that do not fit int64 are no index.
    if (const auto hash = fr.filename.rfind('#'); hash != std::string::npos && hash > 0 && hash + 1 < fr.filename.size() &&
        fr.filename.find_first_not_of("0123456789", hash + 1) == std::string::npos && !parse_video_frame_name(fr.filename))
      f.fail(r.line, "filename", "video frame index out of range in '" + fr.filename + "'");
    out.push_back(std::move(fr));
  }
  return out;
}

std::vector<AttitudeSample> read_imu(const std::string& path) {
  const CsvFile f = read_csv(path, kImuHeader);
  if (f.rows.empty()) f.fail(2, "imu", "no samples (remove imu.csv when there is no angle sensor)");
  std::vector<AttitudeSample> out;
  out.reserve(f.rows.size());
  for (const CsvRow& r : f.rows) {
    AttitudeSample s;
    s.timestamp_ns = f.timestamp(r, 0);
    check_increasing(f, r, out.empty() ? 0 : out.back().timestamp_ns, s.timestamp_ns, out.empty());
    s.q_enu_cam = quaternion(f, r, 1);
    out.push_back(s);
  }
  return out;
}

std::vector<GroundTruthSample> read_groundtruth(const std::string& path) {
  const CsvFile f = read_csv(path, kGroundTruthHeader);
  if (f.rows.empty()) f.fail(2, "groundtruth", "no samples (remove groundtruth.csv when there is none)");
  std::vector<GroundTruthSample> out;
  out.reserve(f.rows.size());
  for (const CsvRow& r : f.rows) {
    GroundTruthSample s;
    s.timestamp_ns = f.timestamp(r, 0);
    check_increasing(f, r, out.empty() ? 0 : out.back().timestamp_ns, s.timestamp_ns, out.empty());
    const Eigen::Vector3d t(f.number(r, 1), f.number(r, 2), f.number(r, 3));
    s.map_from_cam = Pose{quaternion(f, r, 4).toRotationMatrix(), t};
    out.push_back(s);
  }
  return out;
}

std::string child(const std::string& dir, const char* name) { return (fs::path(dir) / name).string(); }

void require_file(const std::string& p) {
  std::error_code ec;
  if (!fs::exists(p, ec)) throw DatasetError(p, 0, "file", "required file is missing");
  if (!fs::is_regular_file(p, ec)) throw DatasetError(p, 0, "file", "is not a regular file");
}

// The quaternion as the CSVs write it: w first, the sign as given (so imu.csv
// reads back coefficient for coefficient).
std::string quaternion_cells(const Eigen::Quaterniond& q) {
  return format_double(q.w()) + "," + format_double(q.x()) + "," + format_double(q.y()) + "," +
         format_double(q.z());
}

// q and -q are the same rotation; from a matrix, write the one with w >= 0.
Eigen::Quaterniond canonical(Eigen::Quaterniond q) {
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

// Everything write_dataset_index will write must read back; check it before
// writing anything so that a bad call leaves no half-written folder.
void check_writable(const std::string& dir, const Dataset& ds) {
  const std::string frames_csv = child(dir, "frames.csv");
  if (ds.frames.empty()) throw DatasetError(frames_csv, 0, "frames", "no frames");
  for (std::size_t i = 0; i < ds.frames.size(); ++i) {
    const int line = static_cast<int>(i) + 2;
    const FrameRecord& fr = ds.frames[i];
    if (i > 0 && !(fr.timestamp_ns > ds.frames[i - 1].timestamp_ns))
      throw DatasetError(frames_csv, line, "timestamp_ns", "not increasing (" + std::to_string(fr.timestamp_ns) +
                                                               " after " + std::to_string(ds.frames[i - 1].timestamp_ns) + ")");
    if (detail::trim(fr.filename).empty() || detail::trim(fr.filename) != fr.filename ||
        fr.filename.find_first_of(",\"\r\n") != std::string::npos)
      throw DatasetError(frames_csv, line, "filename",
                         "'" + fr.filename + "' is empty, has surrounding spaces, a comma, a quote or a newline");
  }
  const std::string imu_csv = child(dir, "imu.csv");
  for (std::size_t i = 0; i < ds.imu.size(); ++i) {
    const int line = static_cast<int>(i) + 2;
    const AttitudeSample& s = ds.imu[i];
    if (i > 0 && !(s.timestamp_ns > ds.imu[i - 1].timestamp_ns))
      throw DatasetError(imu_csv, line, "timestamp_ns", "not increasing (" + std::to_string(s.timestamp_ns) +
                                                            " after " + std::to_string(ds.imu[i - 1].timestamp_ns) + ")");
    if (!is_finite(s.q_enu_cam.coeffs()) || !(std::abs(s.q_enu_cam.norm() - 1.0) <= 1e-3))
      throw DatasetError(imu_csv, line, "qw,qx,qy,qz", "quaternion is not finite and unit");
  }
  const std::string gt_csv = child(dir, "groundtruth.csv");
  for (std::size_t i = 0; i < ds.groundtruth.size(); ++i) {
    const int line = static_cast<int>(i) + 2;
    const GroundTruthSample& s = ds.groundtruth[i];
    if (i > 0 && !(s.timestamp_ns > ds.groundtruth[i - 1].timestamp_ns))
      throw DatasetError(gt_csv, line, "timestamp_ns",
                         "not increasing (" + std::to_string(s.timestamp_ns) + " after " +
                             std::to_string(ds.groundtruth[i - 1].timestamp_ns) + ")");
    if (!is_finite(s.map_from_cam.R) || !is_finite(s.map_from_cam.t))
      throw DatasetError(gt_csv, line, "pose", "not finite");
    const Eigen::Matrix3d& R = s.map_from_cam.R;
    if (!((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6) || !(R.determinant() > 0.0))
      throw DatasetError(gt_csv, line, "pose", "R is not a rotation");
  }
  if (const auto why = validate(ds.camera)) throw DatasetError(child(dir, "camera.yaml"), 0, "camera", std::string(*why));
  if (const auto why = validate(ds.leds)) throw DatasetError(child(dir, "leds.yaml"), 0, "leds", *why);
  if (ds.leds.lamps.empty()) throw DatasetError(child(dir, "leds.yaml"), 0, "leds", "no lamps");
}

void remove_stale(const std::string& p) {
  std::error_code ec;
  if (fs::exists(p, ec) && !fs::remove(p, ec))
    throw DatasetError(p, 0, "file", "cannot remove stale file: " + ec.message());
}

}  // namespace

Dataset read_dataset(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw DatasetError(dir, 0, "dataset", "folder does not exist");
  if (!fs::is_directory(dir, ec)) throw DatasetError(dir, 0, "dataset", "is not a folder");
  if (fs::is_empty(dir, ec))
    throw DatasetError(dir, 0, "dataset", "folder is empty (expected camera.yaml, leds.yaml, frames.csv and frames/)");
  Dataset ds;
  ds.root = dir;
  const std::string camera_yaml = child(dir, "camera.yaml");
  const std::string leds_yaml = child(dir, "leds.yaml");
  const std::string frames_csv = child(dir, "frames.csv");
  const std::string frames_dir = child(dir, "frames");
  require_file(camera_yaml);
  require_file(leds_yaml);
  require_file(frames_csv);
  if (!fs::is_directory(frames_dir, ec)) throw DatasetError(frames_dir, 0, "frames", "required folder is missing");
  const CameraFile cf = load_camera_file(camera_yaml);
  ds.camera = cf.camera;
  ds.camera_format = cf.format;
  ds.leds = load_led_map(leds_yaml);
  ds.frames = read_frames(frames_csv);
  if (const std::string p = child(dir, "imu.csv"); fs::exists(p, ec)) {
    require_file(p);
    ds.imu = read_imu(p);
  }
  if (const std::string p = child(dir, "groundtruth.csv"); fs::exists(p, ec)) {
    require_file(p);
    ds.groundtruth = read_groundtruth(p);
  }
  return ds;
}

void write_dataset_index(const std::string& dir, const Dataset& ds) {
  check_writable(dir, ds);
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "frames", ec);
  if (ec) throw DatasetError(child(dir, "frames"), 0, "frames", "cannot create folder: " + ec.message());
  save_camera(ds.camera, child(dir, "camera.yaml"));
  save_led_map(ds.leds, child(dir, "leds.yaml"));
  {
    std::string s = join(kFramesHeader) + "\n";
    for (const FrameRecord& fr : ds.frames) s += std::to_string(fr.timestamp_ns) + "," + fr.filename + "\n";
    detail::write_text_file(child(dir, "frames.csv"), s, "file");
  }
  const std::string imu_csv = child(dir, "imu.csv");
  if (ds.imu.empty()) {
    remove_stale(imu_csv);
  } else {
    std::string s = join(kImuHeader) + "\n";
    for (const AttitudeSample& a : ds.imu) s += std::to_string(a.timestamp_ns) + "," + quaternion_cells(a.q_enu_cam) + "\n";
    detail::write_text_file(imu_csv, s, "file");
  }
  const std::string gt_csv = child(dir, "groundtruth.csv");
  if (ds.groundtruth.empty()) {
    remove_stale(gt_csv);
  } else {
    std::string s = join(kGroundTruthHeader) + "\n";
    for (const GroundTruthSample& g : ds.groundtruth) {
      const Eigen::Vector3d& t = g.map_from_cam.t;
      s += std::to_string(g.timestamp_ns) + "," + format_double(t.x()) + "," + format_double(t.y()) + "," +
           format_double(t.z()) + "," + quaternion_cells(canonical(g.map_from_cam.quaternion())) + "\n";
    }
    detail::write_text_file(gt_csv, s, "file");
  }
}

std::optional<Eigen::Quaterniond> interpolate_attitude(const std::vector<AttitudeSample>& s, std::int64_t t_ns) {
  if (s.empty()) return std::nullopt;
  auto finite = [](const Eigen::Quaterniond& q) -> std::optional<Eigen::Quaterniond> {
    if (!is_finite(q.coeffs()) || !(q.norm() > 0.0)) return std::nullopt;
    return q.normalized();
  };
  const std::size_t n = s.size();
  if (n == 1) return t_ns == s[0].timestamp_ns ? finite(s[0].q_enu_cam) : std::nullopt;
  // Unsigned differences: exact for any two int64 timestamps, no overflow.
  auto gap = [](std::int64_t later, std::int64_t earlier) {
    return static_cast<std::uint64_t>(later) - static_cast<std::uint64_t>(earlier);
  };
  if (t_ns < s.front().timestamp_ns) {
    if (!(s[1].timestamp_ns > s[0].timestamp_ns)) return std::nullopt;
    if (gap(s[0].timestamp_ns, t_ns) > gap(s[1].timestamp_ns, s[0].timestamp_ns)) return std::nullopt;
    return finite(s.front().q_enu_cam);
  }
  if (t_ns > s.back().timestamp_ns) {
    if (!(s[n - 1].timestamp_ns > s[n - 2].timestamp_ns)) return std::nullopt;
    if (gap(t_ns, s[n - 1].timestamp_ns) > gap(s[n - 1].timestamp_ns, s[n - 2].timestamp_ns)) return std::nullopt;
    return finite(s.back().q_enu_cam);
  }
  const auto it = std::upper_bound(s.begin(), s.end(), t_ns,
                                   [](std::int64_t t, const AttitudeSample& a) { return t < a.timestamp_ns; });
  const std::size_t i = static_cast<std::size_t>(it - s.begin());  // first sample after t; 1 <= i <= n
  if (i == n) return finite(s.back().q_enu_cam);                     // t is the last timestamp
  const AttitudeSample& a = s[i - 1];
  const AttitudeSample& b = s[i];
  if (!(b.timestamp_ns > a.timestamp_ns)) return std::nullopt;  // unsorted input
  const double u = static_cast<double>(gap(t_ns, a.timestamp_ns)) / static_cast<double>(gap(b.timestamp_ns, a.timestamp_ns));
  if (u == 0.0) return finite(a.q_enu_cam);
  // Eigen's slerp takes the shorter arc (it flips b when a.b < 0).
  return finite(a.q_enu_cam.normalized().slerp(u, b.q_enu_cam.normalized()));
}

std::optional<Pose> groundtruth_at(const Dataset& ds, std::int64_t t_ns) {
  const auto& g = ds.groundtruth;
  if (g.empty()) return std::nullopt;
  constexpr std::uint64_t kTolerance_ns = 1'000'000;  // 1 ms
  const auto it = std::lower_bound(g.begin(), g.end(), t_ns,
                                   [](const GroundTruthSample& s, std::int64_t t) { return s.timestamp_ns < t; });
  auto dist = [t_ns](std::int64_t ts) {
    return ts >= t_ns ? static_cast<std::uint64_t>(ts) - static_cast<std::uint64_t>(t_ns)
                      : static_cast<std::uint64_t>(t_ns) - static_cast<std::uint64_t>(ts);
  };
  const GroundTruthSample* best = nullptr;
  if (it != g.end()) best = &*it;
  if (it != g.begin() && (!best || dist(std::prev(it)->timestamp_ns) < dist(best->timestamp_ns))) best = &*std::prev(it);
  if (!best || dist(best->timestamp_ns) > kTolerance_ns) return std::nullopt;
  if (!is_finite(best->map_from_cam.R) || !is_finite(best->map_from_cam.t)) return std::nullopt;
  return best->map_from_cam;
}

void write_tum(std::ostream& os, std::int64_t timestamp_ns, const Pose& p) {
  if (!is_finite(p.R) || !is_finite(p.t)) throw std::invalid_argument("write_tum: pose is not finite");
  Eigen::Quaterniond q = p.quaternion();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  // Seconds from integer nanoseconds without rounding through a double.
  const bool neg = timestamp_ns < 0;
  const std::uint64_t a = neg ? 0 - static_cast<std::uint64_t>(timestamp_ns) : static_cast<std::uint64_t>(timestamp_ns);
  std::string frac = std::to_string(a % 1'000'000'000u);
  frac.insert(0, 9 - frac.size(), '0');
  std::string line = (neg ? "-" : "") + std::to_string(a / 1'000'000'000u) + "." + frac;
  // to_chars, not printf: a decimal-comma locale must not change the file.
  for (const double v : {p.t.x(), p.t.y(), p.t.z(), q.x(), q.y(), q.z(), q.w()}) line += " " + detail::format_fixed(v, 9);
  line += "\n";
  os << line;
}

}  // namespace vlcloc
