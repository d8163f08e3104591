// The dataset contract (dataset-format.md): round trips, hand-written fixtures in
// every calibration format, and one clear error (file, line, field) per broken case.
#include <vlcloc/attitude.hpp>
#include <vlcloc/dataset.hpp>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>

#include <chrono>
#include <clocale>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <locale>
#include <random>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using namespace vlcloc;

namespace {

const fs::path kData = fs::path(VLCLOC_SOURCE_DIR) / "tests" / "data" / "dataset";

// A fresh folder under the system temp dir, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    path = fs::temp_directory_path() /
           ("vlcloc_test_dataset_" + std::to_string(stamp) + "_" + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string str() const { return path.string(); }
};

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The contract fixture copied to a temp folder, ready to be broken one file at a time.
struct ContractCopy {
  TempDir dir;
  ContractCopy() { fs::copy(kData / "contract", dir.path, fs::copy_options::recursive); }
  fs::path operator/(const char* name) const { return dir.path / name; }
};

// Runs f, which must throw a DatasetError for `file_name` at `line` and `field`
// whose what() is "PATH:LINE: FIELD: ..." and contains `text`.
template <typename F>
DatasetError expect_error(F&& f, const std::string& file_name, int line, const std::string& field,
                          const std::string& text) {
  try {
    f();
  } catch (const DatasetError& e) {
    INFO("what(): " << e.what());
    CHECK(fs::path(e.file).filename().string() == file_name);
    CHECK(e.line == line);
    CHECK(e.field == field);
    const std::string prefix = e.file + ":" + std::to_string(line) + ": " + field + ": ";
    CHECK(std::string(e.what()).rfind(prefix, 0) == 0);
    CHECK(std::string(e.what()).find(text) != std::string::npos);
    return e;
  }
  FAIL("no DatasetError thrown (expected " << file_name << ":" << line << ": " << field << ")");
  return DatasetError("", 0, "", "");
}

Eigen::Quaterniond random_unit_quaternion(std::mt19937& rng) {
  std::normal_distribution<double> n;
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

Dataset random_dataset(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Dataset ds;
  ds.camera.width = 1920;
  ds.camera.height = 1080;
  ds.camera.K << 1400.0 + u(rng), 0.1 * u(rng), 959.5 + u(rng), 0.0, 1401.0 + u(rng), 539.5 + u(rng), 0.0, 0.0, 1.0;
  for (int i = 0; i < 8; ++i) ds.camera.distortion[i] = 0.01 * u(rng);
  ds.camera.line_time_s = 1.0 / (30.0 * 1125.0);
  ds.camera.readout = Readout::kColumns;
  ds.camera.exposure_s = 1.0 / 3000.0;
  ds.leds.map_north_rad = deg_to_rad(30.0) + 0.01 * u(rng);
  for (int i = 0; i < 6; ++i) {
    Lamp l;
    l.id = "L" + std::to_string(i) + (i == 3 ? " \"quoted\\\"" : "");
    l.position_m = Eigen::Vector3d(3.0 * u(rng), 3.0 * u(rng), 3.0 + 0.1 * u(rng));
    l.radius_m = 0.075 + 0.01 * u(rng);
    l.frequency_hz = 1000.0 + 500.0 * u(rng);
    l.duty_cycle = 0.5 + 0.3 * u(rng);
    ds.leds.lamps.push_back(l);
  }
  std::int64_t t = 1'700'000'000'123'456'789;
  for (int i = 0; i < 20; ++i) {
    t += 33'333'333 + static_cast<std::int64_t>(1000 * u(rng));
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", i);
    ds.frames.push_back({t, name});
    ds.groundtruth.push_back({t, Pose::from_quaternion(random_unit_quaternion(rng),
                                                       Eigen::Vector3d(u(rng), u(rng), 1.0 + u(rng)))});
  }
  std::int64_t ti = 1'700'000'000'100'000'000;
  for (int i = 0; i < 150; ++i) {
    ti += 5'000'000;
    Eigen::Quaterniond q = random_unit_quaternion(rng);
    if (i % 2) q.coeffs() = -q.coeffs();  // imu.csv keeps the sign it is given
    ds.imu.push_back({ti, q});
  }
  return ds;
}

}  // namespace

TEST_CASE("write_dataset_index then read_dataset gives the same dataset, bit for bit") {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const Dataset a = random_dataset(rng);
    TempDir dir;
    write_dataset_index(dir.str(), a);
    REQUIRE(fs::is_directory(dir.path / "frames"));
    const Dataset b = read_dataset(dir.str());
    CHECK(b.root == dir.str());
    CHECK(b.camera_format == CalibrationFormat::kOpenCV);
    CHECK(b.camera.width == a.camera.width);
    CHECK(b.camera.height == a.camera.height);
    CHECK(b.camera.K == a.camera.K);
    CHECK(b.camera.distortion == a.camera.distortion);
    CHECK(b.camera.line_time_s == a.camera.line_time_s);
    CHECK(b.camera.readout == a.camera.readout);
    CHECK(b.camera.exposure_s == a.camera.exposure_s);
    CHECK(b.leds.map_north_rad == a.leds.map_north_rad);
    REQUIRE(b.leds.lamps.size() == a.leds.lamps.size());
    for (std::size_t i = 0; i < a.leds.lamps.size(); ++i) {
      CHECK(b.leds.lamps[i].id == a.leds.lamps[i].id);
      CHECK(b.leds.lamps[i].position_m == a.leds.lamps[i].position_m);
      CHECK(b.leds.lamps[i].radius_m == a.leds.lamps[i].radius_m);
      CHECK(b.leds.lamps[i].frequency_hz == a.leds.lamps[i].frequency_hz);
      CHECK(b.leds.lamps[i].duty_cycle == a.leds.lamps[i].duty_cycle);
    }
    REQUIRE(b.frames.size() == a.frames.size());
    for (std::size_t i = 0; i < a.frames.size(); ++i) {
      CHECK(b.frames[i].timestamp_ns == a.frames[i].timestamp_ns);
      CHECK(b.frames[i].filename == a.frames[i].filename);
    }
    CHECK(b.frame_path(3) == (dir.path / "frames" / "000003.png").string());
    REQUIRE(b.imu.size() == a.imu.size());
    for (std::size_t i = 0; i < a.imu.size(); ++i) {
      CHECK(b.imu[i].timestamp_ns == a.imu[i].timestamp_ns);
      CHECK(b.imu[i].q_enu_cam.coeffs() == a.imu[i].q_enu_cam.coeffs());
    }
    REQUIRE(b.groundtruth.size() == a.groundtruth.size());
    for (std::size_t i = 0; i < a.groundtruth.size(); ++i) {
      CHECK(b.groundtruth[i].timestamp_ns == a.groundtruth[i].timestamp_ns);
      CHECK(b.groundtruth[i].map_from_cam.t == a.groundtruth[i].map_from_cam.t);
      // The file stores a quaternion, the Pose a matrix: R -> q -> R is exact to
      // rounding, a few ulps (clang's -O1 code lands 1e-15 off where GCC's does not).
      CHECK((b.groundtruth[i].map_from_cam.R - a.groundtruth[i].map_from_cam.R).cwiseAbs().maxCoeff() < 1e-14);
    }
    // Writing what was read gives the same camera, LED map, frames and imu files.
    TempDir again;
    write_dataset_index(again.str(), b);
    for (const char* f : {"camera.yaml", "leds.yaml", "frames.csv", "imu.csv"})
      CHECK(read_file(dir.path / f) == read_file(again.path / f));
  }
}

