// The stripe decoder (docs/decoding.md).
//
// 1. Search (cheap, possibly on a downscaled frame): threshold adaptive to the
//    frame's statistics (median + MAD), morphological close along the readout axis
//    only (merges a lamp's bright bands across its dark stripes, not neighbours
//    side by side), connected components.
// 2. Measure each candidate at full resolution, in "line coordinates" (one row per
//    rolling-shutter line): within a line a lamp's brightness is constant, so its
//    two rim crossings on every bright enough line are clean half-level edges that
//    interpolate to sub-pixel; dark stripes simply contribute no points. A direct
//    (Halir-Flusser) ellipse fit inside a few rounds of outlier rejection.
// 3. The line profile (mean over the inner chord of each line) -> box-smoothed
//    square-wave fit (stripe_fit.cpp) -> period, duty, phase; unmodulated blobs
//    are rejected here.
// 4. ID: nearest lamp in (frequency, duty) scaled by the tolerances.
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/decoder.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace vlcloc {
namespace {

constexpr int kMaxSide = 1 << 15;  // larger images are refused (kInvalidInput -> empty result)

// Single-channel 8U or 16U view of any supported input; copies only for colour.
bool to_grey(const ImageView& v, cv::Mat& grey) {
  if (v.empty() || v.width > kMaxSide || v.height > kMaxSide) return false;
  if (v.channels != 1 && v.channels != 3 && v.channels != 4) return false;
  const int bps = bytes_per_sample(v.depth);
  if (v.stride_bytes < static_cast<std::ptrdiff_t>(v.width) * v.channels * bps) return false;
  const int depth = v.depth == PixelDepth::k8U ? CV_8U : CV_16U;
  const cv::Mat m(v.height, v.width, CV_MAKETYPE(depth, v.channels), const_cast<void*>(v.data),
                  static_cast<std::size_t>(v.stride_bytes));
  if (v.channels == 1)
    grey = m;
  else if (v.channels == 3)
    cv::cvtColor(m, grey, cv::COLOR_BGR2GRAY);
  else
    cv::cvtColor(m, grey, cv::COLOR_BGRA2GRAY);
  return true;
}

// A horizontal run of above-threshold pixels in the search image.
struct Run {
  int y = 0, x0 = 0, x1 = 0;  // inclusive
};

struct Candidate {
  cv::Rect box;           // full-resolution pixels of the component's bounding box
  int area = 0;           // search-scale pixels
  std::vector<int> runs;  // indices into Search::runs
};

// The result of the search over one region of the frame.
struct Search {
  cv::Rect region;  // full-resolution region searched
  int scale = 1;    // search image pixel = scale x scale full-resolution pixels
  std::vector<Run> runs;
  std::vector<Candidate> candidates;
};

// Median and robust sigma (1.4826 MAD) of an 8-bit image from a subsampled
// histogram, and its exact maximum (a lamp may be a few pixels).
void median_sigma_8u(const cv::Mat& m, double& median, double& sigma, double& maxv) {
  std::array<std::uint32_t, 256> hist{};
  const int step = std::max(1, static_cast<int>(std::sqrt(m.total() / 60000.0)));
  std::uint32_t count = 0;
  std::uint8_t mx = 0;
  // Four partial histograms: a ceiling's pixels fall in a few bins, and incrementing
  // one bin over and over waits on its own store (4x slower than four bins in turn).
  std::array<std::array<std::uint32_t, 256>, 4> part{};
  for (int y = 0; y < m.rows; ++y) {
    const std::uint8_t* r = m.ptr<std::uint8_t>(y);
    if (step > 1) {  // (every pixel is in the histogram when step == 1: its top bin is the max)
      std::uint8_t rm = 0;
      for (int x = 0; x < m.cols; ++x) rm = std::max(rm, r[x]);
      mx = std::max(mx, rm);
    }
    if (y % step) continue;
    int x = 0, k = 0;
    for (; x + 3 * step < m.cols; x += 4 * step, k += 4) {
      ++part[0][r[x]];
      ++part[1][r[x + step]];
      ++part[2][r[x + 2 * step]];
      ++part[3][r[x + 3 * step]];
    }
    for (; x < m.cols; x += step, ++k) ++part[0][r[x]];
    count += static_cast<std::uint32_t>(k);
  }
  for (int i = 0; i < 256; ++i) hist[i] = part[0][i] + part[1][i] + part[2][i] + part[3][i];
  if (step == 1)
    for (int i = 0; i < 256; ++i)
      if (hist[i]) mx = static_cast<std::uint8_t>(i);
  const auto quantile = [&](const std::array<std::uint32_t, 256>& h, double q) {
    const double target = q * count;
    double acc = 0.0;
    for (int i = 0; i < 256; ++i) {
      acc += h[i];
      if (acc >= target) return i;
    }
    return 255;
  };
  const int med = quantile(hist, 0.5);
  std::array<std::uint32_t, 256> dev{};
  for (int i = 0; i < 256; ++i) dev[std::abs(i - med)] += hist[i];
  const int mad = quantile(dev, 0.5);
  median = med;
  sigma = std::max(1.0, 1.4826 * mad);
  maxv = mx;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) {
    for (std::size_t i = 0; i < n; ++i) parent[i] = static_cast<int>(i);
  }
  int find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

constexpr std::size_t kMaxRuns = 200000;  // more bright runs than this: clutter, not lamps

// Threshold, then group runs: runs merge when they are within close_lines of each
// other along the readout axis and touch (8-connected) across it. That is a
// morphological close along the readout axis followed by connected components,
// computed on runs (cost ~ the number of runs, not close_lines x pixels).
// Adds run `index` (= r) to blob c and grows its extent e (x0, y0, x1, y1, search scale).
inline void add_run(Candidate& c, std::array<int, 4>& e, const Run& r, int index) {
  c.runs.push_back(index);
  c.area += r.x1 - r.x0 + 1;
  e[0] = std::min(e[0], r.x0);
  e[1] = std::min(e[1], r.y);
  e[2] = std::max(e[2], r.x1);
  e[3] = std::max(e[3], r.y);
}

Search search_region(const cv::Mat& grey, const cv::Rect& region, Readout readout, int close_lines,
                     const DecoderOptions& o) {
  Search s;
  s.region = region;
  const double px = static_cast<double>(region.area());
  s.scale = std::max(1, static_cast<int>(std::ceil(std::sqrt(px / std::max(1.0, o.max_search_pixels)))));
  const int sw = region.width / s.scale, sh = region.height / s.scale;
  if (sw < 1 || sh < 1) return s;
  cv::Mat small;
  const cv::Mat sub = grey(cv::Rect(region.x, region.y, sw * s.scale, sh * s.scale));
  if (s.scale > 1)
    cv::resize(sub, small, cv::Size(sw, sh), 0, 0, cv::INTER_AREA);
  else
    small = sub;
  cv::Mat small8;
  if (small.depth() == CV_16U) {
    double mx = 0.0;
    cv::minMaxLoc(small, nullptr, &mx);
    small.convertTo(small8, CV_8U, 255.0 / std::max(mx, 1.0));
  } else {
    small8 = small;
  }
  double med = 0.0, sigma = 1.0, mx = 0.0;
  median_sigma_8u(small8, med, sigma, mx);
  // Lamps are far above the ceiling: 20% of the way to the brightest pixel, and
  // well out of the noise (6 sigma: ~1 false pixel per 10^9).
  const double thr = med + std::max({0.2 * (mx - med), 6.0 * sigma, 4.0});
  if (!(thr < mx)) return s;
  const std::uint8_t t8 = static_cast<std::uint8_t>(std::min(255.0, std::floor(thr)));
  std::vector<int> row_start(sh + 1, 0);
  s.runs.reserve(4 * static_cast<std::size_t>(sh));  // (a lamp's band crossed by stripes: several runs a row)
#ifdef __SSE2__
  const __m128i bias = _mm_set1_epi8(static_cast<char>(0x80));
  const __m128i thr8 = _mm_set1_epi8(static_cast<char>(t8 ^ 0x80));
#endif
  for (int y = 0; y < sh; ++y) {
    row_start[y] = static_cast<int>(s.runs.size());
    const std::uint8_t* r = small8.ptr<std::uint8_t>(y);
    // 16 pixels at a time: a bit mask of the pixels above the threshold (one SSE2
    // compare). Most blocks are all dark or, inside a lamp's band, all bright; the
    // others give the runs from the mask's bit transitions.
    int run0 = -1;  // start of the run in progress
    for (int x = 0; x < sw; x += 16) {
      const int n = std::min(16, sw - x);
      const unsigned full = (1u << n) - 1u;
      unsigned bits = 0;
#ifdef __SSE2__
      if (n == 16) {  // unsigned r > t8 as a signed compare of both offset by 128
        const __m128i b = _mm_xor_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(r + x)), bias);
        bits = static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpgt_epi8(b, thr8)));
      } else
#endif
      {
        for (int q = 0; q < n; ++q) bits |= static_cast<unsigned>(r[x + q] > t8) << q;
      }
      if (bits == 0) {
        if (run0 >= 0) s.runs.push_back({y, run0, x - 1});
        run0 = -1;
        continue;
      }
      if (bits == full) {
        if (run0 < 0) run0 = x;
        continue;
      }
      for (int q = 0; q < n;) {
        const unsigned rest = (run0 < 0 ? bits : ~bits & full) >> q;
        if (!rest) break;
        q += __builtin_ctz(rest);
        if (run0 < 0) {
          run0 = x + q;
        } else {
          s.runs.push_back({y, run0, x + q - 1});
          run0 = -1;
        }
      }
    }
    if (run0 >= 0) s.runs.push_back({y, run0, sw - 1});
    if (s.runs.size() > kMaxRuns) {
      s.runs.clear();
      return s;
    }
  }
  row_start[sh] = static_cast<int>(s.runs.size());
  const int k = std::max(1, (close_lines + s.scale - 1) / s.scale);
  const int ky = readout == Readout::kRows ? k : 1;
  const int kx = readout == Readout::kRows ? 1 : k;
  UnionFind uf(s.runs.size());
  for (int y = 0; y < sh; ++y) {
    for (int a = row_start[y]; a < row_start[y + 1]; ++a) {
      const Run& ra = s.runs[a];
      if (a > row_start[y] && ra.x0 - s.runs[a - 1].x1 <= kx) uf.unite(a, a - 1);
      for (int dy = 1; dy <= ky && y - dy >= 0; ++dy)
        for (int b = row_start[y - dy]; b < row_start[y - dy + 1]; ++b) {
          const Run& rb = s.runs[b];
          if (rb.x0 > ra.x1 + kx) break;
          if (rb.x1 + kx >= ra.x0) uf.unite(a, b);
        }
    }
  }
  std::vector<int> comp_of(s.runs.size(), -1);
  std::vector<Candidate> comps;
  std::vector<std::array<int, 4>> ext;  // x0, y0, x1, y1 (search scale)
  for (std::size_t i = 0; i < s.runs.size(); ++i) {
    const int root = uf.find(static_cast<int>(i));
    if (comp_of[root] < 0) {
      comp_of[root] = static_cast<int>(comps.size());
      comps.emplace_back();
      ext.push_back({s.runs[i].x0, s.runs[i].y, s.runs[i].x1, s.runs[i].y});
    }
    const int c = comp_of[root];
    add_run(comps[c], ext[c], s.runs[i], static_cast<int>(i));
  }
  const double min_r = std::max(0.5, o.min_radius_px / s.scale);
  const int min_area = std::max(2, static_cast<int>(0.5 * kPi * min_r * min_r * 0.5));
  for (std::size_t c = 0; c < comps.size(); ++c) {
    if (comps[c].area < min_area) continue;
    const auto& e = ext[c];
    comps[c].box = cv::Rect(region.x + e[0] * s.scale, region.y + e[1] * s.scale, (e[2] - e[0] + 1) * s.scale,
                            (e[3] - e[1] + 1) * s.scale);
    s.candidates.push_back(std::move(comps[c]));
  }
  std::sort(s.candidates.begin(), s.candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.area > b.area; });
  if (static_cast<int>(s.candidates.size()) > o.max_candidates) s.candidates.resize(std::max(0, o.max_candidates));
  return s;
}

