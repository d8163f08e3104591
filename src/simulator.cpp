// Rolling-shutter renderer (include/vlcloc/simulator.hpp, docs/simulator.md).
#include <vlcloc/simulator.hpp>

#include "lamp_optics_raster.hpp"
#include "splitmix64.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

namespace vlcloc {
namespace {

// ---- Square-wave integral --------------------------------------------------------
// Cumulative on-time of a unit-period wave that is on in [n, n + duty):
// F(x) = floor(x) * duty + min(frac(x), duty).
double pwm_cumulative(double x, double duty) noexcept {
  const double n = std::floor(x);
  return n * duty + std::min(x - n, duty);
}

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
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01,  -1.328068155288572e+01};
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

using detail::splitmix64;

// ---- Geometry helpers ----------------------------------------------------------------
// Largest squared normalised radius the renderer trusts the distortion model at:
// 1.5 x the ideal image corner's, and below the first radius where the radial
// map r -> r * radial(r) stops increasing (beyond it the polynomial folds back).
double valid_radius2(const Camera& cam) {
  double r2max = 0.0;
  for (const auto& c : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(cam.width - 0.5, -0.5),
                        Eigen::Vector2d(-0.5, cam.height - 0.5),
                        Eigen::Vector2d(cam.width - 0.5, cam.height - 0.5)})
    r2max = std::max(r2max, pixel_to_normalized(cam.K, c).squaredNorm());
  const double limit = 2.25 * r2max;
  if (!cam.has_distortion()) return std::numeric_limits<double>::infinity();
  const auto& d = cam.distortion;
  double prev = 0.0;
  const int steps = 400;
  for (int i = 1; i <= steps; ++i) {
    const double r = std::sqrt(limit) * i / steps, r2 = r * r, r4 = r2 * r2, r6 = r4 * r2;
    const double radial =
        (1.0 + d[0] * r2 + d[1] * r4 + d[4] * r6) / (1.0 + d[5] * r2 + d[6] * r4 + d[7] * r6);
    const double rd = r * radial;
    if (!(rd > prev)) return std::pow(std::sqrt(limit) * (i - 1) / steps, 2);
    prev = rd;
  }
  return limit;
}

struct Box {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // inclusive pixel range
  int w() const noexcept { return x1 - x0 + 1; }
  int h() const noexcept { return y1 - y0 + 1; }
  bool empty() const noexcept { return x1 < x0 || y1 < y0; }
};

// Maps distorted pixels of a box's corner grid to ideal (undistorted) pixels.
// Corner (i, j) is the pixel-grid point (x0 - 0.5 + i, y0 - 0.5 + j).
class UndistortedGrid {
 public:
  UndistortedGrid(const Camera& cam, const Box& b) : w_(b.w() + 1), h_(b.h() + 1) {
    pts_.resize(static_cast<std::size_t>(w_) * h_);
    if (!cam.has_distortion()) {
      for (int j = 0; j < h_; ++j)
        for (int i = 0; i < w_; ++i) at(i, j) = Eigen::Vector2d(b.x0 - 0.5 + i, b.y0 - 0.5 + j);
      return;
    }
    // Newton on distort(x) = target in normalised coordinates (camera.hpp), warm-
    // started from the neighbouring corner: 1-2 steps. Where it does not converge
    // (far outside the distortion's valid field) from there nor from the target
    // itself, the corner keeps the warm start.
    const Eigen::Matrix3d& K = cam.K;
    Eigen::Vector2d x_row = pixel_to_normalized(K, Eigen::Vector2d(b.x0 - 0.5, b.y0 - 0.5));
    for (int j = 0; j < h_; ++j) {
      Eigen::Vector2d x = x_row;
      for (int i = 0; i < w_; ++i) {
        const Eigen::Vector2d target =
            pixel_to_normalized(K, Eigen::Vector2d(b.x0 - 0.5 + i, b.y0 - 0.5 + j));
        if (i == 0 && j == 0) x = target;
        if (const auto u = detail::undistort_normalized(cam.distortion, target, x))
          x = *u;
        else if (const auto v = detail::undistort_normalized(cam.distortion, target, target))
          x = *v;
        if (i == 0) x_row = x;
        at(i, j) = normalized_to_pixel(K, x);
      }
    }
  }
  Eigen::Vector2d& at(int i, int j) { return pts_[static_cast<std::size_t>(j) * w_ + i]; }
  const Eigen::Vector2d& at(int i, int j) const { return pts_[static_cast<std::size_t>(j) * w_ + i]; }

 private:
  int w_, h_;
  std::vector<Eigen::Vector2d> pts_;
};

