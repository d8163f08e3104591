// Raster stage of the renderer: src/render_raster.hpp.
#include "render_raster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vlcloc::detail {

double valid_radius2(const Camera& cam) {
  double r2max = 0.0;
  for (const auto& c : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(cam.width - 0.5, -0.5),
                        Eigen::Vector2d(-0.5, cam.height - 0.5), Eigen::Vector2d(cam.width - 0.5, cam.height - 0.5)})
    r2max = std::max(r2max, pixel_to_normalized(cam.K, c).squaredNorm());
  const double limit = 2.25 * r2max;
  if (!cam.has_distortion()) return std::numeric_limits<double>::infinity();
  const auto& d = cam.distortion;
  double prev = 0.0;
  const int steps = 400;
  for (int i = 1; i <= steps; ++i) {
    const double r = std::sqrt(limit) * i / steps, r2 = r * r, r4 = r2 * r2, r6 = r4 * r2;
    const double radial = (1.0 + d[0] * r2 + d[1] * r4 + d[4] * r6) / (1.0 + d[5] * r2 + d[6] * r4 + d[7] * r6);
    const double rd = r * radial;
    if (!(rd > prev)) return std::pow(std::sqrt(limit) * (i - 1) / steps, 2);
    prev = rd;
  }
  return limit;
}

Box clip_box(double umin, double vmin, double umax, double vmax, int margin, const Camera& cam) {
  Box b;
  b.x0 = std::max(static_cast<int>(std::floor(umin)) - margin, -margin);
  b.y0 = std::max(static_cast<int>(std::floor(vmin)) - margin, -margin);
  b.x1 = std::min(static_cast<int>(std::ceil(umax)) + margin, cam.width - 1 + margin);
  b.y1 = std::min(static_cast<int>(std::ceil(vmax)) + margin, cam.height - 1 + margin);
  return b;
}

UndistortedGrid::UndistortedGrid(const Camera& cam, const Box& b) : w_(b.w() + 1), h_(b.h() + 1) {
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
      const Eigen::Vector2d target = pixel_to_normalized(K, Eigen::Vector2d(b.x0 - 0.5 + i, b.y0 - 0.5 + j));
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

void weight_by_radiance(std::vector<float>& cov, const Camera& cam, const Box& box,
                        const Eigen::Matrix3d& lamp_from_pixel, const LampRadiance& radiance, double angle_rad) {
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

}  // namespace vlcloc::detail
