// Fuzz target: the stripe decoder on raw pixel buffers of arbitrary size, depth,
// channel count and row padding (what a camera driver or numpy hands over).
// Input: 8 header bytes (width, height, channels, depth, padding, readout), then
// pixels, repeated cyclically to fill the buffer. Results must be finite; an
// unsupported channel count may be refused with std::invalid_argument.
#include "decoder_setup.hpp"
#include "fuzz_support.hpp"

#include <stdexcept>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vlcloc;
  if (size < 9) return 0;
  static const StripeDecoder rows(fuzz::decoder_camera(Readout::kRows), fuzz::decoder_map());
  static const StripeDecoder columns(fuzz::decoder_camera(Readout::kColumns), fuzz::decoder_map());
  // Up to 320 x 320: bounds the time per input; sizes the camera does not have are included.
  const int width = (data[0] | (data[1] << 8)) % 321;
  const int height = (data[2] | (data[3] << 8)) % 321;
  const int channels = data[4] % 5;  // 0 and 2 are not supported: must be refused cleanly
  const PixelDepth depth = (data[5] & 1) ? PixelDepth::k16U : PixelDepth::k8U;
  const int bps = bytes_per_sample(depth);
  const int padding = (data[6] % 4) * bps;  // rows padded, as cv::Mat and numpy views can be
  const StripeDecoder& dec = (data[7] & 1) ? columns : rows;
  const std::uint8_t* px = data + 8;
  const std::size_t npx = size - 8;

  const std::ptrdiff_t stride = static_cast<std::ptrdiff_t>(width) * channels * bps + padding;
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(stride) * static_cast<std::size_t>(height));
  for (std::size_t i = 0; i < buf.size(); ++i) buf[i] = px[i % npx];
  const ImageView v{buf.empty() ? nullptr : buf.data(), width, height, channels, depth, stride};
  try {
    const DecodeResult r = dec.decode(v);
    fuzz::check_decode(r, dec.map().lamps.size());
    fuzz::check_decode(dec.track(v, r), dec.map().lamps.size());
    const LineTimeEstimate lt = estimate_line_time_s(v, 1000.0, dec.camera().readout);
    fuzz::require(is_finite(lt.line_time_s) && is_finite(lt.period_lines) && is_finite(lt.periods_in_view),
                  "non-finite line-time estimate");
  } catch (const std::invalid_argument&) {
    fuzz::require(channels != 1 && channels != 3 && channels != 4, "invalid_argument for a supported image");
  }
  return 0;
}
