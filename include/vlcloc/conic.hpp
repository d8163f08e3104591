// Image conics: ellipse <-> conic matrix, the exact image of a horizontal disk,
// pole/polar, and distances of points to a conic.
//
// A conic is a symmetric 3x3 matrix C with x^T C x = 0 for the homogeneous
// pixels x = (u, v, 1) on it. ImageConic keeps C normalised (unit Frobenius norm,
// upper-left 2x2 block positive definite for an ellipse) so that x^T C x < 0
// inside the ellipse and comparisons between conics are meaningful.
#pragma once

#include <vlcloc/common.hpp>
#include <vlcloc/pose.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>
#include <optional>

namespace vlcloc {

// Ellipse in pixels: centre, semi-axes a >= b > 0, angle of the major axis from
// the image x axis towards +y (clockwise on screen, since y points down), radians.
struct Ellipse {
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
  double semi_major_px = 0.0;
  double semi_minor_px = 0.0;
  double angle_rad = 0.0;

  Eigen::Vector2d point_at(double theta) const noexcept {
    const double c = std::cos(angle_rad), s = std::sin(angle_rad);
    const double u = semi_major_px * std::cos(theta), v = semi_minor_px * std::sin(theta);
    return center_px + Eigen::Vector2d(c * u - s * v, s * u + c * v);
  }
};

struct ImageConic {
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();