// The close along the readout axis bridges gaps of up to close_lines - 1 lines, the
// widest dark stripe of the map; two objects closer than that along the readout axis
// (a lamp and a window or a neighbour: both ends of the gap are caps, not the two
// sides of a stripe) become one candidate that is no ellipse. This splits such a
// candidate at its widest gap: the lines (search scale) where it has no run at all.
// Its runs are regrouped with that gap no longer bridged (narrower gaps still are:
// they may be the dark stripes of the parts). Fewer than two parts: no split.
std::vector<Candidate> split_at_widest_gap(const Search& s, const Candidate& c, Readout readout,
                                           const DecoderOptions& o) {
  std::vector<Candidate> parts;
  if (c.runs.size() < 2) return parts;
  const bool rows = readout == Readout::kRows;
  // Readout-axis extent of each run in search lines: rows y..y, columns x0..x1.
  int l0 = std::numeric_limits<int>::max(), l1 = std::numeric_limits<int>::min();
  for (int ri : c.runs) {
    const Run& r = s.runs[ri];
    l0 = std::min(l0, rows ? r.y : r.x0);
    l1 = std::max(l1, rows ? r.y : r.x1);
  }
  std::vector<char> covered(static_cast<std::size_t>(l1 - l0 + 1), 0);
  for (int ri : c.runs) {
    const Run& r = s.runs[ri];
    const int a = (rows ? r.y : r.x0) - l0, b = (rows ? r.y : r.x1) - l0;
    std::fill(covered.begin() + a, covered.begin() + b + 1, 1);
  }
  int widest = 0;
  for (int i = 0, gap = 0; i < static_cast<int>(covered.size()); ++i) {
    gap = covered[i] ? 0 : gap + 1;
    widest = std::max(widest, gap);
  }
  if (widest == 0) return parts;
  // Union-find on the candidate's runs (sorted by row, as the search made them):
  // the search's rule with a close of `widest` lines, which bridges gaps of up to
  // widest - 1 lines.
  const int ky = rows ? widest : 1, kx = rows ? 1 : widest;
  const int n = static_cast<int>(c.runs.size());
  UnionFind uf(static_cast<std::size_t>(n));
  for (int a = 0; a < n; ++a) {
    const Run& ra = s.runs[c.runs[a]];
    for (int b = a - 1; b >= 0; --b) {
      const Run& rb = s.runs[c.runs[b]];
      if (rb.y < ra.y - ky) break;
      // (same row: rb is left of ra)
      const bool touch = rb.y == ra.y ? ra.x0 - rb.x1 <= kx : rb.x1 + kx >= ra.x0 && rb.x0 <= ra.x1 + kx;
      if (touch) uf.unite(a, b);
    }
  }
  std::vector<int> part_of(static_cast<std::size_t>(n), -1);
  std::vector<std::array<int, 4>> ext;  // x0, y0, x1, y1 (search scale)
  for (int i = 0; i < n; ++i) {
    const int root = uf.find(i);
    const Run& r = s.runs[c.runs[i]];
    if (part_of[root] < 0) {
      part_of[root] = static_cast<int>(parts.size());
      parts.emplace_back();
      ext.push_back({r.x0, r.y, r.x1, r.y});
    }
    const int k = part_of[root];
    add_run(parts[k], ext[k], r, c.runs[i]);
  }
  if (parts.size() < 2) return {};
  const double min_r = std::max(0.5, o.min_radius_px / s.scale);
  const int min_area = std::max(2, static_cast<int>(0.5 * kPi * min_r * min_r * 0.5));
  std::vector<Candidate> kept;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    if (parts[k].area < min_area) continue;
    const auto& e = ext[k];
    parts[k].box = cv::Rect(s.region.x + e[0] * s.scale, s.region.y + e[1] * s.scale, (e[2] - e[0] + 1) * s.scale,
                            (e[3] - e[1] + 1) * s.scale);
    kept.push_back(std::move(parts[k]));
  }
  return kept;
}

