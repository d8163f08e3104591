// The stripe decoder (docs/decoding.md): the stages (src/decoder/stages.hpp)
// strung together.
//
// 1. Search (cheap, possibly on a downscaled frame): threshold adaptive to the
//    frame's statistics (median + MAD), morphological close along the readout axis
//    only (merges a lamp's bright bands across its dark stripes, not neighbours
//    side by side), connected components (decoder/search.cpp). A frame so large
//    that the reduced frame cannot delimit its smallest lamps is searched coarse to
//    fine: block maxima find the boxes, each searched at full resolution
//    (decoder/search.cpp coarse_boxes, decoder/track.cpp).
// 2. Measure each candidate at full resolution, in "line coordinates" (one row per
//    rolling-shutter line): within a line a lamp's brightness is constant, so its
//    two rim crossings on every bright enough line are clean half-level edges that
//    interpolate to sub-pixel; dark stripes simply contribute no points. A direct
//    (Halir-Flusser) ellipse fit inside a few rounds of outlier rejection
//    (decoder/patch.cpp, decoder/rim.cpp, decoder/measure.cpp).
// 3. The line profile (mean over the inner chord of each line) -> box-smoothed
//    square-wave fit (stripe_fit.cpp) -> period, duty, phase; unmodulated blobs
//    are rejected here (decoder/stripes.cpp).
// 4. ID: nearest lamp in (frequency, duty) scaled by the tolerances
//    (decoder/match.cpp); a blob that is no lamp is split and its parts measured
//    (decoder/group.cpp).
// 5. Frame filters: reflections (blurred, dim, duplicate IDs) (decoder/filters.cpp).
#include "decoder/stages.hpp"

#include "clock.hpp"

#include <vlcloc/decoder.hpp>

#include <stdexcept>