TEST_CASE("write_dataset_index leaves out empty optional files and removes stale ones") {
  std::mt19937 rng(3);
  Dataset a = random_dataset(rng);
  TempDir dir;
  write_dataset_index(dir.str(), a);
  REQUIRE(fs::exists(dir.path / "imu.csv"));
  a.imu.clear();
  a.groundtruth.clear();
  write_dataset_index(dir.str(), a);
  CHECK_FALSE(fs::exists(dir.path / "imu.csv"));
  CHECK_FALSE(fs::exists(dir.path / "groundtruth.csv"));
  const Dataset b = read_dataset(dir.str());
  CHECK_FALSE(b.has_imu());
  CHECK_FALSE(b.has_groundtruth());
}

TEST_CASE("write_dataset_index refuses what would not read back, before writing") {
  std::mt19937 rng(5);
  Dataset a = random_dataset(rng);
  TempDir dir;
  const fs::path out = dir.path / "ds";
  SECTION("non-increasing frame timestamps") {
    a.frames[4].timestamp_ns = a.frames[3].timestamp_ns;
    expect_error([&] { write_dataset_index(out.string(), a); }, "frames.csv", 6, "timestamp_ns", "not increasing");
  }
  SECTION("filename with a comma") {
    a.frames[0].filename = "a,b.png";
    expect_error([&] { write_dataset_index(out.string(), a); }, "frames.csv", 2, "filename", "comma");
  }
  SECTION("duplicate lamp id") {
    a.leds.lamps[2].id = a.leds.lamps[0].id;
    expect_error([&] { write_dataset_index(out.string(), a); }, "leds.yaml", 0, "leds", "duplicate id");
  }
  SECTION("zero focal length") {
    a.camera.K(0, 0) = 0.0;
    expect_error([&] { write_dataset_index(out.string(), a); }, "camera.yaml", 0, "camera", "focal length");
  }
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("save_led_map writes map_north_deg short and exact") {
  TempDir dir;
  const std::string p = (dir.path / "leds.yaml").string();
  LedMap m;
  m.lamps.push_back({"A", Eigen::Vector3d(0, 0, 3), 0.075, 1000.0, 0.5});
  for (const double deg : {0.0, 30.0, 123.456, 359.9, -12.5}) {
    m.map_north_rad = deg_to_rad(deg);
    save_led_map(m, p);
    CHECK(read_file(p).find("map_north_deg: " + [&] {
      std::ostringstream os;
      os << deg;
      return os.str();
    }() + "\n") != std::string::npos);
    CHECK(load_led_map(p).map_north_rad == m.map_north_rad);
  }
}

TEST_CASE("save_camera writes a file OpenCV's FileStorage reads") {
  Camera cam;
  cam.width = 1920;
  cam.height = 1080;
  cam.K << 1400.123456789, 0.0, 959.5, 0.0, 1400.5, 539.25, 0.0, 0.0, 1.0;
  cam.distortion << -0.1, 0.02, 0.001, -0.002, 0.003, 0.0, 0.0, 0.0;
  cam.line_time_s = 1.0 / 33750.0;
  cam.exposure_s = 1e-4;  // written "1e-04"
  TempDir dir;
  const std::string p = (dir.path / "camera.yaml").string();
  save_camera(cam, p);
  CHECK(read_file(p).rfind("%YAML:1.0\n", 0) == 0);
  cv::FileStorage fs(p, cv::FileStorage::READ);
  REQUIRE(fs.isOpened());
  cv::Mat K, d;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> d;
  CHECK(static_cast<int>(fs["image_width"]) == 1920);
  REQUIRE(K.rows == 3);
  REQUIRE(K.cols == 3);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) CHECK(K.at<double>(r, c) == cam.K(r, c));
  REQUIRE(d.total() == 5);
  for (int i = 0; i < 5; ++i) CHECK(d.at<double>(i) == cam.distortion[i]);
  CHECK(static_cast<double>(fs["line_time_s"]) == cam.line_time_s);
  CHECK(static_cast<std::string>(fs["readout"]) == "rows");
  CHECK(static_cast<double>(fs["exposure_s"]) == 1e-4);
}