// Coverage of each pixel of `box` by a shape given by a signed function of the
// ideal pixel (negative inside). Pixels whose four corners agree are 0 or 1; the
// others (and all, when `always_supersample`) get ss x ss samples placed by
// bilinear interpolation of the corners' ideal positions (the distortion map is
// smooth at the scale of a pixel).
template <typename Inside>
std::vector<float> coverage(const Camera& cam, const Box& box, Inside inside, int ss,
                            bool always_supersample) {
  const UndistortedGrid grid(cam, box);
  const int gw = box.w() + 1, gh = box.h() + 1;
  std::vector<signed char> sign(static_cast<std::size_t>(gw) * gh);
  for (int j = 0; j < gh; ++j)
    for (int i = 0; i < gw; ++i) sign[static_cast<std::size_t>(j) * gw + i] = inside(grid.at(i, j)) < 0.0 ? 1 : 0;
  std::vector<float> cov(static_cast<std::size_t>(box.w()) * box.h(), 0.0f);
  const double inv_ss = 1.0 / ss, inv_n = 1.0 / (ss * ss);
  for (int j = 0; j < box.h(); ++j) {
    for (int i = 0; i < box.w(); ++i) {
      const int s = sign[static_cast<std::size_t>(j) * gw + i] + sign[static_cast<std::size_t>(j) * gw + i + 1] +
                    sign[static_cast<std::size_t>(j + 1) * gw + i] +
                    sign[static_cast<std::size_t>(j + 1) * gw + i + 1];
      float& c = cov[static_cast<std::size_t>(j) * box.w() + i];
      if (!always_supersample && (s == 0 || s == 4)) {
        c = s == 4 ? 1.0f : 0.0f;
        continue;
      }
      const Eigen::Vector2d& p00 = grid.at(i, j);
      const Eigen::Vector2d& p10 = grid.at(i + 1, j);
      const Eigen::Vector2d& p01 = grid.at(i, j + 1);
      const Eigen::Vector2d& p11 = grid.at(i + 1, j + 1);
      int n_in = 0;
      for (int sy = 0; sy < ss; ++sy) {
        const double fy = (sy + 0.5) * inv_ss;
        const Eigen::Vector2d a = p00 + fy * (p01 - p00), b = p10 + fy * (p11 - p10);
        for (int sx = 0; sx < ss; ++sx) {
          const double fx = (sx + 0.5) * inv_ss;
          if (inside(a + fx * (b - a)) < 0.0) ++n_in;
        }
      }
      c = static_cast<float>(n_in * inv_n);
    }
  }
  return cov;
}

// coverage() for a shape that changes from line to line (a moving camera's rolling
// shutter): inside(p, line) with `line` the readout line of the pixel (its row, or
// its column with rows == false). A pixel is decided by its four corners tested
// against its own line's shape, then supersampled as in coverage().
template <typename InsideAtLine>
std::vector<float> coverage_per_line(const Camera& cam, const Box& box, InsideAtLine inside, int ss,
                                     bool always_supersample, bool rows) {
  const UndistortedGrid grid(cam, box);
  std::vector<float> cov(static_cast<std::size_t>(box.w()) * box.h(), 0.0f);
  const double inv_ss = 1.0 / ss, inv_n = 1.0 / (ss * ss);
  for (int j = 0; j < box.h(); ++j) {
    for (int i = 0; i < box.w(); ++i) {
      const int line = rows ? box.y0 + j : box.x0 + i;
      const Eigen::Vector2d& p00 = grid.at(i, j);
      const Eigen::Vector2d& p10 = grid.at(i + 1, j);
      const Eigen::Vector2d& p01 = grid.at(i, j + 1);
      const Eigen::Vector2d& p11 = grid.at(i + 1, j + 1);
      const int s = (inside(p00, line) < 0.0) + (inside(p10, line) < 0.0) + (inside(p01, line) < 0.0) +
                    (inside(p11, line) < 0.0);
      float& c = cov[static_cast<std::size_t>(j) * box.w() + i];
      if (!always_supersample && (s == 0 || s == 4)) {
        c = s == 4 ? 1.0f : 0.0f;
        continue;
      }
      int n_in = 0;
      for (int sy = 0; sy < ss; ++sy) {
        const double fy = (sy + 0.5) * inv_ss;
        const Eigen::Vector2d a = p00 + fy * (p01 - p00), b = p10 + fy * (p11 - p10);
        for (int sx = 0; sx < ss; ++sx) {
          const double fx = (sx + 0.5) * inv_ss;
          if (inside(a + fx * (b - a), line) < 0.0) ++n_in;
        }
      }
      c = static_cast<float>(n_in * inv_n);
    }
  }
  return cov;
}

// Separable Gaussian blur of a w x h buffer, zero outside (the caller's box holds
// all the light plus a 4 sigma margin, so zero padding is exact).
void gaussian_blur(std::vector<float>& buf, int w, int h, double sigma) {
  if (!(sigma > 0.0)) return;
  const int r = static_cast<int>(std::ceil(4.0 * sigma));
  std::vector<float> k(2 * r + 1);
  double sum = 0.0;
  for (int i = -r; i <= r; ++i) sum += k[i + r] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
  for (auto& v : k) v = static_cast<float>(v / sum);
  std::vector<float> tmp(buf.size(), 0.0f);
  for (int y = 0; y < h; ++y) {
    const float* src = &buf[static_cast<std::size_t>(y) * w];
    float* dst = &tmp[static_cast<std::size_t>(y) * w];
    for (int x = 0; x < w; ++x) {
      const float v = src[x];
      if (v == 0.0f) continue;
      const int a = std::max(0, x - r), b = std::min(w - 1, x + r);
      for (int xx = a; xx <= b; ++xx) dst[xx] += v * k[xx - x + r];
    }
  }
  std::fill(buf.begin(), buf.end(), 0.0f);
  for (int y = 0; y < h; ++y) {
    const float* src = &tmp[static_cast<std::size_t>(y) * w];
    const int a = std::max(0, y - r), b = std::min(h - 1, y + r);
    for (int yy = a; yy <= b; ++yy) {
      const float kk = k[yy - y + r];
      float* dst = &buf[static_cast<std::size_t>(yy) * w];
      for (int x = 0; x < w; ++x) dst[x] += kk * src[x];
    }
  }
}

