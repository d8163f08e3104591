// The rim (docs/decoding.md, "Rim and ellipse"): in line coordinates a lamp's
// brightness is constant within a line, so its two rim crossings on every bright
// enough line are clean half-level edges that interpolate to sub-pixel; dark
// stripes simply contribute no points. A direct (Halir-Flusser) ellipse fit inside
// a few rounds of outlier rejection, and the optics blur read on the edges.
#include "stages.hpp"

#include <vlcloc/conic_fit.hpp>

#include <cmath>

namespace vlcloc::decoder_detail {
namespace {

// median_of for 8-bit samples (whole numbers 0..255) given as their histogram
// (count samples): the same element (rank count / 2), without nth_element on
// thousands of doubles.
double median_of_hist(const std::array<std::uint32_t, 256>& hist, std::size_t count) {
  const std::size_t m = count / 2;
  std::size_t acc = 0;
  for (int i = 0; i < 256; ++i) {
    acc += hist[i];
    if (acc > m) return i;
  }
  return 255.0;
}

// Largest of v[0..n) (n >= 1): four running maxima, so the loop does not wait on
// one comparison after another (the same value: max does not depend on the order).
inline float max_of(const float* v, int n) noexcept {
  float m0 = v[0], m1 = v[0], m2 = v[0], m3 = v[0];
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    m0 = std::max(m0, v[j]);
    m1 = std::max(m1, v[j + 1]);
    m2 = std::max(m2, v[j + 2]);
    m3 = std::max(m3, v[j + 3]);
  }
  for (; j < n; ++j) m0 = std::max(m0, v[j]);
  return std::max(std::max(m0, m1), std::max(m2, m3));
}

// Ambient: median of the patch outside the component (search-scale label 0 area).
// 8-bit samples are counted into a histogram (the same median, no sort).
double ambient_level(const LinePatch& p, bool eight_bit, int margin) {
  std::vector<double> bg;
  std::array<std::uint32_t, 256> bg_hist{};
  std::size_t bg_count = 0;
  if (!eight_bit) bg.reserve(1024);
  const int stride = std::max(1, static_cast<int>(std::sqrt(p.v.size() / 2000.0)));
  for (int i = 0; i < p.lines; i += stride) {
    // Samples j = 0, stride, ... outside [lo - margin, hi + margin]: the grid points
    // before that span, then those after it.
    const int in0 = p.lo[i] >= 0 ? p.lo[i] - margin : p.len, in1 = p.lo[i] >= 0 ? p.hi[i] + margin : p.len;
    const float* line = &p.v[static_cast<std::size_t>(i) * p.len];
    const auto take = [&](int j) {
      ++bg_count;
      if (eight_bit)
        ++bg_hist[static_cast<std::uint8_t>(line[j])];
      else
        bg.push_back(line[j]);
    };
    int j = 0;
    for (; j < std::min(in0, p.len); j += stride) take(j);
    if (in1 + 1 > j) j += (in1 + 1 - j + stride - 1) / stride * stride;
    for (; j < p.len; j += stride) take(j);
  }
  if (bg_count >= 8) return eight_bit ? median_of_hist(bg_hist, bg_count) : median_of(bg);
  return *std::min_element(p.v.begin(), p.v.end());
}

// The blurred step ambient + E Phi(dir (x - x0) / s) fitted by damped Gauss-Newton
// to line[k], k in [k0, k1], samples at or above `clip` left out (their level is
// not measured). E, x0, s: start in, fit out. false when the fit fails.
bool fit_blurred_step(const float* line, int k0, int k1, int dir, double ambient, double clip, double& E, double& x0,
                      double& s) {
  int used = 0;
  for (int k = k0; k <= k1; ++k) used += line[k] < clip;
  if (used < kEdgeFitMinSamples) return false;
  for (int it = 0; it < kEdgeFitIterations; ++it) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (int k = k0; k <= k1; ++k) {
      if (!(line[k] < clip)) continue;
      const double u = dir * (k - x0) / s;
      const double Phi = 0.5 * std::erfc(-u * kSqrtHalf);
      const double phi = std::exp(-0.5 * u * u) * kInvSqrt2Pi;
      const Eigen::Vector3d J(Phi, -E * phi * dir / s, -E * phi * u / s);
      A += J * J.transpose();
      g += J * (line[k] - ambient - E * Phi);
    }
    A.diagonal() *= 1.0 + 1e-3;  // Levenberg's damping: a step the data do not pin stays small
    const Eigen::Vector3d d = A.ldlt().solve(g);
    if (!d.allFinite()) return false;
    E += d.x();
    x0 += std::clamp(d.y(), -2.0, 2.0);
    s = std::clamp(s + std::clamp(d.z(), -0.5 * s, s), 0.2, 2.0 * kMaxRimBlurPx);
    if (std::abs(d.y()) < 1e-3 && std::abs(d.z()) < 1e-3) break;
  }
  return E > 0.0;
}

