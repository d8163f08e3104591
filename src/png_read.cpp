// The fast PNG reader (png_read.hpp). PNG: RFC 2083 / ISO 15948. A file is the
// 8-byte signature then chunks {length, type, data, CRC-32 of type+data}; IHDR
// first, the image as one zlib stream split over IDAT chunks, IEND last. Each
// scanline is a filter byte then the filtered row (filters 0-4, section 9).
#include "png_read.hpp"

#include <cstring>
#include <memory>
#include <new>
#include <utility>
#include <vector>

#ifdef VLCLOC_HAVE_LIBDEFLATE
#include <libdeflate.h>
#endif
#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace vlcloc::detail {

#ifdef VLCLOC_HAVE_LIBDEFLATE

namespace {

std::uint32_t be32(const std::uint8_t* p) noexcept {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | std::uint32_t(p[3]);
}

struct DecompressorFree {
  void operator()(libdeflate_decompressor* d) const noexcept { libdeflate_free_decompressor(d); }
};

// Paeth predictor (PNG section 9.4): the neighbour closest to a + b - c.
inline std::uint8_t paeth(int a, int b, int c) noexcept {
  const int p = a + b - c;
  const int pa = p > a ? p - a : a - p, pb = p > b ? p - b : b - p, pc = p > c ? p - c : c - p;
  if (pa <= pb && pa <= pc) return static_cast<std::uint8_t>(a);
  return static_cast<std::uint8_t>(pb <= pc ? b : c);
}

// Undoes one scanline's filter: out = the unfiltered line from the filtered
// `in`; `prev` is the unfiltered line above (all zero for the first line).
// B: bytes per complete pixel, a constant so that the left neighbour a =
// out[i - B] stays in a register for B = 1 (a store-to-load chain otherwise
// costs ~3x on the grey 8-bit frames datasets are made of).
template <std::size_t B>
bool unfilter(std::uint8_t type, const std::uint8_t* in, std::uint8_t* out, const std::uint8_t* prev, std::size_t n) noexcept {
  switch (type) {
    case 0:
      std::memcpy(out, in, n);
      return true;
    case 1:  // Sub
      if constexpr (B == 1) {
        // A running sum mod 256 (OpenCV's writer filters every grey row so). SSE2: 16
        // bytes at a time by a log-step prefix sum in the register plus the block
        // before's last byte, ~4x the scalar chain of one add per byte.
        std::size_t i = 0;
#ifdef __SSE2__
        __m128i carry = _mm_setzero_si128();  // every lane: out[i - 1]
        for (; i + 16 <= n; i += 16) {
          __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i));
          x = _mm_add_epi8(x, _mm_slli_si128(x, 1));
          x = _mm_add_epi8(x, _mm_slli_si128(x, 2));
          x = _mm_add_epi8(x, _mm_slli_si128(x, 4));
          x = _mm_add_epi8(x, _mm_slli_si128(x, 8));
          x = _mm_add_epi8(x, carry);
          _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), x);
          const __m128i last = _mm_srli_si128(x, 15);  // byte 15 to lane 0, then to every lane
          carry = _mm_shuffle_epi32(_mm_shufflelo_epi16(_mm_unpacklo_epi8(last, last), 0), 0);
        }