// Least-squares conic through points (SVD of the design matrix in coordinates
// centred and scaled for conditioning), as an ellipse.
std::optional<Ellipse> fit_ellipse(const std::vector<Eigen::Vector2d>& pts) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  double scale = 0.0;
  for (const auto& p : pts) scale += (p - mean).norm();
  scale = scale > 0.0 ? pts.size() / scale : 1.0;
  Eigen::MatrixXd A(pts.size(), 6);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d q = (pts[i] - mean) * scale;
    A.row(static_cast<Eigen::Index>(i)) << q.x() * q.x(), q.x() * q.y(), q.y() * q.y(), q.x(), q.y(), 1.0;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinV);
  const Eigen::Matrix<double, 6, 1> c = svd.matrixV().col(5);
  Eigen::Matrix3d Cn;
  Cn << c[0], c[1] / 2, c[3] / 2, c[1] / 2, c[2], c[4] / 2, c[3] / 2, c[4] / 2, c[5];
  // Back to pixels: q = S (p - mean), so C = T^T Cn T with T = [S, -S mean; 0 1].
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  T(0, 0) = T(1, 1) = scale;
  T.block<2, 1>(0, 2) = -scale * mean;
  const auto conic = normalize_conic(T.transpose() * Cn * T);
  if (!conic) return std::nullopt;
  return ellipse_from_conic(*conic);
}

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("render_frame: " + what);
}

// One light source to rasterise: its box (in pixels, may extend past the image by
// the blur margin), a signed inside function, its per-line modulation.
struct SourceRaster {
  Box box;
  std::vector<float> light;  // box-sized, brightness * coverage * modulation
};

Box clip_box(double umin, double vmin, double umax, double vmax, int margin, const Camera& cam) {
  Box b;
  b.x0 = std::max(static_cast<int>(std::floor(umin)) - margin, -margin);
  b.y0 = std::max(static_cast<int>(std::floor(vmin)) - margin, -margin);
  b.x1 = std::min(static_cast<int>(std::ceil(umax)) + margin, cam.width - 1 + margin);
  b.y1 = std::min(static_cast<int>(std::ceil(vmax)) + margin, cam.height - 1 + margin);
  return b;
}

// ---- Real optics (lamp_optics.hpp) ---------------------------------------------------
void check_optics(const RenderOptions& o) {
  const LampRadiance& r = o.radiance;
  check(is_finite(r.centre_gain) && r.centre_gain >= 0.0, "radiance.centre_gain must be >= 0");
  check(is_finite(r.centre_width) && r.centre_width > 0.0, "radiance.centre_width must be > 0");
  check(is_finite(r.ring_gain) && r.ring_gain >= 0.0, "radiance.ring_gain must be >= 0");
  check(is_finite(r.ring_radius) && r.ring_radius > 0.0 && r.ring_radius <= 1.0, "radiance.ring_radius must be in (0, 1]");
  check(is_finite(r.ring_width) && r.ring_width > 0.0, "radiance.ring_width must be > 0");
  check(is_finite(r.edge_level) && r.edge_level >= 0.0 && r.edge_level <= 1.0, "radiance.edge_level must be in [0, 1]");
  check(is_finite(r.unevenness) && r.unevenness >= 0.0 && r.unevenness < 1.0, "radiance.unevenness must be in [0, 1)");
  const GlarePsf& g = o.glare;
  check(is_finite(g.halo_fraction) && g.halo_fraction >= 0.0 && g.halo_fraction < 1.0,
        "glare.halo_fraction must be in [0, 1)");
  check(is_finite(g.halo_width_px) && g.halo_width_px > 0.0 && g.halo_width_px <= 200.0,
        "glare.halo_width_px must be in (0, 200]");
  check(is_finite(g.halo_beta) && g.halo_beta > 1.0 && g.halo_beta <= 10.0, "glare.halo_beta must be in (1, 10]");
  const CameraResponse& c = o.response;
  check(is_finite(c.vignetting_loss) && c.vignetting_loss >= 0.0 && c.vignetting_loss < 1.0,
        "response.vignetting_loss must be in [0, 1)");
  check(is_finite(c.gamma) && c.gamma >= 1.0 && c.gamma <= 4.0, "response.gamma must be in [1, 4]");
  check(is_finite(c.lamp_colour_bgr) && c.lamp_colour_bgr.minCoeff() >= 0.0, "response.lamp_colour_bgr must be >= 0");
  check(is_finite(c.ambient_colour_bgr) && c.ambient_colour_bgr.minCoeff() >= 0.0,
        "response.ambient_colour_bgr must be >= 0");
}

// Angle of lamp i's unevenness: its own stream of (phase_seed, index), apart from
// the PWM phase's, so that turning the unevenness on changes no phase.
double radiance_angle(std::uint64_t phase_seed, std::size_t i) {
  std::mt19937_64 rng(splitmix64(phase_seed ^ splitmix64(i + 1) ^ 0x6C616D7052616469ull));
  return std::uniform_real_distribution<double>(-kPi, kPi)(rng);
}

// Multiplies each pixel's coverage by the lamp's radiance at the point of the
// lamp's plane the pixel centre sees: (u, v, 1) ~ lamp_from_pixel * (x, y, 1) in
// lamp radii, x the ideal (undistorted) pixel centre, the mean of its corners'.
void weight_by_radiance(std::vector<float>& cov, const Camera& cam, const Box& box, const Eigen::Matrix3d& lamp_from_pixel,
                        const LampRadiance& radiance, double angle_rad) {
  const UndistortedGrid grid(cam, box);
  for (int j = 0; j < box.h(); ++j)
    for (int i = 0; i < box.w(); ++i) {
      float& c = cov[static_cast<std::size_t>(j) * box.w() + i];
      if (c == 0.0f) continue;
      const Eigen::Vector2d p = 0.25 * (grid.at(i, j) + grid.at(i + 1, j) + grid.at(i, j + 1) + grid.at(i + 1, j + 1));
      const Eigen::Vector3d q = lamp_from_pixel * Eigen::Vector3d(p.x(), p.y(), 1.0);
      if (!(q.z() != 0.0)) continue;
      const double u = q.x() / q.z(), v = q.y() / q.z();
      c *= static_cast<float>(lamp_radiance(radiance, std::hypot(u, v), std::atan2(v, u) - angle_rad));
    }
}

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

