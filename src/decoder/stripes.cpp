// Stripe features (docs/decoding.md, "Stripe features"): the line profile (mean
// over the inner chord of each line) -> box-smoothed square-wave fit
// (stripe_fit.cpp) -> period, duty, phase, stripes; unmodulated blobs are
// rejected here.
#include "stages.hpp"

#include <vlcloc/conic_fit.hpp>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include <cmath>
#include <sstream>

namespace vlcloc::decoder_detail {
namespace {

// Ellipse (conic C in line coordinates) chord on line y: [x1, x2], false if none.
bool chord(const Eigen::Matrix3d& C, double y, double& x1, double& x2) {
  const double a = C(0, 0), b = 2.0 * (C(0, 1) * y + C(0, 2)), c = C(1, 1) * y * y + 2.0 * C(1, 2) * y + C(2, 2);
  const double disc = b * b - 4.0 * a * c;
  if (!(disc > 0.0) || !(a > 0.0)) return false;
  const double sq = std::sqrt(disc);
  x1 = (-b - sq) / (2.0 * a);
  x2 = (-b + sq) / (2.0 * a);
  return true;
}

// The decision sampson_distance(conic, (x, y)) > -inner (inner > 0), without its
// square root and division unless the point is within 1e-9 (relative) of the limit:
// with q = x^T C x < 0 and g = |grad|, q / g > -inner <=> q^2 < inner^2 g^2.
inline bool beyond_inner(const ImageConic& conic, double x, double y, double inner) noexcept {
  const Eigen::Vector3d X(x, y, 1.0);
  const Eigen::Vector3d Cx = conic.C * X;
  const double q = X.dot(Cx);
  const double g2 = 4.0 * Cx.head<2>().squaredNorm();
  if (g2 > 0.0 && q >= 0.0) return true;
  if (g2 > 0.0 && q < 0.0) {
    const double t = q * q, u = inner * inner * g2;
    if (t < u * (1.0 - 1e-9)) return true;
    if (t > u * (1.0 + 1e-9)) return false;
  }
  return sampson_distance(conic, Eigen::Vector2d(x, y)) > -inner;
}

}  // namespace

// Extent of the ellipse along the lines: where the chord exists.
// Lines y with disc(y) = 0 solve a quadratic in y.
LineExtent line_extent(const Eigen::Matrix3d& C) {
  LineExtent e;
  const double A = C(0, 0), B = C(0, 1), Cc = C(1, 1), D = C(0, 2), E = C(1, 2), F = C(2, 2);
  // disc/4 = (B y + D)^2 - A (Cc y^2 + 2 E y + F) = (B^2 - A Cc) y^2 + 2 (B D - A E) y + D^2 - A F
  const double qa = B * B - A * Cc, qb = 2.0 * (B * D - A * E), qc = D * D - A * F;
  const double qdisc = qb * qb - 4.0 * qa * qc;
  if (!(qa < 0.0) || !(qdisc > 0.0)) return e;
  const double y1 = (-qb + std::sqrt(qdisc)) / (2.0 * qa), y2 = (-qb - std::sqrt(qdisc)) / (2.0 * qa);
  e.ymin = std::min(y1, y2);
  e.ymax = std::max(y1, y2);
  double x1, x2;
  if (chord(C, 0.5 * (e.ymin + e.ymax), x1, x2)) e.wmax = 0.5 * (x2 - x1);
  e.ok = true;
  return e;
}

// Line profile: mean over the inner chord, lines away from the caps (vertical
// blur) and inside the patch.
LineProfile read_line_profile(const LinePatch& p, const Eigen::Matrix3d& C, const LineExtent& e,
                              double blur_sigma) {
  LineProfile out;
  std::vector<double>& prof = out.values;
  int& first = out.first;
  float& pmax = out.pmax;
  const double wmax = e.wmax;
  const double inner = std::max(1.0, 2.0 * blur_sigma);
  const int lfirst = std::max(0, static_cast<int>(std::ceil(e.ymin + kProfileCapLines)));
  const int llast = std::min(p.lines - 1, static_cast<int>(std::floor(e.ymax - kProfileCapLines)));
  for (int i = lfirst; i <= llast; ++i) {
    double x1, x2;
    if (!chord(C, i, x1, x2)) {
      if (first >= 0) break;
      continue;
    }
    const double w = 0.5 * (x2 - x1), xc = 0.5 * (x1 + x2);
    const double wi = std::min(0.7 * w, w - 2.0);
    if (w < 0.25 * wmax || wi < 0.5) {
      if (first >= 0) break;
      continue;
    }
    const int ja = std::max(0, static_cast<int>(std::ceil(xc - wi)));
    const int jb = std::min(p.len - 1, static_cast<int>(std::floor(xc + wi)));
    if (jb < ja) {
      if (first >= 0) break;
      continue;
    }
    // Only pixels the blurred outline does not reach (>= 2 sigma inside the rim):
    // the lens blurs the lamp before the readout, so near the rim a line's level
    // is its modulation times a coverage < 1 that changes from line to line.
    double sum = 0.0;
    int count = 0;
    const ImageConic cl{C};
    for (int j = ja; j <= jb; ++j) {
      if (beyond_inner(cl, j, i, inner)) continue;
      sum += p.at(i, j);
      pmax = std::max(pmax, p.at(i, j));
      ++count;
    }
    if (count < 2) {
      if (first >= 0) break;
      continue;
    }
    if (first < 0) first = i;
    prof.push_back(sum / count);
  }
  return out;
}

namespace {

// An unclipped pixel of the halo: its line, position and level above ambient.
struct HaloPx {
  int line, pos;
  double v;
};

// The halo's pixels in line order, and where each line's pixels lie in px: the
// sums over a line (or over a radius bin, which a line crosses in runs of
// neighbouring pixels) are then kept in a register, not stored and reloaded per
// pixel, in the same order of additions. pos: px's positions as doubles (loaded two
// at a time by halo_bins).
struct HaloPixels {
  struct Line {
    int line = 0;
    std::size_t begin = 0, end = 0;
  };
  std::vector<HaloPx> px;
  std::vector<double> pos;
  std::vector<Line> lines;
  // Per line, the sum of its pixels' v in their order (halo_envelope's S_v: the
  // same for every centre and levels, so summed once, not at every trial centre).
  std::vector<double> line_sum;
  void push(const HaloPx& q) {
    if (lines.empty() || lines.back().line != q.line) {
      lines.push_back({q.line, px.size(), px.size()});
      line_sum.push_back(0.0);
    }
    px.push_back(q);
    pos.push_back(q.pos);
    line_sum.back() += q.v;
    ++lines.back().end;
  }
};

// Half-pixel radius bin of (line, pos) around c (pos, line): 2 hypot(dx, dy)
// truncated. It is read for every pixel of the halo at every trial centre, so
// from t = 2 sqrt(dx^2 + dy^2) (an SSE2 instruction, not the libm call), which is
// within ~1e-13 px of 2 hypot for any radius a frame holds: away from a bin's edge
// by more than kBinEdge the two truncate to the same bin, and nearer it hypot
// decides (the same bins as hypot everywhere).
constexpr double kBinEdge = 1e-9;
inline int halo_bin_near_edge(int b, double t, double dx, double dy) noexcept {
  const double f = t - b;
  return f > kBinEdge && f < 1.0 - kBinEdge ? b : static_cast<int>(2.0 * std::hypot(dx, dy));
}

#ifdef __SSE2__
// The bins of two neighbouring pixels of one line (positions pos[0], pos[1]; dy:
// the line's offset from the centre, dy2 = dy^2), at most bins - 1: the same IEEE
// operations as the scalar halo_bin below, two at a time.
inline void halo_bin_pair(const double* pos, double cx, double dy, __m128d vcx, __m128d vdy2, int bins, int& b0,
                          int& b1) noexcept {
  const __m128d dx = _mm_sub_pd(_mm_loadu_pd(pos), vcx);
  const __m128d t = _mm_mul_pd(_mm_set1_pd(2.0), _mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(dx, dx), vdy2)));
  const __m128i b = _mm_cvttpd_epi32(t);
  const __m128d f = _mm_sub_pd(t, _mm_cvtepi32_pd(b));
  const int inside =
      _mm_movemask_pd(_mm_and_pd(_mm_cmpgt_pd(f, _mm_set1_pd(kBinEdge)), _mm_cmplt_pd(f, _mm_set1_pd(1.0 - kBinEdge))));
  b0 = _mm_cvtsi128_si32(b), b1 = _mm_cvtsi128_si32(_mm_srli_si128(b, 4));
  if (inside != 3) {
    alignas(16) double tt[2];
    _mm_store_pd(tt, t);
    b0 = halo_bin_near_edge(b0, tt[0], pos[0] - cx, dy);
    b1 = halo_bin_near_edge(b1, tt[1], pos[1] - cx, dy);
  }
  b0 = std::min(bins - 1, b0);
  b1 = std::min(bins - 1, b1);
}
#endif