#endif
        std::uint8_t a = i ? out[i - 1] : 0;
        for (; i < n; ++i) out[i] = a = static_cast<std::uint8_t>(in[i] + a);
      } else {
        for (std::size_t i = 0; i < B && i < n; ++i) out[i] = in[i];
        for (std::size_t i = B; i < n; ++i) out[i] = static_cast<std::uint8_t>(in[i] + out[i - B]);
      }
      return true;
    case 2:  // Up
      for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(in[i] + prev[i]);
      return true;
    case 3:  // Average
      for (std::size_t i = 0; i < B && i < n; ++i) out[i] = static_cast<std::uint8_t>(in[i] + (prev[i] >> 1));
      if constexpr (B == 1) {
        std::uint8_t a = n ? out[0] : 0;
        for (std::size_t i = 1; i < n; ++i) out[i] = a = static_cast<std::uint8_t>(in[i] + ((unsigned(a) + prev[i]) >> 1));
      } else {
        for (std::size_t i = B; i < n; ++i)
          out[i] = static_cast<std::uint8_t>(in[i] + ((unsigned(out[i - B]) + unsigned(prev[i])) >> 1));
      }
      return true;
    case 4:  // Paeth
      for (std::size_t i = 0; i < B && i < n; ++i) out[i] = static_cast<std::uint8_t>(in[i] + prev[i]);  // a = c = 0
      if constexpr (B == 1) {
        std::uint8_t a = n ? out[0] : 0;
        for (std::size_t i = 1; i < n; ++i) out[i] = a = static_cast<std::uint8_t>(in[i] + paeth(a, prev[i], prev[i - 1]));
      } else {
        for (std::size_t i = B; i < n; ++i)
          out[i] = static_cast<std::uint8_t>(in[i] + paeth(out[i - B], prev[i], prev[i - B]));
      }
      return true;
    default:
      return false;
  }
}

using Unfilter = bool (*)(std::uint8_t, const std::uint8_t*, std::uint8_t*, const std::uint8_t*, std::size_t) noexcept;

Unfilter unfilter_for(std::size_t bpp) noexcept {
  switch (bpp) {
    case 1: return &unfilter<1>;
    case 2: return &unfilter<2>;
    case 3: return &unfilter<3>;
    case 4: return &unfilter<4>;
    case 6: return &unfilter<6>;
    default: return &unfilter<8>;  // 16-bit RGBA; bpp is one of 1, 2, 3, 4, 6, 8
  }
}

}  // namespace

bool fast_png_available() noexcept { return true; }

