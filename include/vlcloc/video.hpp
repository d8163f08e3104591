// Video files as a dataset's frames (dataset-format.md: a frames.csv row
// `NAME#INDEX` is frame INDEX, 0-based in decoding order, of the video
// frames/NAME), read and written through OpenCV's FFmpeg backend, which stays
// inside src/. A video is decoded once, front to back; VideoReader never seeks
// (seeking by frame number is not exact for codecs with inter frames).
#pragma once

#include <vlcloc/image.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

namespace vlcloc {

// A frames.csv filename that names a video frame.
struct VideoFrameName {
  std::string video;      // relative to frames/, e.g. "walk.mp4"
  std::int64_t index = 0; // 0-based, in decoding order
};

// "NAME#INDEX" with NAME non-empty and INDEX decimal digits (no sign) ->
// {NAME, INDEX}; anything else (a still image's name, "a#b.png") -> nullopt, and
// an INDEX too large for int64 -> nullopt as well (the caller reports it).
std::optional<VideoFrameName> parse_video_frame_name(const std::string& filename);
// The inverse: "NAME#INDEX".
std::string video_frame_name(const std::string& video, std::int64_t index);

// Reads a video's frames in order. Frames come out as OpenCV's FFmpeg backend
// delivers them (8-bit BGR), or grey (cv::COLOR_BGR2GRAY, the conversion the
// decoder applies to colour input) when asked. Not thread-safe; one per thread.
class VideoReader {
 public:
  // Throws DatasetError(path, 0, "video", ...) when the file is missing or no
  // backend can open it (not a video, truncated header, unknown codec).
  explicit VideoReader(const std::string& path, bool grey = false);
  ~VideoReader();
  VideoReader(VideoReader&&) noexcept;
  VideoReader& operator=(VideoReader&&) noexcept;
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  // Decodes frame next_index() into `out`; false at the end of the stream (or
  // when the rest of the stream cannot be decoded), `out` then unchanged.
  bool read(Image& out);
  // Steps over frames (demuxed and decoded, not converted) until next_index()
  // == index; false when the stream ends first. An index behind next_index()
  // is the caller's error: returns false and reads nothing.
  bool skip_to(std::int64_t index);
  std::int64_t next_index() const noexcept;
  // The container's frame count, as FFmpeg estimates it (0 when unknown; may be
  // off by a few for some containers: read() is the truth).
  std::int64_t frame_count_estimate() const;
  const std::string& path() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

enum class VideoCodec {
  kFfv1,  // FFV1 (lossless) in Matroska (.mkv): the pixels read back bit-exact
  kH264,  // H.264 (libx264, lossy, at an x264 CRF) in MPEG-4 (.mp4); needs a build with libavcodec
};

// x264's constant rate factor for H.264 (0-51; lower keeps more; 0 is lossless in YUV).
// At 12 a frame's position error changes by a median of +0.03 to +0.11 mm against its
// PNG (grid-walk and hard, 3 seeds each), about what JPEG quality 90 does; x264's own
// default, 23, adds +0.4 to +1.6 mm (docs/dataset.md, "Accuracy of the media users record").
inline constexpr int kDefaultH264Crf = 12;

// Whether VideoWriter can write `codec` in this build: FFV1 always (OpenCV's FFmpeg
// backend), H.264 when vlcloc was built with FFmpeg's libavcodec (VLCLOC_WITH_LIBAV).
bool video_codec_available(VideoCodec codec) noexcept;

// Writes 8-bit frames (grey or BGR) of one size into one video file. Grey
// frames go in as grey (FFV1: gray pixel format, lossless, through OpenCV's writer;
// H.264: the luma plane of yuv420p, through libavcodec: x264 preset medium at
// h264_crf, the encoder `ffmpeg -c:v libx264 -crf N -pix_fmt yuv420p` runs).
class VideoWriter {
 public:
  // Throws DatasetError(path, 0, "video", ...) when the codec or container is
  // not available (video_codec_available), h264_crf is outside 0-51, or the file
  // cannot be created.
  VideoWriter(const std::string& path, VideoCodec codec, int width, int height, bool colour, double fps = 30.0,
              int h264_crf = kDefaultH264Crf);
  ~VideoWriter();
  VideoWriter(VideoWriter&&) noexcept;
  VideoWriter& operator=(VideoWriter&&) noexcept;
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Throws DatasetError for a frame of another size, depth (16-bit has no
  // video path here) or channel count than the writer was opened with.
  void write(const ImageView& frame);
  // Flushes and closes the file (the destructor does it too, without throwing).
  void close();
  std::int64_t frames_written() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vlcloc
