// H.264 encoding through FFmpeg's libavcodec (libx264) with x264's constant rate
// factor, which OpenCV 4.6's FFmpeg writer cannot set (its H.264 files are 1-2 kB a
// frame on mostly dark frames, docs/dataset.md). Internal to src/ (VideoWriter).
#pragma once

#include <vlcloc/image.hpp>

#include <cstdint>
#include <memory>
#include <string>

namespace vlcloc::video_detail {

// Whether this build can encode H.264 (built with libavcodec: VLCLOC_WITH_LIBAV).
bool h264_encoder_built() noexcept;

// One H.264 stream in the container the file name asks for (.mp4), yuv420p, x264
// preset medium at CRF `crf`: the same encoder settings as
// `ffmpeg -c:v libx264 -preset medium -crf CRF -pix_fmt yuv420p`. Frames are
// converted like ffmpeg converts them (libswscale, BT.601 limited range).
class H264Encoder {
 public:
  // Throws DatasetError(path, 0, "video", ...) when this build has no libavcodec, the
  // encoder or container is missing, or the file cannot be created.
  H264Encoder(const std::string& path, int width, int height, bool colour, double fps, int crf);
  ~H264Encoder();  // finish() without throwing
  H264Encoder(const H264Encoder&) = delete;
  H264Encoder& operator=(const H264Encoder&) = delete;

  // `frame` has the size and channel count (1 or 3, 8-bit) given at construction
  // (VideoWriter checks). Throws DatasetError when the encoder fails.
  void write(const ImageView& frame);
  // Flushes the encoder and writes the container's index; idempotent. Throws
  // DatasetError when that fails.
  void finish();

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace vlcloc::video_detail