// The bin (at most bins - 1) of a pixel at dx, dy from the centre (dy2 = dy^2).
inline int halo_bin(double dx, double dy, double dy2, int bins) noexcept {
  const double t = 2.0 * std::sqrt(dx * dx + dy2);
  return std::min(bins - 1, halo_bin_near_edge(static_cast<int>(t), t, dx, dy));
}

// The bins (halo_bin, at most bins - 1) of every pixel around c.
void halo_bins(const HaloPixels& h, const Eigen::Vector2d& c, int bins, std::vector<int>& bin) {
  bin.resize(h.px.size());
  const double cx = c.x(), cy = c.y();
  const double* pos = h.pos.data();
  for (const HaloPixels::Line& l : h.lines) {
    const double dy = l.line - cy, dy2 = dy * dy;
    std::size_t k = l.begin;
#ifdef __SSE2__
    const __m128d vcx = _mm_set1_pd(cx), vdy2 = _mm_set1_pd(dy2);
    for (; k + 2 <= l.end; k += 2) halo_bin_pair(pos + k, cx, dy, vcx, vdy2, bins, bin[k], bin[k + 1]);
#endif
    for (; k < l.end; ++k) bin[k] = halo_bin(pos[k] - cx, dy, dy2, bins);
  }
}

// One radius bin's sums in halo_envelope: S_mv = sum m v, S_mm = sum m^2, S_m = sum m.
struct alignas(32) BinSums {
  double mv = 0.0, mm = 0.0, m = 0.0, pad = 0.0;
};

