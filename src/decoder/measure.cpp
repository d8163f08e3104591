// One candidate measured at full resolution (docs/decoding.md): the patch in line
// coordinates, the rim and its ellipse, the line profile and its stripes.
#include "stages.hpp"

#include <vlcloc/conic_fit.hpp>

#include <cmath>

namespace vlcloc::decoder_detail {
namespace {

// The lamp's ellipse in image pixels (map (pos, line) -> image; for column readout
// x and y swap), its rim points, area and border flag. false when the conic is no
// ellipse in image coordinates.
bool place_in_image(DetectedLamp& L, const LinePatch& p, const RimFit& rf, bool cut_by_edge, int cols, int rows) {
  const Eigen::Matrix3d& C = rf.conic->C;
  {
    Eigen::Matrix3d T;  // image = T * local (homogeneous)
    if (p.columns)
      T << 0, 1, p.line0, 1, 0, p.pos0, 0, 0, 1;
    else
      T << 1, 0, p.pos0, 0, 1, p.line0, 0, 0, 1;
    const Eigen::Matrix3d Ti = T.inverse();
    const auto ci = normalize_conic(Ti.transpose() * C * Ti);
    const auto ei = ci ? ellipse_from_conic(*ci) : std::nullopt;
    if (!ei) return false;
    L.ellipse = *ei;
  }
  L.rim_points_px.reserve(rf.inliers.size());
  for (const auto& q : rf.inliers) L.rim_points_px.push_back(p.to_image(q.x(), q.y()));
  L.rim_rms_px = rf.rms;
  L.area_px = kPi * L.ellipse.semi_major_px * L.ellipse.semi_minor_px;
  const double W = cols, H = rows;
  const Ellipse& e = L.ellipse;
  const double ca = std::cos(e.angle_rad), sa = std::sin(e.angle_rad);
  const double hx = std::sqrt(std::pow(e.semi_major_px * ca, 2) + std::pow(e.semi_minor_px * sa, 2));
  const double hy = std::sqrt(std::pow(e.semi_major_px * sa, 2) + std::pow(e.semi_minor_px * ca, 2));
  L.on_border = cut_by_edge || e.center_px.x() - hx < -0.5 || e.center_px.y() - hy < -0.5 ||
                e.center_px.x() + hx > W - 0.5 || e.center_px.y() + hy > H - 0.5;
  return true;
}

}  // namespace

RimStage measure_rim(const cv::Mat& grey, const Search& s, const Candidate& c, const Camera& cam, double full_scale,
                     const StripeFit* saturated, const RimBlur* saturated_blur) {
  RimStage st;
  const bool columns = cam.readout == Readout::kColumns;
  // Margins around the component: the search's quantisation (scale) plus the blur.
  st.margin = 2 * s.scale + 4;
  st.p = cut_patch(grey, s, c, columns, st.margin);
  const LinePatch& p = st.p;
  if (p.lines < 3 || p.len < 3) {
    st.why = "too small";
    return st;
  }
  const int ext = s.scale + 3;
  st.lv = patch_levels(p, grey.depth() == CV_8U, st.margin, ext);
  const PatchLevels& lv = st.lv;
  if (!(lv.amax > 0.0f)) {
    st.why = "no contrast";
    return st;
  }
  st.clipped = lv.amax + lv.ambient >= kClip * full_scale;
  const RimPoints pts = find_rim_points(p, lv, ext, full_scale, saturated);
  if (pts.rim.size() < kMinRimPoints) {
    st.why = "too few rim points";
    return st;
  }
  st.cut_by_edge = pts.cut_by_edge;
  st.rf = fit_rim(pts.rim);
  if (!st.rf.conic || !ellipse_from_conic(*st.rf.conic)) {
    st.why = "no ellipse fits the rim";
    return st;
  }
  // The second pass over a saturated lamp keeps the first pass's blur (rim_blur).
  st.blur =
      saturated && saturated_blur ? *saturated_blur : rim_blur(p, pts, *st.rf.conic, lv.ambient, kClip * full_scale);
  st.extent = line_extent(st.rf.conic->C);
  if (!st.extent.ok) {
    st.why = "no ellipse fits the rim";
    return st;
  }
  st.ok = true;
  return st;
}

Measured measure_stripes(const RimStage& st, const cv::Mat& grey, const Search& s, const Candidate& c,
                         const Camera& cam, const DecoderOptions& o, double full_scale, const StripeFit* hint,
                         bool halo) {
  Measured out;
  out.clipped = st.clipped;
  out.blur = st.blur;
  if (!st.ok) {
    out.why = st.why;
    return out;
  }
  const LinePatch& p = st.p;
  const PatchLevels& lv = st.lv;
  const RimFit& rf = st.rf;
  const Eigen::Matrix3d& C = rf.conic->C;
  const RimBlur& blur = st.blur;
  const LineExtent& extent = st.extent;
  // A rim that is no conic (DecoderOptions::max_rim_rms_px: a bare LED's glare, a
  // halo) is reported with its centre only (conic_usable false); `halo`: its stripes
  // are read over every line the lamp's light reaches, normalised by its envelope
  // (read_halo_profile), not inside an outline it does not have.
  const bool conic_usable = rf.rms <= o.max_rim_rms_px;
  if (!place_in_image(out.lamp, p, rf, st.cut_by_edge, grey.cols, grey.rows)) {
    out.why = "no ellipse fits the rim";
    return out;
  }
  out.lamp.conic_usable = conic_usable;
  out.brightness = lv.amax;
  if (!halo) {
    read_stripes(out, read_line_profile(p, C, extent, blur.line_px), p, extent, lv.ambient, blur, full_scale, cam, o,
                 hint);
    return out;
  }
  // The halo's patch (kHaloReach) and the rim fit's centre in it.
  const double half = 0.5 * std::max(c.box.width, c.box.height);
  const LinePatch wide =
      cut_patch(grey, s, c, p.columns, static_cast<int>(std::ceil((kHaloReach - 1.0) * half)) + st.margin);
  const Eigen::Vector2d shift(p.pos0 - wide.pos0, p.line0 - wide.line0);
  const Eigen::Vector2d rim_centre = ellipse_from_conic(*rf.conic)->center_px + shift;
  // The stripes over the halo around the envelope's centre, searched from `centre`
  // (range, model: read_halo_profile); the lamp's centre is the envelope's (patch
  // offsets are the same in image pixels, with the axes swapped for column readout).
  const auto read_halo = [&](Eigen::Vector2d& centre, double& radius, double range, const StripeFit* model) {
    Measured m = out;
    double ambient = lv.ambient;
    LineProfile prof = read_halo_profile(wide, centre, radius, ambient, full_scale, range, model);
    radius = prof.lit_radius_px;
    LineExtent e = extent;
    e.ymin = prof.first - 0.5;
    e.ymax = prof.first + static_cast<double>(prof.values.size()) - 0.5;
    const Eigen::Vector2d move = centre - rim_centre;
    m.lamp.ellipse.center_px += p.columns ? Eigen::Vector2d(move.y(), move.x()) : move;
    read_stripes(m, std::move(prof), wide, e, ambient, blur, full_scale, cam, o, hint);
    return m;
  };
  // The lamp's centre lies inside its search component: the start of the centre
  // search covers the component's half size either side of the rim fit's.
  Eigen::Vector2d centre = rim_centre;
  double radius = kHaloReach * half;
  Measured first = read_halo(centre, radius, half, nullptr);
  if (!first.ok) return first;
  // Free line levels absorb the envelope's fall-off along the readout axis, so where
  // one band crosses the core nothing but the start pins the centre's line
  // coordinate (8-12 px off in the renders); the stripes just read give the line
  // levels m(i) up to a scale, and with those the fall-off must be the envelope's.
  // The model's phase was read around the previous centre, so centre and stripes are
  // read alternately until the centre settles (kHaloModelPasses, kHaloSettledPx).
  // Each read is within the radius the lamp lights (plus the centre's largest move):
  // beyond it the disk holds more of other sources' light than of the lamp's.
  Measured best = std::move(first);
  for (int pass = 0; pass < kHaloModelPasses; ++pass) {
    radius = std::min(kHaloReach * half, radius + 2.0 * kHaloCentreStepPx);
    const Eigen::Vector2d before = centre;
    Measured next = read_halo(centre, radius, 0.0, &best.fit);
    if (!next.ok) break;
    best = std::move(next);
    if ((centre - before).norm() < kHaloSettledPx) break;
  }
  return best;
}

Measured measure(const cv::Mat& grey, const Search& s, const Candidate& c, const Camera& cam, const DecoderOptions& o,
                 double full_scale, const StripeFit* saturated, const StripeFit* hint, const RimBlur* saturated_blur,
                 bool halo) {
  return measure_stripes(measure_rim(grey, s, c, cam, full_scale, saturated, saturated_blur), grey, s, c, cam, o,
                         full_scale, hint, halo);
}

}  // namespace vlcloc::decoder_detail