// The lines (in-frame, clipped to the image) on which a source's full-on light
// (box buffer `light` times `brightness`) lifts the stored value of some pixel by
// >= LampTruth::kLitRise above the ambient (green channel in colour).
std::pair<int, int> lit_line_range(const std::vector<float>& light, const Box& box, double brightness, const Camera& cam,
                                   const RenderOptions& o) {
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

// The pose of a moving camera at readout line `line` (continuous), checked finite.
Pose pose_at_line(const PoseAtReadoutTime& motion, const Camera& cam, double line) {
  const Pose p = motion(line * cam.line_time_s);
  check(is_finite(p.R) && is_finite(p.t), "pose at readout time " + std::to_string(line * cam.line_time_s) +
                                              " s has NaN/Inf entries");
  return p;
}

// The readout line at which a moving camera sees the map point X: the fixed point of
// line = line_of(project(pose(line), X)), by iteration from line 0. It contracts when
// the image moves by much less than a line per line time (2 deg of turn per line
// time), i.e. for any camera a person or a robot carries. nullopt when X is not in
// front of the camera at some step.
std::optional<double> line_seeing(const PoseAtReadoutTime& motion, const Camera& cam, const Eigen::Vector3d& X,
                                  double r2_valid) {
  double line = 0.0;
  for (int it = 0; it < 6; ++it) {
    const Eigen::Vector3d Xc = pose_at_line(motion, cam, line).to_camera(X);
    if (!(Xc.z() > 1e-6) || (Xc.head<2>() / Xc.z()).squaredNorm() > r2_valid) return std::nullopt;
    const auto px = project(cam, Xc);
    if (!px) return std::nullopt;
    const double next = cam.readout == Readout::kRows ? px->y() : px->x();
    if (std::abs(next - line) < 1e-6) return next;
    line = next;
  }
  return line;
}

}  // namespace

double pwm_on_fraction(double c0, double width_cycles, double duty) noexcept {
  if (!is_finite(c0) || !is_finite(width_cycles) || !is_finite(duty)) return 0.0;
  duty = std::clamp(duty, 0.0, 1.0);
  const double a = c0 - std::floor(c0);  // the wave has period 1: shift for precision
  if (!(width_cycles > 0.0)) return a < duty ? 1.0 : 0.0;
  const double f = (pwm_cumulative(a + width_cycles, duty) - pwm_cumulative(a, duty)) / width_cycles;
  return std::clamp(f, 0.0, 1.0);
}