// A candidate cut out in line coordinates: row i = rolling-shutter line
// line0 + i, column j = position along the line pos0 + j.
struct LinePatch {
  int lines = 0, len = 0;
  int line0 = 0, pos0 = 0;
  bool columns = false;                 // readout along columns: line = image x
  std::vector<float> v;                 // lines x len
  std::vector<int> lo, hi;              // component span per line (-1 if none)
  std::vector<char> bright;             // the line has a run of the component (not a filled gap)
  bool at_start = false, at_end = false;   // patch touches the image edge in position (left/right of lines)
  int image_lines = 0;
  float at(int i, int j) const { return v[static_cast<std::size_t>(i) * len + j]; }
  Eigen::Vector2d to_image(double pos, double line) const {
    return columns ? Eigen::Vector2d(line0 + line, pos0 + pos) : Eigen::Vector2d(pos0 + pos, line0 + line);
  }
};

// The pixels of r in line coordinates (row-major lines x positions). Column readout
// transposes, in 16 x 16 tiles so that neither the reads nor the writes stride
// through memory one pixel per cache line.
// 8 x 8 bytes transposed in three rounds of block swaps (4x4, 2x2, 1x1) on 64-bit
// words: x[k] byte c becomes x[c] byte k.
inline void transpose8x8(std::uint64_t (&x)[8]) noexcept {
  for (int k = 0; k < 4; ++k) {
    const std::uint64_t t = ((x[k] >> 32) ^ x[k + 4]) & 0x00000000FFFFFFFFull;
    x[k + 4] ^= t;
    x[k] ^= t << 32;
  }
  for (int k : {0, 1, 4, 5}) {
    const std::uint64_t t = ((x[k] >> 16) ^ x[k + 2]) & 0x0000FFFF0000FFFFull;
    x[k + 2] ^= t;
    x[k] ^= t << 16;
  }
  for (int k : {0, 2, 4, 6}) {
    const std::uint64_t t = ((x[k] >> 8) ^ x[k + 1]) & 0x00FF00FF00FF00FFull;
    x[k + 1] ^= t;
    x[k] ^= t << 8;
  }
}

// The 8 bytes of w (little-endian: byte c is pixel c) as 8 floats at d.
inline void bytes_to_floats(std::uint64_t w, float* d) noexcept {
#ifdef __SSE2__
  const __m128i zero = _mm_setzero_si128();
  const __m128i b16 = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(&w)), zero);
  _mm_storeu_ps(d, _mm_cvtepi32_ps(_mm_unpacklo_epi16(b16, zero)));
  _mm_storeu_ps(d + 4, _mm_cvtepi32_ps(_mm_unpackhi_epi16(b16, zero)));
#else
  for (int c = 0; c < 8; ++c) d[c] = static_cast<float>((w >> (8 * c)) & 0xFFu);
#endif
}

// Column readout, 8-bit: v[i * height + j] = grey(r.y + j, r.x + i). The bytes are
// transposed 8 x 8 at a time (word operations) and each transposed word converted
// to 8 floats at once; a pixel-by-pixel transpose converts each pixel alone.
void transpose_lines_8u(const cv::Mat& grey, const cv::Rect& r, std::vector<float>& v) {
  const int W = r.width, H = r.height;
  const int W8 = W / 8 * 8, H8 = H / 8 * 8;
  std::uint64_t x[8];
  for (int y0 = 0; y0 < H8; y0 += 8)
    for (int i0 = 0; i0 < W8; i0 += 8) {
      for (int k = 0; k < 8; ++k) std::memcpy(&x[k], grey.ptr<std::uint8_t>(r.y + y0 + k) + r.x + i0, 8);
      transpose8x8(x);  // little-endian: byte c of a word is the pixel c along it
      for (int c = 0; c < 8; ++c) bytes_to_floats(x[c], &v[static_cast<std::size_t>(i0 + c) * H + y0]);
    }
  for (int y = 0; y < H; ++y) {
    const std::uint8_t* g = grey.ptr<std::uint8_t>(r.y + y) + r.x;
    for (int i = y < H8 ? W8 : 0; i < W; ++i) v[static_cast<std::size_t>(i) * H + y] = g[i];
  }
}

template <typename T>
void copy_lines(const cv::Mat& grey, const cv::Rect& r, bool columns, std::vector<float>& v) {
  if (!columns) {
    for (int y = 0; y < r.height; ++y) {
      const T* g = grey.ptr<T>(r.y + y) + r.x;
      float* d = &v[static_cast<std::size_t>(y) * r.width];
      for (int x = 0; x < r.width; ++x) d[x] = g[x];
    }
    return;
  }
  const std::uint16_t one = 1;
  std::uint8_t low_byte = 0;
  std::memcpy(&low_byte, &one, 1);
  if (sizeof(T) == 1 && low_byte == 1) {  // (the word transpose assumes a little-endian CPU)
    transpose_lines_8u(grey, r, v);
    return;
  }
  constexpr int kTile = 16;
  for (int y0 = 0; y0 < r.height; y0 += kTile)
    for (int x0 = 0; x0 < r.width; x0 += kTile)
      for (int y = y0; y < std::min(r.height, y0 + kTile); ++y) {
        const T* g = grey.ptr<T>(r.y + y) + r.x;
        for (int x = x0; x < std::min(r.width, x0 + kTile); ++x) v[static_cast<std::size_t>(x) * r.height + y] = g[x];
      }
}