// The outline's own edge width at one rim crossing (RimEdge): the blurred step fitted
// where the edge is, from its foot at the ambient to kEdgeFitReachSigmas past its
// steepest point, with its own height E. The line's plateau is no measure of that
// height when the emitter is uneven: a bright centre or a diffuser's fall-off puts
// the plateau up to 2x above the level just inside the rim, the half-plateau
// crossing then lies near the top of the edge, and amplitude / slope there read
// 4-6 px for an optics blur of 1-1.7 px. -1 when no step fits.
double outline_edge_sigma(const LinePatch& p, const RimEdge& e, double ambient, double clip) {
  const float* line = &p.v[static_cast<std::size_t>(e.line) * p.len];
  const int dir = e.dir;
  // Outwards from the crossing to the foot (within kEdgeFootFraction of the half
  // level above ambient), then two samples of the baseline.
  const double foot = ambient + kEdgeFootFraction * (e.half_level - ambient);
  int k_out = e.outside;
  for (int n = 0; n < 4 * kMaxRimBlurPx && k_out - dir != e.limit - dir && line[k_out] >= foot; ++n) k_out -= dir;
  for (int n = 0; n < 2 && k_out != e.limit; ++n) k_out -= dir;
  // The steepest step between the foot and 3 px inside the crossing: the start.
  double best = 0.0, v = 0.0;
  int kb = e.outside;
  for (int k = k_out; dir * (e.outside + 3 * dir - k) >= 0 && dir * (e.inner_limit - (k + dir)) >= 0; k += dir) {
    const double d = line[k + dir] - line[k];
    if (d > best) {
      best = d;
      v = 0.5 * (line[k + dir] + line[k]);
      kb = k;
    }
  }
  if (!(best > 0.0) || !(v > ambient)) return -1.0;
  double E = 2.0 * (v - ambient), x0 = kb + 0.5 * dir, s = std::max(0.5, E * kInvSqrt2Pi / best);
  // Two rounds: the inner end of the window follows the fitted width.
  for (int round = 0; round < 2; ++round) {
    int k_in = static_cast<int>(std::lround(x0 + dir * std::max(3.0, kEdgeFitReachSigmas * s)));
    if (dir * (k_in - e.inner_limit) > 0) k_in = e.inner_limit;
    if (dir * (k_in - k_out) < kEdgeFitMinSamples - 1) return -1.0;  // (x0 wandered outwards: no edge here)
    if (!fit_blurred_step(line, std::min(k_out, k_in), std::max(k_out, k_in), dir, ambient, clip, E, x0, s))
      return -1.0;
  }
  return s;
}

}  // namespace

PatchLevels patch_levels(const LinePatch& p, bool eight_bit, int margin, int ext) {
  PatchLevels lv;
  lv.ambient = ambient_level(p, eight_bit, margin);
  // Per-line maxima over the component span (+ ext for blur and search quantisation).
  lv.lmax.assign(p.lines, 0.0f);
  for (int i = 0; i < p.lines; ++i) {
    if (p.lo[i] < 0) continue;
    const int a = std::max(0, p.lo[i] - ext), b = std::min(p.len - 1, p.hi[i] + ext);
    const float m = max_of(&p.v[static_cast<std::size_t>(i) * p.len + a], b - a + 1);
    lv.lmax[i] = m;
    lv.amax = std::max(lv.amax, m - static_cast<float>(lv.ambient));
  }
  return lv;
}

