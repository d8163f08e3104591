// A frame stored as a phone or a camera module stores it: encoded as a JPEG of the
// given quality and decoded again (8-bit only). Used by the decoder benchmarks.
#pragma once

#include <vlcloc/image.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <vector>

namespace vlcloc::testing {

inline Image jpeg_round_trip(const Image& im, int quality) {
  const cv::Mat m(im.height, im.width, CV_8UC(im.channels), const_cast<std::uint8_t*>(im.bytes.data()));
  std::vector<std::uint8_t> buf;
  cv::imencode(".jpg", m, buf, {cv::IMWRITE_JPEG_QUALITY, quality});
  const cv::Mat d = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
  Image out(d.cols, d.rows, d.channels(), PixelDepth::k8U);
  for (int y = 0; y < d.rows; ++y) std::memcpy(out.row(y), d.ptr(y), static_cast<std::size_t>(d.cols) * d.channels());
  return out;
}

}  // namespace vlcloc::testing
