// Pinhole camera with OpenCV's radial-tangential distortion and a rolling shutter.
//
// Frames (docs/conventions.md): the camera frame is OpenCV's optical frame,
// x right, y down, z forward; pixel (0,0) is the centre of the top-left pixel.
#pragma once

#include <vlcloc/common.hpp>

#include <Eigen/Core>
#include <Eigen/LU>

#include <optional>

namespace vlcloc {

// Which way the rolling shutter reads the sensor: line k is image row k (top to
// bottom) or image column k (left to right).
enum class Readout { kRows, kColumns };

// OpenCV's distortion vector (k1, k2, p1, p2, k3, k4, k5, k6); unused entries are 0.
// Model: cv::projectPoints' radial-tangential model, the rational part included.
using DistortionCoeffs = Eigen::Matrix<double, 8, 1>;

struct Camera {
  int width = 0;
  int height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  DistortionCoeffs distortion = DistortionCoeffs::Zero();
  double line_time_s = 0.0;  // start of exposure of line k+1 minus line k
  Readout readout = Readout::kRows;
  double exposure_s = 0.0;   // exposure of one line; 0 = unknown

  double fx() const noexcept { return K(0, 0); }
  double fy() const noexcept { return K(1, 1); }
  double cx() const noexcept { return K(0, 2); }
  double cy() const noexcept { return K(1, 2); }
  Eigen::Vector2d principal_point() const noexcept { return {K(0, 2), K(1, 2)}; }
  bool has_distortion() const noexcept { return !distortion.isZero(0.0); }
  // Number of lines the rolling shutter reads.
  int line_count() const noexcept { return readout == Readout::kRows ? height : width; }
};

// A reason the camera is unusable, or nullopt when it is valid.
inline std::optional<std::string_view> validate(const Camera& cam) noexcept {
  if (cam.width <= 0 || cam.height <= 0) return "image size must be positive";
  if (!is_finite(cam.K) || !is_finite(cam.distortion)) return "camera has NaN/Inf entries";
  if (!(cam.fx() > 0.0) || !(cam.fy() > 0.0)) return "focal length must be positive";
  if (cam.K(2, 0) != 0.0 || cam.K(2, 1) != 0.0 || cam.K(2, 2) != 1.0)
    return "camera matrix last row must be [0 0 1]";
  if (!is_finite(cam.line_time_s) || cam.line_time_s < 0.0) return "line_time_s must be >= 0";
  if (!is_finite(cam.exposure_s) || cam.exposure_s < 0.0) return "exposure_s must be >= 0";
  return std::nullopt;
}

// Applies the distortion model to a normalised image point (x/z, y/z).
inline Eigen::Vector2d distort_normalized(const DistortionCoeffs& d,
                                          const Eigen::Vector2d& xn) noexcept {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial = (1.0 + d[0] * r2 + d[1] * r4 + d[4] * r6) /
                        (1.0 + d[5] * r2 + d[6] * r4 + d[7] * r6);
  return {x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x),
          y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y};
}

// Jacobian of distort_normalized with respect to the normalised point.
inline Eigen::Matrix2d distort_normalized_jacobian(const DistortionCoeffs& d,
                                                   const Eigen::Vector2d& xn) noexcept {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double num = 1.0 + d[0] * r2 + d[1] * r4 + d[4] * r6;
  const double den = 1.0 + d[5] * r2 + d[6] * r4 + d[7] * r6;
  const double dnum = d[0] + 2.0 * d[1] * r2 + 3.0 * d[4] * r4;  // d num / d r2
  const double dden = d[5] + 2.0 * d[6] * r2 + 3.0 * d[7] * r4;
  const double radial = num / den;
  const double dradial = (dnum * den - num * dden) / (den * den);  // d radial / d r2
  Eigen::Matrix2d J;
  // d(r2)/dx = 2x, d(r2)/dy = 2y.
  J(0, 0) = radial + x * dradial * 2.0 * x + 2.0 * d[2] * y + d[3] * 6.0 * x;
  J(0, 1) = x * dradial * 2.0 * y + 2.0 * d[2] * x + d[3] * 2.0 * y;
  J(1, 0) = y * dradial * 2.0 * x + d[2] * 2.0 * x + 2.0 * d[3] * y;
  J(1, 1) = radial + y * dradial * 2.0 * y + d[2] * 6.0 * y + 2.0 * d[3] * x;
  return J;
}