namespace {
// A locale as a German desktop has it: decimal comma, '.' grouping every 3 digits.
struct GermanNumbers : std::numpunct<char> {
  char do_decimal_point() const override { return ','; }
  char do_thousands_sep() const override { return '.'; }
  std::string do_grouping() const override { return "\3"; }
};
}  // namespace

TEST_CASE("files do not depend on the application's locale") {
  std::mt19937 rng(9);
  const Dataset a = random_dataset(rng);
  TempDir plain, german;
  write_dataset_index(plain.str(), a);
  const std::locale before = std::locale::global(std::locale(std::locale::classic(), new GermanNumbers));
  // The C library's locale too, when the system has one with a decimal comma.
  std::string c_before = std::setlocale(LC_ALL, nullptr);
  const bool have_c_locale = std::setlocale(LC_ALL, "de_DE.UTF-8") || std::setlocale(LC_ALL, "de_DE.utf8");
  std::ostringstream tum;
  write_tum(tum, 1'500'000'000, a.groundtruth[0].map_from_cam);
  write_dataset_index(german.str(), a);
  const Dataset b = read_dataset(german.str());
  std::setlocale(LC_ALL, c_before.c_str());
  std::locale::global(before);
  if (!have_c_locale) WARN("no de_DE C locale installed: only the C++ global locale was switched");
  for (const char* f : {"camera.yaml", "leds.yaml", "frames.csv", "imu.csv", "groundtruth.csv"})
    CHECK(read_file(plain.path / f) == read_file(german.path / f));
  CHECK(b.camera.K == a.camera.K);
  CHECK(b.leds.lamps[0].radius_m == a.leds.lamps[0].radius_m);
  CHECK(tum.str().find(',') == std::string::npos);
  CHECK(tum.str().rfind("1.500000000 ", 0) == 0);
}

TEST_CASE("the contract's example dataset reads") {
  const Dataset ds = read_dataset((kData / "contract").string());
  CHECK(ds.camera_format == CalibrationFormat::kOpenCV);
  CHECK(ds.camera.width == 1920);
  CHECK(ds.camera.height == 1080);
  CHECK(ds.camera.fx() == 1400.0);
  CHECK(ds.camera.cx() == 959.5);
  CHECK(ds.camera.cy() == 539.5);
  CHECK(ds.camera.distortion[0] == -0.12);
  CHECK(ds.camera.distortion[3] == -2.0e-4);
  CHECK(ds.camera.line_time_s == 2.962962962962963e-05);
  CHECK(ds.camera.exposure_s == 1.0e-4);
  CHECK(ds.camera.readout == Readout::kRows);
  // leds.yaml is the contract's example, flow-style maps.
  CHECK(ds.leds.map_north_rad == Approx(deg_to_rad(30.0)).epsilon(1e-15));
  REQUIRE(ds.leds.lamps.size() == 2);
  CHECK(ds.leds.lamps[0].id == "L01");
  CHECK(ds.leds.lamps[1].id == "L02");
  CHECK(ds.leds.lamps[1].position_m == Eigen::Vector3d(1.2, 0.0, 3.0));
  CHECK(ds.leds.lamps[1].radius_m == 0.075);
  CHECK(ds.leds.lamps[1].frequency_hz == 1600.0);
  CHECK(ds.leds.lamps[1].duty_cycle == 0.3);
  REQUIRE(ds.frames.size() == 3);
  CHECK(ds.frames[2].timestamp_ns == 1066666667);
  CHECK(ds.frames[2].filename == "000002.png");
  REQUIRE(ds.imu.size() == 5);
  CHECK(ds.imu[1].q_enu_cam.x() == Approx(std::sin(deg_to_rad(0.5))));
  REQUIRE(ds.groundtruth.size() == 3);
  const auto gt = groundtruth_at(ds, 1066666667);
  REQUIRE(gt);
  CHECK(gt->t == Eigen::Vector3d(0.54, 0.25, 1.0));
  CHECK((gt->R - rot_z(kPi / 2)).norm() < 1e-15);
}

TEST_CASE("camera.yaml with and without %YAML:1.0, opencv-matrix or plain sequences") {
  const CameraFile with = load_camera_file((kData / "contract" / "camera.yaml").string());
  TempDir dir;
  std::string text = read_file(kData / "contract" / "camera.yaml");
  SECTION("without the %YAML:1.0 line") {
    text.erase(0, text.find('\n') + 1);
  }
  SECTION("without %YAML:1.0 and ---") {
    text.erase(0, text.find('\n') + 1);
    text.erase(0, text.find('\n') + 1);
  }
  SECTION("with CRLF line ends") {
    std::string crlf;
    for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    text = crlf;
  }
  write_file(dir.path / "camera.yaml", text);
  const CameraFile without = load_camera_file((dir.path / "camera.yaml").string());
  CHECK(without.camera.K == with.camera.K);
  CHECK(without.camera.distortion == with.camera.distortion);
  CHECK(without.camera.line_time_s == with.camera.line_time_s);
}

TEST_CASE("leds.yaml with and without %YAML:1.0, and with a standard %YAML 1.2 directive") {
  const LedMap with = load_led_map((kData / "contract" / "leds.yaml").string());
  std::string text = read_file(kData / "contract" / "leds.yaml");
  text.erase(0, text.find('\n') + 1);  // drop "%YAML:1.0"
  TempDir dir;
  SECTION("no directive") { write_file(dir.path / "leds.yaml", text); }
  SECTION("no directive, no ---") { write_file(dir.path / "leds.yaml", text.substr(text.find('\n') + 1)); }
  SECTION("%YAML 1.2") { write_file(dir.path / "leds.yaml", "%YAML 1.2\n" + text); }
  const LedMap m = load_led_map((dir.path / "leds.yaml").string());
  REQUIRE(m.lamps.size() == with.lamps.size());
  CHECK(m.map_north_rad == with.map_north_rad);
  CHECK(m.lamps[1].position_m == with.lamps[1].position_m);
}

TEST_CASE("camera files: distortion with 0, 4, 5 and 8 coefficients") {
  SECTION("plain sequences, no %YAML line, N = 4") {
    const CameraFile f = load_camera_file((kData / "camera" / "opencv_plain_no_directive.yaml").string());
    CHECK(f.format == CalibrationFormat::kOpenCV);
    CHECK(f.camera.width == 1280);
    CHECK(f.camera.fy() == 1001.0);
    CHECK(f.camera.cx() == 639.5);
    DistortionCoeffs d = DistortionCoeffs::Zero();
    d.head<4>() << -0.2, 0.05, 0.001, -0.001;
    CHECK(f.camera.distortion == d);
    CHECK(f.camera.line_time_s == 4.6e-05);
    CHECK(f.camera.readout == Readout::kRows);
    CHECK(f.camera.exposure_s == 0.0);
  }
  SECTION("N = 0 (empty sequence), readout columns") {
    const Camera c = load_camera((kData / "camera" / "opencv_n0.yaml").string());
    CHECK_FALSE(c.has_distortion());
    CHECK(c.readout == Readout::kColumns);
    CHECK(c.line_count() == 640);
  }
  SECTION("N = 5") {
    const Camera c = load_camera((kData / "contract" / "camera.yaml").string());
    CHECK(c.distortion[2] == 1.0e-4);
    CHECK(c.distortion[4] == 0.0);
  }
  SECTION("N = 8 as an 8x1 matrix") {
    const Camera c = load_camera((kData / "camera" / "opencv_n8.yaml").string());
    DistortionCoeffs d;
    d << 0.1, -0.2, 0.001, 0.002, 0.03, 0.01, -0.02, 0.005;
    CHECK(c.distortion == d);
    CHECK(c.exposure_s == 5.0e-4);
  }
  SECTION("absent (dt: f matrix)") {
    const Camera c = load_camera((kData / "camera" / "opencv_no_distortion.yaml").string());
    CHECK_FALSE(c.has_distortion());
    CHECK(c.fx() == 700.0);
  }
}

TEST_CASE("a ROS camera_calibration YAML with line_time_s is read and named") {
  const CameraFile f = load_camera_file((kData / "camera" / "ros_plumb_bob.yaml").string());
  CHECK(f.format == CalibrationFormat::kROS);
  CHECK(to_string(f.format) == "ROS camera_calibration");
  CHECK(f.camera.width == 1280);
  CHECK(f.camera.height == 720);
  Eigen::Matrix3d K;
  K << 1012.5, 0, 641.25, 0, 1013.75, 362.5, 0, 0, 1;
  CHECK(f.camera.K == K);
  DistortionCoeffs d = DistortionCoeffs::Zero();
  d.head<5>() << -0.31, 0.11, 0.0012, -0.0007, 0.0;
  CHECK(f.camera.distortion == d);
  CHECK(f.camera.line_time_s == 2.5e-05);
  CHECK(f.camera.exposure_s == 0.0002);
}

TEST_CASE("a Kalibr camchain.yaml with line_time_s is read and named") {
  const CameraFile f = load_camera_file((kData / "camera" / "kalibr_camchain.yaml").string());
  CHECK(f.format == CalibrationFormat::kKalibr);
  CHECK(to_string(f.format) == "Kalibr camchain");
  CHECK(f.camera.width == 752);
  CHECK(f.camera.height == 480);
  CHECK(f.camera.fx() == 458.654);
  CHECK(f.camera.fy() == 457.296);
  CHECK(f.camera.cx() == 367.215);
  CHECK(f.camera.cy() == 248.375);
  CHECK(f.camera.K(0, 1) == 0.0);
  DistortionCoeffs d = DistortionCoeffs::Zero();
  d.head<4>() << -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05;  // radtan = OpenCV k1 k2 p1 p2
  CHECK(f.camera.distortion == d);
  CHECK(f.camera.line_time_s == 3.0e-05);
  CHECK(f.camera.readout == Readout::kColumns);

  SECTION("rolling-shutter keys at the top level") {
    TempDir dir;
    write_file(dir.path / "camchain.yaml",
               "cam0:\n  intrinsics: [400, 400, 320, 240]\n  resolution: [640, 480]\n"
               "  distortion_model: radtan\n  distortion_coeffs: [0, 0, 0, 0]\n"
               "line_time_s: 1.0e-05\n");
    const CameraFile g = load_camera_file((dir.path / "camchain.yaml").string());
    CHECK(g.format == CalibrationFormat::kKalibr);
    CHECK(g.camera.line_time_s == 1.0e-05);
  }
}

TEST_CASE("Kalibr's rolling-shutter output: cam0.line_delay is line_time_s") {
  // Layout of kalibr_calibrate_rs_cameras' result (ethz-asl/kalibr PR #416).
  const CameraFile f = load_camera_file((kData / "camera" / "kalibr_rs_line_delay.yaml").string());
  CHECK(f.format == CalibrationFormat::kKalibr);
  CHECK(f.camera.line_time_s == 3.3966922363735363e-05);
  CHECK(f.camera.distortion[3] == 0.000820039786788532);  // sequence continued on the next line
  CHECK(f.camera.width == 640);
}

// --- Broken configuration and index: one clear error each ----------------------------

TEST_CASE("missing or empty dataset folder") {
  TempDir dir;
  expect_error([&] { read_dataset(dir.str()); }, dir.path.filename().string(), 0, "dataset", "folder is empty");
  expect_error([&] { read_dataset((dir.path / "nope").string()); }, "nope", 0, "dataset", "does not exist");
}

TEST_CASE("missing required files") {
  ContractCopy ds;
  SECTION("camera.yaml") {
    fs::remove(ds / "camera.yaml");
    expect_error([&] { read_dataset(ds.dir.str()); }, "camera.yaml", 0, "file", "required file is missing");
  }
  SECTION("leds.yaml") {
    fs::remove(ds / "leds.yaml");
    expect_error([&] { read_dataset(ds.dir.str()); }, "leds.yaml", 0, "file", "required file is missing");
  }
  SECTION("frames.csv") {
    fs::remove(ds / "frames.csv");
    expect_error([&] { read_dataset(ds.dir.str()); }, "frames.csv", 0, "file", "required file is missing");
  }
  SECTION("frames/") {
    fs::remove_all(ds / "frames");
    expect_error([&] { read_dataset(ds.dir.str()); }, "frames", 0, "frames", "required folder is missing");
  }
}

TEST_CASE("broken camera.yaml") {
  ContractCopy ds;
  const std::string good = read_file(ds / "camera.yaml");
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    REQUIRE(at != std::string::npos);
    s.replace(at, from.size(), to);
    write_file(ds / "camera.yaml", s);
  };
  auto read = [&] { read_dataset(ds.dir.str()); };
  SECTION("unparsable YAML (unclosed flow sequence) names the line where the parser stops") {
    // The sequence opened on line 14 swallows the next lines; yaml-cpp notices at
    // line 17, column 8 ("readout: rows"), where a mapping cannot continue a flow sequence.
    replace("data: [ -1.2e-01, 3.5e-02, 1.0e-04, -2.0e-04, 0. ]", "data: [ -1.2e-01, 3.5e-02,\nline_time_s: [");
    const DatasetError e = expect_error(read, "camera.yaml", 17, "yaml", "unparsable YAML");
    CHECK(e.message.find("column") != std::string::npos);
  }
  SECTION("tab indentation / bad mapping") {
    replace("image_height: 1080", "image_height: 1080: 3");
    expect_error(read, "camera.yaml", 4, "yaml", "unparsable YAML");
  }
  SECTION("missing key") {
    replace("line_time_s: 2.962962962962963e-05\n", "");
    expect_error(read, "camera.yaml", 3, "line_time_s", "missing key 'line_time_s'");
  }
  SECTION("missing camera_matrix") {
    replace("camera_matrix:", "camera_matrixx:");
    expect_error(read, "camera.yaml", 3, "camera_matrix", "missing key 'camera_matrix'");
  }
  SECTION("zero focal length") {
    replace("data: [ 1.4e+03, 0., 9.595e+02", "data: [ 0., 0., 9.595e+02");
    expect_error(read, "camera.yaml", 5, "camera_matrix", "focal length must be > 0");
  }
  SECTION("NaN focal length") {
    replace("data: [ 1.4e+03, 0., 9.595e+02", "data: [ .nan, 0., 9.595e+02");
    expect_error(read, "camera.yaml", 9, "camera_matrix.data[0]", "finite");
  }
  SECTION("matrix data count does not match rows x cols") {
    replace("0., 0., 1. ]", "0., 0. ]");
    expect_error(read, "camera.yaml", 9, "camera_matrix.data", "has 8 numbers, rows x cols = 3 x 3");
  }
  SECTION("6 distortion coefficients") {
    replace("cols: 5", "cols: 6");
    replace("cols: 5\n   dt: d\n   data: [ -1.2e-01, 3.5e-02, 1.0e-04, -2.0e-04, 0. ]",
            "cols: 6\n   dt: d\n   data: [ -1.2e-01, 3.5e-02, 1.0e-04, -2.0e-04, 0., 0. ]");
    expect_error(read, "camera.yaml", 10, "distortion_coefficients", "expected 0, 4, 5 or 8 coefficients");
  }
  SECTION("not a number") {
    replace("image_width: 1920", "image_width: wide");
    expect_error(read, "camera.yaml", 3, "image_width", "expected an integer, found 'wide'");
  }
  SECTION("bad readout") {
    replace("readout: rows", "readout: diagonal");
    expect_error(read, "camera.yaml", 16, "readout", "expected 'rows' or 'columns'");
  }
  SECTION("negative line time") {
    replace("line_time_s: 2.962962962962963e-05", "line_time_s: -1e-5");
    expect_error(read, "camera.yaml", 15, "line_time_s", "must be a finite number >= 0");
  }
  SECTION("empty file") {
    write_file(ds / "camera.yaml", "");
    expect_error(read, "camera.yaml", 0, "yaml", "file is empty");
  }
}