// On every line bright enough, the two half-level crossings of the line's own
// plateau (within a line the lamp is uniformly lit).
RimPoints find_rim_points(const LinePatch& p, const PatchLevels& lv, int ext, double full_scale,
                          const StripeFit* saturated) {
  const double ambient = lv.ambient;
  const std::vector<float>& lmax = lv.lmax;
  RimPoints out;
  std::vector<Eigen::Vector2d>& rim = out.rim;
  rim.reserve(2 * p.lines);
  out.sigma.reserve(2 * p.lines);
  out.clipped.reserve(2 * p.lines);
  out.edges.reserve(2 * p.lines);
  for (int i = 0; i < p.lines; ++i) {
    if (p.lo[i] < 0 || lmax[i] - ambient < kRimLineFraction * lv.amax) continue;
    const int a = std::max(0, p.lo[i] - ext), b = std::min(p.len - 1, p.hi[i] + ext);
    const float h0 = static_cast<float>(ambient + 0.5 * (lmax[i] - ambient));
    int jf = -1, jl = -1;
    for (int j = a; j <= b; ++j)
      if (p.at(i, j) >= h0) {
        if (jf < 0) jf = j;
        jl = j;
      }
    if (jf < 0 || jl - jf < 1) continue;
    double plateau;
    if (saturated && lmax[i] >= kClip * full_scale) {
      // A clipped line's own plateau is the clip level, and half of it lies outside
      // the true half-level edge (by sigma * InvPhi(1 - clip / 2 level), 0.5-0.9 px
      // for a lamp 1.5x over full scale under 1.6 px blur). The stripe model fitted
      // to the unclipped lines gives the level the line would have: its half level
      // is the unbiased edge as long as it is itself below the clip.
      plateau = stripe_profile_level(*saturated, p.line0 + i);
      const double hs = ambient + 0.5 * (plateau - ambient);
      if (!(hs < kClip * full_scale) || !(hs > ambient)) continue;
      jf = -1;
      for (int j = a; j <= b; ++j)
        if (p.at(i, j) >= hs) {
          if (jf < 0) jf = j;
          jl = j;
        }
      if (jf < 0 || jl - jf < 1) continue;
    } else {
      const int q = (jl - jf) / 4;
      double sum = 0.0;
      for (int j = jf + q; j <= jl - q; ++j) sum += p.at(i, j);
      plateau = sum / (jl - jf - 2 * q + 1);
    }
    const float h = static_cast<float>(ambient + 0.5 * (plateau - ambient));
    const char clipped = lmax[i] >= kClip * full_scale;
    int j = jf;
    while (j >= a && p.at(i, j) >= h) --j;
    if (j >= a) {
      const double f0 = p.at(i, j), f1 = p.at(i, j + 1);
      rim.emplace_back(j + (h - f0) / (f1 - f0), i);
      out.sigma.push_back((plateau - ambient) / ((f1 - f0) * std::sqrt(2.0 * kPi)));
      out.clipped.push_back(clipped);
      out.edges.push_back({i, j, a, (jf + jl) / 2, +1, h});
    } else if (a == 0 && p.at_start) {
      out.cut_by_edge = true;
    }
    j = jl;
    while (j <= b && p.at(i, j) >= h) ++j;
    if (j <= b) {
      const double f0 = p.at(i, j), f1 = p.at(i, j - 1);
      rim.emplace_back(j - (h - f0) / (f1 - f0), i);
      out.sigma.push_back((plateau - ambient) / ((f1 - f0) * std::sqrt(2.0 * kPi)));
      out.clipped.push_back(clipped);
      out.edges.push_back({i, j, b, (jf + jl) / 2, -1, h});
    } else if (b == p.len - 1 && p.at_end) {
      out.cut_by_edge = true;
    }
  }
  // Lines: does the lamp reach the first or last line of the image?
  for (int i = 0; i < p.lines; ++i)
    if (p.lo[i] >= 0 && ((p.line0 + i) == 0 || (p.line0 + i) == p.image_lines - 1)) out.cut_by_edge = true;
  return out;
}