// Normalised point -> pixel, without distortion (K applied to [x y 1]).
inline Eigen::Vector2d normalized_to_pixel(const Eigen::Matrix3d& K,
                                           const Eigen::Vector2d& xn) noexcept {
  return {K(0, 0) * xn.x() + K(0, 1) * xn.y() + K(0, 2), K(1, 1) * xn.y() + K(1, 2)};
}

inline Eigen::Vector2d pixel_to_normalized(const Eigen::Matrix3d& K,
                                           const Eigen::Vector2d& px) noexcept {
  const double y = (px.y() - K(1, 2)) / K(1, 1);
  return {(px.x() - K(0, 2) - K(0, 1) * y) / K(0, 0), y};
}

// Projects a point given in the camera frame to a (distorted) pixel, as
// cv::projectPoints does. Returns nullopt for points at or behind the camera.
inline std::optional<Eigen::Vector2d> project(const Camera& cam,
                                              const Eigen::Vector3d& X_cam) noexcept {
  if (!(X_cam.z() > 0.0) || !is_finite(X_cam)) return std::nullopt;
  const Eigen::Vector2d xn = X_cam.head<2>() / X_cam.z();
  const Eigen::Vector2d px = normalized_to_pixel(cam.K, distort_normalized(cam.distortion, xn));
  if (!is_finite(px)) return std::nullopt;  // a non-finite K or distortion, or overflow
  return px;
}

// Inverts the distortion on normalised points: x with distort_normalized(d, x) =
// target (finite), by Newton's method started at x0. Started at the target itself
// it converges in 3-6 steps for any distortion a calibration tool accepts; started
// from a neighbouring point's solution (x0 = target + that point's correction),
// in 1-2. Stops at a residual below 1e-15; nullopt when it does not converge (a
// singular Jacobian, or a residual above 1e-9 after 30 steps). The one Newton
// loop of the library: undistort_to_normalized, the decoder's rim points and the
// simulator's pixel grid call it.
namespace detail {
inline std::optional<Eigen::Vector2d> undistort_normalized(const DistortionCoeffs& d,
                                                           const Eigen::Vector2d& target,
                                                           Eigen::Vector2d x0) noexcept {
  Eigen::Vector2d& x = x0;
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector2d r = distort_normalized(d, x) - target;
    if (r.squaredNorm() < 1e-30) break;
    const Eigen::Matrix2d J = distort_normalized_jacobian(d, x);
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-12)) return std::nullopt;
    x -= J.inverse() * r;
    if (!is_finite(x)) return std::nullopt;
  }
  if ((distort_normalized(d, x) - target).norm() > 1e-9) return std::nullopt;
  return x;
}
}  // namespace detail

// Inverts the distortion: a distorted pixel -> the undistorted normalised point
// (detail::undistort_normalized started at the distorted point).
inline std::optional<Eigen::Vector2d> undistort_to_normalized(const Camera& cam,
                                                              const Eigen::Vector2d& px) noexcept {
  if (!is_finite(px)) return std::nullopt;
  const Eigen::Vector2d target = pixel_to_normalized(cam.K, px);
  if (!is_finite(target)) return std::nullopt;  // a non-finite or zero-focal K
  if (!cam.has_distortion()) return target;
  return detail::undistort_normalized(cam.distortion, target, target);
}

// A distorted pixel -> the pixel an ideal (distortion-free) camera with the same K sees.
inline std::optional<Eigen::Vector2d> undistort_pixel(const Camera& cam,
                                                      const Eigen::Vector2d& px) noexcept {
  const auto xn = undistort_to_normalized(cam, px);
  if (!xn) return std::nullopt;
  const Eigen::Vector2d ideal = normalized_to_pixel(cam.K, *xn);
  if (!is_finite(ideal)) return std::nullopt;  // e.g. an infinite focal length times 0
  return ideal;
}

}  // namespace vlcloc