LinePatch cut_patch(const cv::Mat& grey, const Search& s, const Candidate& c, bool columns, int margin) {
  LinePatch p;
  p.columns = columns;
  cv::Rect r(c.box.x - margin, c.box.y - margin, c.box.width + 2 * margin, c.box.height + 2 * margin);
  r &= cv::Rect(0, 0, grey.cols, grey.rows);
  p.lines = columns ? r.width : r.height;
  p.len = columns ? r.height : r.width;
  p.line0 = columns ? r.x : r.y;
  p.pos0 = columns ? r.y : r.x;
  p.image_lines = columns ? grey.cols : grey.rows;
  p.at_start = p.pos0 == 0;
  p.at_end = p.pos0 + p.len == (columns ? grey.rows : grey.cols);
  p.v.resize(static_cast<std::size_t>(p.lines) * p.len);
  p.lo.assign(p.lines, -1);
  p.hi.assign(p.lines, -1);
  p.bright.assign(p.lines, 0);
  if (grey.depth() == CV_16U)
    copy_lines<std::uint16_t>(grey, r, columns, p.v);
  else
    copy_lines<std::uint8_t>(grey, r, columns, p.v);
  // Spans of the component per line, from its runs (full-resolution pixels).
  const int S = s.scale;
  for (int ri : c.runs) {
    const Run& run = s.runs[ri];
    const int y0 = s.region.y + run.y * S, y1 = y0 + S - 1;
    const int x0 = s.region.x + run.x0 * S, x1 = s.region.x + run.x1 * S + S - 1;
    // Line range and position range of this run in patch coordinates.
    const int la = (columns ? x0 - r.x : y0 - r.y), lb = (columns ? x1 - r.x : y1 - r.y);
    const int pa = (columns ? y0 - r.y : x0 - r.x), pb = (columns ? y1 - r.y : x1 - r.x);
    const int a = std::max(0, pa), b = std::min(p.len - 1, pb);
    if (b < a) continue;
    // (Column readout: a run spans many lines; one loop per array vectorises.)
    const int i0 = std::max(0, la), i1 = std::min(p.lines - 1, lb);
    if (i1 < i0) continue;
    int* lo = p.lo.data();
    int* hi = p.hi.data();
    for (int i = i0; i <= i1; ++i) lo[i] = lo[i] < 0 ? a : std::min(lo[i], a);
    for (int i = i0; i <= i1; ++i) hi[i] = std::max(hi[i], b);
    std::memset(p.bright.data() + i0, 1, static_cast<std::size_t>(i1 - i0 + 1));
  }
  // Dark stripes between bands: the union of the spans of the nearest bright lines.
  int prev = -1;
  for (int i = 0; i < p.lines; ++i) {
    if (!p.bright[i]) continue;
    if (prev >= 0 && i - prev > 1)
      for (int g = prev + 1; g < i; ++g) {
        p.lo[g] = std::min(p.lo[prev], p.lo[i]);
        p.hi[g] = std::max(p.hi[prev], p.hi[i]);
      }
    prev = i;
  }
  return p;
}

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

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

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

// Pixels at or above this fraction of full scale count as clipped.
constexpr double kClip = 0.98;

struct Measured {
  bool ok = false;
  bool saturated = false;  // the lamp's brightest lines are clipped
  StripeFit fit;
  std::string why;  // when !ok: why this blob is not a lamp
  DetectedLamp lamp;
  double brightness = 0.0;  // plateau above ambient (for duplicate resolution)
  // The line profile the stripes were fitted to and how (for the ID test against
  // each map lamp's code, test_stripe_hypothesis).
  std::vector<double> profile;
  double profile_first_line = 0.0, exposure_lines = -1.0, clip = 0.0, ambient = 0.0;
  double blur_centre_lines = 0.0, blur_prior_lines = 0.0;  // the fit's blur prior (0: blur held)
  double line_first = 0.0, line_last = 0.0;                 // the lamp's extent along the readout axis
};

// The stripe features of a lamp from its stripe fit; line_first, line_last: the
// lamp's extent along the readout axis (absolute lines).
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

