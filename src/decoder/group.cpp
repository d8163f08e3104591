// Candidates -> lamps (docs/decoding.md, "Search" and "Rim and ellipse"): each
// candidate the search found is measured (measure.cpp) and matched (match.cpp); a
// candidate that is no lamp may be two objects bridged by the readout-axis close and
// is split at its widest gap (search.cpp) and its parts measured instead. The
// lamps' rim points are undistorted for the conic the solvers take.
#include "stages.hpp"

#include <vlcloc/conic_fit.hpp>

namespace vlcloc::decoder_detail {
namespace {

// undistort_pixel with Newton's method started from the previous rim point's
// correction (`shift`: undistorted - distorted, normalised; neighbouring rim points
// have nearly the same): 1-2 iterations instead of 4-6, the same root to ~1e-12 px
// (both stop at a residual below 1e-15). Falls back to undistort_pixel when the
// warm start does not converge.
std::optional<Eigen::Vector2d> undistort_pixel_near(const Camera& cam, const Eigen::Vector2d& px,
                                                    Eigen::Vector2d& shift, bool& have_shift) noexcept {
  if (have_shift && cam.has_distortion() && is_finite(px)) {
    const Eigen::Vector2d target = pixel_to_normalized(cam.K, px);
    const auto x = is_finite(target) ? detail::undistort_normalized(cam.distortion, target, target + shift)
                                     : std::nullopt;
    if (x) {
      const Eigen::Vector2d ideal = normalized_to_pixel(cam.K, *x);
      if (is_finite(ideal)) {
        shift = *x - target;
        return ideal;
      }
    }
  }
  const auto u = undistort_pixel(cam, px);
  if (u && cam.has_distortion()) {
    shift = pixel_to_normalized(cam.K, *u) - pixel_to_normalized(cam.K, px);
    have_shift = is_finite(shift);
  }
  return u;
}

// The conic of the lamp's undistorted rim points (ideal camera K); nullopt when a
// point does not undistort.
std::optional<ImageConic> undistorted_conic(const DetectedLamp& L, const Camera& cam) {
  std::vector<Eigen::Vector2d> und;
  und.reserve(L.rim_points_px.size());
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();  // undistorted - distorted, normalised, of the last point
  bool have_shift = false;
  for (const auto& q : L.rim_points_px) {
    const auto u = undistort_pixel_near(cam, q, shift, have_shift);
    if (!u) return std::nullopt;
    und.push_back(*u);
  }
  return cam.has_distortion() ? fit_conic_direct(und) : conic_from_ellipse(L.ellipse);
}

// Measures candidate c (measure_one(c) -> Measured). When it is no lamp (measure
// failed: no ellipse, no stripes read on it; or its rim is no ellipse) it may be two
// objects bridged by the readout-axis close (split_at_widest_gap): its parts are
// measured instead (recursively, at most `depth` splits deep), and kept when one
// of them is a lamp (an ellipse with stripes); otherwise c stays one blob as it was.
// `budget`: splits left for the whole search (bounds the work on a cluttered image).
// Appends (candidate, measurement) pairs to out.
template <typename MeasureOne>
void measure_pieces(const Search& s, const Candidate& c, Readout readout, const DecoderOptions& o,
                    const MeasureOne& measure_one, int depth, int& budget,
                    std::vector<std::pair<Candidate, Measured>>& out) {
  Measured m = measure_one(c);
  // A lamp: stripes that match a map lamp (its rim an ellipse or not: a bare LED's
  // halo is no ellipse, and its bands would split apart), or an ellipse with too
  // few periods to read a code. One whose code matches no lamp may be two objects
  // merged too.
  const auto lamp_like = [&](const Measured& q) {
    return q.ok && (q.lamp.map_index.has_value() ||
                    (q.lamp.rim_rms_px <= o.max_rim_rms_px && !(q.lamp.frequency_hz > 0.0)));
  };
  if (!lamp_like(m) && depth > 0 && budget > 0) {
    const std::vector<Candidate> parts = split_at_widest_gap(s, c, readout, o);
    if (parts.size() >= 2) {
      --budget;
      std::vector<std::pair<Candidate, Measured>> sub;
      for (const Candidate& part : parts) measure_pieces(s, part, readout, o, measure_one, depth - 1, budget, sub);
      bool any = false;
      for (const auto& q : sub) any = any || lamp_like(q.second);
      if (any) {
        for (auto& q : sub) out.push_back(std::move(q));
        return;
      }
    }
  }
  out.emplace_back(c, std::move(m));
}

// The stripe fit a tracked lamp starts from (period, duty, blur; the phase is
// re-read from the profile).
std::optional<StripeFit> track_hint(const DetectedLamp* previous) {
  std::optional<StripeFit> hint;
  if (previous && previous->period_lines > 0.0) {
    hint.emplace();
    hint->reason = Reason::kOk;
    hint->period_lines = previous->period_lines;
    hint->duty = previous->duty_cycle;
    hint->blur_sigma_lines = previous->stripe_blur_lines;
    hint->exposure_lines = previous->exposure_lines;
    hint->duty_sigma = previous->duty_sigma;
  }
  return hint;
}

}  // namespace

void measure_region(const cv::Mat& grey, const cv::Rect& region, const Pipeline& pl, DecodeResult& res,
                    std::vector<LampLight>& brightness, const std::optional<cv::Rect>& must_be_inside,
                    const DetectedLamp* previous, const SearchLevel* level) {
  const std::optional<StripeFit> hint = track_hint(previous);
  const int close = close_lines_for(pl.cam, pl.map, pl.o, pl.cam.readout == Readout::kRows ? grey.rows : grey.cols);
  const Search s = search_region(grey, region, pl.cam.readout, close, pl.o, level);
  const int s_scale_slack = s.scale;
  const auto measure_one = [&](const Candidate& c) {
    // The first pass's rim stage serves the halo pass too (the same inputs).
    const RimStage first = measure_rim(grey, s, c, pl.cam, pl.full_scale);
    Measured m = measure_stripes(first, grey, s, c, pl.cam, pl.o, pl.full_scale, hint ? &*hint : nullptr, false);
    if (m.ok && m.saturated) {
      // Second pass: rim points of the clipped lines at the model's half level.
      Measured m2 = measure(grey, s, c, pl.cam, pl.o, pl.full_scale, &m.fit, &m.fit, &m.blur);
      if (m2.ok) m = std::move(m2);
    }
    // A rim that is no conic (a bare LED's glare), or a clipped blob whose stripes
    // inside the rim give no frequency (a saturated core in its halo: the stripes go
    // on beyond it): the stripes are read again over every line the light reaches.
    // Kept when they give a frequency there; then the rim is no outline of the lamp
    // (its light reaches past it), so the lamp reports its centre only.
    // When its halo gives no stripes, a blob whose rim is no conic is not identified
    // on the stripes inside that rim (they rest on a shape that is no lamp's outline).
    const bool no_conic = m.lamp.rim_rms_px > pl.o.max_rim_rms_px;
    bool halo_read = false;
    if (first.ok && (no_conic || (m.clipped && (!m.ok || !(m.lamp.frequency_hz > 0.0))))) {
      Measured mh = measure_stripes(first, grey, s, c, pl.cam, pl.o, pl.full_scale, hint ? &*hint : nullptr, true);
      if (mh.ok && (mh.lamp.frequency_hz > 0.0 || !m.ok)) {
        m = std::move(mh);
        m.lamp.conic_usable = false;
        halo_read = true;
      }
    }
    // Matched here, so that a blob whose stripes match no lamp of the map (a lamp
    // and a window merged into one ellipse-like blob) is split too (measure_pieces).
    if (m.ok && (halo_read || !no_conic)) {
      match(m, pl.cam, pl.map, pl.o, pl.tone_curve_unknown);
    } else if (m.ok) {
      m.lamp.reason = Reason::kOutlier;
      m.lamp.why = "not an ellipse (rim RMS " + std::to_string(m.lamp.rim_rms_px) + " px) and no stripes over a halo";
    }
    return m;
  };
  std::vector<std::pair<Candidate, Measured>> pieces;
  int split_budget = pl.o.max_candidates;  // at most as many splits as candidates, over the whole search
  for (const Candidate& cand : s.candidates) {
    pieces.clear();
    measure_pieces(s, cand, pl.cam.readout, pl.o, measure_one, kMaxSplitDepth, split_budget, pieces);
    for (auto& [c, m] : pieces) {
      if (!m.ok) {
        res.rejected.push_back({Eigen::Vector2d(c.box.x + 0.5 * c.box.width - 0.5, c.box.y + 0.5 * c.box.height - 0.5),
                                Eigen::Vector2d(c.box.width, c.box.height), m.why});
        continue;
      }
      if (must_be_inside) {
        // Tracking box: a lamp touching the box edge (not the image edge) may be cut
        // by the box; treat it as lost so that the full-frame search runs.
        const cv::Rect& r = *must_be_inside;
        const bool touches = (c.box.x <= r.x && r.x > 0) || (c.box.y <= r.y && r.y > 0) ||
                             (c.box.x + c.box.width >= r.x + r.width - s_scale_slack && r.x + r.width < grey.cols) ||
                             (c.box.y + c.box.height >= r.y + r.height - s_scale_slack && r.y + r.height < grey.rows);
        if (touches) continue;
      }
      // Matched in measure_one. Undistorted conic for the solvers (a lamp whose rim
      // is no conic, conic_usable false, gives them its centre only).
      m.lamp.conic_undistorted = undistorted_conic(m.lamp, pl.cam);
      res.lamps.push_back(std::move(m.lamp));
      brightness.push_back({m.brightness, m.saturated});
    }
  }
}

}  // namespace vlcloc::decoder_detail