std::optional<Image> decode_png_fast(const std::uint8_t* data, std::size_t size) {
  static const std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (size < 8 + 25 || std::memcmp(data, kSignature, 8) != 0) return std::nullopt;
  // IHDR: width, height, bit depth, colour type, compression, filter, interlace.
  std::size_t pos = 8;
  if (be32(data + pos) != 13 || std::memcmp(data + pos + 4, "IHDR", 4) != 0) return std::nullopt;
  const std::uint8_t* ihdr = data + pos + 8;
  if (libdeflate_crc32(0, data + pos + 4, 17) != be32(ihdr + 13)) return std::nullopt;
  const std::uint32_t width = be32(ihdr), height = be32(ihdr + 4);
  const int bit_depth = ihdr[8], colour_type = ihdr[9];
  if (width == 0 || height == 0 || width > (1u << 15) || height > (1u << 15)) return std::nullopt;
  if ((bit_depth != 8 && bit_depth != 16) || ihdr[10] != 0 || ihdr[11] != 0 || ihdr[12] != 0) return std::nullopt;
  int channels = 0;
  if (colour_type == 0) channels = 1;
  else if (colour_type == 2) channels = 3;
  else if (colour_type == 6) channels = 4;
  else return std::nullopt;  // palette, grey+alpha: OpenCV
  pos += 25;
  // The IDAT chunks, concatenated (libpng writes 8 kB chunks) unless there is only one.
  // Per-thread scratch, reused: a fresh 2 MB buffer per frame costs page faults.
  thread_local std::vector<std::uint8_t> joined, raw;
  joined.clear();
  const std::uint8_t* zdata = nullptr;
  std::size_t zsize = 0;
  int idat_chunks = 0;
  bool iend = false;
  while (!iend) {
    if (size - pos < 12) return std::nullopt;
    const std::uint32_t len = be32(data + pos);
    if (len > size - pos - 12) return std::nullopt;
    const std::uint8_t* type = data + pos + 4;
    const std::uint8_t* body = data + pos + 8;
    // A chunk type is four ASCII letters (PNG spec 5.3); libpng refuses anything else.
    for (int k = 0; k < 4; ++k)
      if (!((type[k] >= 'A' && type[k] <= 'Z') || (type[k] >= 'a' && type[k] <= 'z'))) return std::nullopt;
    const bool critical = (type[0] & 0x20) == 0;
    const bool is_idat = std::memcmp(type, "IDAT", 4) == 0;
    if (critical || is_idat || std::memcmp(type, "tRNS", 4) == 0) {  // ancillary chunks are skipped unchecked, as libpng does
      if (libdeflate_crc32(0, type, len + 4) != be32(body + len)) return std::nullopt;
    }
    if (is_idat) {
      if (idat_chunks > 0 && zdata + zsize + 12 != body) return std::nullopt;  // IDATs must be consecutive
      if (idat_chunks == 0) {
        zdata = body;
        zsize = len;
      } else {
        if (idat_chunks == 1) joined.assign(zdata, zdata + zsize);
        joined.insert(joined.end(), body, body + len);
      }
      ++idat_chunks;
      if (idat_chunks > 1) zdata = body, zsize = len;  // where the next IDAT must follow
    } else if (std::memcmp(type, "IEND", 4) == 0) {
      iend = true;
    } else if (std::memcmp(type, "tRNS", 4) == 0 || std::memcmp(type, "PLTE", 4) == 0) {
      return std::nullopt;  // OpenCV turns tRNS into alpha; leave both to it
    } else if (critical) {
      return std::nullopt;  // an unknown critical chunk
    }
    pos += 12 + std::size_t(len);
  }
  if (idat_chunks == 0) return std::nullopt;
  if (idat_chunks > 1) zdata = joined.data(), zsize = joined.size();

  const PixelDepth depth = bit_depth == 8 ? PixelDepth::k8U : PixelDepth::k16U;
  const std::size_t bpp = static_cast<std::size_t>(channels) * (bit_depth / 8);
  const std::size_t row_bytes = bpp * width;
  const std::size_t raw_size = (row_bytes + 1) * height;
  // Deflate expands at most ~1032:1; a header claiming more than the data can
  // hold is damage (and must not make us allocate gigabytes).
  if (raw_size / 1032 > zsize + 64) return std::nullopt;
  if (raw.size() < raw_size) raw.resize(raw_size);
  if (raw.size() > 4 * raw_size + (std::size_t(1) << 24)) {  // do not keep a huge buffer for small images
    raw.resize(raw_size);
    raw.shrink_to_fit();
  }
  thread_local std::unique_ptr<libdeflate_decompressor, DecompressorFree> inflater(libdeflate_alloc_decompressor());
  if (!inflater) throw std::bad_alloc();
  std::size_t got = 0;
  // Exactly raw_size bytes: a short stream or one with more data is damage.
  if (libdeflate_zlib_decompress(inflater.get(), zdata, zsize, raw.data(), raw_size, &got) != LIBDEFLATE_SUCCESS ||
      got != raw_size)
    return std::nullopt;

  Image img(static_cast<int>(width), static_cast<int>(height), channels, depth);
  const Unfilter undo = unfilter_for(bpp);
  const std::vector<std::uint8_t> zero(row_bytes, 0);
  const std::uint8_t* prev = zero.data();
  for (std::uint32_t y = 0; y < height; ++y) {
    const std::uint8_t* line = raw.data() + static_cast<std::size_t>(y) * (row_bytes + 1);
    std::uint8_t* out = img.row(static_cast<int>(y));
    if (!undo(line[0], line + 1, out, prev, row_bytes)) return std::nullopt;
    prev = out;
  }
  // To OpenCV's layout: host-order 16-bit samples (PNG is big-endian), BGR(A).
  if (depth == PixelDepth::k16U) {
    std::uint8_t* b = img.bytes.data();
    for (std::size_t i = 0; i + 1 < img.bytes.size(); i += 2) std::swap(b[i], b[i + 1]);
  }
  if (channels >= 3) {
    const std::size_t s = bit_depth / 8;  // bytes per sample
    for (int y = 0; y < img.height; ++y) {
      std::uint8_t* r = img.row(y);
      for (std::size_t x = 0; x < width; ++x) {
        std::uint8_t* px = r + x * bpp;
        for (std::size_t k = 0; k < s; ++k) std::swap(px[k], px[2 * s + k]);
      }
    }
  }
  return img;
}

#else

bool fast_png_available() noexcept { return false; }
std::optional<Image> decode_png_fast(const std::uint8_t*, std::size_t) { return std::nullopt; }

#endif

}  // namespace vlcloc::detail