TEST_CASE("broken ROS and Kalibr calibration files") {
  TempDir dir;
  const fs::path p = dir.path / "cam.yaml";
  SECTION("ROS: unsupported distortion model") {
    std::string s = read_file(kData / "camera" / "ros_plumb_bob.yaml");
    s.replace(s.find("plumb_bob"), 9, "equidistant");
    write_file(p, s);
    expect_error([&] { load_camera_file(p.string()); }, "cam.yaml", 8, "distortion_model", "'equidistant' is not supported");
  }
  SECTION("ROS: no line_time_s") {
    std::string s = read_file(kData / "camera" / "ros_plumb_bob.yaml");
    s.erase(s.find("line_time_s"));
    write_file(p, s);
    expect_error([&] { load_camera_file(p.string()); }, "cam.yaml", 1, "line_time_s", "rolling-shutter line period");
  }
  SECTION("Kalibr: three intrinsics") {
    std::string s = read_file(kData / "camera" / "kalibr_camchain.yaml");
    s.replace(s.find("458.654, "), 9, "");
    write_file(p, s);
    expect_error([&] { load_camera_file(p.string()); }, "cam.yaml", 11, "cam0.intrinsics", "expected [fu, fv, pu, pv]");
  }
  SECTION("Kalibr: zero focal length") {
    std::string s = read_file(kData / "camera" / "kalibr_camchain.yaml");
    s.replace(s.find("458.654"), 7, "0");
    write_file(p, s);
    expect_error([&] { load_camera_file(p.string()); }, "cam.yaml", 11, "cam0.intrinsics", "focal length must be > 0");
  }
  SECTION("Kalibr: equidistant") {
    std::string s = read_file(kData / "camera" / "kalibr_camchain.yaml");
    s.replace(s.find("radtan"), 6, "equidistant");
    write_file(p, s);
    expect_error([&] { load_camera_file(p.string()); }, "cam.yaml", 10, "cam0.distortion_model", "not supported");
  }
}

