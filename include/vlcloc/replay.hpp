// Offline replay of a dataset folder (shared/spec/dataset-format.md): every
// frame through the Localizer, in parallel, results in frame order, a summary
// against groundtruth.csv when present. vlcloc_replay and the Python module call it.
#pragma once

#include <vlcloc/dataset.hpp>
#include <vlcloc/localizer.hpp>

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace vlcloc {

struct ReplayOptions {
  LocalizerOptions localizer;
  int threads = 0;  // 0: all cores. Frames go to the threads in blocks of block_frames
                    // consecutive frames, one track each (the results do not depend on
                    // the thread count). Stills are read by the worker (grey, read_image
                    // kGrey); the frames of videos (NAME#INDEX rows) by one thread that
                    // decodes each video once, in order, about threads x (block_frames +
                    // warm_up_frames) frames ahead of the workers (a 1080p grey frame: 2 MB).
  // The frames one worker replays with one track (LocalizerTrack: tracking, velocity,
  // compass offset); full searches at its first frame and every
  // localizer.full_search_every frames after. Longer blocks restart the track less often
  // and leave fewer blocks to share among the threads (docs/localizer.md, "Replay").
  // 0: the whole dataset is one block (one thread, a stream's track).
  int block_frames = 60;
  // Each block's track is first run on the previous block's last warm_up_frames (their
  // results dropped): the block's first frame then has the track's velocity and compass
  // offset (LocalizerTrack) as a stream's would. 0: each block starts a new track.
  int warm_up_frames = 4;
  bool keep_decodes = false;  // keep each frame's DecodeResult (overlays); costs memory
  // Called from worker threads (serialised) after each frame: (frames done, total).
  std::function<void(std::size_t, std::size_t)> progress;
};

struct FrameOutcome {
  std::size_t index = 0;
  std::int64_t timestamp_ns = 0;
  std::string filename;
  LocalizationResult result;   // decode dropped unless keep_decodes
  bool image_read = false;     // false: the image could not be read (warning says why: for a
                               // video row, frames.csv's file, line and field)
  bool attitude_used = false;
  std::string warning;         // per-frame problem (unreadable image, no attitude at this time, ...)
  double read_ms = 0.0;        // reading + decoding the image file (a video frame: waiting for it)
  std::optional<double> position_error_m;  // against groundtruth.csv
  std::optional<double> yaw_error_rad;
};

struct ErrorStats {
  std::size_t count = 0;
  double median = 0.0, p90 = 0.0, max = 0.0, rmse = 0.0;
};

struct ReplaySummary {
  std::size_t frames = 0;
  std::size_t localized = 0;
  std::size_t frames_with_2plus_lamps = 0;   // the decoder matched >= 2 lamps
  std::size_t localized_with_2plus_lamps = 0;
  std::size_t unreadable_images = 0;
  bool has_groundtruth = false;
  ErrorStats position_error_m;
  ErrorStats yaw_error_deg;
  double wall_s = 0.0;          // whole replay
  double frames_per_s = 0.0;
  double read_s = 0.0;          // summed over threads: image file decoding (PNG)
  double decode_s = 0.0;        // stripe decoding
  double solve_s = 0.0;         // solvers + refinement
  int threads = 1;
  std::string solver;

  double coverage() const noexcept { return frames ? double(localized) / frames : 0.0; }
  double coverage_2plus() const noexcept {
    return frames_with_2plus_lamps ? double(localized_with_2plus_lamps) / frames_with_2plus_lamps : 0.0;
  }
};

struct ReplayResult {
  std::vector<FrameOutcome> frames;  // in frame order
  ReplaySummary summary;
};

// Replays every frame. Broken configuration is caught by read_dataset (throws
// DatasetError); a bad frame is a per-frame warning and the rest is replayed.
ReplayResult replay_dataset(const Dataset& dataset, const ReplayOptions& options = {});

ErrorStats error_stats(std::vector<double> values);

// Output files.
void write_tum_trajectory(const std::string& path, const ReplayResult& r);    // localized frames only
void write_frame_table_csv(const std::string& path, const ReplayResult& r);  // one row per frame
void write_report_json(const std::string& path, const ReplayResult& r, const Dataset& ds);
std::string summary_text(const ReplaySummary& s);
// A PNG with the position error over time and the trajectory from above, truth beside it.
void write_error_plot(const std::string& path, const ReplayResult& r, const Dataset& ds);

}  // namespace vlcloc