// Robust direct fit: rounds of Sampson-distance outlier rejection.
RimFit fit_rim(const std::vector<Eigen::Vector2d>& rim) {
  RimFit out;
  std::optional<ImageConic>& conic = out.conic;
  std::vector<Eigen::Vector2d>& inliers = out.inliers;
  inliers = rim;
  bool fitted_on_inliers = false;  // `conic` was fitted to exactly `inliers`
  for (int round = 0; round < kRimFitRounds; ++round) {
    conic = fit_conic_direct(inliers);
    fitted_on_inliers = true;
    if (!conic) break;
    std::vector<double> ad(rim.size());
    for (std::size_t k = 0; k < rim.size(); ++k) ad[k] = std::abs(sampson_distance(*conic, rim[k]));
    const double sigma = 1.4826 * median_of(ad);
    const double lim = std::max(kRimOutlierSigmas * sigma, kRimOutlierFloorPx);
    std::vector<Eigen::Vector2d> next;
    next.reserve(rim.size());
    double ss = 0.0;
    for (std::size_t k = 0; k < rim.size(); ++k)
      if (ad[k] <= lim) {
        next.push_back(rim[k]);
        ss += ad[k] * ad[k];
      }
    if (next.size() < kMinRimPoints) break;
    out.rms = std::sqrt(ss / next.size());
    const bool same = next.size() == inliers.size();
    fitted_on_inliers = next == inliers;
    inliers.swap(next);
    if (same && round > 0) break;
  }
  if (!conic) return out;
  // The final fit on the inliers (skipped when the last round's fit already used
  // exactly these points: the same conic).
  if (!fitted_on_inliers) conic = fit_conic_direct(inliers);
  return out;
}

// Blur sigma from the rim edges where the rim is nearly normal to the line (the
// edge seen along the line is widened by 1 / cos of that angle), two ways:
// - line_px: amplitude / slope at the half-plateau crossing, with the pixel
//   aperture's share (~0.4 px for a sharp edge) removed in quadrature. The edge
//   width is amplitude / slope: on a clipped line the amplitude is not measured.
//   Its own plateau (the clip) gives a lower bound (by 0.5-1x for a lamp 1-3x over
//   full scale); the stripe model's level that the second pass puts the rim at is
//   no measurement either: the fit's amplitude rests on the one or two unclipped
//   lines of each stripe edge and comes out up to ~1.8x too high, which read as a
//   blur of 2.5-6 px (a real lamp rejected as a reflection). So the blur is read
//   on the unclipped lines when there are enough of them (4 points), else on all
//   lines with their own plateau (the lower bound); the second pass keeps the first
//   pass's value (measure()).
// - outline_px: the blurred step fitted at each edge with its own height
//   (outline_edge_sigma), on the same edges, at most kEdgeFitMaxEdges of them, the
//   pixel's box (1/12 px^2) removed in quadrature.
RimBlur rim_blur(const LinePatch& p, const RimPoints& pts, const ImageConic& conic, double ambient, double clip) {
  const std::vector<Eigen::Vector2d>& rim = pts.rim;
  const Eigen::Matrix3d& C = conic.C;
  std::vector<std::size_t> used, used_unclipped;
  std::vector<double> cos_used(rim.size(), 0.0);
  for (std::size_t k = 0; k < rim.size(); ++k) {
    if (std::abs(sampson_distance(conic, rim[k])) > 1.0) continue;
    const Eigen::Vector3d g = C * Eigen::Vector3d(rim[k].x(), rim[k].y(), 1.0);
    const double cth = std::abs(g.x()) / std::max(1e-12, g.head<2>().norm());
    if (cth > kRimBlurMinCos) {
      cos_used[k] = cth;
      used.push_back(k);
      if (!pts.clipped[k]) used_unclipped.push_back(k);
    }
  }
  if (used_unclipped.size() >= 4) used.swap(used_unclipped);
  RimBlur out;
  if (used.size() < 4) return out;
  std::vector<double> sig;
  sig.reserve(used.size());
  for (const std::size_t k : used) sig.push_back(pts.sigma[k] * cos_used[k]);
  const double se = median_of(sig);
  out.line_px = std::min(std::sqrt(std::max(0.0, se * se - kPixelApertureVarPx2)), kMaxRimBlurPx);
  sig.clear();
  const std::size_t stride = (used.size() + kEdgeFitMaxEdges - 1) / kEdgeFitMaxEdges;
  for (std::size_t n = 0; n < used.size(); n += stride) {
    const double sk = outline_edge_sigma(p, pts.edges[used[n]], ambient, clip);
    if (sk > 0.0) sig.push_back(sk * cos_used[used[n]]);
  }
  if (sig.size() < 4) {
    out.outline_px = out.line_px;
    return out;
  }
  const double so = median_of(sig);
  out.outline_px = std::min(std::sqrt(std::max(0.0, so * so - kPixelBoxVarPx2)), kMaxRimBlurPx);
  return out;
}

}  // namespace vlcloc::decoder_detail
