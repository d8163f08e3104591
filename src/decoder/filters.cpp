// Per-frame filters on the identified lamps (docs/decoding.md, "Reflections"):
// blurred outlines and dim lamps are reflections, two blobs of one ID keep the
// brighter.
#include "stages.hpp"

#include <algorithm>
#include <sstream>

namespace vlcloc::decoder_detail {
namespace {

void demote(DetectedLamp& L, Reason reason, const std::string& why) {
  L.reason = reason;
  L.why = why;
  L.map_index.reset();
  L.id.clear();
  L.confidence = 0.0;
}

}  // namespace

// Blurred outlines: reflections, not lamps (see DecoderOptions::max_rim_blur_px).
void reject_blurred(DecodeResult& res, const DecoderOptions& o) {
  // The limits are for a 1920-pixel-wide frame: the same optics blur more pixels
  // of a finer sensor (a 6000-pixel phone photo: x3.1).
  const double px_scale = std::max(1.0, std::max(res.width, res.height) / kReferenceFramePx);
  // A lamp whose rim is no conic (a glare halo) has no outline: its edge width is
  // the halo's falloff, not a blur (the dim and duplicate tests still apply to it).
  std::vector<double> blur;
  for (const auto& l : res.lamps)
    if (l.map_index && l.conic_usable) blur.push_back(l.blur_sigma_px);
  const double med = median_of(blur);
  for (auto& l : res.lamps) {
    if (!l.map_index || !l.conic_usable) continue;
    // The ratio to the frame's lamps compares like with like, on any sensor; its
    // floor guards against the noise of small blurs, which is a rim fit's, in pixels
    // whatever the sensor's size (so it does not scale with px_scale).
    const bool too_blurred = l.blur_sigma_px > o.max_rim_blur_px * px_scale ||
                             (blur.size() >= 2 && l.blur_sigma_px > std::max(kMinRelativeBlurPx, o.blur_ratio * med));
    if (too_blurred) {
      std::ostringstream why;
      why.precision(3);
      why << "blurred outline (" << l.blur_sigma_px << " px): a reflection of " << l.id << "?";
      demote(l, Reason::kOutlier, why.str());
    }
  }
}

// Dim for a lamp of this map: a reflection (see DecoderOptions::min_brightness_ratio).
// Compared with the median of the other identified lamps, so one reflection among
// two or more lamps, or next to one lamp, is caught whichever lamp it carries.
void reject_dim(DecodeResult& res, const DecoderOptions& o, const std::vector<LampLight>& light) {
  if (!(o.min_brightness_ratio > 0.0)) return;
  // A lamp whose rim is no conic (a saturated core in its halo) has no measured
  // on-level to compare (its stripes are read on the halo): it is neither tested
  // nor a reference (a reflection of it is caught as a duplicate ID).
  const auto comparable = [](const DetectedLamp& L) { return L.map_index && L.conic_usable; };
  // A saturated lamp's on-level is the stripe model's extrapolation above the clip,
  // which the clipped plateaus leave loose (lamps of one radiance at 5-20x full scale
  // read on-levels over 2x apart: docs/decoding.md, step 6). So a saturated blob is
  // compared at its plateau with the others at theirs: it is never dimmer than a lamp
  // the sensor clipped too. An unclipped blob among saturated lamps is compared with
  // their extrapolated levels: lamps of one map have one radiance, so where they clip
  // a lamp of the map does too, and a reflection at a third of a lamp 1.5x over full
  // scale (hard's distractors) reads half the plateau but a third of the lamp.
  const auto saturated = [&](std::size_t i) { return i < light.size() && light[i].saturated; };
  const auto level = [&](std::size_t i, bool at_plateau) {
    const double on = res.lamps[i].on_level;
    return at_plateau && saturated(i) ? std::min(on, light[i].brightness) : on;
  };
  std::vector<bool> dim(res.lamps.size(), false);
  for (std::size_t i = 0; i < res.lamps.size(); ++i) {
    if (!comparable(res.lamps[i])) continue;
    const bool at_plateau = saturated(i);
    std::vector<double> others;
    for (std::size_t j = 0; j < res.lamps.size(); ++j)
      if (j != i && comparable(res.lamps[j])) others.push_back(level(j, at_plateau));
    if (others.empty()) continue;
    dim[i] = level(i, at_plateau) < o.min_brightness_ratio * median_of(others);
  }
  for (std::size_t i = 0; i < res.lamps.size(); ++i) {
    if (!dim[i]) continue;
    DetectedLamp& L = res.lamps[i];
    std::ostringstream why;
    why.precision(3);
    why << "dim for a lamp of this map (on-level " << L.on_level << "): a reflection of " << L.id << "?";
    demote(L, Reason::kOutlier, why.str());
  }
}

// Two blobs with the same ID: keep the brighter (a reflection is dimmer), report
// the other as ambiguous.
void resolve_duplicates(DecodeResult& res, const std::vector<LampLight>& brightness) {
  for (std::size_t i = 0; i < res.lamps.size(); ++i) {
    if (!res.lamps[i].map_index) continue;
    for (std::size_t j = 0; j < res.lamps.size(); ++j) {
      if (i == j || !res.lamps[j].map_index || *res.lamps[j].map_index != *res.lamps[i].map_index) continue;
      if (brightness[j].brightness > brightness[i].brightness ||
          (brightness[j].brightness == brightness[i].brightness && j < i)) {
        DetectedLamp& L = res.lamps[i];
        std::ostringstream why;
        why.precision(5);
        why << "same ID as the brighter lamp at (" << res.lamps[j].ellipse.center_px.x() << ", "
            << res.lamps[j].ellipse.center_px.y() << "): a reflection?";
        L.why = why.str();
        L.reason = Reason::kAmbiguous;
        L.map_index.reset();
        L.id.clear();
        L.confidence = 0.0;
        break;
      }
    }
  }
}

}  // namespace vlcloc::decoder_detail
