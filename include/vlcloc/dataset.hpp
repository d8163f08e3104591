// The dataset folder (docs/dataset.md, the contract in dataset-format.md):
// camera.yaml, leds.yaml, frames.csv + frames/, optional imu.csv and
// groundtruth.csv. One implementation, shared by the simulator (writer) and
// replay (reader). Calibration files users already have are read too: OpenCV
// FileStorage YAML, ROS camera_calibration YAML and Kalibr camchain.yaml.
//
// A broken configuration or index throws DatasetError naming the file, the line
// (1-based, as an editor shows it; 0 when unknown) and the field. Per-frame
// problems (an unreadable image) are the caller's to skip.
//
// Quaternion order: the CSV files write w first (qw,qx,qy,qz); TUM output writes
// w last (qx qy qz qw), as evo expects.
#pragma once

#include <vlcloc/camera.hpp>
#include <vlcloc/image.hpp>
#include <vlcloc/led_map.hpp>
#include <vlcloc/pose.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace vlcloc {

// A broken configuration or index. what() = "FILE:LINE: FIELD: message".
struct DatasetError : std::runtime_error {
  std::string file;
  int line = 0;        // 1-based; 0 when the problem has no line (a missing file)
  std::string field;   // key, column or part that is wrong, e.g. "leds[1].radius"
  std::string message; // the message without the location prefix

  DatasetError(std::string file, int line, std::string field, const std::string& message);
};

// Which calibration file layout load_camera_file found (detected by its keys).
enum class CalibrationFormat {
  kOpenCV,  // cv::FileStorage: camera_matrix (!!opencv-matrix or 9 numbers), distortion_coefficients
  kROS,     // ROS camera_calibration: camera_matrix {rows, cols, data}, distortion_model plumb_bob
  kKalibr,  // Kalibr camchain.yaml: cam0 {intrinsics [fu fv pu pv], distortion_coeffs, resolution}
};

std::string_view to_string(CalibrationFormat f) noexcept;

struct CameraFile {
  Camera camera;
  CalibrationFormat format = CalibrationFormat::kOpenCV;
};

// Reads a camera calibration in any of the three formats. The rolling-shutter keys
// (line_time_s required; readout "rows"|"columns" and exposure_s optional) are read
// in all three (Kalibr: inside cam0 or at the top level). Validates the camera.
CameraFile load_camera_file(const std::string& path);
inline Camera load_camera(const std::string& path) { return load_camera_file(path).camera; }
// Writes OpenCV FileStorage style (first line %YAML:1.0, !!opencv-matrix), with
// every float round-tripping exactly. Throws DatasetError for an invalid camera.
void save_camera(const Camera& cam, const std::string& path);

// Reads leds.yaml; validates unique ids, finite positions, radius > 0,
// frequency_hz > 0, duty_cycle in (0, 1). map_north_deg (default 0) -> radians.
LedMap load_led_map(const std::string& path);
void save_led_map(const LedMap& map, const std::string& path);

struct FrameRecord {
  std::int64_t timestamp_ns = 0;  // start of exposure of line 0
  std::string filename;           // relative to DATASET/frames/
};

// imu.csv row: attitude of the camera frame in the ENU frame (R_enu_cam), as the
// angle sensor reports it. The file writes w first.
struct AttitudeSample {
  std::int64_t timestamp_ns = 0;
  Eigen::Quaterniond q_enu_cam = Eigen::Quaterniond::Identity();
};

// groundtruth.csv row: the true camera-to-map pose.
struct GroundTruthSample {
  std::int64_t timestamp_ns = 0;
  Pose map_from_cam;
};

struct Dataset {
  std::string root;  // the folder
  Camera camera;
  CalibrationFormat camera_format = CalibrationFormat::kOpenCV;
  LedMap leds;
  std::vector<FrameRecord> frames;
  std::vector<AttitudeSample> imu;                // empty when there is no imu.csv
  std::vector<GroundTruthSample> groundtruth;     // empty when there is no groundtruth.csv

  bool has_imu() const noexcept { return !imu.empty(); }
  bool has_groundtruth() const noexcept { return !groundtruth.empty(); }
  // root/frames/filename of frame i (throws std::out_of_range for a bad i).
  std::string frame_path(std::size_t i) const;
};

// Reads and checks the whole index (not the images). Throws DatasetError for a
// missing or unparsable file, a wrong CSV header or column count, a malformed
// row, non-increasing timestamps, a NaN, a non-unit quaternion (|q| off 1 by more
// than 1e-3; small deviations are renormalised), an empty folder or frames.csv.
Dataset read_dataset(const std::string& dir);

// Writes camera.yaml, leds.yaml, frames.csv, imu.csv and groundtruth.csv (each
// only when non-empty; a stale one is removed), creating dir and dir/frames.
// Checks first that what it writes will read back (throws DatasetError).
void write_dataset_index(const std::string& dir, const Dataset& ds);

// Attitude at time t by slerp between the neighbouring samples (sorted by time).
// Within one sample period before the first or after the last sample, the end
// sample is returned (no extrapolation); further out, or with no samples,
// nullopt. With a single sample, only its exact timestamp gives a value.
std::optional<Eigen::Quaterniond> interpolate_attitude(const std::vector<AttitudeSample>& samples,
                                                       std::int64_t t_ns);

// The ground-truth pose at a frame's timestamp: the nearest sample within 1 ms.
std::optional<Pose> groundtruth_at(const Dataset& ds, std::int64_t t_ns);

// Reads an image as stored (8/16-bit, grey/BGR/BGRA; PNG or anything OpenCV
// reads). Throws DatasetError(path, 0, "image", ...) if missing, unreadable or truncated.
Image read_image(const std::string& path);
// Writes a PNG (8- or 16-bit, 1/3/4 channels). Throws DatasetError on failure.
void write_png(const std::string& path, const Image& img);
// Writes a baseline JPEG (8-bit, 1 or 3 channels; colour with 4:2:0 chroma
// subsampling, as libjpeg and phones do) at quality in [1, 100]. Throws DatasetError
// on failure or for a 16-bit image.
void write_jpeg(const std::string& path, const Image& img, int quality);

// One TUM trajectory line "timestamp_s x y z qx qy qz qw\n" (w last), the time in
// seconds with 9 decimals (exact from nanoseconds). Throws std::invalid_argument
// for a non-finite pose.
void write_tum(std::ostream& os, std::int64_t timestamp_ns, const Pose& map_from_cam);

}  // namespace vlcloc
