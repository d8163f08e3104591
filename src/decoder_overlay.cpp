// Overlay of a DecodeResult on its frame (vlcloc_decode --overlay).
#include <vlcloc/decoder.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace vlcloc {

Image draw_decode_overlay(const ImageView& image, const DecodeResult& result) {
  if (image.empty() || (image.channels != 1 && image.channels != 3 && image.channels != 4)) return Image();
  const int depth = image.depth == PixelDepth::k8U ? CV_8U : CV_16U;
  const cv::Mat src(image.height, image.width, CV_MAKETYPE(depth, image.channels), const_cast<void*>(image.data),
                    static_cast<std::size_t>(image.stride_bytes));
  cv::Mat m8;
  if (depth == CV_16U) {
    double mx = 0.0;
    cv::minMaxLoc(src.reshape(1), nullptr, &mx);
    src.convertTo(m8, CV_8U, 255.0 / std::max(mx, 1.0));
  } else {
    m8 = src;
  }
  cv::Mat bgr;
  if (image.channels == 1)
    cv::cvtColor(m8, bgr, cv::COLOR_GRAY2BGR);
  else if (image.channels == 4)
    cv::cvtColor(m8, bgr, cv::COLOR_BGRA2BGR);
  else
    bgr = m8.clone();
  // Line widths and text scale grow with the frame so a 30 MP photo stays readable.
  const double unit = std::max(1.0, std::max(image.width, image.height) / 1500.0);
  const int thick = std::max(1, static_cast<int>(std::lround(unit)));
  const double font = 0.5 * unit;
  constexpr int kShift = 4;  // sub-pixel drawing (1/16 px)
  const auto fx = [](double v) { return static_cast<int>(std::lround((v + 0.5) * (1 << kShift))); };
  for (const auto& rj : result.rejected) {
    const cv::Point p0(static_cast<int>(rj.center_px.x() - 0.5 * rj.size_px.x()),
                       static_cast<int>(rj.center_px.y() - 0.5 * rj.size_px.y()));
    const cv::Point p1(static_cast<int>(rj.center_px.x() + 0.5 * rj.size_px.x()),
                       static_cast<int>(rj.center_px.y() + 0.5 * rj.size_px.y()));
    cv::rectangle(bgr, p0, p1, cv::Scalar(160, 160, 160), thick);
    cv::putText(bgr, rj.why, p0 + cv::Point(0, -4 * thick), cv::FONT_HERSHEY_SIMPLEX, 0.8 * font,
                cv::Scalar(200, 200, 200), thick);
  }
  for (const auto& l : result.lamps) {
    const cv::Scalar colour = l.reason == Reason::kOk          ? cv::Scalar(0, 220, 0)
                              : l.reason == Reason::kAmbiguous ? cv::Scalar(0, 160, 255)
                                                               : cv::Scalar(0, 0, 255);
    for (const auto& q : l.rim_points_px)
      cv::circle(bgr, cv::Point(fx(q.x()), fx(q.y())), static_cast<int>(0.8 * unit * (1 << kShift)),
                 cv::Scalar(255, 255, 0), -1, cv::LINE_AA, kShift);
    const Ellipse& e = l.ellipse;
    cv::ellipse(bgr, cv::Point(fx(e.center_px.x()), fx(e.center_px.y())),
                cv::Size(fx(e.semi_major_px - 0.5), fx(e.semi_minor_px - 0.5)), e.angle_rad * 180.0 / kPi, 0, 360,
                colour, thick, cv::LINE_AA, kShift);
    cv::drawMarker(bgr, cv::Point(static_cast<int>(e.center_px.x()), static_cast<int>(e.center_px.y())), colour,
                   cv::MARKER_CROSS, static_cast<int>(8 * unit), thick);
    char buf[160];
    const std::string name = l.id.empty() ? std::string(to_string(l.reason)) : l.id;
    std::snprintf(buf, sizeof buf, "%s %.2f%s", name.c_str(), l.confidence, l.on_border ? " [border]" : "");
    char buf2[160];
    std::snprintf(buf2, sizeof buf2, "%.0f Hz d=%.2f n=%d", l.frequency_hz, l.duty_cycle, l.stripes);
    const cv::Point org(static_cast<int>(e.center_px.x() + e.semi_major_px + 4 * unit),
                        static_cast<int>(e.center_px.y()));
    cv::putText(bgr, buf, org, cv::FONT_HERSHEY_SIMPLEX, font, colour, thick, cv::LINE_AA);
    cv::putText(bgr, buf2, org + cv::Point(0, static_cast<int>(18 * unit)), cv::FONT_HERSHEY_SIMPLEX, 0.8 * font,
                colour, thick, cv::LINE_AA);
  }
  Image out(bgr.cols, bgr.rows, 3, PixelDepth::k8U);
  for (int y = 0; y < bgr.rows; ++y) std::copy(bgr.ptr<std::uint8_t>(y), bgr.ptr<std::uint8_t>(y) + 3 * bgr.cols, out.row(y));
  return out;
}

}  // namespace vlcloc
