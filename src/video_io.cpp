// Video frames through OpenCV's FFmpeg backend, and H.264 written through
// libavcodec (video_h264.cpp) (include/vlcloc/video.hpp).
#include <vlcloc/video.hpp>

#include "video_h264.hpp"

#include <vlcloc/dataset.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <charconv>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace vlcloc {

std::optional<VideoFrameName> parse_video_frame_name(const std::string& filename) {
  const auto hash = filename.rfind('#');
  if (hash == std::string::npos || hash == 0 || hash + 1 == filename.size()) return std::nullopt;
  const char* b = filename.data() + hash + 1;
  const char* e = filename.data() + filename.size();
  for (const char* p = b; p != e; ++p)
    if (*p < '0' || *p > '9') return std::nullopt;
  std::int64_t index = 0;
  const auto r = std::from_chars(b, e, index, 10);
  if (r.ec != std::errc() || r.ptr != e) return std::nullopt;
  return VideoFrameName{filename.substr(0, hash), index};
}

std::string video_frame_name(const std::string& video, std::int64_t index) {
  return video + "#" + std::to_string(index);
}

// ---- VideoReader -----------------------------------------------------------------

struct VideoReader::Impl {
  std::string path;
  bool grey = false;
  cv::VideoCapture cap;
  cv::Mat frame;
  std::int64_t next = 0;
  bool ended = false;
};

VideoReader::VideoReader(const std::string& path, bool grey) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->grey = grey;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw DatasetError(path, 0, "video", "file not found");
  bool opened = false;
  try {
    opened = impl_->cap.open(path, cv::CAP_FFMPEG);
  } catch (const cv::Exception& e) {
    throw DatasetError(path, 0, "video", std::string("cannot open: ") + e.what());
  }
  if (!opened)
    throw DatasetError(path, 0, "video",
                       "cannot open (not a video container FFmpeg reads, truncated, or an unknown codec)");
}

VideoReader::~VideoReader() = default;
VideoReader::VideoReader(VideoReader&&) noexcept = default;
VideoReader& VideoReader::operator=(VideoReader&&) noexcept = default;

bool VideoReader::read(Image& out) {
  Impl& s = *impl_;
  if (s.ended) return false;
  bool ok = false;
  try {
    ok = s.cap.read(s.frame);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok || s.frame.empty()) {
    s.ended = true;
    return false;
  }
  cv::Mat m = s.frame;
  if (m.depth() != CV_8U) {  // FFmpeg's backend converts to 8-bit BGR; anything else is not ours to guess
    s.ended = true;
    return false;
  }
  if (s.grey && m.channels() == 3) cv::cvtColor(s.frame, m, cv::COLOR_BGR2GRAY);
  else if (s.grey && m.channels() == 4) cv::cvtColor(s.frame, m, cv::COLOR_BGRA2GRAY);
  Image img(m.cols, m.rows, m.channels(), PixelDepth::k8U);
  const std::size_t row_bytes = static_cast<std::size_t>(img.stride_bytes());
  if (m.isContinuous()) std::memcpy(img.bytes.data(), m.data, row_bytes * static_cast<std::size_t>(m.rows));
  else
    for (int y = 0; y < m.rows; ++y) std::memcpy(img.row(y), m.ptr(y), row_bytes);
  out = std::move(img);
  ++s.next;
  return true;
}

bool VideoReader::skip_to(std::int64_t index) {
  Impl& s = *impl_;
  if (index < s.next) return false;
  while (s.next < index) {
    if (s.ended) return false;
    bool ok = false;
    try {
      ok = s.cap.grab();  // demux + decode, no colour conversion
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) {
      s.ended = true;
      return false;
    }
    ++s.next;
  }
  return !s.ended;
}

std::int64_t VideoReader::next_index() const noexcept { return impl_->next; }

std::int64_t VideoReader::frame_count_estimate() const {
  const double n = impl_->cap.get(cv::CAP_PROP_FRAME_COUNT);
  return n > 0 && n < 9.0e18 ? static_cast<std::int64_t>(n) : 0;
}

const std::string& VideoReader::path() const noexcept { return impl_->path; }

// ---- VideoWriter -----------------------------------------------------------------