// The envelope g (per radius bin) and the offset a that best explain the pixels (in
// their bins `bin`, halo_bins) for line levels m: v = a + m(line) g(bin), linear
// least squares in (a, g). a is the error of the ambient the pixels were taken
// against: the patch's ambient is the median around the search component, which
// lies inside the glow (by 2-14 grey levels in the bare-LED renders), and a constant
// left in v biases the line levels towards the off level by different amounts on
// different lines (the duty read 0.1 low). Per bin g_b = (S_mv - a S_m) / S_mm; a
// solves the normal equation with g eliminated,
//   a (N - sum_b S_m^2 / S_mm) = S_v - sum_b S_m S_mv / S_mm,
// (N pixels, S_v = sum v), and is left as it is when the levels do not determine it
// (m the same on every line: the first round) or !fit_offset. Returns the explained
// energy sum v^2 - the residual = 2 a S_v - N a^2 + sum_b (S_mv - a S_m)^2 / S_mm.
// Adds a pixel of level v on a line of level ml (vml: ml in both lanes, vml2: ml^2
// in the low one) to its bin's sums: (S_mv, S_mm) += (ml v, ml^2) in one packed add.
inline void add_to_bin(BinSums& q, double v, double ml, double ml2) noexcept {
#ifdef __SSE2__
  const __m128d add = _mm_unpacklo_pd(_mm_mul_sd(_mm_set_sd(ml), _mm_set_sd(v)), _mm_set_sd(ml2));
  _mm_store_pd(&q.mv, _mm_add_pd(_mm_load_pd(&q.mv), add));
#else
  q.mv += ml * v;
  q.mm += ml2;
#endif
  q.m += ml;
}

// halo_envelope's solution from the bins' sums (sum_v: S_v).
double envelope_from_sums(const std::vector<BinSums>& sums, double sum_v, std::size_t pixels, std::vector<double>& g,
                          double& a, bool fit_offset);

// Each bin's sums (S_mv, S_mm, S_m) side by side, added to in place pixel by pixel:
// a line crosses a half-pixel bin in runs of 1-2 pixels, so holding a run's sums in
// registers saved little and cost a branch per pixel. The same additions in the same
// order as any other grouping of them by bin.
double halo_envelope(const HaloPixels& h, const std::vector<int>& bin, const std::vector<double>& m, int bins,
                     std::vector<double>& g, double& a, bool fit_offset = true) {
  std::vector<BinSums> sums(static_cast<std::size_t>(bins));
  double sum_v = 0.0;
  const HaloPx* px = h.px.data();
  const int* bn = bin.data();
  for (std::size_t li = 0; li < h.lines.size(); ++li) {
    const HaloPixels::Line& l = h.lines[li];
    const double ml = m[l.line], ml2 = ml * ml;
    for (std::size_t k = l.begin, end = l.end; k < end; ++k)
      add_to_bin(sums[static_cast<std::size_t>(bn[k])], px[k].v, ml, ml2);
    sum_v += h.line_sum[li];
  }
  return envelope_from_sums(sums, sum_v, h.px.size(), g, a, fit_offset);
}

