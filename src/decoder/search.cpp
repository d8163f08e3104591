// Candidate search (docs/decoding.md, "Search"): a threshold adaptive to the
// frame's statistics (median + MAD), a morphological close along the readout axis
// only (merges a lamp's bright bands across its dark stripes, not neighbours side
// by side), connected components; and the split of a candidate at its widest gap.
#include "stages.hpp"

#include <opencv2/imgproc.hpp>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include <cmath>
#include <cstring>
#include <limits>

namespace vlcloc::decoder_detail {
namespace {

// Median and robust sigma (1.4826 MAD) of the `count` samples in a histogram.
void median_sigma_of(const std::array<std::uint32_t, 256>& hist, std::uint32_t count, double& median, double& sigma) {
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
}

// The histogram's sampling step: ~60000 samples (every step-th pixel of every
// step-th row).
int histogram_step(std::size_t pixels) { return std::max(1, static_cast<int>(std::sqrt(pixels / 60000.0))); }

// Median and robust sigma (1.4826 MAD) of an 8-bit image from a subsampled
// histogram, and its exact maximum (a lamp may be a few pixels).
void median_sigma_8u(const cv::Mat& m, double& median, double& sigma, double& maxv) {
  std::array<std::uint32_t, 256> hist{};
  const int step = histogram_step(m.total());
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
  median_sigma_of(hist, count, median, sigma);
  maxv = mx;
}

// The search threshold above the median (kSearchPeakFraction, kSearchNoiseSigmas,
// kSearchMinStep).
double search_threshold(double med, double sigma, double mx) {
  return med + std::max({kSearchPeakFraction * (mx - med), kSearchNoiseSigmas * sigma, kSearchMinStep});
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

// Adds run `index` (= r) to blob c and grows its extent e (x0, y0, x1, y1, search scale).
inline void add_run(Candidate& c, std::array<int, 4>& e, const Run& r, int index) {
  c.runs.push_back(index);
  c.area += r.x1 - r.x0 + 1;
  e[0] = std::min(e[0], r.x0);
  e[1] = std::min(e[1], r.y);
  e[2] = std::max(e[2], r.x1);
  e[3] = std::max(e[3], r.y);
}

// Block means of the frame's grey over scale x scale blocks, exactly as cv::resize
// INTER_AREA computes them for an integer factor (its rounding below), without a
// full-resolution grey image: 8-bit colour blocks of 4 or 8 pixels are summed as the
// frame is converted (colour_group_sums_8u), other colour frames converted a block of
// rows at a time into a buffer (to_grey_roi), and the rows are summed down the block
// into per-column sums, then across it. One read of the frame: cv::resize's
// area path for factors other than 2 ran ~3x slower, and a full-frame grey copy of a
// 33 MP colour photo cost more than the rest of its decode (page faults included).
// Acc: the column sums' type (uint16 holds 8-bit sums of up to 257 rows).
// One row of blocks from the column sums: each block's S sums added (S known at
// compile time: unrolled; integer sums, so in any order the same), scaled by
// inv_area and rounded as cv::resize does (saturate_cast, half to even).
template <int S, typename T, typename Acc>
void block_row(const Acc* col, int sw, float inv_area, T* o) {
  for (int bx = 0; bx < sw; ++bx) {
    std::uint32_t sum = 0;
    for (int q = 0; q < S; ++q) sum += col[bx * S + q];
    o[bx] = cv::saturate_cast<T>(static_cast<float>(sum) * inv_area);
  }
}

#ifdef __SSE2__
// The sums of each G = 8 (or 4) neighbouring pixels of 8-bit rows over a block's
// `scale` rows (rows[k]: its k-th row, n pixels, n a multiple of G): _mm_sad_epu8
// against zero adds 8 bytes in one instruction (G = 4: the bytes of the other half
// of each 8 masked off), summed down the rows in its 64-bit lanes. Integer sums, so
// those of the column sums below: 2/3 fewer instructions than widening every pixel
// to 16 bits and adding the rows, then the blocks' columns.
template <int G>
void group_sums_8u(const std::uint8_t* const* rows, int scale, int n, std::uint32_t* group) {
  static_assert(G == 4 || G == 8, "groups of 4 or 8 pixels");
  const __m128i zero = _mm_setzero_si128(), lo4 = _mm_set_epi32(0, -1, 0, -1);
  const auto lane = [](__m128i s, int i) {
    return static_cast<std::uint32_t>(_mm_cvtsi128_si32(i ? _mm_unpackhi_epi64(s, s) : s));
  };
  int x = 0;
  if (G == 8)  // (32 pixels a step: half the loop's overhead per row)
    for (; x + 32 <= n; x += 32) {
      __m128i a = zero, b = zero;
      for (int k = 0; k < scale; ++k) {
        const __m128i* p = reinterpret_cast<const __m128i*>(rows[k] + x);
        a = _mm_add_epi64(a, _mm_sad_epu8(_mm_loadu_si128(p), zero));
        b = _mm_add_epi64(b, _mm_sad_epu8(_mm_loadu_si128(p + 1), zero));
      }
      std::uint32_t* g = group + x / 8;
      g[0] = lane(a, 0), g[1] = lane(a, 1), g[2] = lane(b, 0), g[3] = lane(b, 1);
    }
  for (; x + 16 <= n; x += 16) {
    __m128i a = zero, b = zero;
    for (int k = 0; k < scale; ++k) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(rows[k] + x));
      if (G == 8) {
        a = _mm_add_epi64(a, _mm_sad_epu8(v, zero));
      } else {
        a = _mm_add_epi64(a, _mm_sad_epu8(_mm_and_si128(v, lo4), zero));
        b = _mm_add_epi64(b, _mm_sad_epu8(_mm_andnot_si128(lo4, v), zero));
      }
    }
    std::uint32_t* g = group + x / G;
    if (G == 8) {
      g[0] = lane(a, 0), g[1] = lane(a, 1);
    } else {
      g[0] = lane(a, 0), g[1] = lane(b, 0), g[2] = lane(a, 1), g[3] = lane(b, 1);
    }
  }
  for (; x < n; x += G) {  // (the last groups of a row not a multiple of 16)
    std::uint32_t sum = 0;
    for (int k = 0; k < scale; ++k)
      for (int q = 0; q < G; ++q) sum += rows[k][x + q];
    group[x / G] = sum;
  }
}
#endif

template <typename T, typename Acc>
void block_means(const cv::Mat& frame, const cv::Rect& r, int scale, int colour_code, cv::Mat& out) {
  const int sw = r.width / scale, sh = r.height / scale, n = sw * scale;
  out.create(sh, sw, cv::DataType<T>::type);
  std::vector<Acc> col(static_cast<std::size_t>(n));
  cv::Mat row_grey;
  const float inv_area = 1.0f / static_cast<float>(scale * scale);
#ifdef __SSE2__
  // 8-bit blocks of a multiple of 4 pixels (8 MP frames: 4, 33 MP: 8): sums of
  // groups of pixels (group_sums_8u), then of a block's groups.
  const int G = scale % 8 == 0 ? 8 : 4;
  const bool grouped = sizeof(T) == 1 && scale % 4 == 0;
  std::vector<std::uint32_t> group(grouped ? static_cast<std::size_t>(n / G) : 0);
  std::vector<const std::uint8_t*> rows(static_cast<std::size_t>(scale));
#endif
  for (int by = 0; by < sh; ++by) {
    const cv::Rect block_rows(r.x, r.y + by * scale, n, scale);
    // A colour frame: 8-bit groups summed as they are converted (colour_group_sums_8u),
    // else the block's rows converted in one call (per row, the call's own cost is a
    // good part of converting ~1000 pixels).
#ifdef __SSE2__
    const bool summed = grouped && colour_code >= 0 && colour_group_sums_8u(frame, block_rows, G, group.data());
#else
    const bool summed = false;
#endif
    if (colour_code >= 0 && !summed) to_grey_roi(frame, block_rows, row_grey);
#ifdef __SSE2__
    if constexpr (sizeof(T) == 1) {
      if (grouped) {
        if (!summed) {
          for (int k = 0; k < scale; ++k)
            rows[k] =
                colour_code >= 0 ? row_grey.ptr<std::uint8_t>(k) : frame.ptr<std::uint8_t>(r.y + by * scale + k) + r.x;
          if (G == 8)
            group_sums_8u<8>(rows.data(), scale, n, group.data());
          else
            group_sums_8u<4>(rows.data(), scale, n, group.data());
        }
        T* o = out.ptr<T>(by);
        const int per = scale / G;
        int bx = 0;
        if (per == 1) {  // four blocks at a time: cvtps rounds half to even, as saturate_cast's cvRound
          const __m128 inv = _mm_set1_ps(inv_area);
          for (; bx + 4 <= sw; bx += 4) {
            const __m128i sum = _mm_loadu_si128(reinterpret_cast<const __m128i*>(group.data() + bx));
            const __m128i m = _mm_cvtps_epi32(_mm_mul_ps(_mm_cvtepi32_ps(sum), inv));
            const __m128i m16 = _mm_packs_epi32(m, m);
            const int four = _mm_cvtsi128_si32(_mm_packus_epi16(m16, m16));
            std::memcpy(o + bx, &four, 4);
          }
        }
        for (; bx < sw; ++bx) {
          std::uint32_t sum = 0;
          for (int q = 0; q < per; ++q) sum += group[static_cast<std::size_t>(bx) * per + q];
          o[bx] = cv::saturate_cast<T>(static_cast<float>(sum) * inv_area);
        }
        continue;
      }
    }
#endif
    for (int k = 0; k < scale; ++k) {
      const int y = r.y + by * scale + k;
      const T* g = colour_code >= 0 ? row_grey.ptr<T>(k) : frame.ptr<T>(y) + r.x;
      Acc* c = col.data();
      if (k == 0)  // (the block's first row starts the sums: no pass to clear them)
        for (int x = 0; x < n; ++x) c[x] = g[x];
      else
        for (int x = 0; x < n; ++x) c[x] = static_cast<Acc>(c[x] + g[x]);
    }
    T* o = out.ptr<T>(by);
    const Acc* cs = col.data();
    // (A loop of `scale` sums per block runs up to ~10x slower than one whose trip
    // count the compiler knows: the factors of 1080p (2) to 33 MP (8) frames.)
    switch (scale) {
      case 2:  // (cv::resize's factor-2 path rounds (sum + 2) >> 2, half up)
        for (int bx = 0; bx < sw; ++bx) o[bx] = static_cast<T>((std::uint32_t{cs[2 * bx]} + cs[2 * bx + 1] + 2) >> 2);
        continue;
      case 3:
        block_row<3>(cs, sw, inv_area, o);
        continue;
      case 4:
        block_row<4>(cs, sw, inv_area, o);
        continue;
      case 5:
        block_row<5>(cs, sw, inv_area, o);
        continue;
      case 6:
        block_row<6>(cs, sw, inv_area, o);
        continue;
      case 7:
        block_row<7>(cs, sw, inv_area, o);
        continue;
      case 8:
        block_row<8>(cs, sw, inv_area, o);
        continue;
      default:
        break;
    }
    for (int bx = 0; bx < sw; ++bx) {
      std::uint32_t sum = 0;
      const Acc* c = col.data() + static_cast<std::size_t>(bx) * scale;
      for (int q = 0; q < scale; ++q) sum += c[q];
      // (cv::resize's factor-2 path rounds (sum + 2) >> 2, half up; the others
      // saturate_cast, half to even.)
      o[bx] = scale == 2 ? static_cast<T>((sum + 2) >> 2) : cv::saturate_cast<T>(static_cast<float>(sum) * inv_area);
    }
  }
}

// The frame region as the 8-bit search image: downscaled (block means of its grey)
// by an integer factor to at most max_search_pixels, 16-bit scaled to its maximum.
struct SearchImage {
  int scale = 1;
  int width = 0, height = 0;  // 0: the region is smaller than one search pixel
  cv::Mat grey8;
};
SearchImage search_image(const cv::Mat& frame, const cv::Rect& region, const DecoderOptions& o,
                         const SearchLevel* level) {
  SearchImage si;
  si.scale = search_scale(region, o);
  const int sw = region.width / si.scale, sh = region.height / si.scale;
  if (sw < 1 || sh < 1) return si;
  si.width = sw;
  si.height = sh;
  cv::Mat small;
  const cv::Rect sub(region.x, region.y, sw * si.scale, sh * si.scale);
  if (si.scale == 1)
    to_grey_roi(frame, sub, small);
  else
    search_block_means(frame, sub, si.scale, small);
  if (small.depth() == CV_16U) {
    double mx = 0.0;
    if (!level) cv::minMaxLoc(small, nullptr, &mx);
    small.convertTo(si.grey8, CV_8U, level ? level->to8 : 255.0 / std::max(mx, 1.0));
  } else {
    si.grey8 = small;
  }
  return si;
}

// The runs of pixels above t8, row by row (row_start[y]: index of row y's first run,
// row_start[height] = runs.size()). false (runs cleared) beyond kMaxRuns.
bool find_runs(const cv::Mat& small8, int sw, int sh, std::uint8_t t8, std::vector<Run>& runs,
               std::vector<int>& row_start) {
  row_start.assign(sh + 1, 0);
  runs.reserve(4 * static_cast<std::size_t>(sh));  // (a lamp's band crossed by stripes: several runs a row)
#ifdef __SSE2__
  const __m128i bias = _mm_set1_epi8(static_cast<char>(0x80));
  const __m128i thr8 = _mm_set1_epi8(static_cast<char>(t8 ^ 0x80));
#endif
  for (int y = 0; y < sh; ++y) {
    row_start[y] = static_cast<int>(runs.size());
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
        if (run0 >= 0) runs.push_back({y, run0, x - 1});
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
          runs.push_back({y, run0, x + q - 1});
          run0 = -1;
        }
      }
    }
    if (run0 >= 0) runs.push_back({y, run0, sw - 1});
    if (runs.size() > kMaxRuns) {
      runs.clear();
      return false;
    }
  }
  row_start[sh] = static_cast<int>(runs.size());
  return true;
}