TEST_CASE("broken leds.yaml") {
  ContractCopy ds;
  const std::string good = read_file(ds / "leds.yaml");
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.rfind(from);
    REQUIRE(at != std::string::npos);
    s.replace(at, from.size(), to);
    write_file(ds / "leds.yaml", s);
  };
  auto read = [&] { read_dataset(ds.dir.str()); };
  SECTION("duplicate lamp ids") {
    replace("\"L02\"", "\"L01\"");
    expect_error(read, "leds.yaml", 6, "leds[1].id", "duplicate id 'L01' (first at line 5)");
  }
  SECTION("NaN radius") {
    replace("radius: 0.075", "radius: .nan");
    expect_error(read, "leds.yaml", 6, "leds[1].radius", "must be a finite number");
  }
  SECTION("NaN radius, OpenCV's spelling") {
    replace("radius: 0.075", "radius: .Nan");
    expect_error(read, "leds.yaml", 6, "leds[1].radius", "must be a finite number");
  }
  SECTION("infinite frequency") {
    replace("frequency_hz: 1600.0", "frequency_hz: .Inf");
    expect_error(read, "leds.yaml", 6, "leds[1].frequency_hz", "must be a finite number");
  }
  SECTION("nan radius, C spelling") {
    replace("radius: 0.075", "radius: nan");
    expect_error(read, "leds.yaml", 6, "leds[1].radius", "must be a finite number");
  }
  SECTION("zero radius") {
    replace("radius: 0.075", "radius: 0");
    expect_error(read, "leds.yaml", 6, "leds[1].radius", "must be > 0");
  }
  SECTION("negative radius") {
    replace("radius: 0.075", "radius: -0.075");
    expect_error(read, "leds.yaml", 6, "leds[1].radius", "must be > 0");
  }
  SECTION("duty cycle 1") {
    replace("duty_cycle: 0.3", "duty_cycle: 1.0");
    expect_error(read, "leds.yaml", 6, "leds[1].duty_cycle", "must be in (0, 1)");
  }
  SECTION("missing frequency") {
    replace("frequency_hz: 1600.0, ", "");
    expect_error(read, "leds.yaml", 6, "leds[1].frequency_hz", "missing key 'frequency_hz'");
  }
  SECTION("duplicate key in a lamp") {
    replace("duty_cycle: 0.3 }", "duty_cycle: 0.3, radius: 0.1 }");
    expect_error(read, "leds.yaml", 6, "leds[1].radius", "duplicate key 'radius'");
  }
  SECTION("two-number position") {
    replace("[ 1.2, 0.0, 3.0 ]", "[ 1.2, 0.0 ]");
    expect_error(read, "leds.yaml", 6, "leds[1].position", "expected [x, y, z]");
  }
  SECTION("unparsable (unclosed map)") {
    replace("duty_cycle: 0.3 }", "duty_cycle: 0.3");
    const DatasetError e = expect_error(read, "leds.yaml", 7, "yaml", "unparsable YAML");
    (void)e;
  }
}

