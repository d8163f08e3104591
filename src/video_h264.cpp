// H.264 through libavcodec/libx264 (video_h264.hpp). The encode loop is FFmpeg's
// own (doc/examples/encode_video.c, mux.c): send a frame, drain the packets,
// rescale their times to the stream's, interleave them into the container.
#include "video_h264.hpp"

#include <vlcloc/dataset.hpp>

#ifdef VLCLOC_HAVE_LIBAV
extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}
#include <mutex>
#endif

namespace vlcloc::video_detail {

#ifdef VLCLOC_HAVE_LIBAV

bool h264_encoder_built() noexcept { return true; }

namespace {

std::string av_error_text(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(err, buf, sizeof buf);
  return buf;
}

}  // namespace

struct H264Encoder::State {
  std::string path;
  int width = 0, height = 0;
  AVFormatContext* fmt = nullptr;
  AVCodecContext* enc = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* sws = nullptr;
  bool header_written = false, finished = false;
  std::int64_t next_pts = 0;

  [[noreturn]] void fail(const std::string& what, int err) const {
    throw DatasetError(path, 0, "video", what + (err < 0 ? ": " + av_error_text(err) : std::string()));
  }

  // Sends `f` (nullptr: flush) and writes every packet the encoder has ready.
  void encode(const AVFrame* f) {
    int err = avcodec_send_frame(enc, f);
    if (err < 0) fail(f ? "cannot encode frame " + std::to_string(next_pts - 1) : "cannot flush the encoder", err);
    for (;;) {
      err = avcodec_receive_packet(enc, packet);
      if (err == AVERROR(EAGAIN) || err == AVERROR_EOF) return;
      if (err < 0) fail("cannot encode", err);
      av_packet_rescale_ts(packet, enc->time_base, stream->time_base);
      packet->stream_index = stream->index;
      err = av_interleaved_write_frame(fmt, packet);  // takes the packet's data, leaves it blank
      if (err < 0) fail("cannot write", err);
    }
  }

  ~State() {
    sws_freeContext(sws);
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&enc);
    if (fmt && !(fmt->oformat->flags & AVFMT_NOFILE)) avio_closep(&fmt->pb);
    avformat_free_context(fmt);
  }
};

H264Encoder::H264Encoder(const std::string& path, int width, int height, bool colour, double fps, int crf)
    : s_(std::make_unique<State>()) {
  State& s = *s_;
  s.path = path;
  s.width = width;
  s.height = height;
  // x264's statistics and notes go to stderr at libav's default level; errors come back
  // as return codes and are reported with the file.
  static std::once_flag quiet;
  std::call_once(quiet, [] { av_log_set_level(AV_LOG_ERROR); });

  int err = avformat_alloc_output_context2(&s.fmt, nullptr, nullptr, path.c_str());
  if (err < 0 || !s.fmt) s.fail("cannot create (no container FFmpeg writes for this file name)", err);
  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  if (!codec) s.fail("cannot create: this FFmpeg has no libx264 encoder", 0);
  s.stream = avformat_new_stream(s.fmt, nullptr);
  s.enc = avcodec_alloc_context3(codec);
  s.frame = av_frame_alloc();
  s.packet = av_packet_alloc();
  if (!s.stream || !s.enc || !s.frame || !s.packet) s.fail("cannot create: out of memory", 0);

  const AVRational rate = av_d2q(fps, 1 << 20);
  s.enc->width = width;
  s.enc->height = height;
  s.enc->pix_fmt = AV_PIX_FMT_YUV420P;
  s.enc->time_base = av_inv_q(rate);
  s.enc->framerate = rate;
  s.enc->thread_count = 0;  // x264's own choice, as the ffmpeg tool does
  if (s.fmt->oformat->flags & AVFMT_GLOBALHEADER) s.enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  av_opt_set(s.enc->priv_data, "preset", "medium", 0);
  av_opt_set_double(s.enc->priv_data, "crf", crf, 0);
  if ((err = avcodec_open2(s.enc, codec, nullptr)) < 0) s.fail("cannot open the H.264 encoder", err);
  if ((err = avcodec_parameters_from_context(s.stream->codecpar, s.enc)) < 0) s.fail("cannot create", err);
  s.stream->time_base = s.enc->time_base;
  s.stream->avg_frame_rate = rate;

  if (!(s.fmt->oformat->flags & AVFMT_NOFILE) && (err = avio_open(&s.fmt->pb, path.c_str(), AVIO_FLAG_WRITE)) < 0)
    s.fail("cannot create the file", err);
  if ((err = avformat_write_header(s.fmt, nullptr)) < 0) s.fail("cannot write the container's header", err);
  s.header_written = true;

  s.frame->format = AV_PIX_FMT_YUV420P;
  s.frame->width = width;
  s.frame->height = height;
  if ((err = av_frame_get_buffer(s.frame, 0)) < 0) s.fail("cannot create", err);
  s.sws = sws_getContext(width, height, colour ? AV_PIX_FMT_BGR24 : AV_PIX_FMT_GRAY8, width, height, AV_PIX_FMT_YUV420P,
                         SWS_BICUBIC, nullptr, nullptr, nullptr);
  if (!s.sws) s.fail("cannot create the pixel format conversion", 0);
}

H264Encoder::~H264Encoder() {
  try {
    finish();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor does not throw; finish() reports
  }
}

void H264Encoder::write(const ImageView& f) {
  State& s = *s_;
  if (s.finished) throw DatasetError(s.path, 0, "video", "writer is closed");
  // The encoder may still hold a reference to the last frame's buffers.
  int err = av_frame_make_writable(s.frame);
  if (err < 0) s.fail("cannot encode", err);
  const std::uint8_t* src[1] = {static_cast<const std::uint8_t*>(f.data)};
  const int src_stride[1] = {static_cast<int>(f.stride_bytes)};
  sws_scale(s.sws, src, src_stride, 0, f.height, s.frame->data, s.frame->linesize);
  s.frame->pts = s.next_pts++;
  s.encode(s.frame);
}

void H264Encoder::finish() {
  State& s = *s_;
  if (s.finished) return;
  s.finished = true;
  if (!s.header_written) return;
  s.encode(nullptr);
  const int err = av_write_trailer(s.fmt);
  if (err < 0) s.fail("cannot finish the file", err);
}

#else  // !VLCLOC_HAVE_LIBAV

bool h264_encoder_built() noexcept { return false; }

struct H264Encoder::State {};

H264Encoder::H264Encoder(const std::string& path, int, int, bool, double, int) {
  throw DatasetError(path, 0, "video",
                     "this build of vlcloc writes no H.264: it needs FFmpeg's libavcodec, libavformat and libswscale "
                     "(Debian libavcodec-dev libavformat-dev libswscale-dev; CMake option VLCLOC_WITH_LIBAV)");
}
H264Encoder::~H264Encoder() = default;
void H264Encoder::write(const ImageView&) {}
void H264Encoder::finish() {}

#endif

}  // namespace vlcloc::video_detail