// Candidates from the runs: runs merge when they are within close_lines of each
// other along the readout axis and touch (8-connected) across it. That is a
// morphological close along the readout axis followed by connected components,
// computed on runs (cost ~ the number of runs, not close_lines x pixels).
void group_runs(Search& s, const std::vector<int>& row_start, int sh, Readout readout, int close_lines, int min_area) {
  const cv::Rect& region = s.region;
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
  for (std::size_t c = 0; c < comps.size(); ++c) {
    if (comps[c].area < min_area) continue;
    const auto& e = ext[c];
    comps[c].box = cv::Rect(region.x + e[0] * s.scale, region.y + e[1] * s.scale, (e[2] - e[0] + 1) * s.scale,
                            (e[3] - e[1] + 1) * s.scale);
    s.candidates.push_back(std::move(comps[c]));
  }
}

// Blobs smaller than half a disk of min_radius_px (search pixels; at least 2).
int min_blob_area(const DecoderOptions& o, int scale) {
  const double min_r = std::max(0.5, o.min_radius_px / scale);
  return std::max(2, static_cast<int>(0.5 * kPi * min_r * min_r * 0.5));
}

}  // namespace

void search_block_means(const cv::Mat& frame, const cv::Rect& r, int scale, cv::Mat& out) {
  const int code = grey_code(frame);
  if (frame.depth() == CV_16U)
    block_means<std::uint16_t, std::uint32_t>(frame, r, scale, code, out);
  else if (scale <= 257)
    block_means<std::uint8_t, std::uint16_t>(frame, r, scale, code, out);
  else
    block_means<std::uint8_t, std::uint32_t>(frame, r, scale, code, out);
}

