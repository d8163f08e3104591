// The frame the decoder reads (to_frame) and the grey of a colour frame where it is
// read (to_grey_roi, colour_group_sums_8u): exactly the grey cv::cvtColor makes.
//
// OpenCV 4 converts 8-bit BGR(A) to grey as Y = (3735 B + 19235 G + 9798 R + 2^14) >> 15
// (color_rgb.simd.hpp, RGB2Gray<uchar>: the 0.114 / 0.587 / 0.299 weights in 15-bit
// fixed point, rounded half up), the same value in its SIMD and scalar paths. The AVX2
// conversion below computes that integer expression, 8 pixels per instruction: the
// 16-bit pairs (B, G) and (R, 1) against (3735, 19235) and (9798, 2^14) (pmaddwd),
// added and shifted. Before it is used it is checked once per process against
// cv::cvtColor on 65536 colours (every (B, G), R drawn from them), BGR and BGRA: an
// OpenCV whose conversion differs (OpenCV 3 rounded 14-bit weights) gets cv::cvtColor.
// On a 33 MP colour frame the search's block sums read the frame once and convert in
// registers (colour_group_sums_8u): 6 ms against 15 ms for cv::cvtColor a block of rows
// at a time, then the sums (one core of the project's 2-core EPYC VM, taskset).
#include "stages.hpp"

#include <opencv2/imgproc.hpp>

#if defined(__GNUC__) && defined(__x86_64__)
#define VLCLOC_GREY_AVX2 1
#include <immintrin.h>
#endif

#include <cstring>

namespace vlcloc::decoder_detail {
namespace {

// OpenCV's 8-bit BGR(A) -> grey, one pixel (p: its B, G, R).
inline std::uint32_t grey_of_pixel(const std::uint8_t* p) {
  return (3735u * p[0] + 19235u * p[1] + 9798u * p[2] + 16384u) >> 15;
}

#ifdef VLCLOC_GREY_AVX2
#define VLCLOC_AVX2 __attribute__((target("avx2")))

// The constants of grey8: byte shuffles of 4 pixels of CN bytes in each 128-bit lane to
// the 16-bit pairs (B, G) and (R, 0) (-128: a zero byte), the 1 that makes (R, 1), and
// the weights.
struct GreyConstants {
  __m256i bg, r, one, w_bg, w_r;
};
template <int CN>
VLCLOC_AVX2 inline GreyConstants grey_constants() {
  constexpr char z = -128, b = 0, g = 1, r = 2;
  const __m128i bg =
      _mm_setr_epi8(b, z, g, z, CN + b, z, CN + g, z, 2 * CN + b, z, 2 * CN + g, z, 3 * CN + b, z, 3 * CN + g, z);
  const __m128i rr = _mm_setr_epi8(r, z, z, z, CN + r, z, z, z, 2 * CN + r, z, z, z, 3 * CN + r, z, z, z);
  GreyConstants k;
  k.bg = _mm256_broadcastsi128_si256(bg);
  k.r = _mm256_broadcastsi128_si256(rr);
  k.one = _mm256_set1_epi32(1 << 16);
  k.w_bg = _mm256_set1_epi32((19235 << 16) | 3735);
  k.w_r = _mm256_set1_epi32((16384 << 16) | 9798);
  return k;
}

// The grey of 4 pixels at p0 (lane 0) and 4 at p1 (lane 1), as 32-bit values. Reads 16
// bytes at each.
VLCLOC_AVX2 inline __m256i grey8(const std::uint8_t* p0, const std::uint8_t* p1, const GreyConstants& k) {
  const __m256i v =
      _mm256_inserti128_si256(_mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p0))),
                              _mm_loadu_si128(reinterpret_cast<const __m128i*>(p1)), 1);
  const __m256i bg = _mm256_madd_epi16(_mm256_shuffle_epi8(v, k.bg), k.w_bg);
  const __m256i r = _mm256_madd_epi16(_mm256_or_si256(_mm256_shuffle_epi8(v, k.r), k.one), k.w_r);
  return _mm256_srli_epi32(_mm256_add_epi32(bg, r), 15);
}