// saturated: the stripe model of a first pass over a saturated lamp (see below), and
// saturated_blur the rim blur that pass measured.
Measured measure(const cv::Mat& grey, const Search& s, const Candidate& c, const Camera& cam,
                 const DecoderOptions& o, double full_scale, const StripeFit* saturated = nullptr,
                 const StripeFit* hint = nullptr, double saturated_blur = 0.0) {
  Measured out;
  const bool columns = cam.readout == Readout::kColumns;
  const int margin = 2 * s.scale + 4;
  const LinePatch p = cut_patch(grey, s, c, columns, margin);
  if (p.lines < 3 || p.len < 3) {
    out.why = "too small";
    return out;
  }
  // Ambient: median of the patch outside the component (search-scale label 0 area).
  // 8-bit samples are counted into a histogram (the same median, no sort).
  const bool eight_bit = grey.depth() == CV_8U;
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
  double ambient;
  if (bg_count >= 8) {
    ambient = eight_bit ? median_of_hist(bg_hist, bg_count) : median_of(bg);
  } else {
    ambient = *std::min_element(p.v.begin(), p.v.end());
  }
  // Per-line maxima over the component span (+ margin for blur and search quantisation).
  const int ext = s.scale + 3;
  std::vector<float> lmax(p.lines, 0.0f);
  float amax = 0.0f;
  for (int i = 0; i < p.lines; ++i) {
    if (p.lo[i] < 0) continue;
    const int a = std::max(0, p.lo[i] - ext), b = std::min(p.len - 1, p.hi[i] + ext);
    const float m = max_of(&p.v[static_cast<std::size_t>(i) * p.len + a], b - a + 1);
    lmax[i] = m;
    amax = std::max(amax, m - static_cast<float>(ambient));
  }
  if (!(amax > 0.0f)) {
    out.why = "no contrast";
    return out;
  }
  // Rim points: on every line bright enough, the two half-level crossings of the
  // line's own plateau (within a line the lamp is uniformly lit).
  std::vector<Eigen::Vector2d> rim;  // (pos, line), patch coordinates
  std::vector<double> rim_sigma;     // edge width: amplitude / (slope sqrt(2 pi)), along the line
  std::vector<char> rim_clipped;     // the point's line is clipped (its plateau is not measured)
  rim.reserve(2 * p.lines);
  rim_sigma.reserve(2 * p.lines);
  rim_clipped.reserve(2 * p.lines);
  bool cut_by_edge = false;
  for (int i = 0; i < p.lines; ++i) {
    if (p.lo[i] < 0 || lmax[i] - ambient < 0.3 * amax) continue;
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
      rim_sigma.push_back((plateau - ambient) / ((f1 - f0) * std::sqrt(2.0 * kPi)));
      rim_clipped.push_back(clipped);
    } else if (a == 0 && p.at_start) {
      cut_by_edge = true;
    }
    j = jl;
    while (j <= b && p.at(i, j) >= h) ++j;
    if (j <= b) {
      const double f0 = p.at(i, j), f1 = p.at(i, j - 1);
      rim.emplace_back(j - (h - f0) / (f1 - f0), i);
      rim_sigma.push_back((plateau - ambient) / ((f1 - f0) * std::sqrt(2.0 * kPi)));
      rim_clipped.push_back(clipped);
    } else if (b == p.len - 1 && p.at_end) {
      cut_by_edge = true;
    }
  }
  // Lines: does the lamp reach the first or last line of the image?
  for (int i = 0; i < p.lines; ++i)
    if (p.lo[i] >= 0 && ((p.line0 + i) == 0 || (p.line0 + i) == p.image_lines - 1)) cut_by_edge = true;
  if (rim.size() < 8) {
    out.why = "too few rim points";
    return out;
  }
  // Robust direct fit: rounds of Sampson-distance outlier rejection.
  std::optional<ImageConic> conic;
  std::vector<Eigen::Vector2d> inliers = rim;
  double rms = 0.0;
  bool fitted_on_inliers = false;  // `conic` was fitted to exactly `inliers`
  for (int round = 0; round < 4; ++round) {
    conic = fit_conic_direct(inliers);
    fitted_on_inliers = true;
    if (!conic) break;
    std::vector<double> ad(rim.size());
    for (std::size_t k = 0; k < rim.size(); ++k) ad[k] = std::abs(sampson_distance(*conic, rim[k]));
    const double sigma = 1.4826 * median_of(ad);
    const double lim = std::max(3.0 * sigma, 0.3);
    std::vector<Eigen::Vector2d> next;
    next.reserve(rim.size());
    double ss = 0.0;
    for (std::size_t k = 0; k < rim.size(); ++k)
      if (ad[k] <= lim) {
        next.push_back(rim[k]);
        ss += ad[k] * ad[k];
      }
    if (next.size() < 8) break;
    rms = std::sqrt(ss / next.size());
    const bool same = next.size() == inliers.size();
    fitted_on_inliers = next == inliers;
    inliers.swap(next);
    if (same && round > 0) break;
  }
  if (!conic) {
    out.why = "no ellipse fits the rim";
    return out;
  }
  // The final fit on the inliers (skipped when the last round's fit already used
  // exactly these points: the same conic).
  if (!fitted_on_inliers) conic = fit_conic_direct(inliers);
  const auto ell_local = conic ? ellipse_from_conic(*conic) : std::nullopt;
  if (!ell_local) {
    out.why = "no ellipse fits the rim";
    return out;
  }
  const Eigen::Matrix3d& C = conic->C;
  // Blur sigma from the rim edges where the rim is nearly normal to the line (the
  // edge seen along the line is widened by 1 / cos of that angle); the pixel
  // aperture's share (~0.4 px for a sharp edge) is removed in quadrature.
  // The edge width is amplitude / slope: on a clipped line the amplitude is not
  // measured. Its own plateau (the clip) gives a lower bound (by 0.5-1x for a lamp
  // 1-3x over full scale); the stripe model's level that the second pass puts the
  // rim at is no measurement either: the fit's amplitude rests on the one or two
  // unclipped lines of each stripe edge and comes out up to ~1.8x too high, which
  // read as a blur of 2.5-6 px (a real lamp rejected as a reflection). So the blur
  // is read on the unclipped lines when there are enough of them (4 points), else
  // on all lines with their own plateau (the lower bound); the second pass keeps
  // the first pass's value.
  double blur_sigma = 0.0;
  if (saturated) {
    blur_sigma = saturated_blur;
  } else {
    std::vector<double> sig, sig_unclipped;
    for (std::size_t k = 0; k < rim.size(); ++k) {
      if (std::abs(sampson_distance(*conic, rim[k])) > 1.0) continue;
      const Eigen::Vector3d g = C * Eigen::Vector3d(rim[k].x(), rim[k].y(), 1.0);
      const double cth = std::abs(g.x()) / std::max(1e-12, g.head<2>().norm());
      if (cth > 0.8) {
        sig.push_back(rim_sigma[k] * cth);
        if (!rim_clipped[k]) sig_unclipped.push_back(rim_sigma[k] * cth);
      }
    }
    if (sig_unclipped.size() >= 4) sig.swap(sig_unclipped);
    if (sig.size() >= 4) {
      const double se = median_of(sig);
      blur_sigma = std::sqrt(std::max(0.0, se * se - 0.16));
      blur_sigma = std::min(blur_sigma, 6.0);
    }
  }
  // Extent of the ellipse along the lines: where the chord exists.
  // Lines y with disc(y) = 0 solve a quadratic in y.
  const double A = C(0, 0), B = C(0, 1), Cc = C(1, 1), D = C(0, 2), E = C(1, 2), F = C(2, 2);
  // disc/4 = (B y + D)^2 - A (Cc y^2 + 2 E y + F) = (B^2 - A Cc) y^2 + 2 (B D - A E) y + D^2 - A F
  const double qa = B * B - A * Cc, qb = 2.0 * (B * D - A * E), qc = D * D - A * F;
  const double qdisc = qb * qb - 4.0 * qa * qc;
  if (!(qa < 0.0) || !(qdisc > 0.0)) {
    out.why = "no ellipse fits the rim";
    return out;
  }
  const double y1 = (-qb + std::sqrt(qdisc)) / (2.0 * qa), y2 = (-qb - std::sqrt(qdisc)) / (2.0 * qa);
  const double ymin = std::min(y1, y2), ymax = std::max(y1, y2);
  double wmax = 0.0;
  {
    double x1, x2;
    if (chord(C, 0.5 * (ymin + ymax), x1, x2)) wmax = 0.5 * (x2 - x1);
  }
  // Line profile: mean over the inner chord, lines away from the caps (vertical
  // blur) and inside the patch.
  std::vector<double> prof;
  int first = -1;
  float pmax = 0.0f;
  const double inner = std::max(1.0, 2.0 * blur_sigma);
  const int lfirst = std::max(0, static_cast<int>(std::ceil(ymin + 2.0)));
  const int llast = std::min(p.lines - 1, static_cast<int>(std::floor(ymax - 2.0)));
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
  // Ellipse in image pixels: map (pos, line) -> image; for column readout x and y swap.
  DetectedLamp& L = out.lamp;
  {
    Eigen::Matrix3d T;  // image = T * local (homogeneous)
    if (columns)
      T << 0, 1, p.line0, 1, 0, p.pos0, 0, 0, 1;
    else
      T << 1, 0, p.pos0, 0, 1, p.line0, 0, 0, 1;
    const Eigen::Matrix3d Ti = T.inverse();
    const auto ci = normalize_conic(Ti.transpose() * C * Ti);
    const auto ei = ci ? ellipse_from_conic(*ci) : std::nullopt;
    if (!ei) {
      out.why = "no ellipse fits the rim";
      return out;
    }
    L.ellipse = *ei;
  }
  L.rim_points_px.reserve(inliers.size());
  for (const auto& q : inliers) L.rim_points_px.push_back(p.to_image(q.x(), q.y()));
  L.rim_rms_px = rms;
  L.area_px = kPi * L.ellipse.semi_major * L.ellipse.semi_minor;
  {
    const double W = grey.cols, H = grey.rows;
    const Ellipse& e = L.ellipse;
    const double ca = std::cos(e.angle_rad), sa = std::sin(e.angle_rad);
    const double hx = std::sqrt(std::pow(e.semi_major * ca, 2) + std::pow(e.semi_minor * sa, 2));
    const double hy = std::sqrt(std::pow(e.semi_major * sa, 2) + std::pow(e.semi_minor * ca, 2));
    L.on_border = cut_by_edge || e.center.x() - hx < -0.5 || e.center.y() - hy < -0.5 ||
                  e.center.x() + hx > W - 0.5 || e.center.y() + hy > H - 0.5;
  }
  out.brightness = amax;

  // Stripes.
  if (prof.size() < 6) {
    out.why = "too few lines to read stripes";
    return out;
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
    return out;
  }
  const double exposure_s = o.exposure_s > 0.0 ? o.exposure_s : cam.exposure_s;
  const double exposure_lines = exposure_s > 0.0 && cam.line_time_s > 0.0 ? exposure_s / cam.line_time_s : -1.0;
  // Saturated lamps: the profile is clipped; model it (the duty is read below the clip).
  const double clip = pmax >= kClip * full_scale ? kClip * full_scale : 0.0;
  out.saturated = clip > 0.0;
  // Tracking (or the second pass over a saturated lamp): start from the known fit;
  // if that run does not land near it, fit from scratch.
  StripeFit fit;
  if (hint) fit = refit_stripe_profile(prof, p.line0 + first, exposure_lines, clip, ambient, *hint);
  const bool refitted =
      hint && fit.ok && fit.r2 >= o.min_fit_r2 && std::abs(fit.period_lines / hint->period_lines - 1.0) <= 0.05;
  if (!refitted)
    fit = fit_stripe_profile(prof, p.line0 + first, exposure_lines, clip,
                             o.stripe_blur_from_rim ? blur_sigma : o.stripe_blur_sigma_px, ambient,
                             o.stripe_blur_from_rim ? 0.0 : o.stripe_blur_prior_px);
  if (!fit.ok || fit.r2 < o.min_fit_r2) {
    out.why = "no periodic stripes";
    return out;
  }
  const double profile_periods = prof.size() / fit.period_lines;
  if (profile_periods < 1.0) {
    out.why = "no periodic stripes";
    return out;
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
  out.line_first = p.line0 + ymin;
  out.line_last = p.line0 + ymax;
  set_stripe_features(L, fit, ambient, out.line_first, out.line_last, static_cast<double>(prof.size()), cam, o);
  out.profile = std::move(prof);
  out.ok = true;
  return out;
}

