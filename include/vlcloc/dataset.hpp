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
#include <vlcloc/video.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <functional>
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
  std::string filename;           // relative to DATASET/frames/; "NAME#INDEX" names a video frame (video.hpp)
  int line = 0;                   // its line in frames.csv (1-based; 0 when not read from a file)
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
// than 1e-3; small deviations are renormalised), an empty folder or frames.csv,
// a video frame index too large for int64. Video rows out of order, an index
// past a video's end and an unreadable video are per-frame problems for the
// reader (replay reports them with frames.csv's file, line and field).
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

enum class ImageReadMode {
  kAsStored,  // 8/16-bit, grey/BGR/BGRA as in the file
  kGrey,      // one channel, the depth as stored: colour goes through cv::COLOR_BGR2GRAY
              // (BGRA2GRAY), the conversion the decoder applies, so localizing gives the same result
};

// Reads a still image: PNG (8- or 16-bit), JPEG, TIFF or anything else OpenCV
// reads; grey, colour or with alpha. Non-interlaced 8/16-bit grey, RGB or RGBA
// PNGs without palette or tRNS are decoded by vlcloc's own reader (libdeflate's
// inflate; the same pixels as OpenCV's, about twice as fast, docs/dataset.md)
// when built with libdeflate; everything else, and any damaged PNG, by OpenCV.
// Throws DatasetError(path, 0, "image", ...) if missing, unreadable or truncated.
Image read_image(const std::string& path, ImageReadMode mode = ImageReadMode::kAsStored);
// Writes a PNG (8- or 16-bit, 1/3/4 channels). Throws DatasetError on failure.
void write_png(const std::string& path, const Image& img);
// Writes a still by the name's extension: .png (as write_png), .jpg/.jpeg (8-bit,
// grey or BGR, at jpeg_quality 1-100), .tif/.tiff (8/16-bit, 1/3/4 channels,
// lossless). Throws DatasetError for another extension or what the format cannot hold.
void write_image(const std::string& path, const Image& img, int jpeg_quality = 95);

// How convert_dataset writes the frames.
struct FrameEncoding {
  enum class Kind { kStills, kVideo };
  Kind kind = Kind::kStills;
  std::string still_extension = ".png";  // kStills: .png, .jpg/.jpeg or .tif/.tiff (write_image)
  int jpeg_quality = 95;                 // kStills, JPEG: 1-100 (OpenCV/libjpeg quality)
  VideoCodec codec = VideoCodec::kFfv1;  // kVideo: FFV1 in .mkv (lossless) or H.264 in .mp4
  std::string video_name;                // kVideo: file in frames/; empty: "video.mkv" / "video.mp4"
  double fps = 30.0;                     // kVideo: the container's nominal rate (frames.csv has the times)
  int h264_crf = kDefaultH264Crf;        // kVideo, H.264: x264's constant rate factor, 0-51 (video.hpp)
};

// Rewrites a dataset's frames in another encoding: stills named like the
// originals with the new extension, or one video whose frame k is frames.csv's
// row k (rows NAME#k). The index files (and the simulator's truth.csv) are
// carried over unchanged except frames.csv. out_dir may be in_dir: the new
// frames are written first, then frames.csv, then the old frame files removed.
// Video needs 8-bit frames of one size (16-bit frames throw DatasetError, as
// do unreadable frames and what the chosen format cannot hold). progress(done, total).
void convert_dataset(const std::string& in_dir, const std::string& out_dir, const FrameEncoding& encoding,
                     const std::function<void(std::size_t, std::size_t)>& progress = {});

// One TUM trajectory line "timestamp_s x y z qx qy qz qw\n" (w last), the time in
// seconds with 9 decimals (exact from nanoseconds). Throws std::invalid_argument
// for a non-finite pose.
void write_tum(std::ostream& os, std::int64_t timestamp_ns, const Pose& map_from_cam);

}  // namespace vlcloc
