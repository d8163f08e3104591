// A minimal image type at the API, so that OpenCV stays behind the decoder and
// simulator boundary: an owning Image and a non-owning ImageView (numpy arrays
// and cv::Mat map onto the view without a copy).
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace vlcloc {

enum class PixelDepth { k8U, k16U };

inline int bytes_per_sample(PixelDepth d) noexcept { return d == PixelDepth::k8U ? 1 : 2; }

struct ImageView {
  const void* data = nullptr;
  int width = 0;
  int height = 0;
  int channels = 1;             // 1 (grey), 3 (BGR as OpenCV reads it) or 4 (BGRA)
  PixelDepth depth = PixelDepth::k8U;
  std::ptrdiff_t stride_bytes = 0;  // bytes from one row to the next

  bool empty() const noexcept { return data == nullptr || width <= 0 || height <= 0; }
  const std::uint8_t* row(int y) const noexcept {
    return static_cast<const std::uint8_t*>(data) + static_cast<std::ptrdiff_t>(y) * stride_bytes;
  }
};

struct Image {
  int width = 0;
  int height = 0;
  int channels = 1;
  PixelDepth depth = PixelDepth::k8U;
  std::vector<std::uint8_t> bytes;  // rows packed, no padding

  Image() = default;
  Image(int w, int h, int c, PixelDepth d)
      : width(w), height(h), channels(c), depth(d) {
    if (w < 0 || h < 0 || c <= 0) throw std::invalid_argument("Image: negative size or no channels");
    bytes.assign(static_cast<std::size_t>(w) * h * c * bytes_per_sample(d), 0);
  }
  std::ptrdiff_t stride_bytes() const noexcept {
    return static_cast<std::ptrdiff_t>(width) * channels * bytes_per_sample(depth);
  }
  ImageView view() const noexcept { return {bytes.data(), width, height, channels, depth, stride_bytes()}; }
  std::uint8_t* row(int y) noexcept { return bytes.data() + static_cast<std::ptrdiff_t>(y) * stride_bytes(); }
};

}  // namespace vlcloc