// 16 pixels from x on: a = pixels 0-3 | 8-11, b = 4-7 | 12-15 (so that packing a, b
// lane by lane gives pixels 0-15 in order). Reads up to byte CN * 12 + 16 of s.
template <int CN>
VLCLOC_AVX2 inline void grey16(const std::uint8_t* s, const GreyConstants& k, __m256i& a, __m256i& b) {
  a = grey8(s, s + 8 * CN, k);
  b = grey8(s + 4 * CN, s + 12 * CN, k);
}
// Whether the chunk of 16 pixels at x reads only the row's `readable` pixels.
template <int CN>
inline bool chunk_fits(int x, int n, int readable) {
  return x + 16 <= n && CN * x + 12 * CN + 16 <= CN * readable;
}

// One row of n pixels (readable: pixels of the row that may be read from s on).
template <int CN>
VLCLOC_AVX2 void grey_row_avx2(const std::uint8_t* s, std::uint8_t* d, int n, int readable) {
  const GreyConstants k = grey_constants<CN>();
  int x = 0;
  for (; chunk_fits<CN>(x, n, readable); x += 16) {
    __m256i a, b;
    grey16<CN>(s + CN * x, k, a, b);
    const __m256i w = _mm256_packus_epi16(_mm256_packs_epi32(a, b), _mm256_setzero_si256());
    _mm_storeu_si128(reinterpret_cast<__m128i*>(d + x), _mm256_castsi256_si128(_mm256_permute4x64_epi64(w, 0x08)));
  }
  for (; x < n; ++x) d[x] = static_cast<std::uint8_t>(grey_of_pixel(s + CN * x));
}

// The sums of each G neighbouring pixels' grey over `rows` rows from s on, `step`
// bytes apart (colour_group_sums_8u).
template <int CN, int G>
VLCLOC_AVX2 void group_sums_avx2(const std::uint8_t* s, std::size_t step, int rows, int n, int readable,
                                 std::uint32_t* group) {
  const GreyConstants k = grey_constants<CN>();
  int x = 0;
  for (; chunk_fits<CN>(x, n, readable); x += 16) {
    __m256i a = _mm256_setzero_si256(), b = a;
    for (int i = 0; i < rows; ++i) {
      __m256i ga, gb;
      grey16<CN>(s + i * step + CN * x, k, ga, gb);
      a = _mm256_add_epi32(a, ga);
      b = _mm256_add_epi32(b, gb);
    }
    // Lane 0 of h: the sums of pixels 0-3, 4-7 (twice), lane 1 of 8-11, 12-15.
    const __m256i h0 = _mm256_hadd_epi32(a, b);
    const __m256i h = _mm256_hadd_epi32(h0, h0);
    std::uint32_t* o = group + x / G;
    if (G == 4) {
      _mm_storel_epi64(reinterpret_cast<__m128i*>(o), _mm256_castsi256_si128(h));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(o + 2), _mm256_extracti128_si256(h, 1));
    } else {
      const __m256i h8 = _mm256_hadd_epi32(h, h);
      o[0] = static_cast<std::uint32_t>(_mm256_cvtsi256_si32(h8));
      o[1] = static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm256_extracti128_si256(h8, 1)));
    }
  }
  for (; x < n; x += G) {
    std::uint32_t sum = 0;
    for (int i = 0; i < rows; ++i)
      for (int q = 0; q < G; ++q) sum += grey_of_pixel(s + i * step + CN * (x + q));
    group[x / G] = sum;
  }
}

// The check against cv::cvtColor (the file's comment): 256 x 256 colours, every (B, G)
// with an R drawn from them, each converted by the scalar and the AVX2 path (the row
// of 256 is converted from several starts: chunks and the scalar tail).
template <int CN>
bool matches_opencv() {
  cv::Mat colour(256, 256, CV_8UC(CN));
  for (int g = 0; g < 256; ++g)
    for (int b = 0; b < 256; ++b) {
      std::uint8_t* p = colour.ptr<std::uint8_t>(g) + CN * b;
      p[0] = static_cast<std::uint8_t>(b);
      p[1] = static_cast<std::uint8_t>(g);
      p[2] = static_cast<std::uint8_t>((b * 167 + g * 89 + ((b * g) >> 3)) & 255);
      if (CN == 4) p[3] = static_cast<std::uint8_t>(b ^ g);
    }
  cv::Mat ref;
  cv::cvtColor(colour, ref, CN == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  std::uint8_t row[256];
  for (int y = 0; y < 256; ++y) {
    const std::uint8_t* s = colour.ptr<std::uint8_t>(y);
    const std::uint8_t* want = ref.ptr<std::uint8_t>(y);
    for (int x = 0; x < 256; ++x)
      if (grey_of_pixel(s + CN * x) != want[x]) return false;
    for (const int start : {0, 5}) {
      grey_row_avx2<CN>(s + CN * start, row, 256 - start, 256 - start);
      if (std::memcmp(row, want + start, static_cast<std::size_t>(256 - start)) != 0) return false;
    }
  }
  return true;
}

// AVX2 on this CPU, and the conversion checked (once per process: thread-safe statics;
// __builtin_cpu_init for a first call made before the constructors ran).
bool use_avx2(int channels) {
  static const bool avx2 = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  static const bool bgr = avx2 && matches_opencv<3>();
  static const bool bgra = avx2 && matches_opencv<4>();
  return channels == 3 ? bgr : channels == 4 && bgra;
}
#endif

}  // namespace

