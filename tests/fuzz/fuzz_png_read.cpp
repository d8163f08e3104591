// Fuzz target: vlcloc's own PNG reader (src/png_read.cpp) on arbitrary bytes,
// differentially: whatever it decodes must be what OpenCV's libpng decodes, pixel
// for pixel; what it refuses OpenCV gets (and may decode or refuse itself).
#include "../../src/png_read.hpp"
#include "fuzz_support.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vlcloc;
  const std::optional<Image> img = detail::decode_png_fast(data, size);
  if (!img) return 0;
  fuzz::require(img->width > 0 && img->height > 0 && (img->channels == 1 || img->channels == 3 || img->channels == 4),
                "decoded image of an impossible shape");
  fuzz::require(img->bytes.size() == static_cast<std::size_t>(img->stride_bytes()) * img->height, "buffer size");
  cv::Mat ref;
  try {
    ref = cv::imdecode(cv::Mat(1, static_cast<int>(size), CV_8U, const_cast<std::uint8_t*>(data)), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
  }
  fuzz::require(!ref.empty(), "decoded a PNG that libpng refuses");
  fuzz::require(ref.cols == img->width && ref.rows == img->height && ref.channels() == img->channels &&
                    ref.elemSize1() == static_cast<std::size_t>(bytes_per_sample(img->depth)),
                "shape differs from libpng's");
  const std::size_t row = static_cast<std::size_t>(img->stride_bytes());
  for (int y = 0; y < img->height; ++y)
    fuzz::require(std::memcmp(ref.ptr(y), img->bytes.data() + row * static_cast<std::size_t>(y), row) == 0,
                  "pixels differ from libpng's");
  return 0;
}