// halo_envelope around the centre c, the pixels' bins computed as they are added
// (halo_bins, not stored: the centre search reads each trial centre's bins once).
double halo_envelope_around(const HaloPixels& h, const Eigen::Vector2d& c, const std::vector<double>& m, int bins,
                            std::vector<double>& g, double& a) {
  std::vector<BinSums> sums(static_cast<std::size_t>(bins));
  double sum_v = 0.0;
  const HaloPx* px = h.px.data();
  const double cx = c.x(), cy = c.y();
  const double* pos = h.pos.data();
  for (std::size_t li = 0; li < h.lines.size(); ++li) {
    const HaloPixels::Line& l = h.lines[li];
    const double ml = m[l.line], ml2 = ml * ml;
    const double dy = l.line - cy, dy2 = dy * dy;
    std::size_t k = l.begin;
    const std::size_t end = l.end;
#ifdef __SSE2__
    const __m128d vcx = _mm_set1_pd(cx), vdy2 = _mm_set1_pd(dy2);
    for (; k + 2 <= end; k += 2) {
      int b0, b1;
      halo_bin_pair(pos + k, cx, dy, vcx, vdy2, bins, b0, b1);
      add_to_bin(sums[static_cast<std::size_t>(b0)], px[k].v, ml, ml2);
      add_to_bin(sums[static_cast<std::size_t>(b1)], px[k + 1].v, ml, ml2);
    }
#endif
    for (; k < end; ++k)
      add_to_bin(sums[static_cast<std::size_t>(halo_bin(pos[k] - cx, dy, dy2, bins))], px[k].v, ml, ml2);
    sum_v += h.line_sum[li];
  }
  return envelope_from_sums(sums, sum_v, h.px.size(), g, a, true);
}

double envelope_from_sums(const std::vector<BinSums>& sums, double sum_v, std::size_t pixels, std::vector<double>& g,
                          double& a, bool fit_offset) {
  const int bins = static_cast<int>(sums.size());
  const double n = static_cast<double>(pixels);
  double a_den = n, a_num = sum_v;
  for (int k = 0; k < bins; ++k) {
    const BinSums& q = sums[static_cast<std::size_t>(k)];
    if (q.mm > 0.0) {
      a_den -= q.m * q.m / q.mm;
      a_num -= q.m * q.mv / q.mm;
    }
  }
  if (fit_offset && a_den > 1e-6 * n) a = a_num / a_den;
  g.assign(bins, 0.0);
  double explained = 2.0 * a * sum_v - n * a * a;
  for (int k = 0; k < bins; ++k) {
    const BinSums& q = sums[static_cast<std::size_t>(k)];
    if (q.mm > 0.0) {
      const double r = q.mv - a * q.m;
      g[k] = r / q.mm;
      explained += r * g[k];
    }
  }
  return explained;
}

// Each line's sums S_gv = sum g (v - a) and S_gg = sum g^2 over its pixels (g of
// their bins), into num and den (indexed by line). Each line's sums are a chain of
// additions in pixel order; two lines' chains run side by side in the two lanes
// of an SSE2 register (one line's additions in its own order: the same sums as one
// line at a time, in half the additions' latency).
void halo_line_sums(const HaloPixels& h, const std::vector<int>& bin, const std::vector<double>& g, double a,
                    std::vector<double>& num, std::vector<double>& den) {
  const HaloPx* px = h.px.data();
  const int* bn = bin.data();
  const double* gb = g.data();
  const auto tail = [&](const HaloPixels::Line& l, std::size_t from, double& sn, double& sd) {
    for (std::size_t k = from; k < l.end; ++k) {
      const double gq = gb[bn[k]];
      sn += gq * (px[k].v - a);
      sd += gq * gq;
    }
  };
  std::size_t li = 0;
#ifdef __SSE2__
  const __m128d va = _mm_set1_pd(a);
  for (; li + 2 <= h.lines.size(); li += 2) {
    const HaloPixels::Line &l0 = h.lines[li], &l1 = h.lines[li + 1];
    const std::size_t n = std::min(l0.end - l0.begin, l1.end - l1.begin);
    __m128d sn = _mm_setzero_pd(), sd = _mm_setzero_pd();
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t k0 = l0.begin + j, k1 = l1.begin + j;
      const __m128d gq = _mm_set_pd(gb[bn[k1]], gb[bn[k0]]);
      const __m128d v = _mm_set_pd(px[k1].v, px[k0].v);
      sn = _mm_add_pd(sn, _mm_mul_pd(gq, _mm_sub_pd(v, va)));
      sd = _mm_add_pd(sd, _mm_mul_pd(gq, gq));
    }
    alignas(16) double s[2], d[2];
    _mm_store_pd(s, sn);
    _mm_store_pd(d, sd);
    tail(l0, l0.begin + n, s[0], d[0]);
    tail(l1, l1.begin + n, s[1], d[1]);
    num[l0.line] = s[0], den[l0.line] = d[0];
    num[l1.line] = s[1], den[l1.line] = d[1];
  }
