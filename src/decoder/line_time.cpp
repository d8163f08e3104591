// Rolling-shutter calibration (docs/decoding.md, "Line time"): the line time from
// a photo of a lamp of known PWM frequency.
#include "stages.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

namespace vlcloc {
namespace {

// A flat field: one lamp lighting the whole sensor (a diffuser over the lens, the
// usual line-time calibration set-up) gives bands across the frame and no outline,
// so the blob search finds no lamp. Every pixel of a line is exposed over the same
// interval, so the line's mean carries the band: the stripe fit reads the period
// over every line of the frame (tens of periods: ~0.1% on a real 1080p frame).
// Vignetting only scales a line's mean, which the fit's amplitude absorbs to first
// order. nullopt when the profile is not a modulated square wave (min_fit_r2,
// min_modulation, min_periods as for a lamp).
std::optional<StripeFit> fit_flat_field(const cv::Mat& grey, Readout readout, double exposure_lines,
                                        double full_scale, const DecoderOptions& o) {
  cv::Mat mean;
  cv::reduce(grey, mean, readout == Readout::kRows ? 1 : 0, cv::REDUCE_AVG, CV_64F);
  std::vector<double> prof(mean.begin<double>(), mean.end<double>());
  if (prof.size() < 6) return std::nullopt;
  const auto [lo, hi] = std::minmax_element(prof.begin(), prof.end());
  if (!(*hi - *lo >= o.min_modulation * *hi)) return std::nullopt;
  // A line's mean reaches the clip only when the whole line is clipped.
  const double clip = *hi >= decoder_detail::kClip * full_scale ? decoder_detail::kClip * full_scale : 0.0;
  const StripeFit fit = fit_stripe_profile(prof, 0.0, exposure_lines, clip);
  if (!fit.ok() || fit.r2 < o.min_fit_r2 || !(prof.size() / fit.period_lines >= o.min_periods)) return std::nullopt;
  return fit;
}

}  // namespace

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
    out.why = "the lamp frequency must be > 0 and the exposure >= 0, both finite";
    return out;
  }
  cv::Mat grey;
  if (!to_grey(image, grey)) {
    out.reason = Reason::kInvalidInput;
    out.why = "an empty image or a pixel format the decoder does not read";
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
  std::vector<decoder_detail::LampLight> brightness;
  measure_region(grey, cv::Rect(0, 0, grey.cols, grey.rows), Pipeline{cam, empty, o, full_scale_of(image)}, res,
                 brightness, std::nullopt);
  const DetectedLamp* best = nullptr;
  for (const auto& l : res.lamps) {
    if (l.period_lines <= 0.0) continue;
    ++out.lamps_used;
    if (!best || l.periods_in_view > best->periods_in_view) best = &l;
  }
  if (!best || best->periods_in_view < options.min_periods) {
    const double full_scale = full_scale_of(image);
    auto fit = fit_flat_field(grey, readout, -1.0, full_scale, options);
    if (!fit) {
      out.reason = Reason::kNoLamp;
      out.why = best ? "the modulated blobs show too few stripe periods, and the frame has no bands across it"
                     : "no modulated blob, and the frame has no bands across it";
      return out;
    }
    out.line_time_s = 1.0 / (lamp_frequency_hz * fit->period_lines);
    if (exposure_s > 0.0) {  // again with the exposure smoothing known, in lines
      if (auto again = fit_flat_field(grey, readout, exposure_s / out.line_time_s, full_scale, options)) fit = again;
    }
    out.flat_field = true;
    out.period_lines = fit->period_lines;
    out.periods_in_view = (readout == Readout::kRows ? grey.rows : grey.cols) / fit->period_lines;
    out.line_time_s = 1.0 / (lamp_frequency_hz * fit->period_lines);
    out.reason = Reason::kOk;
    out.why = "bands across the whole frame (flat field), read on every line's mean";
    return out;
  }
  out.period_lines = best->period_lines;
  out.periods_in_view = best->periods_in_view;
  out.line_time_s = 1.0 / (lamp_frequency_hz * best->period_lines);
  if (exposure_s > 0.0) {
    cam.line_time_s = out.line_time_s;
    cam.exposure_s = exposure_s;
    DecodeResult r2;
    std::vector<decoder_detail::LampLight> b2;
    measure_region(grey, cv::Rect(0, 0, grey.cols, grey.rows), Pipeline{cam, empty, o, full_scale_of(image)}, r2, b2,
                   std::nullopt);
    for (const auto& l : r2.lamps)
      if (l.period_lines > 0.0 &&
          std::abs(l.ellipse.center_px.x() - best->ellipse.center_px.x()) < kSameLampLineTimePx &&
          std::abs(l.ellipse.center_px.y() - best->ellipse.center_px.y()) < kSameLampLineTimePx) {
        out.period_lines = l.period_lines;
        out.line_time_s = 1.0 / (lamp_frequency_hz * l.period_lines);
      }
  }
  out.reason = Reason::kOk;
  out.why =
      "the stripes of the blob with the most periods in view (" + std::to_string(out.lamps_used) + " modulated blobs)";
  return out;
}

}  // namespace vlcloc
