// Lamp radiance patterns, the glare halo and the camera response
// (include/vlcloc/lamp_optics.hpp, docs/simulator.md "Real optics").
#include "lamp_optics_raster.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace vlcloc {

double lamp_radiance(const LampRadiance& r, double rho, double theta_rad) noexcept {
  if (!std::isfinite(rho) || !std::isfinite(theta_rad)) return 0.0;
  const double base = 1.0 - (1.0 - r.edge_level) * rho * rho;
  double L = base * (1.0 + r.unevenness * std::cos(theta_rad));
  if (r.centre_gain > 0.0) L += r.centre_gain * std::exp(-0.5 * rho * rho / (r.centre_width * r.centre_width));
  if (r.ring_gain > 0.0) {
    const double d = (rho - r.ring_radius) / r.ring_width;
    L += r.ring_gain * std::exp(-0.5 * d * d);
  }
  return std::max(L, 0.0);
}

int glare_halo_radius_px(const GlarePsf& g) noexcept {
  if (!g.enabled() || !(g.halo_width_px > 0.0) || !(g.halo_beta > 1.0)) return 0;
  // (1 + r^2 / alpha^2)^-beta = 1e-3  <=>  r = alpha sqrt(1000^(1/beta) - 1).
  const double r = g.halo_width_px * std::sqrt(std::pow(1000.0, 1.0 / g.halo_beta) - 1.0);
  return static_cast<int>(std::ceil(std::min(r, 400.0)));
}

namespace {
// Unnormalised kernel value and its sum over the integer grid of the support.
double moffat(const GlarePsf& g, double r2) {
  return std::pow(1.0 + r2 / (g.halo_width_px * g.halo_width_px), -g.halo_beta);
}
double moffat_sum(const GlarePsf& g, int R) {
  double sum = 0.0;
  for (int y = -R; y <= R; ++y)
    for (int x = -R; x <= R; ++x)
      if (x * x + y * y <= R * R) sum += moffat(g, x * x + y * y);
  return sum;
}
}  // namespace

double glare_halo_profile(const GlarePsf& g, double r_px) noexcept {
  const int R = glare_halo_radius_px(g);
  if (R == 0 || !(r_px <= R)) return 0.0;
  return moffat(g, r_px * r_px) / moffat_sum(g, R);
}

double vignetting_factor(const CameraResponse& c, double q) noexcept {
  if (!(c.vignetting_loss > 0.0)) return 1.0;
  const double loss = std::min(c.vignetting_loss, 0.999);
  // V(1) = (1 + a)^-2 = 1 - loss.
  const double a = 1.0 / std::sqrt(1.0 - loss) - 1.0;
  const double s = 1.0 + a * q * q;
  return 1.0 / (s * s);
}

namespace detail {

void apply_glare(std::vector<float>& buf, int w, int h, const GlarePsf& g) {
  const int R = glare_halo_radius_px(g);
  if (R == 0 || w <= 0 || h <= 0) return;
  cv::Mat kernel(2 * R + 1, 2 * R + 1, CV_32F, cv::Scalar(0));
  const double inv_sum = 1.0 / moffat_sum(g, R);
  for (int y = -R; y <= R; ++y)
    for (int x = -R; x <= R; ++x)
      if (x * x + y * y <= R * R) kernel.at<float>(y + R, x + R) = static_cast<float>(moffat(g, x * x + y * y) * inv_sum);
  const cv::Mat src(h, w, CV_32F, buf.data());
  cv::Mat halo;
  // The kernel is symmetric, so filter2D's correlation is the convolution. Large
  // kernels go through the DFT inside filter2D; zero outside the box (the caller's
  // margin holds the whole halo).
  cv::filter2D(src, halo, CV_32F, kernel, cv::Point(-1, -1), 0.0, cv::BORDER_CONSTANT);
  const float keep = static_cast<float>(1.0 - g.halo_fraction), f = static_cast<float>(g.halo_fraction);
  for (int y = 0; y < h; ++y) {
    const float* hr = halo.ptr<float>(y);
    float* b = &buf[static_cast<std::size_t>(y) * w];
    // The DFT leaves ~1e-7 relative noise where there is no light: clamp at 0.
    for (int x = 0; x < w; ++x) b[x] = std::max(0.0f, keep * b[x] + f * hr[x]);
  }
}

}  // namespace detail
}  // namespace vlcloc
