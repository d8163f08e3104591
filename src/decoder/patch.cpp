// A candidate cut out of the frame in line coordinates (one row per rolling-shutter
// line), with the component's span on each line (docs/decoding.md, "Rim").
#include "stages.hpp"

#include <cstring>

namespace vlcloc::decoder_detail {
namespace {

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

}  // namespace

LinePatch cut_patch(const cv::Mat& frame, const Search& s, const Candidate& c, bool columns, int margin) {
  LinePatch p;
  p.columns = columns;
  cv::Rect r(c.box.x - margin, c.box.y - margin, c.box.width + 2 * margin, c.box.height + 2 * margin);
  r &= cv::Rect(0, 0, frame.cols, frame.rows);
  // The patch's grey (a colour frame converted here only: to_frame).
  cv::Mat grey;
  to_grey_roi(frame, r, grey);
  p.lines = columns ? r.width : r.height;
  p.len = columns ? r.height : r.width;
  p.line0 = columns ? r.x : r.y;
  p.pos0 = columns ? r.y : r.x;
  p.image_lines = columns ? frame.cols : frame.rows;
  p.at_start = p.pos0 == 0;
  p.at_end = p.pos0 + p.len == (columns ? frame.rows : frame.cols);
  p.v.resize(static_cast<std::size_t>(p.lines) * p.len);
  p.lo.assign(p.lines, -1);
  p.hi.assign(p.lines, -1);
  p.bright.assign(p.lines, 0);
  const cv::Rect in_grey(0, 0, r.width, r.height);  // (grey is the patch's rectangle)
  if (grey.depth() == CV_16U)
    copy_lines<std::uint16_t>(grey, in_grey, columns, p.v);
  else
    copy_lines<std::uint8_t>(grey, in_grey, columns, p.v);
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

}  // namespace vlcloc::decoder_detail