#endif
  for (; li < h.lines.size(); ++li) {
    double sn = 0.0, sd = 0.0;
    tail(h.lines[li], h.lines[li].begin, sn, sd);
    num[h.lines[li].line] = sn, den[h.lines[li].line] = sd;
  }
}

// Alternating least squares of v = a + m(line) g(bin) from the current m and a
// (`rounds`) around c; `bin`: out, the pixels' bins around c (halo_bins).
void halo_als(const HaloPixels& h, const Eigen::Vector2d& c, int lines, int bins, std::vector<double>& m,
              std::vector<double>& g, double& a, std::vector<char>& line_has, std::vector<int>& bin,
              int rounds = kHaloRounds, bool fit_offset = true) {
  halo_bins(h, c, bins, bin);
  std::vector<double> num, den;
  for (int round = 0; round < rounds; ++round) {
    halo_envelope(h, bin, m, bins, g, a, fit_offset);
    num.assign(lines, 0.0);
    den.assign(lines, 0.0);
    halo_line_sums(h, bin, g, a, num, den);
    line_has.assign(lines, 0);
    for (int i = 0; i < lines; ++i) {
      line_has[i] = den[i] > 0.0;
      m[i] = line_has[i] ? num[i] / den[i] : 0.0;
    }
  }
}

// The centre that the radial envelope explains best (for fixed line levels m):
// coordinate descent in halving steps from kHaloCentreStepPx down to 1/8 px. The
// rim fit's centre is biased along the readout axis (its points lie on the bright
// lines only); the envelope's symmetry does not depend on which lines are bright.
// A trial centre met again (the way back after a move, the other axis's two after
// a sweep without a move there) takes its value from `seen`: the same pixels,
// levels and centre give the same value.
Eigen::Vector2d halo_centre(const HaloPixels& h, Eigen::Vector2d c, const std::vector<double>& m, double a0, int bins) {
  std::vector<double> g;
  std::vector<std::pair<Eigen::Vector2d, double>> seen;
  const auto value = [&](const Eigen::Vector2d& x) {
    for (const auto& [y, e] : seen)
      if (y.x() == x.x() && y.y() == x.y()) return e;
    double a = a0;
    const double e = halo_envelope_around(h, x, m, bins, g, a);
    seen.emplace_back(x, e);
    return e;
  };
  double best = value(c);
  for (double step = kHaloCentreStepPx; step >= 0.125; step *= 0.5) {
    bool moved = true;
    while (moved) {
      moved = false;
      for (const Eigen::Vector2d& d : {Eigen::Vector2d(step, 0), Eigen::Vector2d(-step, 0), Eigen::Vector2d(0, step),
                                      Eigen::Vector2d(0, -step)}) {
        const double e = value(c + d);
        if (e > best) {
          best = e;
          c += d;
          moved = true;
        }
      }
    }
  }
  return c;
}

// The start of the centre search along the readout axis. The rim fit's centre can
// be off there by a good part of the core (its points lie on the bright lines only,
// and a dark band across the core leaves two caps that fit no ellipse); the descent
// of halo_centre from there, with line levels fitted around the wrong centre, may
// stop short. So the line coordinate is first searched on a grid of twice
// kHaloCentreStepPx over +-`range` (the descent refines from kHaloCentreStepPx), each
// with line levels and envelope fitted afresh (kHaloStartRounds of halo_als: the
// comparison needs the model's shape, not its last digit), keeping the one whose
// rank-1 model explains the pixels best. The offset is held at 0 there: fitted
// from levels two rounds old it moved the grid's choice 16 px off on a bare-LED
// render whose start at 0 was right; the rounds after the start fit it.
Eigen::Vector2d halo_start(const HaloPixels& h, Eigen::Vector2d c, int lines, int bins, double range) {
  std::vector<double> m, g;
  std::vector<char> line_has;
  std::vector<int> bin;
  double best = -1.0;
  const Eigen::Vector2d c0 = c;
  const double step = 2.0 * kHaloCentreStepPx;
  const int k_max = static_cast<int>(range / step);
  for (int k = -k_max; k <= k_max; ++k) {
    const Eigen::Vector2d ck = c0 + Eigen::Vector2d(0.0, k * step);
    m.assign(lines, 1.0);
    double a = 0.0;
    halo_als(h, ck, lines, bins, m, g, a, line_has, bin, kHaloStartRounds, false);
    const double e = halo_envelope(h, bin, m, bins, g, a, false);
    if (e > best) best = e, c = ck;
  }
  return c;
}

