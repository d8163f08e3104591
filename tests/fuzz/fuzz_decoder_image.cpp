// Fuzz target: an image file's bytes, decoded by OpenCV's codecs as read_image
// does (cv::imdecode, IMREAD_UNCHANGED), then the stripe decoder (decode, track,
// line-time estimate). Only finite results; OpenCV may refuse the bytes.
#include "decoder_setup.hpp"
#include "fuzz_support.hpp"

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <vector>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Bounds what a crafted header can make OpenCV allocate (the default is 2^30
  // pixels); the fuzzer's -rss_limit_mb would otherwise report it as an OOM.
  setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "4000000", 1);
  cv::setNumThreads(0);
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);  // codec warnings per bad input
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vlcloc;
  static const StripeDecoder decoder(fuzz::decoder_camera(), fuzz::decoder_map());
  cv::Mat m;
  try {
    const std::vector<std::uint8_t> buf(data, data + size);
    m = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    return 0;
  }
  if (m.empty()) return 0;
  if (m.depth() != CV_8U && m.depth() != CV_16U) return 0;  // read_image refuses these too
  if (m.channels() != 1 && m.channels() != 3 && m.channels() != 4) return 0;
  if (!m.isContinuous()) m = m.clone();
  ImageView v{m.data, m.cols, m.rows, m.channels(), m.depth() == CV_8U ? PixelDepth::k8U : PixelDepth::k16U,
              static_cast<std::ptrdiff_t>(m.step[0])};
  const DecodeResult r = decoder.decode(v);
  fuzz::check_decode(r, decoder.map().lamps.size());
  fuzz::check_decode(decoder.track(v, r), decoder.map().lamps.size());
  const LineTimeEstimate lt = estimate_line_time_s(v, 1000.0);
  fuzz::require(is_finite(lt.line_time_s) && is_finite(lt.period_lines) && is_finite(lt.periods_in_view),
                "non-finite line-time estimate");
  return 0;
}
