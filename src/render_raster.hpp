// Raster stage of the renderer (src/simulator.cpp): pixel boxes, the ideal (undistorted)
// positions of their corners, a shape's coverage of each pixel, the optics blur and the
// lamp's radiance weights. Internal to src/.
#pragma once

#include <vlcloc/camera.hpp>
#include <vlcloc/lamp_optics.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace vlcloc::detail {

// Largest squared normalised radius the renderer trusts the distortion model at:
// 1.5 x the ideal image corner's, and below the first radius where the radial
// map r -> r * radial(r) stops increasing (beyond it the polynomial folds back).
double valid_radius2(const Camera& cam);

struct Box {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // inclusive pixel range
  int w() const noexcept { return x1 - x0 + 1; }
  int h() const noexcept { return y1 - y0 + 1; }
  bool empty() const noexcept { return x1 < x0 || y1 < y0; }
};

// One light source to rasterise: its box (in pixels, may extend past the image by
// the blur margin) and its light in the box.
struct SourceRaster {
  Box box;
  std::vector<float> light;  // box-sized, brightness * coverage * modulation
};

// The box of the pixels a source covers, [umin, umax] x [vmin, vmax] grown by
// `margin`, clipped to the image grown by `margin`.
Box clip_box(double umin, double vmin, double umax, double vmax, int margin, const Camera& cam);

// Maps distorted pixels of a box's corner grid to ideal (undistorted) pixels.
// Corner (i, j) is the pixel-grid point (x0 - 0.5 + i, y0 - 0.5 + j).
class UndistortedGrid {
 public:
  UndistortedGrid(const Camera& cam, const Box& b);
  Eigen::Vector2d& at(int i, int j) { return pts_[static_cast<std::size_t>(j) * w_ + i]; }
  const Eigen::Vector2d& at(int i, int j) const { return pts_[static_cast<std::size_t>(j) * w_ + i]; }

 private:
  int w_, h_;
  std::vector<Eigen::Vector2d> pts_;
};

// Fraction of ss x ss samples inside the shape, placed by bilinear interpolation of
// the pixel's corners' ideal positions (the distortion map is smooth at the scale
// of a pixel).
template <typename Inside>
float supersampled_coverage(const Eigen::Vector2d& p00, const Eigen::Vector2d& p10, const Eigen::Vector2d& p01,
                            const Eigen::Vector2d& p11, int ss, Inside inside) {
  const double inv_ss = 1.0 / ss;
  int n_in = 0;
  for (int sy = 0; sy < ss; ++sy) {
    const double fy = (sy + 0.5) * inv_ss;
    const Eigen::Vector2d a = p00 + fy * (p01 - p00), b = p10 + fy * (p11 - p10);
    for (int sx = 0; sx < ss; ++sx) {
      const double fx = (sx + 0.5) * inv_ss;
      if (inside(a + fx * (b - a)) < 0.0) ++n_in;
    }
  }
  return static_cast<float>(n_in * (1.0 / (ss * ss)));
}

// Coverage of each pixel of `box` by a shape given by a signed function of the
// ideal pixel (negative inside). Pixels whose four corners agree are 0 or 1; the
// others (and all, when `always_supersample`) get ss x ss samples placed by
// bilinear interpolation of the corners' ideal positions (the distortion map is
// smooth at the scale of a pixel).
template <typename Inside>
std::vector<float> coverage(const Camera& cam, const Box& box, Inside inside, int ss, bool always_supersample) {
  const UndistortedGrid grid(cam, box);
  const int gw = box.w() + 1, gh = box.h() + 1;
  std::vector<signed char> sign(static_cast<std::size_t>(gw) * gh);
  for (int j = 0; j < gh; ++j)
    for (int i = 0; i < gw; ++i) sign[static_cast<std::size_t>(j) * gw + i] = inside(grid.at(i, j)) < 0.0 ? 1 : 0;
  std::vector<float> cov(static_cast<std::size_t>(box.w()) * box.h(), 0.0f);
  for (int j = 0; j < box.h(); ++j) {
    for (int i = 0; i < box.w(); ++i) {
      const int s = sign[static_cast<std::size_t>(j) * gw + i] + sign[static_cast<std::size_t>(j) * gw + i + 1] +
                    sign[static_cast<std::size_t>(j + 1) * gw + i] + sign[static_cast<std::size_t>(j + 1) * gw + i + 1];
      float& c = cov[static_cast<std::size_t>(j) * box.w() + i];
      if (!always_supersample && (s == 0 || s == 4)) {
        c = s == 4 ? 1.0f : 0.0f;
        continue;
      }
      c = supersampled_coverage(grid.at(i, j), grid.at(i + 1, j), grid.at(i, j + 1), grid.at(i + 1, j + 1), ss, inside);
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
  for (int j = 0; j < box.h(); ++j) {
    for (int i = 0; i < box.w(); ++i) {
      const int line = rows ? box.y0 + j : box.x0 + i;
      const Eigen::Vector2d& p00 = grid.at(i, j);
      const Eigen::Vector2d& p10 = grid.at(i + 1, j);
      const Eigen::Vector2d& p01 = grid.at(i, j + 1);
      const Eigen::Vector2d& p11 = grid.at(i + 1, j + 1);
      const int s =
          (inside(p00, line) < 0.0) + (inside(p10, line) < 0.0) + (inside(p01, line) < 0.0) + (inside(p11, line) < 0.0);
      float& c = cov[static_cast<std::size_t>(j) * box.w() + i];
      if (!always_supersample && (s == 0 || s == 4)) {
        c = s == 4 ? 1.0f : 0.0f;
        continue;
      }
      c = supersampled_coverage(p00, p10, p01, p11, ss, [&](const Eigen::Vector2d& p) { return inside(p, line); });
    }
  }
  return cov;
}

// Separable Gaussian blur of a w x h buffer, zero outside (the caller's box holds
// all the light plus a 4 sigma margin, so zero padding is exact).
void gaussian_blur(std::vector<float>& buf, int w, int h, double sigma);

// Multiplies each pixel's coverage by the lamp's radiance at the point of the
// lamp's plane the pixel centre sees: (u, v, 1) ~ lamp_from_pixel * (x, y, 1) in
// lamp radii, x the ideal (undistorted) pixel centre, the mean of its corners'.
void weight_by_radiance(std::vector<float>& cov, const Camera& cam, const Box& box,
                        const Eigen::Matrix3d& lamp_from_pixel, const LampRadiance& radiance, double angle_rad);

}  // namespace vlcloc::detail