  // Algebraic value x^T C x of a pixel (negative inside an ellipse).
  double evaluate(const Eigen::Vector2d& p) const noexcept {
    const Eigen::Vector3d x(p.x(), p.y(), 1.0);
    return x.dot(C * x);
  }
};

// Normalises a symmetric conic matrix: unit Frobenius norm, positive definite
// upper-left block when it is an ellipse. nullopt for a zero or non-finite matrix.
inline std::optional<ImageConic> normalize_conic(const Eigen::Matrix3d& M) noexcept {
  if (!is_finite(M)) return std::nullopt;
  Eigen::Matrix3d S = 0.5 * (M + M.transpose());
  const double n = S.norm();
  if (!(n > 0.0)) return std::nullopt;
  S /= n;
  if (S(0, 0) + S(1, 1) < 0.0) S = -S;
  return ImageConic{S};
}

inline ImageConic conic_from_ellipse(const Ellipse& e) noexcept {
  const double c = std::cos(e.angle_rad), s = std::sin(e.angle_rad);
  Eigen::Matrix2d R;
  R << c, -s, s, c;
  const Eigen::Matrix2d A =
      R *
      Eigen::Vector2d(1.0 / (e.semi_major_px * e.semi_major_px), 1.0 / (e.semi_minor_px * e.semi_minor_px))
          .asDiagonal() *
      R.transpose();
  Eigen::Matrix3d C;
  C.topLeftCorner<2, 2>() = A;
  C.topRightCorner<2, 1>() = -A * e.center_px;
  C.bottomLeftCorner<1, 2>() = (-A * e.center_px).transpose();
  C(2, 2) = e.center_px.dot(A * e.center_px) - 1.0;
  const auto n = normalize_conic(C);
  return n ? *n : ImageConic{};
}

// Ellipse parameters of a conic; nullopt when the conic is not a real ellipse
// (hyperbola, parabola, imaginary or degenerate).
inline std::optional<Ellipse> ellipse_from_conic(const ImageConic& conic) noexcept {
  const Eigen::Matrix3d& C = conic.C;
  if (!is_finite(C)) return std::nullopt;
  const Eigen::Matrix2d A = C.topLeftCorner<2, 2>();
  const Eigen::Vector2d b = C.topRightCorner<2, 1>();
  const double detA = A.determinant();
  if (!(detA > 1e-14 * A.squaredNorm())) return std::nullopt;  // not an ellipse
  const Eigen::Vector2d center = -A.inverse() * b;
  const double s = center.dot(A * center) - C(2, 2);  // (x-c)^T A (x-c) = s on the conic
  if (!(s > 0.0)) return std::nullopt;                 // imaginary or a point
  // The closed form of a symmetric 2x2 (computeDirect): exact here, and a fraction of
  // the iterative solver's template instantiation, which every includer paid.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
  es.computeDirect(A / s);
  const Eigen::Vector2d l = es.eigenvalues();  // ascending
  if (!(l(0) > 0.0) || !(l(1) > 0.0) || !is_finite(l)) return std::nullopt;
  Ellipse e;
  e.center_px = center;
  e.semi_major_px = 1.0 / std::sqrt(l(0));
  e.semi_minor_px = 1.0 / std::sqrt(l(1));
  const Eigen::Vector2d major = es.eigenvectors().col(0);
  e.angle_rad = std::atan2(major.y(), major.x());
  if (e.angle_rad < 0.0) e.angle_rad += kPi;  // [0, pi): an axis, not a direction
  if (e.angle_rad >= kPi) e.angle_rad -= kPi;
  return e;
}

// Exact image of a horizontal disk (normal along map z) of centre `disk_center_m`
// and `radius_m`, seen by an ideal pinhole camera K at pose map_from_cam:
//   C = H^-T diag(1, 1, -r^2) H^-1,  H = K R_cw [e1 e2 (p - c)],
// because the rim p + (u, v, 0), u^2 + v^2 = r^2, maps to pixels H (u, v, 1)^T.
// nullopt when the camera lies in the disk's plane (H singular).
inline std::optional<ImageConic> disk_image_conic(const Eigen::Matrix3d& K, const Pose& map_from_cam,
                                                  const Eigen::Vector3d& disk_center_m, double radius_m) noexcept {
  if (!(radius_m > 0.0) || !is_finite(radius_m) || !is_finite(disk_center_m)) return std::nullopt;
  const Eigen::Matrix3d R_cw = map_from_cam.R.transpose();
  Eigen::Matrix3d B;
  B.col(0) = R_cw.col(0);
  B.col(1) = R_cw.col(1);
  B.col(2) = R_cw * (disk_center_m - map_from_cam.t);
  const Eigen::Matrix3d H = K * B;
  Eigen::FullPivLU<Eigen::Matrix3d> lu(H);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::Matrix3d Hinv = lu.inverse();
  const Eigen::Matrix3d C = Hinv.transpose() * Eigen::Vector3d(1.0, 1.0, -radius_m * radius_m).asDiagonal() * Hinv;
  return normalize_conic(C);
}

// Pole of a line l (homogeneous, l^T x = 0) with respect to a conic: x = C^-1 l.
// Returned as a pixel; nullopt if the pole is at infinity or C is singular.
inline std::optional<Eigen::Vector2d> pole(const ImageConic& conic, const Eigen::Vector3d& line) noexcept {
  Eigen::FullPivLU<Eigen::Matrix3d> lu(conic.C);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::Vector3d x = lu.solve(line);
  if (!(std::abs(x.z()) > 1e-300) || !is_finite(x)) return std::nullopt;
  const Eigen::Vector2d p = x.head<2>() / x.z();
  if (!is_finite(p)) return std::nullopt;
  return p;
}

// Polar line of a pixel with respect to a conic: l = C x.
inline Eigen::Vector3d polar(const ImageConic& conic, const Eigen::Vector2d& p) noexcept {
  return conic.C * Eigen::Vector3d(p.x(), p.y(), 1.0);
}

// Vanishing line of planes with normal n_cam (in the camera frame) in the image
// of an ideal camera K: l = K^-T n. The image of any horizontal disk's centre is
// the pole of this line with respect to the disk's image conic, since the disk's
// centre is the pole of the plane's line at infinity and poles survive projection.
inline Eigen::Vector3d vanishing_line(const Eigen::Matrix3d& K, const Eigen::Vector3d& n_cam) noexcept {
  return K.inverse().transpose() * n_cam;
}

// Sampson (first-order geometric) distance of a pixel to a conic, in pixels:
// (x^T C x) / (2 |(C x)_{1,2}|). Signed: negative inside the ellipse.
inline double sampson_distance(const ImageConic& conic, const Eigen::Vector2d& p) noexcept {
  const Eigen::Vector3d x(p.x(), p.y(), 1.0);
  const Eigen::Vector3d Cx = conic.C * x;
  const double g = 2.0 * Cx.head<2>().norm();
  if (!(g > 0.0)) return 0.0;
  return x.dot(Cx) / g;
}

}  // namespace vlcloc