TEST_CASE("broken frames.csv") {
  ContractCopy ds;
  auto read = [&] { read_dataset(ds.dir.str()); };
  SECTION("wrong header") {
    write_file(ds / "frames.csv", "timestamp,file\n1000,000000.png\n");
    expect_error(read, "frames.csv", 1, "header", "expected 'timestamp_ns,filename', found 'timestamp,file'");
  }
  SECTION("wrong column count") {
    write_file(ds / "frames.csv", "timestamp_ns,filename\n1000,000000.png\n2000,000001.png,extra\n");
    expect_error(read, "frames.csv", 3, "columns", "expected 2 columns (timestamp_ns,filename), found 3");
  }
  SECTION("malformed timestamp") {
    write_file(ds / "frames.csv", "timestamp_ns,filename\n1000,000000.png\n20x0,000001.png\n");
    expect_error(read, "frames.csv", 3, "timestamp_ns", "not an integer (nanoseconds): '20x0'");
  }
  SECTION("fractional timestamp") {
    write_file(ds / "frames.csv", "timestamp_ns,filename\n1.5,000000.png\n");
    expect_error(read, "frames.csv", 2, "timestamp_ns", "not an integer");
  }
  SECTION("empty filename") {
    write_file(ds / "frames.csv", "timestamp_ns,filename\n1000, \n");
    expect_error(read, "frames.csv", 2, "filename", "is empty");
  }
  SECTION("non-monotonic timestamps, line as an editor shows it (blank line counted)") {
    write_file(ds / "frames.csv",
               "timestamp_ns,filename\n0,a.png\n500,b.png\n\n2000,c.png\n3000,d.png\n1000,e.png\n");
    expect_error(read, "frames.csv", 7, "timestamp_ns", "not increasing (1000 after 3000)");
  }
  SECTION("equal timestamps") {
    write_file(ds / "frames.csv", "timestamp_ns,filename\n1000,a.png\n1000,b.png\n");
    expect_error(read, "frames.csv", 3, "timestamp_ns", "not increasing (1000 after 1000)");
  }
  SECTION("only the header") {
    write_file(ds / "frames.csv", "timestamp_ns,filename\n");
    expect_error(read, "frames.csv", 2, "frames", "no frames");
  }
  SECTION("empty file") {
    write_file(ds / "frames.csv", "");
    expect_error(read, "frames.csv", 0, "header", "file is empty");
  }
}