int search_scale(const cv::Rect& region, const DecoderOptions& o) {
  const double px = static_cast<double>(region.area());
  return std::max(1, static_cast<int>(std::ceil(std::sqrt(px / std::max(1.0, o.max_search_pixels)))));
}

double full_scale_of(const ImageView& v) { return v.depth == PixelDepth::k8U ? 255.0 : 65535.0; }

int close_lines_for(const Camera& cam, const LedMap& map, const DecoderOptions& o, int image_lines) {
  if (o.close_lines > 0) return o.close_lines;
  double gap = 0.0;
  if (cam.line_time_s > 0.0)
    for (const Lamp& l : map.lamps) gap = std::max(gap, (1.0 - l.duty_cycle) / (l.frequency_hz * cam.line_time_s));
  if (!(gap > 0.0)) gap = kDefaultCloseLines;
  return std::clamp(static_cast<int>(std::ceil(gap)) + 2, 1, std::max(1, image_lines / 4));
}

Search search_region(const cv::Mat& frame, const cv::Rect& region, Readout readout, int close_lines,
                     const DecoderOptions& o, const SearchLevel* level) {
  Search s;
  s.region = region;
  const SearchImage si = search_image(frame, region, o, level);
  s.scale = si.scale;
  if (si.width < 1) return s;
  std::uint8_t t8 = 0;
  if (level) {
    t8 = level->t8;
  } else {
    double med = 0.0, sigma = 1.0, mx = 0.0;
    median_sigma_8u(si.grey8, med, sigma, mx);
    const double thr = search_threshold(med, sigma, mx);
    if (!(thr < mx)) return s;
    t8 = static_cast<std::uint8_t>(std::min(255.0, std::floor(thr)));
  }
  std::vector<int> row_start;
  if (!find_runs(si.grey8, si.width, si.height, t8, s.runs, row_start)) return s;
  group_runs(s, row_start, si.height, readout, close_lines, min_blob_area(o, s.scale));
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
  const int min_area = min_blob_area(o, s.scale);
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

// ---- Coarse search (docs/decoding.md, "Search": frames far above max_search_pixels) ----

bool use_coarse_search(const cv::Mat& frame, const DecoderOptions& o) {
  const int scale = search_scale(cv::Rect(0, 0, frame.cols, frame.rows), o);
  return o.coarse_search && scale > 1 && 2.0 * o.min_radius_px <= kMaxLampSearchPixels * scale;
}

namespace {

// Block maxima of the frame's grey over scale x scale blocks (the last row and
// column of blocks partial), the grey converted a row at a time as block_means
// does; and the grey of the pixels median_sigma_8u samples from the whole frame
// (every step-th pixel of every step-th row).
template <typename T>
void block_max_and_samples(const cv::Mat& frame, int scale, int step, cv::Mat& out, std::vector<T>& samples) {
  const int code = grey_code(frame);
  const int sw = (frame.cols + scale - 1) / scale, sh = (frame.rows + scale - 1) / scale;
  out.create(sh, sw, cv::DataType<T>::type);
  std::vector<T> col(static_cast<std::size_t>(frame.cols));
  cv::Mat row_grey;
  for (int by = 0; by < sh; ++by) {
    std::fill(col.begin(), col.end(), T{0});
    const int y0 = by * scale, y1 = std::min(frame.rows, (by + 1) * scale);
    if (code >= 0) to_grey_roi(frame, cv::Rect(0, y0, frame.cols, y1 - y0), row_grey);  // (the block's rows at once)
    for (int y = y0; y < y1; ++y) {
      const T* g = code >= 0 ? row_grey.ptr<T>(y - y0) : frame.ptr<T>(y);
      T* c = col.data();
      for (int x = 0; x < frame.cols; ++x) c[x] = std::max(c[x], g[x]);
      if (y % step == 0)
        for (int x = 0; x < frame.cols; x += step) samples.push_back(g[x]);
    }
    T* o = out.ptr<T>(by);
    for (int bx = 0; bx < sw; ++bx) {
      T m = 0;
      for (int x = bx * scale; x < std::min(frame.cols, (bx + 1) * scale); ++x) m = std::max(m, col[x]);
      o[bx] = m;
    }
  }
}

// The boxes of the candidates, merged until no two overlap.
std::vector<cv::Rect> merged_boxes(std::vector<cv::Rect> boxes) {
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t i = 0; i < boxes.size() && !merged; ++i)
      for (std::size_t j = i + 1; j < boxes.size(); ++j)
        if ((boxes[i] & boxes[j]).area() > 0) {
          boxes[i] |= boxes[j];
          boxes.erase(boxes.begin() + static_cast<std::ptrdiff_t>(j));
          merged = true;
          break;
        }
  }
  std::sort(boxes.begin(), boxes.end(),
            [](const cv::Rect& a, const cv::Rect& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
  return boxes;
}

}  // namespace

std::vector<cv::Rect> coarse_boxes(const cv::Mat& frame, Readout readout, int close_lines, const DecoderOptions& o,
                                   SearchLevel& level) {
  const cv::Rect all(0, 0, frame.cols, frame.rows);
  const int scale = search_scale(all, o), step = histogram_step(all.area());
  cv::Mat bmax;
  std::array<std::uint32_t, 256> hist{};
  std::uint32_t count = 0;
  double mx = 0.0;
  // The frame's 8-bit search levels (search_image at scale 1: 16-bit scaled to the
  // frame's maximum), from its block maxima (the maximum of the frame) and the
  // samples of median_sigma_8u.
  const auto add = [&](const cv::Mat& samples8) {
    for (int k = 0; k < samples8.cols; ++k) ++hist[samples8.at<std::uint8_t>(0, k)];
    count += static_cast<std::uint32_t>(samples8.cols);
  };
  if (frame.depth() == CV_16U) {
    std::vector<std::uint16_t> samples;
    block_max_and_samples(frame, scale, step, bmax, samples);
    cv::minMaxLoc(bmax, nullptr, &mx);
    level.to8 = 255.0 / std::max(mx, 1.0);
    cv::Mat s8, m8;
    cv::Mat(1, static_cast<int>(samples.size()), CV_16U, samples.data()).convertTo(s8, CV_8U, level.to8);
    add(s8);
    cv::Mat(1, 1, CV_64F, &mx).convertTo(m8, CV_8U, level.to8);
    mx = m8.at<std::uint8_t>(0, 0);
    bmax.convertTo(bmax, CV_8U, level.to8);
  } else {
    std::vector<std::uint8_t> samples;
    block_max_and_samples(frame, scale, step, bmax, samples);
    cv::minMaxLoc(bmax, nullptr, &mx);
    add(cv::Mat(1, static_cast<int>(samples.size()), CV_8U, samples.data()));
  }
  double med = 0.0, sigma = 1.0;
  median_sigma_of(hist, count, med, sigma);
  const double thr = search_threshold(med, sigma, mx);
  if (!(thr < mx) || count == 0) return {};
  level.t8 = static_cast<std::uint8_t>(std::min(255.0, std::floor(thr)));
  // A block is on when any of its pixels is above the frame's threshold: every
  // component the search at full resolution finds lies inside one component here
  // (the close, ceil(close / scale) blocks, bridges at least the lines it does).
  Search s;
  s.region = all;
  s.scale = scale;
  std::vector<int> row_start;
  if (!find_runs(bmax, bmax.cols, bmax.rows, level.t8, s.runs, row_start)) return {};
  group_runs(s, row_start, bmax.rows, readout, close_lines, 1);
  std::sort(s.candidates.begin(), s.candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.area > b.area; });
  if (static_cast<int>(s.candidates.size()) > o.max_candidates) s.candidates.resize(std::max(0, o.max_candidates));
  std::vector<cv::Rect> boxes;
  for (const Candidate& c : s.candidates) boxes.push_back(c.box & all);
  return merged_boxes(std::move(boxes));
}

}  // namespace vlcloc::decoder_detail
