// Sensor stage of the renderer: src/render_sensor.hpp.
#include "render_sensor.hpp"

#include "splitmix64.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <type_traits>

namespace vlcloc::detail {
namespace {

// ---- Fast, seeded random numbers ---------------------------------------------------
// xoshiro256+ (Blackman & Vigna): 64 random bits in about a nanosecond, seeded
// from std::mt19937_64 so that the seed fully determines the stream.
class Xoshiro256 {
 public:
  explicit Xoshiro256(std::uint64_t seed) {
    std::mt19937_64 mt(seed);
    for (auto& s : s_) s = mt();
    if ((s_[0] | s_[1] | s_[2] | s_[3]) == 0) s_[0] = 1;
  }
  std::uint64_t operator()() noexcept {
    const std::uint64_t result = s_[0] + s_[3];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = (s_[3] << 45) | (s_[3] >> 19);
    return result;
  }

 private:
  std::array<std::uint64_t, 4> s_{};
};

// Inverse of the standard normal CDF, Acklam's rational approximation
// (relative error < 1.2e-9), used once to build the quantile table.
double inverse_normal_cdf(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01, -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  const double plow = 0.02425;
  if (p < plow) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  if (p > 1.0 - plow) return -inverse_normal_cdf(1.0 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

// Standard normal deviates from 12 random bits each: the 4096 quantiles
// Phi^-1((i + 0.5) / 4096). Tails stop at 3.5 sigma, far below what 8-/16-bit
// quantisation of sensor noise can show. Built once, immutable (thread-safe).
constexpr int kNormalBits = 12;
const std::array<float, 1 << kNormalBits>& normal_table() {
  static const auto table = [] {
    std::array<float, 1 << kNormalBits> t{};
    for (std::size_t i = 0; i < t.size(); ++i)
      t[i] = static_cast<float>(inverse_normal_cdf((static_cast<double>(i) + 0.5) / t.size()));
    return t;
  }();
  return table;
}

class NormalStream {
 public:
  explicit NormalStream(std::uint64_t seed) : rng_(seed), table_(normal_table()) {}
  float operator()() noexcept {
    if (left_ == 0) {
      bits_ = rng_();
      left_ = 64 / kNormalBits;
    }
    const float z = table_[bits_ & ((1u << kNormalBits) - 1)];
    bits_ >>= kNormalBits;
    --left_;
    return z;
  }

 private:
  Xoshiro256 rng_;
  const std::array<float, 1 << kNormalBits>& table_;
  std::uint64_t bits_ = 0;
  int left_ = 0;
};

// Stored value (fraction of full scale) of linear signal s: clip, then the tone curve.
double stored_value(double s, double gain, double gamma) {
  const double v = std::clamp(gain * s, 0.0, 1.0);
  return gamma == 1.0 ? v : std::pow(v, 1.0 / gamma);
}

// Vignetting of the whole frame: V(p) = (1 + a q^2)^-2 (lamp_optics.hpp) as
// 1 / (1 + a_px (dx^2 + dy^2))^2 with a_px = a / (farthest corner distance)^2.
struct Vignetting {
  double a_px = 0.0, cx = 0.0, cy = 0.0;
  Vignetting(const Camera& cam, const CameraResponse& r) : cx(cam.K(0, 2)), cy(cam.K(1, 2)) {
    if (!(r.vignetting_loss > 0.0)) return;
    double d2 = 0.0;
    for (const double x : {-0.5, cam.width - 0.5})
      for (const double y : {-0.5, cam.height - 0.5}) d2 = std::max(d2, (x - cx) * (x - cx) + (y - cy) * (y - cy));
    a_px = (1.0 / std::sqrt(1.0 - std::min(r.vignetting_loss, 0.999)) - 1.0) / d2;
  }
  float at(int x, int y) const noexcept {
    const double s = 1.0 + a_px * ((x - cx) * (x - cx) + (y - cy) * (y - cy));
    return static_cast<float>(1.0 / (s * s));
  }
};

// The sensor stage with a CameraResponse that is not the identity: per pixel and
// channel s_c = V(p) (ambient * ambient_colour_c + light * lamp_colour_c), then
// gain * s_c + n_c (n_c independent per channel), clipping, the tone curve (a
// 16-bit table), quantisation.
template <typename T>
void emit_with_response(Image& out, const std::vector<std::vector<float>>& light, const Camera& cam,
                        const RenderOptions& o, std::uint64_t seed) {
  const int W = cam.width, H = cam.height, C = o.channels;
  const float full = o.bit_depth == 8 ? 255.0f : 65535.0f;
  const Vignetting vig(cam, o.response);
  const bool shot = o.full_well_electrons > 0.0;
  const bool noisy = shot || o.read_noise > 0.0;
  const float gain = static_cast<float>(o.gain);
  const float inv_fw = shot ? static_cast<float>(1.0 / o.full_well_electrons) : 0.0f;
  const float read2 = static_cast<float>(o.read_noise * o.read_noise);
  float lamp_c[3] = {1.0f, 1.0f, 1.0f}, amb_c[3] = {1.0f, 1.0f, 1.0f};
  if (C == 3)
    for (int c = 0; c < 3; ++c) {
      lamp_c[c] = static_cast<float>(o.response.lamp_colour_bgr[c]);
      amb_c[c] = static_cast<float>(o.response.ambient_colour_bgr[c]);
    }
  constexpr int kLut = 1 << 16;
  std::vector<T> tone(kLut);
  for (int i = 0; i < kLut; ++i) {
    const double v = static_cast<double>(i) / (kLut - 1);
    tone[static_cast<std::size_t>(i)] =
        static_cast<T>((o.response.gamma == 1.0 ? v : std::pow(v, 1.0 / o.response.gamma)) * full + 0.5);
  }
  NormalStream normal(splitmix64(seed));
  const float ambient = static_cast<float>(o.ambient);
  for (int y = 0; y < H; ++y) {
    T* row = reinterpret_cast<T*>(out.row(y));
    const auto& lrow = light[static_cast<std::size_t>(y)];
    for (int x = 0; x < W; ++x) {
      const float V = vig.at(x, y);
      const float l = lrow.empty() ? 0.0f : lrow[static_cast<std::size_t>(x)];
      for (int c = 0; c < C; ++c) {
        const float s = V * (ambient * amb_c[c] + l * lamp_c[c]);
        float v = gain * s;
        if (noisy) v += std::sqrt(gain * gain * std::max(s, 0.0f) * inv_fw + read2) * normal();
        const float u = std::min(std::max(v, 0.0f), 1.0f);
        const T q = tone[static_cast<std::size_t>(u * (kLut - 1) + 0.5f)];
        std::memcpy(row + static_cast<std::size_t>(x) * C + c, &q, sizeof(T));
      }
    }
  }
}

}  // namespace

std::pair<int, int> lit_line_range(const std::vector<float>& light, const Box& box, double brightness,
                                   const Camera& cam, const RenderOptions& o) {
  const bool rows = cam.readout == Readout::kRows;
  const Vignetting vig(cam, o.response);
  const bool colour = o.channels == 3;
  const double lamp_c = colour ? o.response.lamp_colour_bgr[1] : 1.0;
  const double amb = o.ambient * (colour ? o.response.ambient_colour_bgr[1] : 1.0);
  int first = -1, last = -1;
  for (int y = std::max(0, box.y0); y <= std::min(cam.height - 1, box.y1); ++y)
    for (int x = std::max(0, box.x0); x <= std::min(cam.width - 1, box.x1); ++x) {
      const float l = light[static_cast<std::size_t>(y - box.y0) * box.w() + (x - box.x0)];
      if (!(l > 0.0f)) continue;
      const double V = vig.at(x, y);
      const double rise = stored_value(V * (amb + lamp_c * brightness * l), o.gain, o.response.gamma) -
                          stored_value(V * amb, o.gain, o.response.gamma);
      if (rise < LampTruth::kLitRise) continue;
      const int line = rows ? y : x;
      first = first < 0 ? line : std::min(first, line);
      last = std::max(last, line);
    }
  return {first, last};
}

Image expose_sensor(const std::vector<std::vector<float>>& light, const Camera& cam, const RenderOptions& o,
                    std::uint64_t seed) {
  const PixelDepth depth = o.bit_depth == 8 ? PixelDepth::k8U : PixelDepth::k16U;
  Image image(cam.width, cam.height, o.channels, depth);
  const int W = cam.width, H = cam.height;
  const float full = o.bit_depth == 8 ? 255.0f : 65535.0f;
  const bool shot = o.full_well_electrons > 0.0;
  const bool noisy = shot || o.read_noise > 0.0;
  const float gain = static_cast<float>(o.gain), ambient = static_cast<float>(o.ambient);
  const float inv_fw = shot ? static_cast<float>(1.0 / o.full_well_electrons) : 0.0f;
  const float read2 = static_cast<float>(o.read_noise * o.read_noise);
  // Variance (fraction of full scale squared) of gain * (s + shot) + read at signal s.
  const auto sigma_at = [&](float s) { return std::sqrt(gain * gain * std::max(s, 0.0f) * inv_fw + read2); };
  const float sigma_ambient = sigma_at(ambient);
  NormalStream normal(splitmix64(seed));
  const int C = o.channels;
  // One loop per (sample type, noise) combination, so the pixel loop has no branches
  // on them.
  const auto emit = [&](auto sample, auto with_noise) {
    using T = decltype(sample);
    constexpr bool kNoisy = decltype(with_noise)::value;
    const auto quantise = [full](float v) { return static_cast<T>(std::min(std::max(v, 0.0f), 1.0f) * full + 0.5f); };
    const float base = gain * ambient;
    for (int y = 0; y < H; ++y) {
      std::uint8_t* row = image.row(y);
      const auto put = [row, C](int x, T q) {
        for (int c = 0; c < C; ++c) std::memcpy(row + sizeof(T) * (static_cast<std::size_t>(x) * C + c), &q, sizeof(T));
      };
      const auto& lrow = light[static_cast<std::size_t>(y)];
      if (lrow.empty()) {  // ambient only
        if constexpr (kNoisy) {
          for (int x = 0; x < W; ++x) put(x, quantise(base + sigma_ambient * normal()));
        } else {
          const T q = quantise(base);
          for (int x = 0; x < W; ++x) put(x, q);
        }
        continue;
      }
      for (int x = 0; x < W; ++x) {
        const float l = lrow[static_cast<std::size_t>(x)];
        float v = gain * (ambient + l);
        if constexpr (kNoisy) v += (l == 0.0f ? sigma_ambient : sigma_at(ambient + l)) * normal();
        put(x, quantise(v));
      }
    }
  };
  // 16-bit samples are stored in native byte order (write_png handles it).
  if (!o.response.is_identity()) {
    if (depth == PixelDepth::k8U)
      emit_with_response<std::uint8_t>(image, light, cam, o, seed);
    else
      emit_with_response<std::uint16_t>(image, light, cam, o, seed);
  } else if (depth == PixelDepth::k8U) {
    if (noisy)
      emit(std::uint8_t{}, std::true_type{});
    else
      emit(std::uint8_t{}, std::false_type{});
  } else {
    if (noisy)
      emit(std::uint16_t{}, std::true_type{});
    else
      emit(std::uint16_t{}, std::false_type{});
  }
  return image;
}

}  // namespace vlcloc::detail