TEST_CASE("broken imu.csv and groundtruth.csv") {
  ContractCopy ds;
  auto read = [&] { read_dataset(ds.dir.str()); };
  SECTION("imu header in the wrong quaternion order") {
    write_file(ds / "imu.csv", "timestamp_ns,qx,qy,qz,qw\n0,0,0,0,1\n");
    expect_error(read, "imu.csv", 1, "header", "expected 'timestamp_ns,qw,qx,qy,qz'");
  }
  SECTION("non-unit quaternion") {
    write_file(ds / "imu.csv", "timestamp_ns,qw,qx,qy,qz\n0,1,0,0,0\n10,0.5,0,0,0\n");
    expect_error(read, "imu.csv", 3, "qw,qx,qy,qz", "quaternion is not unit (norm 0.5)");
  }
  SECTION("NaN in imu") {
    write_file(ds / "imu.csv", "timestamp_ns,qw,qx,qy,qz\n0,1,0,nan,0\n");
    expect_error(read, "imu.csv", 2, "qy", "must be finite");
  }
  SECTION("imu non-monotonic") {
    write_file(ds / "imu.csv", "timestamp_ns,qw,qx,qy,qz\n10,1,0,0,0\n5,1,0,0,0\n");
    expect_error(read, "imu.csv", 3, "timestamp_ns", "not increasing (5 after 10)");
  }
  SECTION("groundtruth missing a column") {
    write_file(ds / "groundtruth.csv", "timestamp_ns,x,y,z,qw,qx,qy,qz\n0,1,2,3,1,0,0\n");
    expect_error(read, "groundtruth.csv", 2, "columns", "expected 8 columns");
  }
  SECTION("groundtruth NaN position") {
    write_file(ds / "groundtruth.csv", "timestamp_ns,x,y,z,qw,qx,qy,qz\n0,1,NaN,3,1,0,0,0\n");
    expect_error(read, "groundtruth.csv", 2, "y", "must be finite");
  }
  SECTION("groundtruth word for a number") {
    write_file(ds / "groundtruth.csv", "timestamp_ns,x,y,z,qw,qx,qy,qz\n0,1,2,three,1,0,0,0\n");
    expect_error(read, "groundtruth.csv", 2, "z", "not a number: 'three'");
  }
}

TEST_CASE("small quaternion deviations are renormalised") {
  ContractCopy ds;
  write_file(ds / "imu.csv", "timestamp_ns,qw,qx,qy,qz\n0,0.7071,0.7071,0,0\n10,1.0004,0,0,0\n");
  const Dataset d = read_dataset(ds.dir.str());
  REQUIRE(d.imu.size() == 2);
  CHECK(d.imu[0].q_enu_cam.norm() == Approx(1.0).epsilon(1e-15));
  CHECK(d.imu[0].q_enu_cam.w() == Approx(std::sqrt(0.5)).epsilon(1e-15));
  CHECK(d.imu[1].q_enu_cam.w() == 1.0);
}

// --- Attitude interpolation ---------------------------------------------------------

TEST_CASE("interpolate_attitude is the constant-rate rotation between samples") {
  std::mt19937 rng(11);
  std::normal_distribution<double> n;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::Quaterniond q0 = random_unit_quaternion(rng);
    const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const double angle = 3.0 * u01(rng);  // up to ~172 degrees
    const Eigen::Quaterniond q1 = q0 * Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis));
    // Store q1 with either sign: the same rotation, the interpolation must not care.
    Eigen::Quaterniond q1_stored = q1;
    if (trial % 2) q1_stored.coeffs() = -q1.coeffs();
    const std::vector<AttitudeSample> s = {{1000, q0}, {11000, q1_stored}};
    const std::int64_t t = 1000 + static_cast<std::int64_t>(10000 * u01(rng));
    const double frac = (t - 1000) / 10000.0;
    // Independent construction: rotate by frac of the angle about the fixed body axis.
    const Eigen::Quaterniond expected = q0 * Eigen::Quaterniond(Eigen::AngleAxisd(frac * angle, axis));
    const auto got = interpolate_attitude(s, t);
    REQUIRE(got);
    CHECK(got->angularDistance(expected) < 1e-12);
    CHECK(std::abs(got->norm() - 1.0) < 1e-15);
  }
}