// The lines the halo lights, [first, last] (first < 0: none), for the line levels m
// (on-level mmax) and the envelope g (brightest well-sampled bin gmax; count: the
// bins' pixels on lines at least half on), and the radius (px) where the envelope
// falls below kHaloLineFraction of the full scale.
struct LitLines {
  int first = -1, last = -1;
  double radius_px = 0.0;
};
LitLines halo_lit_lines(const HaloPixels& h, const std::vector<int>& bin, const std::vector<double>& g,
                        const std::vector<int>& count, const std::vector<char>& line_has, double mmax, double gmax,
                        double centre_line, double radius, double full_scale) {
  LitLines out;
  const int bins = static_cast<int>(g.size()), lines = static_cast<int>(line_has.size());
  const double level = kHaloLineFraction * full_scale;
  // The envelope falls off with the radius: beyond its peak, a bin brighter than one
  // nearer the centre holds another source's light (a neighbour's glow, a window
  // within the disk), so the envelope that says which lines the lamp lights is the
  // running minimum of g outwards (over bins with pixels).
  std::vector<double> envelope = g;
  int peak = 0;
  for (int k = 0; k < bins; ++k)
    if (count[k] >= kHaloMinBinPixels && g[k] == gmax) peak = k;
  double low = gmax;
  out.radius_px = radius;
  for (int k = peak + 1; k < bins; ++k) {
    if (count[k] == 0) continue;
    low = std::min(low, g[k]);
    envelope[k] = low;
    if (mmax * low < level && out.radius_px == radius) out.radius_px = 0.5 * k;
  }
  // A line is lit when the envelope's brightest pixel on it, in grey levels above
  // ambient with the line fully on (mmax g), reaches the level. The lit lines are
  // one run about the centre: a line beyond the first unlit one that is lit again
  // sees another source's light in the disk's outer bins, where its level is that
  // source's, not the lamp's.
  std::vector<double> line_peak(lines, 0.0);
  for (std::size_t k = 0; k < h.px.size(); ++k)
    line_peak[h.px[k].line] = std::max(line_peak[h.px[k].line], mmax * envelope[bin[k]]);
  const auto lit = [&](int i) { return line_has[i] && line_peak[i] >= level; };
  const auto unlit = [&](int i) { return line_has[i] && !lit(i); };
  const int c = std::clamp(static_cast<int>(std::lround(centre_line)), 0, lines - 1);
  if (!lit(c)) return out;
  out.first = out.last = c;
  for (int i = c - 1; i >= 0 && !unlit(i); --i)
    if (lit(i)) out.first = i;
  for (int i = c + 1; i < lines && !unlit(i); ++i)
    if (lit(i)) out.last = i;
  return out;
}

}  // namespace

