// Fuzz target: the dataset's CSV files through read_dataset. The first byte picks
// the file under test (frames.csv, imu.csv or groundtruth.csv), the rest is its
// content; the other files are a valid minimal dataset. Accepts only a dataset
// whose rows are finite, increasing and unit-quaternion, or a DatasetError; then
// the attitude interpolation and ground-truth lookup must stay finite too.
#include "fuzz_support.hpp"

#include <vlcloc/dataset.hpp>

#include <cmath>
#include <limits>

namespace {

constexpr const char* kCamera =
    "%YAML:1.0\n---\nimage_width: 64\nimage_height: 48\n"
    "camera_matrix: [ 50., 0., 31.5, 0., 50., 23.5, 0., 0., 1. ]\n"
    "distortion_coefficients: [ 0., 0., 0., 0., 0. ]\nline_time_s: 3.0e-05\n";
constexpr const char* kLeds =
    "map_north_deg: 0\nleds:\n  - { id: \"L01\", position: [0, 0, 3], radius: 0.075, frequency_hz: 1000, "
    "duty_cycle: 0.5 }\n";
constexpr const char* kFrames = "timestamp_ns,filename\n1000000000,000000.png\n1033333333,000001.png\n";

void check_quaternion(const Eigen::Quaterniond& q) {
  vlcloc::fuzz::require(vlcloc::is_finite(q.coeffs()) && std::abs(q.norm() - 1.0) < 1e-9, "non-unit quaternion");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  namespace fs = std::filesystem;
  const fs::path dir = vlcloc::fuzz::scratch_dir() / "dataset";
  fs::create_directories(dir / "frames");
  for (const char* f : {"imu.csv", "groundtruth.csv"}) fs::remove(dir / f);
  vlcloc::fuzz::write_text(dir / "camera.yaml", kCamera);
  vlcloc::fuzz::write_text(dir / "leds.yaml", kLeds);
  vlcloc::fuzz::write_text(dir / "frames.csv", kFrames);
  static const char* const kFiles[] = {"frames.csv", "imu.csv", "groundtruth.csv"};
  const fs::path target = dir / kFiles[data[0] % 3];
  vlcloc::fuzz::write_bytes(target, data + 1, size - 1);
  try {
    const vlcloc::Dataset ds = vlcloc::read_dataset(dir.string());
    vlcloc::fuzz::require(!ds.frames.empty(), "a dataset without frames was accepted");
    for (std::size_t i = 1; i < ds.frames.size(); ++i)
      vlcloc::fuzz::require(ds.frames[i].timestamp_ns > ds.frames[i - 1].timestamp_ns, "frames not increasing");
    for (std::size_t i = 0; i < ds.imu.size(); ++i) {
      check_quaternion(ds.imu[i].q_enu_cam);
      if (i) vlcloc::fuzz::require(ds.imu[i].timestamp_ns > ds.imu[i - 1].timestamp_ns, "imu not increasing");
    }
    for (const auto& g : ds.groundtruth) {
      check_quaternion(Eigen::Quaterniond(g.map_from_cam.R));
      vlcloc::fuzz::require(vlcloc::is_finite(g.map_from_cam.t) && vlcloc::is_finite(g.map_from_cam.R),
                            "non-finite ground truth");
    }
    // Lookups at every sample time, between samples and at the int64 extremes.
    std::vector<std::int64_t> times = {std::numeric_limits<std::int64_t>::min(), -1, 0,
                                       std::numeric_limits<std::int64_t>::max()};
    for (const auto& s : ds.imu) times.push_back(s.timestamp_ns);
    for (const auto& f : ds.frames) times.push_back(f.timestamp_ns);
    for (std::size_t i = 1; i < ds.imu.size(); ++i)
      times.push_back(ds.imu[i - 1].timestamp_ns / 2 + ds.imu[i].timestamp_ns / 2);
    for (const std::int64_t t : times) {
      if (const auto q = vlcloc::interpolate_attitude(ds.imu, t)) check_quaternion(*q);
      if (const auto p = vlcloc::groundtruth_at(ds, t))
        vlcloc::fuzz::require(vlcloc::is_finite(p->t) && vlcloc::is_finite(p->R), "non-finite ground truth lookup");
    }
  } catch (const vlcloc::DatasetError& e) {
    vlcloc::fuzz::require(e.file == target.string(), "DatasetError names a file that was not fuzzed: " + e.file);
  }
  return 0;
}