TEST_CASE("interpolate_attitude: exact samples, and no extrapolation beyond one sample period") {
  const Eigen::Quaterniond a(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond b(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond c(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  // Periods: 10 ms at the start, 20 ms at the end.
  const std::vector<AttitudeSample> s = {{0, a}, {10'000'000, b}, {30'000'000, c}};
  auto dist = [](const std::optional<Eigen::Quaterniond>& q, const Eigen::Quaterniond& r) {
    REQUIRE(q);
    return q->angularDistance(r);
  };
  CHECK(dist(interpolate_attitude(s, 0), a) < 1e-15);
  CHECK(dist(interpolate_attitude(s, 10'000'000), b) < 1e-15);
  CHECK(dist(interpolate_attitude(s, 30'000'000), c) < 1e-15);
  CHECK(dist(interpolate_attitude(s, 20'000'000), Eigen::Quaterniond(Eigen::AngleAxisd(0.25, Eigen::Vector3d::UnitZ()))) <
        1e-15);
  // Within one period outside: the end sample, not an extrapolation.
  CHECK(dist(interpolate_attitude(s, -5'000'000), a) < 1e-15);
  CHECK(dist(interpolate_attitude(s, -10'000'000), a) < 1e-15);
  CHECK_FALSE(interpolate_attitude(s, -10'000'001));
  CHECK(dist(interpolate_attitude(s, 50'000'000), c) < 1e-15);
  CHECK_FALSE(interpolate_attitude(s, 50'000'001));
  CHECK_FALSE(interpolate_attitude(s, std::numeric_limits<std::int64_t>::min()));
  CHECK_FALSE(interpolate_attitude(s, std::numeric_limits<std::int64_t>::max()));
  CHECK_FALSE(interpolate_attitude({}, 0));
  const std::vector<AttitudeSample> one = {{100, a}};
  CHECK(interpolate_attitude(one, 100));
  CHECK_FALSE(interpolate_attitude(one, 101));
}

TEST_CASE("groundtruth_at: nearest sample within 1 ms") {
  Dataset ds;
  ds.groundtruth = {{1'000'000'000, Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 0, 0)}},
                    {1'033'333'333, Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(2, 0, 0)}}};
  CHECK(groundtruth_at(ds, 1'000'000'000)->t.x() == 1.0);
  CHECK(groundtruth_at(ds, 1'033'333'333)->t.x() == 2.0);
  CHECK(groundtruth_at(ds, 1'000'999'999)->t.x() == 1.0);
  CHECK(groundtruth_at(ds, 1'032'400'000)->t.x() == 2.0);
  CHECK_FALSE(groundtruth_at(ds, 1'002'000'000));
  CHECK_FALSE(groundtruth_at(ds, 0));
  CHECK_FALSE(groundtruth_at(Dataset{}, 0));
}

// --- Images and TUM ---------------------------------------------------------------

TEST_CASE("write_png and read_image round trip 8/16-bit grey and colour") {
  TempDir dir;
  std::mt19937 rng(1);
  for (const PixelDepth depth : {PixelDepth::k8U, PixelDepth::k16U}) {
    for (const int channels : {1, 3, 4}) {
      Image img(37, 23, channels, depth);
      for (auto& b : img.bytes) b = static_cast<std::uint8_t>(rng());
      const std::string p = (dir.path / ("img_" + std::to_string(channels) + ".png")).string();
      write_png(p, img);
      const Image back = read_image(p);
      CHECK(back.width == 37);
      CHECK(back.height == 23);
      CHECK(back.channels == channels);
      CHECK(back.depth == depth);
      CHECK(back.bytes == img.bytes);
    }
  }
}

TEST_CASE("read_image: missing, truncated and non-image files are DatasetErrors") {
  TempDir dir;
  Image img(640, 480, 1, PixelDepth::k8U);
  std::mt19937 rng(2);
  for (auto& b : img.bytes) b = static_cast<std::uint8_t>(rng());
  const fs::path good = dir.path / "good.png";
  write_png(good.string(), img);
  const std::string bytes = read_file(good);
  write_file(dir.path / "truncated.png", bytes.substr(0, bytes.size() / 2));
  write_file(dir.path / "text.png", "this is not a PNG\n");
  expect_error([&] { read_image((dir.path / "missing.png").string()); }, "missing.png", 0, "image", "not found");
  expect_error([&] { read_image((dir.path / "truncated.png").string()); }, "truncated.png", 0, "image", "cannot decode");
  expect_error([&] { read_image((dir.path / "text.png").string()); }, "text.png", 0, "image", "cannot decode");
  expect_error([&] { write_png((dir.path / "no" / "such" / "dir.png").string(), img); }, "dir.png", 0, "image",
               "cannot create file");
}

TEST_CASE("write_tum writes seconds with 9 decimals and the quaternion w last") {
  std::ostringstream os;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()));
  write_tum(os, 1'700'000'000'000'000'001, Pose::from_quaternion(q, Eigen::Vector3d(1.5, -2.25, 0.125)));
  CHECK(os.str() == "1700000000.000000001 1.500000000 -2.250000000 0.125000000 0.000000000 0.000000000 0.707106781 0.707106781\n");
  std::ostringstream neg;
  write_tum(neg, -1'500'000'000, Pose{});
  CHECK(neg.str() == "-1.500000000 0.000000000 0.000000000 0.000000000 0.000000000 0.000000000 0.000000000 1.000000000\n");
  Pose bad;
  bad.t.x() = std::nan("");
  std::ostringstream sink;
  CHECK_THROWS_AS(write_tum(sink, 0, bad), std::invalid_argument);
}

// --- Robustness: mutated files give a DatasetError or a valid result, never anything else ---

TEST_CASE("randomly mutated index files never crash the reader") {
  ContractCopy ds;
  const char* files[] = {"camera.yaml", "leds.yaml", "frames.csv", "imu.csv", "groundtruth.csv"};
  std::vector<std::string> originals;
  for (const char* f : files) originals.push_back(read_file(ds / f));
  const std::string alphabet = ":{}[],-\n\"'#&*!%|>. 0123456789e+nax\t";
  std::mt19937 rng(42);
  int errors = 0, reads = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const std::size_t which = static_cast<std::size_t>(trial) % originals.size();
    std::string s = originals[which];
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int k = 0; k < edits && !s.empty(); ++k) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 4) {
        case 0: s.erase(at, 1 + rng() % 4); break;
        case 1: s.insert(at, 1, alphabet[rng() % alphabet.size()]); break;
        case 2: s[at] = alphabet[rng() % alphabet.size()]; break;
        default: s.resize(at); break;
      }
    }
    write_file(ds / files[which], s);
    try {
      const Dataset d = read_dataset(ds.dir.str());
      ++reads;
      // Whatever reads is valid.
      CHECK_FALSE(validate(d.camera));
      CHECK_FALSE(validate(d.leds));
      CHECK_FALSE(d.frames.empty());
    } catch (const DatasetError& e) {
      ++errors;
      CHECK_FALSE(e.field.empty());
      CHECK(e.line >= 0);
    } catch (const std::exception& e) {
      FAIL_CHECK("not a DatasetError from " << files[which] << ": " << e.what() << "\n---\n" << s);
    }
    write_file(ds / files[which], originals[which]);
  }
  INFO(reads << " mutated datasets read, " << errors << " rejected");
  CHECK(errors > 0);
  CHECK(reads > 0);
}