namespace vlcloc {

using decoder_detail::full_scale_of;
using decoder_detail::LampLight;
using decoder_detail::measure_region;
using decoder_detail::Pipeline;
using decoder_detail::reject_blurred;
using decoder_detail::reject_dim;
using decoder_detail::resolve_duplicates;
using decoder_detail::response_unknown;
using decoder_detail::to_frame;
using detail::Clock;
using detail::ms_since;

StripeDecoder::StripeDecoder(Camera camera, LedMap map, DecoderOptions options)
    : camera_(std::move(camera)), map_(std::move(map)), options_(options) {
  if (const auto e = validate(camera_)) throw std::invalid_argument("StripeDecoder: camera: " + std::string(*e));
  if (const auto e = validate(map_)) throw std::invalid_argument("StripeDecoder: LED map: " + *e);
  const DecoderOptions& o = options_;
  if (!(o.frequency_tolerance > 0.0) || !(o.duty_tolerance > 0.0) || !(o.ambiguity_margin >= 0.0) ||
      !(o.min_radius_px >= 0.0) || !(o.max_search_pixels >= 1.0) || !(o.roi_growth >= 0.0) ||
      !(o.roi_margin_px >= 0.0) || !is_finite(o.min_confidence) || !is_finite(o.min_periods) ||
      !is_finite(o.min_modulation) || !is_finite(o.min_fit_r2) || !is_finite(o.max_rim_rms_px) ||
      !(o.exposure_s >= 0.0) || o.close_lines < 0 || o.max_candidates < 0 ||
      !(o.stripe_blur_sigma_px >= 0.0 && o.stripe_blur_sigma_px <= 50.0) ||
      !(o.stripe_blur_prior_px >= 0.0 && o.stripe_blur_prior_px <= 50.0) ||
      !(o.min_brightness_ratio >= 0.0 && o.min_brightness_ratio <= 1.0))
    throw std::invalid_argument("StripeDecoder: DecoderOptions out of range");
  // Finite, and small enough for the int pixel boxes they turn into (a radius of
  // 1e300 px squared is Inf, and casting that to int is undefined behaviour).
  for (const double v : {o.min_radius_px, o.roi_margin_px, o.roi_growth, o.max_rim_blur_px, o.blur_ratio,
                         o.exposure_s, o.max_search_pixels})
    if (!(std::abs(v) <= 1e9)) throw std::invalid_argument("StripeDecoder: DecoderOptions out of range");
}

namespace {

// DecodeResult::reason and why from its lamps and rejected blobs.
DecodeResult& summarize(DecodeResult& res) {
  std::size_t identified = 0;
  for (const DetectedLamp& l : res.lamps) identified += l.ok() ? 1 : 0;
  res.reason = identified > 0 ? Reason::kOk : res.lamps.empty() ? Reason::kNoLamp : Reason::kUnknownLamp;
  res.why = std::to_string(res.lamps.size()) + (res.lamps.size() == 1 ? " lamp, " : " lamps, ") +
            std::to_string(identified) + " identified; " + std::to_string(res.rejected.size()) +
            (res.rejected.size() == 1 ? " blob rejected" : " blobs rejected");
  return res;
}

}  // namespace

DecodeResult StripeDecoder::decode(const ImageView& image) const {
  const auto t0 = Clock::now();
  DecodeResult res;
  res.width = std::max(0, image.width);
  res.height = std::max(0, image.height);
  cv::Mat grey;  // the frame, grey or colour (converted where it is read)
  if (!to_frame(image, grey)) {
    res.decode_ms = ms_since(t0);
    res.reason = Reason::kInvalidInput;
    res.why = "an empty image or a pixel format the decoder does not read (8/16-bit grey, BGR, BGRA)";
    return res;
  }
  std::vector<LampLight> brightness;
  const Pipeline pl{camera_, map_, options_, full_scale_of(image), response_unknown(options_, image)};
  if (decoder_detail::use_coarse_search(grey, options_))
    decoder_detail::measure_coarse_to_fine(grey, pl, res, brightness);
  else
    measure_region(grey, cv::Rect(0, 0, grey.cols, grey.rows), pl, res, brightness, std::nullopt);
  reject_blurred(res, options_);
  reject_dim(res, options_, brightness);
  resolve_duplicates(res, brightness);
  res.decode_ms = ms_since(t0);
  return summarize(res);
}

DecodeResult StripeDecoder::track(const ImageView& image, const DecodeResult& previous) const {
  const auto t0 = Clock::now();
  bool have_prev = false;
  for (const auto& l : previous.lamps) have_prev = have_prev || l.map_index.has_value();
  cv::Mat grey;
  if (!have_prev || previous.width != image.width || previous.height != image.height || !to_frame(image, grey)) {
    DecodeResult r = decode(image);
    r.decode_ms = ms_since(t0);
    return r;
  }
  DecodeResult res;
  res.width = image.width;
  res.height = image.height;
  std::vector<LampLight> brightness;
  const Pipeline pl{camera_, map_, options_, full_scale_of(image), response_unknown(options_, image)};
  std::vector<std::size_t> wanted;
  for (const auto& l : previous.lamps) {
    if (!l.map_index) continue;
    wanted.push_back(*l.map_index);
    const std::optional<cv::Rect> r = decoder_detail::track_box(l, options_, grey.cols, grey.rows);
    if (!r) continue;
    DecodeResult part;
    std::vector<LampLight> b;
    measure_region(grey, *r, pl, part, b, *r, &l);
    decoder_detail::merge_tracked(res, brightness, part, b);
  }
  reject_blurred(res, options_);
  reject_dim(res, options_, brightness);
  resolve_duplicates(res, brightness);
  if (!decoder_detail::all_found(res, wanted)) {
    DecodeResult r = decode(image);  // lost one: search the whole frame
    r.decode_ms = ms_since(t0);
    return r;
  }
  res.used_tracking = true;
  res.decode_ms = ms_since(t0);
  return summarize(res);
}

}  // namespace vlcloc