// Nearest lamp in (frequency, duty), distances in units of the tolerances.
//
// First from the stripe fit's estimate and standard errors: a Mahalanobis distance
// with covariance diag(tolerance^2) + the fit's covariance. That quadratic picture
// fails where only the fundamental survives the smoothing (small lamps, short
// periods): duty and blur trade off along a curved valley with several basins and
// the fit may stop in the wrong one with a small standard error. So when it does
// not give a clean match, each lamp whose frequency alone is close enough is
// tested on the profile itself (test_stripe_hypothesis: the fit under that lamp's
// code against the free fit, the same distance in the quadratic limit), and those
// exact distances decide.
void match(Measured& m, const Camera& cam, const LedMap& map, const DecoderOptions& o) {
  DetectedLamp& L = m.lamp;
  L.map_index.reset();
  L.id.clear();
  L.confidence = 0.0;
  std::ostringstream why;
  why.precision(4);
  if (L.frequency_hz <= 0.0) {
    L.reason = Reason::kUnknownLamp;
    why << "frequency not measured (" << L.periods_in_view << " periods in view)";
    L.note = why.str();
    return;
  }
  const auto distances = [&](std::vector<double>& dist, std::vector<double>& dist_f) {
    const double sf = is_finite(L.frequency_sigma_hz) ? L.frequency_sigma_hz : 0.0;
    const double sd = is_finite(L.duty_sigma) ? L.duty_sigma : 0.0;
    const double rho =
        is_finite(L.frequency_duty_correlation) ? std::clamp(L.frequency_duty_correlation, -1.0, 1.0) : 0.0;
    dist.assign(map.lamps.size(), 0.0);
    dist_f.assign(map.lamps.size(), 0.0);
    for (std::size_t i = 0; i < map.lamps.size(); ++i) {
      const Lamp& ml = map.lamps[i];
      const double vf = L.frequency_hz - ml.frequency_hz, vd = L.duty_cycle - ml.duty_cycle;
      const double tf = o.frequency_tolerance * ml.frequency_hz;
      const double a = tf * tf + sf * sf, c = o.duty_tolerance * o.duty_tolerance + sd * sd, b = rho * sf * sd;
      const double det = a * c - b * b;
      dist[i] = std::sqrt(std::max(0.0, (c * vf * vf - 2.0 * b * vf * vd + a * vd * vd) / det));
      dist_f[i] = std::abs(vf) / std::sqrt(a);
    }
  };
  const auto two_best = [](const std::vector<double>& dist, std::size_t& best, double& d1, double& d2) {
    d1 = d2 = std::numeric_limits<double>::infinity();
    best = 0;
    for (std::size_t i = 0; i < dist.size(); ++i) {
      if (dist[i] < d1) {
        d2 = d1;
        d1 = dist[i];
        best = i;
      } else if (dist[i] < d2) {
        d2 = dist[i];
      }
    }
  };
  std::vector<double> dist, dist_f;
  distances(dist, dist_f);
  std::size_t best = 0;
  double d1 = 0.0, d2 = 0.0;
  two_best(dist, best, d1, d2);
  const bool clean = d1 <= 1.0 && !(d2 - d1 < o.ambiguity_margin);
  std::size_t tested = 0;
  for (int pass = 0; o.stripe_id_test && !clean && pass < 2 && !m.profile.empty() && m.fit.ok && cam.line_time_s > 0.0; ++pass) {
    std::vector<std::pair<std::size_t, double>> exact;
    bool refit = false;
    for (std::size_t i = 0; i < map.lamps.size() && !refit; ++i) {
      const Lamp& ml = map.lamps[i];
      // A lamp whose frequency alone is too far cannot come within the margin.
      if (!(dist_f[i] <= 1.0 + o.ambiguity_margin) || !(ml.frequency_hz > 0.0)) continue;
      StripeCode code;
      code.period_lines = 1.0 / (ml.frequency_hz * cam.line_time_s);
      // An exposure close to a whole number of the code's periods erases its stripes
      // (fundamental x |sinc(E / P)|): what is left of the profile cannot vouch for
      // that code, its distance stays the standard errors' one.
      if (m.exposure_lines > 0.0) {
        const double x = kPi * m.exposure_lines / code.period_lines;
        if (std::abs(std::sin(x) / x) < 0.2) continue;
      }
      code.period_tolerance_lines = o.frequency_tolerance * code.period_lines;
      code.duty = ml.duty_cycle;
      code.duty_tolerance = o.duty_tolerance;
      const StripeHypothesis h = test_stripe_hypothesis(m.profile, m.profile_first_line, m.exposure_lines, m.clip,
                                                        m.ambient, m.blur_centre_lines, m.blur_prior_lines, m.fit, code);
      if (!h.ok) continue;
      if (h.free_fit && pass == 0) {
        // The free fit had stopped in a local minimum: the lamp's features are
        // re-read from the deeper one, and every lamp is tested again from there.
        m.fit = *h.free_fit;
        set_stripe_features(L, m.fit, m.ambient, m.line_first, m.line_last, static_cast<double>(m.profile.size()),
                            cam, o);
        refit = true;
      }
      exact.emplace_back(i, h.distance);
    }
    if (refit) {
      if (L.frequency_hz <= 0.0) break;
      distances(dist, dist_f);
      continue;
    }
    for (const auto& [i, d] : exact) dist[i] = d;
    tested = exact.size();
    break;
  }
  if (tested > 0) two_best(dist, best, d1, d2);
  if (L.frequency_hz <= 0.0) {
    L.reason = Reason::kUnknownLamp;
    why << "frequency not measured (" << L.periods_in_view << " periods in view)";
    L.note = why.str();
    return;
  }
  if (!(d1 <= 1.0)) {
    L.reason = Reason::kUnknownLamp;
    why << "matches no lamp: " << L.frequency_hz << " Hz (+-" << L.frequency_sigma_hz << "), duty "
        << L.duty_cycle << " (+-" << L.duty_sigma << ")";
    if (tested > 0) why << "; nearest by the stripes: " << map.lamps[best].id << " at " << d1;
    L.note = why.str();
    return;
  }
  // Confidence: closeness to the best lamp times separation from the second.
  const double sep = std::isfinite(d2) ? d2 - d1 : std::numeric_limits<double>::infinity();
  const double conf = std::exp(-0.5 * d1 * d1) *
                      (std::isfinite(sep) ? 1.0 - std::exp(-0.5 * sep * sep / (o.ambiguity_margin * o.ambiguity_margin + 1e-12)) : 1.0);
  if (sep < o.ambiguity_margin) {
    L.reason = Reason::kAmbiguous;
    why << "ambiguous: " << L.frequency_hz << " Hz, duty " << L.duty_cycle << " fits "
        << map.lamps[best].id << " and another lamp";
    L.note = why.str();
    return;
  }
  if (conf < o.min_confidence) {
    L.reason = Reason::kUnknownLamp;
    why << "low confidence " << conf << " for " << map.lamps[best].id;
    L.note = why.str();
    return;
  }
  L.map_index = best;
  L.id = map.lamps[best].id;
  L.confidence = conf;
  L.reason = Reason::kOk;
  L.note.clear();
}