bool video_codec_available(VideoCodec codec) noexcept {
  return codec == VideoCodec::kFfv1 || video_detail::h264_encoder_built();
}

struct VideoWriter::Impl {
  std::string path;
  cv::VideoWriter ffv1;                             // kFfv1
  std::unique_ptr<video_detail::H264Encoder> h264;  // kH264
  int width = 0, height = 0, channels = 1;
  std::int64_t written = 0;
  bool closed = false;

  void release() {
    closed = true;
    ffv1.release();
    h264.reset();  // finishes the file, without throwing
  }
};

VideoWriter::VideoWriter(const std::string& path, VideoCodec codec, int width, int height, bool colour, double fps,
                         int h264_crf)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.path = path;
  s.width = width;
  s.height = height;
  s.channels = colour ? 3 : 1;
  if (width <= 0 || height <= 0) throw DatasetError(path, 0, "video", "frame size must be positive");
  if (!(fps > 0.0) || !(fps <= 1.0e6)) throw DatasetError(path, 0, "video", "fps must be in (0, 1e6]");
  if (codec == VideoCodec::kH264) {
    if (h264_crf < 0 || h264_crf > 51)
      throw DatasetError(path, 0, "video", "H.264 CRF must be 0-51, found " + std::to_string(h264_crf));
    // H.264 in yuv420p needs even sides.
    if (width % 2 || height % 2)
      throw DatasetError(
          path, 0, "video",
          "H.264 needs an even width and height, found " + std::to_string(width) + "x" + std::to_string(height));
    s.h264 = std::make_unique<video_detail::H264Encoder>(path, width, height, colour, fps, h264_crf);
    return;
  }
  bool opened = false;
  try {
    opened = s.ffv1.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), fps,
                         cv::Size(width, height), {cv::VIDEOWRITER_PROP_IS_COLOR, colour ? 1 : 0});
  } catch (const cv::Exception& e) {
    throw DatasetError(path, 0, "video", std::string("cannot create: ") + e.what());
  }
  if (!opened)
    throw DatasetError(path, 0, "video",
                       "cannot create (FFV1 encoder or container missing in OpenCV's FFmpeg, or the folder is not "
                       "writable)");
}

VideoWriter::~VideoWriter() {
  if (impl_) impl_->release();
}
VideoWriter::VideoWriter(VideoWriter&&) noexcept = default;
VideoWriter& VideoWriter::operator=(VideoWriter&&) noexcept = default;

void VideoWriter::write(const ImageView& f) {
  Impl& s = *impl_;
  if (s.closed) throw DatasetError(s.path, 0, "video", "writer is closed");
  if (f.empty() || f.width != s.width || f.height != s.height)
    throw DatasetError(s.path, 0, "video",
                       "frame " + std::to_string(s.written) + " is " + std::to_string(f.width) + "x" +
                           std::to_string(f.height) + ", the video is " + std::to_string(s.width) + "x" +
                           std::to_string(s.height));
  if (f.depth != PixelDepth::k8U)
    throw DatasetError(s.path, 0, "video", "frame " + std::to_string(s.written) + " is 16-bit; video frames are 8-bit");
  if (f.channels != s.channels)
    throw DatasetError(s.path, 0, "video",
                       "frame " + std::to_string(s.written) + " has " + std::to_string(f.channels) +
                           " channels, the video " + std::to_string(s.channels));
  if (s.h264) {
    s.h264->write(f);
  } else {
    const cv::Mat m(f.height, f.width, CV_MAKETYPE(CV_8U, f.channels), const_cast<void*>(f.data),
                    static_cast<std::size_t>(f.stride_bytes));
    try {
      s.ffv1.write(m);
    } catch (const cv::Exception& e) {
      throw DatasetError(s.path, 0, "video", std::string("cannot encode frame: ") + e.what());
    }
  }
  ++s.written;
}

void VideoWriter::close() {
  if (!impl_ || impl_->closed) return;
  Impl& s = *impl_;
  s.closed = true;
  if (s.h264) s.h264->finish();  // reports a failure to finish the file
  s.release();
}

std::int64_t VideoWriter::frames_written() const noexcept { return impl_->written; }

}  // namespace vlcloc