LineProfile read_halo_profile(const LinePatch& p, Eigen::Vector2d& centre, double radius, double& ambient,
                              double full_scale, double range_px, const StripeFit* model) {
  LineProfile out;
  out.unclipped = true;
  // The unclipped pixels within `radius` of the centre.
  HaloPixels halo;
  const std::vector<HaloPx>& px = halo.px;
  const float clip = static_cast<float>(kClip * full_scale);
  {
    const double d = std::min(2.0 * radius + 1.0, static_cast<double>(std::max(p.lines, p.len)));
    const std::size_t n = static_cast<std::size_t>(std::min(d * d, static_cast<double>(p.v.size())));
    halo.px.reserve(n);  // (at most the disk's bounding square within the patch)
    halo.pos.reserve(n);
  }
  for (int i = 0; i < p.lines; ++i) {
    const double dy = i - centre.y();
    if (std::abs(dy) > radius) continue;
    const double half = std::sqrt(radius * radius - dy * dy);
    const int a = std::max(0, static_cast<int>(std::ceil(centre.x() - half)));
    const int b = std::min(p.len - 1, static_cast<int>(std::floor(centre.x() + half)));
    for (int j = a; j <= b; ++j) {
      const float v = p.at(i, j);
      if (v < clip) halo.push({i, j, v - ambient});
    }
  }
  if (px.empty()) return out;
  // Bins out to the radius plus the centre's largest move.
  const int bins = static_cast<int>(2.0 * (radius + range_px + 2.0 * kHaloCentreStepPx)) + 2;
  std::vector<double> m(p.lines, 1.0), g;
  double a = 0.0;  // the ambient's error (halo_envelope)
  std::vector<char> line_has;
  std::vector<int> bin;  // the pixels' bins around the centre (halo_bins)
  {
    // The centre searches on every kHaloCentreSubsample-th pixel (their cost is
    // their passes over the pixels; the ALS runs on all of them).
    HaloPixels sub;
    sub.px.reserve(px.size() / kHaloCentreSubsample + 1);
    sub.pos.reserve(px.size() / kHaloCentreSubsample + 1);
    for (std::size_t k = 0; k < px.size(); k += kHaloCentreSubsample) sub.push(px[k]);
    if (model) {
      // The line levels of the stripes' model: with them the envelope's fall-off
      // along the readout axis is no longer absorbed by free levels (measure.cpp).
      for (int i = 0; i < p.lines; ++i) m[i] = stripe_profile_level(*model, p.line0 + i) - model->offset;
    } else {
      if (range_px > 0.0) centre = halo_start(sub, centre, p.lines, bins, range_px);
      halo_als(halo, centre, p.lines, bins, m, g, a, line_has, bin);
    }
    centre = halo_centre(sub, centre, m, a, bins);
  }
  halo_als(halo, centre, p.lines, bins, m, g, a, line_has, bin);
  ambient += a;
  // Scale: g's brightest well-sampled bin is 1 (kHaloMinBinPixels on lines at least
  // half on), m in grey levels there. "On" is relative to mmax, the lines' on-level:
  // the kHaloOnQuantile-th of m over the lines within kHaloInnerLines of the radius
  // from the centre. Not the largest m: a line near the disk's edge sees only the
  // envelope's tail, and its level sum g v / sum g^2 rests on a few faint pixels
  // (noise, the ambient's error).
  std::vector<double> inner;
  for (int i = 0; i < p.lines; ++i)
    if (line_has[i] && std::abs(i - centre.y()) <= kHaloInnerLines * radius) inner.push_back(m[i]);
  if (inner.empty()) return out;
  const std::size_t qk = static_cast<std::size_t>(kHaloOnQuantile * static_cast<double>(inner.size() - 1));
  std::nth_element(inner.begin(), inner.begin() + qk, inner.end());
  const double mmax = inner[qk];
  if (!(mmax > 0.0)) return out;
  std::vector<int> count(bins, 0);
  for (std::size_t k = 0; k < px.size(); ++k)
    if (m[px[k].line] >= 0.5 * mmax) ++count[bin[k]];
  double gmax = 0.0;
  for (int k = 0; k < bins; ++k)
    if (count[k] >= kHaloMinBinPixels) gmax = std::max(gmax, g[k]);
  if (!(gmax > 0.0)) return out;
  const LitLines lit = halo_lit_lines(halo, bin, g, count, line_has, mmax, gmax, centre.y(), radius, full_scale);
  if (lit.first < 0) return out;
  out.lit_radius_px = lit.radius_px;
  const int first = lit.first, last = lit.last;
  out.first = first;
  std::vector<double>& val = out.values;
  val.assign(static_cast<std::size_t>(last - first + 1), 0.0);
  int prev = -1;  // last line with a level (lines between without one: interpolated)
  for (int i = first; i <= last; ++i) {
    if (!line_has[i]) continue;
    const double level = ambient + m[i] * gmax;
    val[static_cast<std::size_t>(i - first)] = level;
    for (int k = prev + 1; prev >= 0 && k < i; ++k)
      val[static_cast<std::size_t>(k - first)] =
          val[static_cast<std::size_t>(prev - first)] +
          (level - val[static_cast<std::size_t>(prev - first)]) * (k - prev) / static_cast<double>(i - prev);
    out.pmax = std::max(out.pmax, static_cast<float>(level));
    prev = i;
  }
  return out;
}

void set_stripe_features(DetectedLamp& L, const StripeFit& fit, double ambient, double line_first, double line_last,
                         double profile_lines, const Camera& cam, const DecoderOptions& o) {
  L.period_lines = fit.period_lines;
  L.phase = fit.phase;
  L.duty_cycle = fit.duty;
  L.stripe_blur_lines = fit.blur_sigma_lines;
  L.on_level = std::max(0.0, fit.offset + fit.amplitude - ambient);
  L.exposure_lines = fit.exposure_lines;
  L.periods_in_view = (line_last - line_first) / fit.period_lines;
  // White stripes: on-interval centres (c = n + duty/2 at the window centre) inside the lamp.
  {
    const double P = fit.period_lines, w = fit.exposure_lines;
    // line k has window centre cycle k / P + phase + w / (2P)
    const double c0 = line_first / P + fit.phase + 0.5 * w / P, c1 = line_last / P + fit.phase + 0.5 * w / P;
    const double n0 = std::ceil(c0 - 0.5 * fit.duty), n1 = std::floor(c1 - 0.5 * fit.duty);
    L.stripes = static_cast<int>(std::max(0.0, n1 - n0 + 1.0));
  }
  L.frequency_hz = 0.0;
  L.frequency_sigma_hz = L.duty_sigma = L.frequency_duty_correlation = 0.0;
  if (profile_lines / fit.period_lines >= o.min_periods && cam.line_time_s > 0.0) {
    L.frequency_hz = 1.0 / (fit.period_lines * cam.line_time_s);
    // f = 1 / (P line_time): sigma_f / f = sigma_P / P, and d f / d P < 0.
    L.frequency_sigma_hz = L.frequency_hz * fit.period_sigma_lines / fit.period_lines;
    L.duty_sigma = fit.duty_sigma;
    L.frequency_duty_correlation = -fit.period_duty_correlation;
  }
}