// The renderer of render_frame and render_frame_moving: `motion` null draws every line
// from map_from_cam, otherwise line k from (*motion)(k * line_time_s) (map_from_cam is
// then its pose at line 0).
static RenderedFrame render_frame_impl(const Camera& cam, const LedMap& leds, const Pose& map_from_cam,
                                       const PoseAtReadoutTime* motion, double frame_time_s, const RenderOptions& o,
                                       std::uint64_t seed) {
  // ---- Validate -------------------------------------------------------------------
  if (const auto e = validate(cam)) throw std::invalid_argument("render_frame: camera: " + std::string(*e));
  check(is_finite(map_from_cam.R) && is_finite(map_from_cam.t), "pose has NaN/Inf entries");
  check(is_finite(frame_time_s), "frame_time_s is not finite");
  check(o.bit_depth == 8 || o.bit_depth == 16, "bit_depth must be 8 or 16");
  check(o.channels == 1 || o.channels == 3, "channels must be 1 or 3");
  check(o.supersample >= 1 && o.supersample <= 32, "supersample must be in [1, 32]");
  check(is_finite(o.exposure_s) && o.exposure_s >= 0.0, "exposure_s must be >= 0");
  check(is_finite(o.lamp_brightness) && o.lamp_brightness >= 0.0, "lamp_brightness must be >= 0");
  check(is_finite(o.ambient) && o.ambient >= 0.0, "ambient must be >= 0");
  check(is_finite(o.blur_sigma_px) && o.blur_sigma_px >= 0.0 && o.blur_sigma_px <= 50.0,
        "blur_sigma_px must be in [0, 50]");
  check(is_finite(o.isp_blur_sigma_px) && o.isp_blur_sigma_px >= 0.0 && o.isp_blur_sigma_px <= 50.0,
        "isp_blur_sigma_px must be in [0, 50]");
  check(is_finite(o.read_noise) && o.read_noise >= 0.0, "read_noise must be >= 0");
  check(is_finite(o.full_well_electrons) && o.full_well_electrons >= 0.0, "full_well_electrons must be >= 0");
  check(is_finite(o.gain) && o.gain >= 0.0, "gain must be >= 0");
  check_optics(o);
  check(is_finite(leds.map_north_rad), "map_north is not finite");
  for (std::size_t i = 0; i < leds.lamps.size(); ++i) {
    const Lamp& l = leds.lamps[i];
    const std::string where = "leds[" + std::to_string(i) + "]: ";
    check(is_finite(l.position), where + "position is not finite");
    check(is_finite(l.radius) && l.radius > 0.0, where + "radius must be > 0");
    check(is_finite(l.frequency_hz) && l.frequency_hz > 0.0, where + "frequency_hz must be > 0");
    check(is_finite(l.duty_cycle) && l.duty_cycle >= 0.0 && l.duty_cycle <= 1.0,
          where + "duty_cycle must be in [0, 1]");
  }
  for (std::size_t i = 0; i < o.distractors.size(); ++i) {
    const Distractor& d = o.distractors[i];
    const std::string where = "distractors[" + std::to_string(i) + "]: ";
    check(is_finite(d.position) && is_finite(d.size_m) && is_finite(d.yaw_rad), where + "not finite");
    check(is_finite(d.brightness) && d.brightness >= 0.0, where + "brightness must be >= 0");
    check(is_finite(d.blur_sigma_px) && d.blur_sigma_px >= 0.0 && d.blur_sigma_px <= 50.0,
          where + "blur_sigma_px must be in [0, 50]");
    if (d.kind == Distractor::Kind::kWindow)
      check(d.size_m.x() > 0.0 && d.size_m.y() > 0.0, where + "size_m must be > 0");
    else
      check(is_finite(d.radius_m) && d.radius_m > 0.0, where + "radius_m must be > 0");
    if (d.kind == Distractor::Kind::kReflection)
      check(d.source_lamp < leds.lamps.size(), where + "source_lamp is not a lamp of the map");
  }

  const int W = cam.width, H = cam.height;
  const double exposure = o.exposure_s > 0.0 ? o.exposure_s : cam.exposure_s > 0.0 ? cam.exposure_s : 100e-6;
  const bool rows = cam.readout == Readout::kRows;
  const double r2_valid = valid_radius2(cam);
  const int ss = o.supersample;
  const int glare_margin = glare_halo_radius_px(o.glare);  // the halo's reach (0 when off)

  // Per-lamp PWM phase at line 0: f * t0 + a free-running offset from (phase_seed, index).
  std::vector<double> phase(leds.lamps.size());
  for (std::size_t i = 0; i < leds.lamps.size(); ++i) {
    std::mt19937_64 rng(splitmix64(o.phase_seed ^ splitmix64(i + 1)));
    const double offset = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    // Reduce f * t0 modulo 1 in two parts to keep precision for long recordings.
    const double f = leds.lamps[i].frequency_hz;
    const double whole = std::floor(frame_time_s);
    const double c = std::fmod(f * whole, 1.0) + f * (frame_time_s - whole) + offset;
    phase[i] = c - std::floor(c);
  }
  // Modulation of a source on lines [l0, l1]: exact exposure integral of its PWM.
  const auto line_modulation = [&](std::size_t lamp, int l0, int l1) {
    const Lamp& L = leds.lamps[lamp];
    std::vector<float> m(static_cast<std::size_t>(l1 - l0 + 1));
    for (int k = l0; k <= l1; ++k) {
      const double c0 = phase[lamp] + L.frequency_hz * cam.line_time_s * k;
      m[static_cast<std::size_t>(k - l0)] =
          static_cast<float>(pwm_on_fraction(c0, L.frequency_hz * exposure, L.duty_cycle));
    }
    return m;
  };

  // The light of all sources, one lazily allocated row per image row that any
  // source touches (most of a frame is ambient only).
  std::vector<std::vector<float>> light(static_cast<std::size_t>(H));
  // Adds a source's box buffer, already blurred by the optics and modulated by the
  // rolling shutter, into the frame, after the post-readout (ISP) blur.
  const auto add_source = [&](SourceRaster&& s) {
    gaussian_blur(s.light, s.box.w(), s.box.h(), o.isp_blur_sigma_px);
    for (int y = std::max(0, s.box.y0); y <= std::min(H - 1, s.box.y1); ++y) {
      const float* src = &s.light[static_cast<std::size_t>(y - s.box.y0) * s.box.w()];
      auto& row = light[static_cast<std::size_t>(y)];
      if (row.empty()) row.assign(static_cast<std::size_t>(W), 0.0f);
      for (int x = std::max(0, s.box.x0); x <= std::min(W - 1, s.box.x1); ++x) row[x] += src[x - s.box.x0];
    }
  };

  // Rasterises a horizontal disk; fills truth when asked. Returns whether it was drawn.
  struct DiskGeometry {
    bool in_front = false, visible = false, on_border = false;
    ImageConic conic;
    Ellipse ellipse;
    Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
    Box box;
    bool small = false;
    // Moving camera: the disk's conic on each line of the box (ideal pixels), from
    // line_conics_first on; line_conic_ok false where the line's pose has no conic.
    int line_conics_first = 0;
    std::vector<Eigen::Matrix3d> line_conics;
    std::vector<char> line_conic_ok;
  };
  // A moving camera's disk: the truth from the pose at the line of the centre's image,
  // the box from every rim point seen at its own line, a conic per line of the box.
  const auto moving_disk_geometry = [&](const Eigen::Vector3d& centre, double radius, double sigma) {
    DiskGeometry g;
    const auto line_c = line_seeing(*motion, cam, centre, r2_valid);
    if (!line_c) return g;
    const Pose pose_c = pose_at_line(*motion, cam, *line_c);
    const auto C = disk_image_conic(cam.K, pose_c, centre, radius);
    if (!C) return g;
    g.conic = *C;
    constexpr int kRim = 360;
    std::vector<Eigen::Vector2d> rim, rim_c;
    rim.reserve(kRim);
    rim_c.reserve(kRim);
    double umin = 1e300, vmin = 1e300, umax = -1e300, vmax = -1e300;
    for (int k = 0; k < kRim; ++k) {
      const double th = 2.0 * kPi * k / kRim;
      const Eigen::Vector3d X = centre + radius * Eigen::Vector3d(std::cos(th), std::sin(th), 0.0);
      const auto line = line_seeing(*motion, cam, X, r2_valid);
      if (!line) return g;
      const auto px = project(cam, pose_at_line(*motion, cam, *line).to_camera(X));
      const Eigen::Vector3d Xc = pose_c.to_camera(X);
      const auto px_c = (Xc.z() > 1e-6 && (Xc.head<2>() / Xc.z()).squaredNorm() <= r2_valid) ? project(cam, Xc) : std::nullopt;
      if (!px || !px_c) return g;
      rim.push_back(*px);
      rim_c.push_back(*px_c);
      umin = std::min(umin, px->x()), umax = std::max(umax, px->x());
      vmin = std::min(vmin, px->y()), vmax = std::max(vmax, px->y());
    }
    const auto c = project(cam, pose_c.to_camera(centre));
    if (!c) return g;
    g.in_front = true;
    g.center_px = *c;
    const auto e = cam.has_distortion() ? fit_ellipse(rim_c) : ellipse_from_conic(g.conic);
    if (e) g.ellipse = *e;
    // One pixel more than the still box: the outline between two sampled rim points
    // is sheared by at most the motion over those lines.
    const int margin = 3 + static_cast<int>(std::ceil(4.0 * std::hypot(sigma, o.isp_blur_sigma_px))) + glare_margin;
    g.box = clip_box(umin, vmin, umax, vmax, margin, cam);
    g.visible = umax >= -0.5 && vmax >= -0.5 && umin <= W - 0.5 && vmin <= H - 0.5 && !g.box.empty();
    g.on_border = g.visible && (umin < -0.5 || vmin < -0.5 || umax > W - 0.5 || vmax > H - 0.5);
    g.small = !e || e->semi_minor < 3.0;
    if (!g.visible) return g;
    g.line_conics_first = rows ? g.box.y0 : g.box.x0;
    const int n_lines = rows ? g.box.h() : g.box.w();
    g.line_conics.resize(static_cast<std::size_t>(n_lines));
    g.line_conic_ok.assign(static_cast<std::size_t>(n_lines), 0);
    for (int k = 0; k < n_lines; ++k) {
      const auto Ck = disk_image_conic(cam.K, pose_at_line(*motion, cam, g.line_conics_first + k), centre, radius);
      if (!Ck) continue;
      g.line_conics[static_cast<std::size_t>(k)] = Ck->C;
      g.line_conic_ok[static_cast<std::size_t>(k)] = 1;
    }
    return g;
  };
  const auto disk_geometry = [&](const Eigen::Vector3d& centre, double radius, double sigma) {
    if (motion) return moving_disk_geometry(centre, radius, sigma);
    DiskGeometry g;
    const auto C = disk_image_conic(cam.K, map_from_cam, centre, radius);
    if (!C) return g;
    g.conic = *C;
    constexpr int kRim = 360;
    std::vector<Eigen::Vector2d> rim;
    rim.reserve(kRim);
    double umin = 1e300, vmin = 1e300, umax = -1e300, vmax = -1e300;
    for (int k = 0; k < kRim; ++k) {
      const double th = 2.0 * kPi * k / kRim;
      const Eigen::Vector3d Xc =
          map_from_cam.to_camera(centre + radius * Eigen::Vector3d(std::cos(th), std::sin(th), 0.0));
      if (!(Xc.z() > 1e-6)) return g;
      if ((Xc.head<2>() / Xc.z()).squaredNorm() > r2_valid) return g;  // outside the lens model
      const auto px = project(cam, Xc);
      if (!px) return g;
      rim.push_back(*px);
      umin = std::min(umin, px->x()), umax = std::max(umax, px->x());
      vmin = std::min(vmin, px->y()), vmax = std::max(vmax, px->y());
    }
    const auto c = project(cam, map_from_cam.to_camera(centre));
    if (!c) return g;
    g.in_front = true;
    g.center_px = *c;
    const auto e = cam.has_distortion() ? fit_ellipse(rim) : ellipse_from_conic(g.conic);
    if (e) g.ellipse = *e;
    // Sampling 360 points leaves at most r (1 - cos 0.5 deg) < 0.01 px unseen for r < 300 px.
    const int margin = 2 + static_cast<int>(std::ceil(4.0 * std::hypot(sigma, o.isp_blur_sigma_px))) + glare_margin;
    g.box = clip_box(umin, vmin, umax, vmax, margin, cam);
    g.visible = umax >= -0.5 && vmax >= -0.5 && umin <= W - 0.5 && vmin <= H - 0.5 && !g.box.empty();
    g.on_border = g.visible && (umin < -0.5 || vmin < -0.5 || umax > W - 0.5 || vmax > H - 0.5);
    g.small = !e || e->semi_minor < 3.0;
    return g;
  };
  // `truth` (map lamps only) gets the lit lines and selects the lamp's radiance
  // pattern, seen through lamp_from_pixel (ideal pixel -> lamp plane in radii).
  const auto render_disk = [&](const DiskGeometry& g, double brightness, std::optional<std::size_t> lamp,
                               double sigma, LampTruth* truth = nullptr,
                               const Eigen::Matrix3d& lamp_from_pixel = Eigen::Matrix3d::Identity()) {
    const Eigen::Matrix3d Cm = g.conic.C;
    const auto inside = [&Cm](const Eigen::Vector2d& p) {
      const Eigen::Vector3d x(p.x(), p.y(), 1.0);
      return x.dot(Cm * x);
    };
    SourceRaster s;
    s.box = g.box;
    if (g.line_conics.empty()) {
      s.light = coverage(cam, g.box, inside, ss, g.small);
    } else {
      const auto inside_at_line = [&g](const Eigen::Vector2d& p, int line) {
        const std::size_t k = static_cast<std::size_t>(line - g.line_conics_first);
        if (!g.line_conic_ok[k]) return 1.0;
        const Eigen::Vector3d x(p.x(), p.y(), 1.0);
        return x.dot(g.line_conics[k] * x);
      };
      s.light = coverage_per_line(cam, g.box, inside_at_line, ss, g.small, rows);
    }
    if (truth && !o.radiance.is_uniform())
      weight_by_radiance(s.light, cam, g.box, lamp_from_pixel, o.radiance, truth->radiance_angle_rad);
    // The lens blurs the scene at every instant; the rolling shutter then samples
    // each line's exposure window: pixel = (blur * disk) * m(line). The optics blur
    // the outline, not the stripes (the blurred disk spreads into neighbouring
    // lines, which carry those lines' modulation).
    gaussian_blur(s.light, g.box.w(), g.box.h(), sigma);
    // The glare halo is light of the same instant too: before the modulation.
    detail::apply_glare(s.light, g.box.w(), g.box.h(), o.glare);
    if (truth) std::tie(truth->lit_first_line, truth->lit_last_line) = lit_line_range(s.light, g.box, brightness, cam, o);
    std::vector<float> mod;
    if (lamp) mod = rows ? line_modulation(*lamp, g.box.y0, g.box.y1) : line_modulation(*lamp, g.box.x0, g.box.x1);
    for (int j = 0; j < g.box.h(); ++j)
      for (int i = 0; i < g.box.w(); ++i) {
        float& v = s.light[static_cast<std::size_t>(j) * g.box.w() + i];
        if (v == 0.0f) continue;
        const float m = lamp ? mod[static_cast<std::size_t>(rows ? j : i)] : 1.0f;
        v *= static_cast<float>(brightness) * m;
      }
    add_source(std::move(s));
  };

  // Ideal pixel -> point of a horizontal disk's plane in its radii: the inverse of
  // K R_cw [r ex, r ey, centre - t] (as for the window below). A moving camera's
  // pattern is seen from the pose at the line of the centre's image (the pattern
  // moves by the lamp's shear, under a pixel at 2 deg per readout for a 70 px lamp).
  const auto lamp_from_pixel = [&](const Eigen::Vector3d& centre, double radius) -> Eigen::Matrix3d {
    if (o.radiance.is_uniform()) return Eigen::Matrix3d::Identity();
    Pose pose = map_from_cam;
    if (motion) {
      const auto line = line_seeing(*motion, cam, centre, r2_valid);
      if (line) pose = pose_at_line(*motion, cam, *line);
    }
    const Eigen::Matrix3d R_cw = pose.R.transpose();
    Eigen::Matrix3d Hm;
    Hm.col(0) = cam.K * R_cw * Eigen::Vector3d(radius, 0.0, 0.0);
    Hm.col(1) = cam.K * R_cw * Eigen::Vector3d(0.0, radius, 0.0);
    Hm.col(2) = cam.K * R_cw * (centre - pose.t);
    return Hm.inverse();
  };
  // How far the image of X moves during the exposure of the line that sees it.
  const auto line_motion_blur_px = [&](const Eigen::Vector3d& X) {
    const auto line = line_seeing(*motion, cam, X, r2_valid);
    if (!line) return 0.0;
    const double tau = *line * cam.line_time_s;
    const auto a = project(cam, (*motion)(tau).to_camera(X));
    const auto b = project(cam, (*motion)(tau + exposure).to_camera(X));
    return a && b ? (*a - *b).norm() : 0.0;
  };

  RenderedFrame out;
  out.lamps.resize(leds.lamps.size());
  for (std::size_t i = 0; i < leds.lamps.size(); ++i) {
    const Lamp& L = leds.lamps[i];
    LampTruth& t = out.lamps[i];
    t.map_index = i;
    t.id = L.id;
    t.frequency_hz = L.frequency_hz;
    t.duty_cycle = L.duty_cycle;
    // A global shutter (line_time_s = 0) shows no stripes: period 0 by convention.
    t.stripe_period_lines = cam.line_time_s > 0.0 ? 1.0 / (L.frequency_hz * cam.line_time_s) : 0.0;
    t.phase = phase[i];
    const DiskGeometry g = disk_geometry(L.position, L.radius, o.blur_sigma_px);
    t.in_front = g.in_front;
    t.visible = g.visible;
    t.on_border = g.on_border;
    t.conic_undistorted = g.conic;
    t.ellipse = g.ellipse;
    t.center_px = g.center_px;
    t.radiance_angle_rad = radiance_angle(o.phase_seed, i);
    if (g.visible && o.lamp_brightness > 0.0)
      render_disk(g, o.lamp_brightness, i, o.blur_sigma_px, &t, lamp_from_pixel(L.position, L.radius));
    if (motion && g.visible) out.motion_blur_px = std::max(out.motion_blur_px, line_motion_blur_px(L.position));
  }

  for (const Distractor& d : o.distractors) {
    const double sigma = std::sqrt(o.blur_sigma_px * o.blur_sigma_px + d.blur_sigma_px * d.blur_sigma_px);
    if (d.kind != Distractor::Kind::kWindow) {
      const DiskGeometry g = disk_geometry(d.position, d.radius_m, sigma);
      if (!g.visible || !(d.brightness > 0.0)) continue;
      std::optional<std::size_t> lamp;
      if (d.kind == Distractor::Kind::kReflection) lamp = d.source_lamp;
      render_disk(g, d.brightness, lamp, sigma);
      continue;
    }
    // Window: a horizontal rectangle; ideal pixels map to its plane by the inverse
    // of H = K [R_cw ex, R_cw ey, R_cw (p - t)]. A moving camera sees it from the
    // pose at its centre's line (a distractor: its shear does not matter).
    std::optional<double> window_line = 0.0;
    if (motion) window_line = line_seeing(*motion, cam, d.position, r2_valid);
    if (!window_line) continue;
    const Pose window_pose = motion ? pose_at_line(*motion, cam, *window_line) : map_from_cam;
    const Eigen::Vector3d ex(std::cos(d.yaw_rad), std::sin(d.yaw_rad), 0.0), ey(-ex.y(), ex.x(), 0.0);
    const Eigen::Matrix3d R_cw = window_pose.R.transpose();
    Eigen::Matrix3d Hm;
    Hm.col(0) = cam.K * R_cw * ex;
    Hm.col(1) = cam.K * R_cw * ey;
    Hm.col(2) = cam.K * R_cw * (d.position - window_pose.t);
    Eigen::FullPivLU<Eigen::Matrix3d> lu(Hm);
    if (!lu.isInvertible()) continue;
    const Eigen::Matrix3d Hinv = lu.inverse();
    const double hx = 0.5 * d.size_m.x(), hy = 0.5 * d.size_m.y();
    double umin = 1e300, vmin = 1e300, umax = -1e300, vmax = -1e300;
    bool ok = true;
    constexpr int kEdge = 64;
    for (int k = 0; k < 4 * kEdge && ok; ++k) {
      const int side = k / kEdge;
      const double f = -1.0 + 2.0 * (k % kEdge) / kEdge;
      const double a = side == 0 ? f * hx : side == 1 ? hx : side == 2 ? -f * hx : -hx;
      const double b = side == 0 ? -hy : side == 1 ? f * hy : side == 2 ? hy : -f * hy;
      const Eigen::Vector3d Xc = window_pose.to_camera(d.position + a * ex + b * ey);
      if (!(Xc.z() > 1e-6) || (Xc.head<2>() / Xc.z()).squaredNorm() > r2_valid) ok = false;
      const auto px = ok ? project(cam, Xc) : std::nullopt;
      if (!px) {
        ok = false;
        break;
      }
      umin = std::min(umin, px->x()), umax = std::max(umax, px->x());
      vmin = std::min(vmin, px->y()), vmax = std::max(vmax, px->y());
    }
    if (!ok || !(d.brightness > 0.0)) continue;
    const Box box =
        clip_box(umin, vmin, umax, vmax,
                 2 + static_cast<int>(std::ceil(4.0 * std::hypot(sigma, o.isp_blur_sigma_px))) + glare_margin, cam);
    if (box.empty() || umax < -0.5 || vmax < -0.5 || umin > W - 0.5 || vmin > H - 0.5) continue;
    const auto inside = [&Hinv, hx, hy](const Eigen::Vector2d& p) {
      const Eigen::Vector3d q = Hinv * Eigen::Vector3d(p.x(), p.y(), 1.0);
      if (!(q.z() > 0.0)) return 1.0;
      return std::max(std::abs(q.x() / q.z()) - hx, std::abs(q.y() / q.z()) - hy);
    };
    SourceRaster s;
    s.box = box;
    s.light = coverage(cam, box, inside, ss, box.w() < 8 || box.h() < 8);
    gaussian_blur(s.light, box.w(), box.h(), sigma);
    detail::apply_glare(s.light, box.w(), box.h(), o.glare);
    for (auto& v : s.light) v *= static_cast<float>(d.brightness);
    add_source(std::move(s));
  }

  // ---- Sensor: ambient, shot + read noise, gain, saturation, quantisation ----------
  const PixelDepth depth = o.bit_depth == 8 ? PixelDepth::k8U : PixelDepth::k16U;
  out.image = Image(W, H, o.channels, depth);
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
      std::uint8_t* row = out.image.row(y);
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
    if (depth == PixelDepth::k8U) emit_with_response<std::uint8_t>(out.image, light, cam, o, seed);
    else emit_with_response<std::uint16_t>(out.image, light, cam, o, seed);
  } else if (depth == PixelDepth::k8U) {
    if (noisy) emit(std::uint8_t{}, std::true_type{});
    else emit(std::uint8_t{}, std::false_type{});
  } else {
    if (noisy) emit(std::uint16_t{}, std::true_type{});
    else emit(std::uint16_t{}, std::false_type{});
  }
  return out;
}

RenderedFrame render_frame(const Camera& cam, const LedMap& leds, const Pose& map_from_cam, double frame_time_s,
                           const RenderOptions& o, std::uint64_t seed) {
  return render_frame_impl(cam, leds, map_from_cam, nullptr, frame_time_s, o, seed);
}

RenderedFrame render_frame_moving(const Camera& cam, const LedMap& leds, const PoseAtReadoutTime& map_from_cam_at,
                                  double frame_time_s, const RenderOptions& o, std::uint64_t seed) {
  if (!map_from_cam_at) throw std::invalid_argument("render_frame_moving: no pose function");
  const Pose p0 = map_from_cam_at(0.0);
  check(is_finite(p0.R) && is_finite(p0.t), "pose at readout time 0 has NaN/Inf entries");
  return render_frame_impl(cam, leds, p0, &map_from_cam_at, frame_time_s, o, seed);
}

}  // namespace vlcloc