bool to_frame(const ImageView& v, cv::Mat& frame) {
  if (v.empty() || v.width > kMaxSide || v.height > kMaxSide) return false;
  if (v.channels != 1 && v.channels != 3 && v.channels != 4) return false;
  const int bps = bytes_per_sample(v.depth);
  if (v.stride_bytes < static_cast<std::ptrdiff_t>(v.width) * v.channels * bps) return false;
  const int depth = v.depth == PixelDepth::k8U ? CV_8U : CV_16U;
  frame = cv::Mat(v.height, v.width, CV_MAKETYPE(depth, v.channels), const_cast<void*>(v.data),
                  static_cast<std::size_t>(v.stride_bytes));
  return true;
}

bool to_grey(const ImageView& v, cv::Mat& grey) {
  cv::Mat m;
  if (!to_frame(v, m)) return false;
  to_grey_roi(m, cv::Rect(0, 0, m.cols, m.rows), grey);
  return true;
}

int grey_code(const cv::Mat& frame) {
  return frame.channels() == 3 ? cv::COLOR_BGR2GRAY : frame.channels() == 4 ? cv::COLOR_BGRA2GRAY : -1;
}

void to_grey_roi(const cv::Mat& frame, const cv::Rect& r, cv::Mat& grey) {
  const int code = grey_code(frame);
  if (code < 0) {
    grey = frame(r);
    return;
  }
#ifdef VLCLOC_GREY_AVX2
  const int cn = frame.channels();
  if (frame.depth() == CV_8U && use_avx2(cn)) {
    grey.create(r.height, r.width, CV_8U);
    for (int y = 0; y < r.height; ++y) {
      const std::uint8_t* s = frame.ptr<std::uint8_t>(r.y + y) + cn * r.x;
      if (cn == 3)
        grey_row_avx2<3>(s, grey.ptr<std::uint8_t>(y), r.width, frame.cols - r.x);
      else
        grey_row_avx2<4>(s, grey.ptr<std::uint8_t>(y), r.width, frame.cols - r.x);
    }
    return;
  }
#endif
  cv::cvtColor(frame(r), grey, code);
}

bool colour_group_sums_8u(const cv::Mat& frame, const cv::Rect& r, int group_px, std::uint32_t* group) {
#ifdef VLCLOC_GREY_AVX2
  const int cn = frame.channels();
  if (frame.depth() != CV_8U || (cn != 3 && cn != 4) || (group_px != 4 && group_px != 8) || r.width % group_px != 0 ||
      !use_avx2(cn))
    return false;
  const std::uint8_t* s = frame.ptr<std::uint8_t>(r.y) + cn * r.x;
  const std::size_t step = frame.step[0];
  const int h = r.height, n = r.width, readable = frame.cols - r.x;
  if (cn == 3)
    group_px == 4 ? group_sums_avx2<3, 4>(s, step, h, n, readable, group)
                  : group_sums_avx2<3, 8>(s, step, h, n, readable, group);
  else
    group_px == 4 ? group_sums_avx2<4, 4>(s, step, h, n, readable, group)
                  : group_sums_avx2<4, 8>(s, step, h, n, readable, group);
  return true;
#else
  (void)frame, (void)r, (void)group_px, (void)group;
  return false;
#endif
}

}  // namespace vlcloc::decoder_detail
