// Rolling-shutter calibration (docs/decoding.md, "Line time"): the line time from
// a photo of a lamp of known PWM frequency.
#include "stages.hpp"

#include <cmath>

namespace vlcloc {

using decoder_detail::full_scale_of;
using decoder_detail::kSameLampLineTimePx;
using decoder_detail::measure_region;
using decoder_detail::Pipeline;
using decoder_detail::to_grey;

LineTimeEstimate estimate_line_time_s(const ImageView& image, double lamp_frequency_hz, Readout readout,
                                      double exposure_s, const DecoderOptions& options) {
  LineTimeEstimate out;
  if (!(lamp_frequency_hz > 0.0) || !is_finite(lamp_frequency_hz) || !(exposure_s >= 0.0) || !is_finite(exposure_s)) {
    out.reason = Reason::kInvalidInput;
    return out;
  }
  cv::Mat grey;
  if (!to_grey(image, grey)) {
    out.reason = Reason::kInvalidInput;
    return out;
  }
  // Without a line time, the exposure cannot be put in lines: first pass fits the
  // smoothing freely, a second pass (if exposure_s is known) uses it.
  Camera cam;
  cam.width = grey.cols;
  cam.height = grey.rows;
  cam.readout = readout;
  cam.line_time_s = 0.0;
  cam.exposure_s = 0.0;
  DecoderOptions o = options;
  o.exposure_s = 0.0;
  const LedMap empty;
  DecodeResult res;
  std::vector<double> brightness;
  measure_region(grey, cv::Rect(0, 0, grey.cols, grey.rows), Pipeline{cam, empty, o, full_scale_of(image)}, res,
                 brightness, std::nullopt);
  const DetectedLamp* best = nullptr;
  for (const auto& l : res.lamps) {
    if (l.period_lines <= 0.0) continue;
    ++out.lamps_used;
    if (!best || l.periods_in_view > best->periods_in_view) best = &l;
  }
  if (!best || best->periods_in_view < options.min_periods) {
    out.reason = Reason::kNoLamp;
    return out;
  }
  out.period_lines = best->period_lines;
  out.periods_in_view = best->periods_in_view;
  out.line_time_s = 1.0 / (lamp_frequency_hz * best->period_lines);
  if (exposure_s > 0.0) {
    cam.line_time_s = out.line_time_s;
    cam.exposure_s = exposure_s;
    DecodeResult r2;
    std::vector<double> b2;
    measure_region(grey, cv::Rect(0, 0, grey.cols, grey.rows), Pipeline{cam, empty, o, full_scale_of(image)}, r2, b2,
                   std::nullopt);
    for (const auto& l : r2.lamps)
      if (l.period_lines > 0.0 && std::abs(l.ellipse.center.x() - best->ellipse.center.x()) < kSameLampLineTimePx &&
          std::abs(l.ellipse.center.y() - best->ellipse.center.y()) < kSameLampLineTimePx) {
        out.period_lines = l.period_lines;
        out.line_time_s = 1.0 / (lamp_frequency_hz * l.period_lines);
      }
  }
  out.reason = Reason::kOk;
  return out;
}

}  // namespace vlcloc
