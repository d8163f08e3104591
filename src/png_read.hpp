// Internal (not installed): the fast PNG reader behind read_image.
#pragma once

#include <vlcloc/image.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>

namespace vlcloc::detail {

// Decodes a PNG held in memory with libdeflate's inflate (~1.4x zlib's) and a
// plain unfilter, for the PNGs datasets hold: non-interlaced, 8- or 16-bit
// grey, RGB or RGBA, no palette, no tRNS. Returns the pixels as OpenCV's
// IMREAD_UNCHANGED does (BGR(A) channel order, 16-bit in host order), or nullopt
// for any other PNG and for any damage (bad CRC, short or long data, bad filter
// byte): the caller then hands the file to OpenCV, which decodes what it can and
// words the error. Checks every size before touching memory; never throws but
// std::bad_alloc.
std::optional<Image> decode_png_fast(const std::uint8_t* data, std::size_t size);

// Whether decode_png_fast is compiled in (vlcloc built with libdeflate).
bool fast_png_available() noexcept;

}  // namespace vlcloc::detail
