// Tracking (docs/decoding.md, "Tracking"): search boxes around the previous frame's
// lamps, the lamps found in them merged into one frame result. And the boxes of the
// coarse search of a large frame, each searched at full resolution.
#include "stages.hpp"

#include <cmath>

namespace vlcloc::decoder_detail {

std::optional<cv::Rect> track_box(const DetectedLamp& previous, const DecoderOptions& o, int cols, int rows) {
  const Ellipse& e = previous.ellipse;
  const double ca = std::cos(e.angle_rad), sa = std::sin(e.angle_rad);
  const double hx = std::hypot(e.semi_major_px * ca, e.semi_minor_px * sa);
  const double hy = std::hypot(e.semi_major_px * sa, e.semi_minor_px * ca);
  const double gx = hx * (1.0 + o.roi_growth) + o.roi_margin_px;
  const double gy = hy * (1.0 + o.roi_growth) + o.roi_margin_px;
  // `previous` comes from the caller: a NaN or absurd ellipse has no box (and its
  // int cast would be undefined behaviour).
  if (!(std::abs(e.center_px.x()) + gx < 1e9) || !(std::abs(e.center_px.y()) + gy < 1e9)) return std::nullopt;
  cv::Rect r(static_cast<int>(std::floor(e.center_px.x() - gx)), static_cast<int>(std::floor(e.center_px.y() - gy)),
             static_cast<int>(std::ceil(2.0 * gx)) + 1, static_cast<int>(std::ceil(2.0 * gy)) + 1);
  r &= cv::Rect(0, 0, cols, rows);
  if (r.width < 3 || r.height < 3) return std::nullopt;
  return r;
}

void merge_tracked(DecodeResult& res, std::vector<LampLight>& brightness, DecodeResult& part,
                   const std::vector<LampLight>& part_brightness) {
  for (std::size_t k = 0; k < part.lamps.size(); ++k) {
    // Boxes can overlap: skip a lamp already found through another box.
    bool dup = false;
    for (const auto& q : res.lamps)
      dup = dup || (q.ellipse.center_px - part.lamps[k].ellipse.center_px).norm() < kSameLampPx;
    if (dup) continue;
    res.lamps.push_back(std::move(part.lamps[k]));
    brightness.push_back(part_brightness[k]);
  }
  for (auto& rj : part.rejected) res.rejected.push_back(std::move(rj));
}

void measure_coarse_to_fine(const cv::Mat& frame, const Pipeline& pl, DecodeResult& res,
                            std::vector<LampLight>& brightness) {
  const int close = close_lines_for(pl.cam, pl.map, pl.o, pl.cam.readout == Readout::kRows ? frame.rows : frame.cols);
  SearchLevel level;
  for (const cv::Rect& box : coarse_boxes(frame, pl.cam.readout, close, pl.o, level)) {
    DecodeResult part;
    std::vector<LampLight> b;
    measure_region(frame, box, pl, part, b, std::nullopt, nullptr, &level);
    // (The boxes do not overlap: every blob is in one; what is one lamp seen twice,
    // as in a search of the whole frame, resolve_duplicates decides.)
    for (std::size_t k = 0; k < part.lamps.size(); ++k) {
      res.lamps.push_back(std::move(part.lamps[k]));
      brightness.push_back(b[k]);
    }
    for (auto& rj : part.rejected) res.rejected.push_back(std::move(rj));
  }
}

bool all_found(const DecodeResult& res, const std::vector<std::size_t>& wanted) {
  for (std::size_t idx : wanted) {
    bool found = false;
    for (const auto& l : res.lamps) found = found || (l.map_index && *l.map_index == idx);
    if (!found) return false;
  }
  return true;
}

}  // namespace vlcloc::decoder_detail