int close_lines_for(const Camera& cam, const LedMap& map, const DecoderOptions& o, int image_lines) {
  if (o.close_lines > 0) return o.close_lines;
  double gap = 0.0;
  if (cam.line_time_s > 0.0)
    for (const Lamp& l : map.lamps) gap = std::max(gap, (1.0 - l.duty_cycle) / (l.frequency_hz * cam.line_time_s));
  if (!(gap > 0.0)) gap = 40.0;  // unknown line time: wide enough for typical stripes
  return std::clamp(static_cast<int>(std::ceil(gap)) + 2, 1, std::max(1, image_lines / 4));
}

// undistort_pixel with Newton's method started from the previous rim point's
// correction (`shift`: undistorted - distorted, normalised; neighbouring rim points
// have nearly the same): 1-2 iterations instead of 4-6, the same root to ~1e-12 px
// (both stop at a residual below 1e-15). Falls back to undistort_pixel when the
// warm start does not converge.
std::optional<Eigen::Vector2d> undistort_pixel_near(const Camera& cam, const Eigen::Vector2d& px,
                                                    Eigen::Vector2d& shift, bool& have_shift) noexcept {
  if (have_shift && cam.has_distortion() && is_finite(px)) {
    const Eigen::Vector2d target = pixel_to_normalized(cam.K, px);
    Eigen::Vector2d x = target + shift;
    bool ok = is_finite(target);
    for (int it = 0; ok && it < 30; ++it) {
      const Eigen::Vector2d r = distort_normalized(cam.distortion, x) - target;
      if (r.squaredNorm() < 1e-30) break;
      const Eigen::Matrix2d J = distort_normalized_jacobian(cam.distortion, x);
      if (!(std::abs(J.determinant()) > 1e-12)) ok = false;
      if (ok) x -= J.inverse() * r;
      ok = ok && is_finite(x);
    }
    if (ok && (distort_normalized(cam.distortion, x) - target).norm() <= 1e-9) {
      const Eigen::Vector2d ideal = normalized_to_pixel(cam.K, x);
      if (is_finite(ideal)) {
        shift = x - target;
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
  // A lamp: an ellipse with stripes that match a map lamp (or too few periods to
  // read a code). One whose code matches no lamp may be two objects merged too.
  const auto lamp_like = [&](const Measured& q) {
    return q.ok && q.lamp.rim_rms_px <= o.max_rim_rms_px &&
           (q.lamp.map_index.has_value() || !(q.lamp.frequency_hz > 0.0));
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

struct Pipeline {
  const Camera& cam;
  const LedMap& map;
  const DecoderOptions& o;
  double full_scale;
};

void measure_region(const cv::Mat& grey, const cv::Rect& region, const Pipeline& pl, DecodeResult& res,
                    std::vector<double>& brightness, const std::optional<cv::Rect>& must_be_inside,
                    const DetectedLamp* previous = nullptr) {
  std::optional<StripeFit> hint;
  if (previous && previous->period_lines > 0.0) {
    hint.emplace();
    hint->ok = true;
    hint->period_lines = previous->period_lines;
    hint->duty = previous->duty_cycle;
    hint->blur_sigma_lines = previous->stripe_blur_lines;
    hint->exposure_lines = previous->exposure_lines;
    hint->duty_sigma = previous->duty_sigma;
  }
  const int close = close_lines_for(pl.cam, pl.map, pl.o, pl.cam.readout == Readout::kRows ? grey.rows : grey.cols);
  const Search s = search_region(grey, region, pl.cam.readout, close, pl.o);
  const int s_scale_slack = s.scale;
  const auto measure_one = [&](const Candidate& c) {
    Measured m = measure(grey, s, c, pl.cam, pl.o, pl.full_scale, nullptr, hint ? &*hint : nullptr);
    if (m.ok && m.saturated) {
      // Second pass: rim points of the clipped lines at the model's half level.
      Measured m2 = measure(grey, s, c, pl.cam, pl.o, pl.full_scale, &m.fit, &m.fit, m.lamp.blur_sigma_px);
      if (m2.ok) m = std::move(m2);
    }
    // Matched here, so that a blob whose stripes match no lamp of the map (a lamp
    // and a window merged into one ellipse-like blob) is split too (measure_pieces).
    if (m.ok && m.lamp.rim_rms_px <= pl.o.max_rim_rms_px) match(m, pl.cam, pl.map, pl.o);
    return m;
  };
  std::vector<std::pair<Candidate, Measured>> pieces;
  int split_budget = pl.o.max_candidates;  // at most as many splits as candidates, over the whole search
  for (const Candidate& cand : s.candidates) {
    pieces.clear();
    measure_pieces(s, cand, pl.cam.readout, pl.o, measure_one, 3, split_budget, pieces);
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
      if (m.lamp.rim_rms_px > pl.o.max_rim_rms_px) {
        m.lamp.reason = Reason::kOutlier;
        m.lamp.note = "not an ellipse (rim RMS " + std::to_string(m.lamp.rim_rms_px) + " px)";
      }  // else matched in measure_one
      // Undistorted conic for the solvers.
      std::vector<Eigen::Vector2d> und;
      und.reserve(m.lamp.rim_points_px.size());
      bool ok = true;
      Eigen::Vector2d shift = Eigen::Vector2d::Zero();  // undistorted - distorted, normalised, of the last point
      bool have_shift = false;
      for (const auto& q : m.lamp.rim_points_px) {
        const auto u = undistort_pixel_near(pl.cam, q, shift, have_shift);
        if (!u) {
          ok = false;
          break;
        }
        und.push_back(*u);
      }
      if (ok) m.lamp.conic_undistorted = pl.cam.has_distortion() ? fit_conic_direct(und) : conic_from_ellipse(m.lamp.ellipse);
      res.lamps.push_back(std::move(m.lamp));
      brightness.push_back(m.brightness);
    }
  }
}

void demote(DetectedLamp& L, Reason why, const std::string& note) {
  L.reason = why;
  L.note = note;
  L.map_index.reset();
  L.id.clear();
  L.confidence = 0.0;
}

// Blurred outlines: reflections, not lamps (see DecoderOptions::max_rim_blur_px).
void reject_blurred(DecodeResult& res, const DecoderOptions& o) {
  // The limits are for a 1920-pixel-wide frame: the same optics blur more pixels
  // of a finer sensor (a 6000-pixel phone photo: x3.1).
  const double px_scale = std::max(1.0, std::max(res.width, res.height) / 1920.0);
  std::vector<double> blur;
  for (const auto& l : res.lamps)
    if (l.map_index) blur.push_back(l.blur_sigma_px);
  const double med = median_of(blur);
  for (auto& l : res.lamps) {
    if (!l.map_index) continue;
    const bool too_blurred = l.blur_sigma_px > o.max_rim_blur_px * px_scale ||
                             (blur.size() >= 2 && l.blur_sigma_px > std::max(1.5 * px_scale, o.blur_ratio * med));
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
void reject_dim(DecodeResult& res, const DecoderOptions& o) {
  if (!(o.min_brightness_ratio > 0.0)) return;
  std::vector<bool> dim(res.lamps.size(), false);
  for (std::size_t i = 0; i < res.lamps.size(); ++i) {
    if (!res.lamps[i].map_index) continue;
    std::vector<double> others;
    for (std::size_t j = 0; j < res.lamps.size(); ++j)
      if (j != i && res.lamps[j].map_index) others.push_back(res.lamps[j].on_level);
    if (others.empty()) continue;
    dim[i] = res.lamps[i].on_level < o.min_brightness_ratio * median_of(others);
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
void resolve_duplicates(DecodeResult& res, const std::vector<double>& brightness) {
  for (std::size_t i = 0; i < res.lamps.size(); ++i) {
    if (!res.lamps[i].map_index) continue;
    for (std::size_t j = 0; j < res.lamps.size(); ++j) {
      if (i == j || !res.lamps[j].map_index || *res.lamps[j].map_index != *res.lamps[i].map_index) continue;
      if (brightness[j] > brightness[i] || (brightness[j] == brightness[i] && j < i)) {
        DetectedLamp& L = res.lamps[i];
        std::ostringstream why;
        why.precision(5);
        why << "same ID as the brighter lamp at (" << res.lamps[j].ellipse.center.x() << ", "
            << res.lamps[j].ellipse.center.y() << "): a reflection?";
        L.note = why.str();
        L.reason = Reason::kAmbiguous;
        L.map_index.reset();
        L.id.clear();
        L.confidence = 0.0;
        break;
      }
    }
  }
}

double full_scale_of(const ImageView& v) { return v.depth == PixelDepth::k8U ? 255.0 : 65535.0; }

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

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

DecodeResult StripeDecoder::decode(const ImageView& image) const {
  const auto t0 = std::chrono::steady_clock::now();
  DecodeResult res;
  res.width = std::max(0, image.width);
  res.height = std::max(0, image.height);
  cv::Mat grey;
  if (!to_grey(image, grey)) {
    res.decode_ms = ms_since(t0);
    return res;
  }
  std::vector<double> brightness;
  measure_region(grey, cv::Rect(0, 0, grey.cols, grey.rows), Pipeline{camera_, map_, options_, full_scale_of(image)},
                 res, brightness, std::nullopt);
  reject_blurred(res, options_);
  reject_dim(res, options_);
  resolve_duplicates(res, brightness);
  res.decode_ms = ms_since(t0);
  return res;
}

DecodeResult StripeDecoder::track(const ImageView& image, const DecodeResult& previous) const {
  const auto t0 = std::chrono::steady_clock::now();
  bool have_prev = false;
  for (const auto& l : previous.lamps) have_prev = have_prev || l.map_index.has_value();
  cv::Mat grey;
  if (!have_prev || previous.width != image.width || previous.height != image.height || !to_grey(image, grey)) {
    DecodeResult r = decode(image);
    r.decode_ms = ms_since(t0);
    return r;
  }
  DecodeResult res;
  res.width = image.width;
  res.height = image.height;
  std::vector<double> brightness;
  const Pipeline pl{camera_, map_, options_, full_scale_of(image)};
  std::vector<std::size_t> wanted;
  for (const auto& l : previous.lamps) {
    if (!l.map_index) continue;
    wanted.push_back(*l.map_index);
    const Ellipse& e = l.ellipse;
    const double ca = std::cos(e.angle_rad), sa = std::sin(e.angle_rad);
    const double hx = std::hypot(e.semi_major * ca, e.semi_minor * sa);
    const double hy = std::hypot(e.semi_major * sa, e.semi_minor * ca);
    const double gx = hx * (1.0 + options_.roi_growth) + options_.roi_margin_px;
    const double gy = hy * (1.0 + options_.roi_growth) + options_.roi_margin_px;
    // `previous` comes from the caller: a NaN or absurd ellipse has no box (and its
    // int cast would be undefined behaviour).
    if (!(std::abs(e.center.x()) + gx < 1e9) || !(std::abs(e.center.y()) + gy < 1e9)) continue;
    cv::Rect r(static_cast<int>(std::floor(e.center.x() - gx)), static_cast<int>(std::floor(e.center.y() - gy)),
               static_cast<int>(std::ceil(2.0 * gx)) + 1, static_cast<int>(std::ceil(2.0 * gy)) + 1);
    r &= cv::Rect(0, 0, grey.cols, grey.rows);
    if (r.width < 3 || r.height < 3) continue;
    DecodeResult part;
    std::vector<double> b;
    measure_region(grey, r, pl, part, b, r, &l);
    for (std::size_t k = 0; k < part.lamps.size(); ++k) {
      // Boxes can overlap: skip a lamp already found through another box.
      bool dup = false;
      for (const auto& q : res.lamps) dup = dup || (q.ellipse.center - part.lamps[k].ellipse.center).norm() < 1.0;
      if (dup) continue;
      res.lamps.push_back(std::move(part.lamps[k]));
      brightness.push_back(b[k]);
    }
    for (auto& rj : part.rejected) res.rejected.push_back(std::move(rj));
  }
  reject_blurred(res, options_);
  reject_dim(res, options_);
  resolve_duplicates(res, brightness);
  for (std::size_t idx : wanted) {
    bool found = false;
    for (const auto& l : res.lamps) found = found || (l.map_index && *l.map_index == idx);
    if (!found) {
      DecodeResult r = decode(image);  // lost one: search the whole frame
      r.decode_ms = ms_since(t0);
      return r;
    }
  }
  res.used_tracking = true;
  res.decode_ms = ms_since(t0);
  return res;
}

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
      if (l.period_lines > 0.0 && std::abs(l.ellipse.center.x() - best->ellipse.center.x()) < 2.0 &&
          std::abs(l.ellipse.center.y() - best->ellipse.center.y()) < 2.0) {
        out.period_lines = l.period_lines;
        out.line_time_s = 1.0 / (lamp_frequency_hz * l.period_lines);
      }
  }
  out.reason = Reason::kOk;
  return out;
}

}  // namespace vlcloc