void read_stripes(Measured& out, LineProfile&& lp, const LinePatch& p, const LineExtent& e, double ambient,
                  const RimBlur& blur, double full_scale, const Camera& cam, const DecoderOptions& o,
                  const StripeFit* hint) {
  const double blur_sigma = blur.outline_px;
  DetectedLamp& L = out.lamp;
  std::vector<double>& prof = lp.values;
  const int first = lp.first;
  if (prof.size() < kMinProfileLines) {
    out.why = "too few lines to read stripes";
    return;
  }
  double pmin_v = prof[0], pmax_v = prof[0];
  for (double v : prof) {
    pmin_v = std::min(pmin_v, v);
    pmax_v = std::max(pmax_v, v);
  }
  const double modulation = (pmax_v - pmin_v) / std::max(pmax_v - ambient, 1e-9);
  L.modulation = modulation;
  L.blur_sigma_px = blur_sigma;
  if (modulation < o.min_modulation) {
    std::ostringstream why;
    why.precision(2);
    why << "no stripes (unmodulated light: swing " << modulation << " of the brightness)";
    out.why = why.str();
    return;
  }
  const double exposure_s = o.exposure_s > 0.0 ? o.exposure_s : cam.exposure_s;
  const double exposure_lines = exposure_s > 0.0 && cam.line_time_s > 0.0 ? exposure_s / cam.line_time_s : -1.0;
  // Saturated lamps: the profile is clipped; model it (the duty is read below the clip).
  const double clip = !lp.unclipped && lp.pmax >= kClip * full_scale ? kClip * full_scale : 0.0;
  out.saturated = clip > 0.0;
  // Tracking (or the second pass over a saturated lamp): start from the known fit;
  // if that run does not land near it, fit from scratch.
  StripeFit fit;
  if (hint) fit = refit_stripe_profile(prof, p.line0 + first, exposure_lines, clip, ambient, *hint);
  const bool refitted = hint && fit.ok() && fit.r2 >= o.min_fit_r2 &&
                        std::abs(fit.period_lines / hint->period_lines - 1.0) <= kRefitPeriodTolerance;
  if (!refitted)
    fit = fit_stripe_profile(prof, p.line0 + first, exposure_lines, clip,
                             o.stripe_blur_from_rim ? blur_sigma : o.stripe_blur_sigma_px, ambient,
                             o.stripe_blur_from_rim ? 0.0 : o.stripe_blur_prior_px);
  if (!fit.ok() || fit.r2 < o.min_fit_r2) {
    out.why = "no periodic stripes";
    return;
  }
  const double profile_periods = prof.size() / fit.period_lines;
  if (profile_periods < 1.0) {
    out.why = "no periodic stripes";
    return;
  }
  out.fit = fit;
  out.profile_first_line = p.line0 + first;
  out.exposure_lines = exposure_lines;
  out.clip = clip;
  out.ambient = ambient;
  // The ID test frees the blur around its prior even where this fit held it
  // (tracking, the second pass over a saturated lamp): a blur held at a wrong value
  // is what moves a clipped profile's duty (the ramps' slope and the plateaus'
  // width trade amplitude, blur and duty).
  out.blur_centre_lines = o.stripe_blur_from_rim ? blur_sigma : o.stripe_blur_sigma_px;
  out.blur_prior_lines = o.stripe_blur_from_rim ? 0.0 : o.stripe_blur_prior_px;
  out.line_first = p.line0 + e.ymin;
  out.line_last = p.line0 + e.ymax;
  set_stripe_features(L, fit, ambient, out.line_first, out.line_last, static_cast<double>(prof.size()), cam, o);
  out.profile = std::move(prof);
  out.ok = true;
}

}  // namespace vlcloc::decoder_detail
