// The rim-point residual shared by the pose refinement (src/refinement.cpp) and
// the map survey (src/survey_fit.cpp): one model, one implementation.
//
// A rim point is kept as its undistorted normalised coordinates b = (bx, by, 1)
// with the transposed inverse of d(raw pixel)/db, so that a gradient in b maps to
// the raw-pixel gradient. The lamp's rim is the conic F(b) = b^T Q b = 0 with
// Q = R^T W R and, in the map frame,
//   W = [a^2 0 a dx; 0 a^2 a dy; a dx a dy |d|^2 - r^2],  a = c_z - t_z, d = t - c,
// (pose R = R_map_cam, t; lamp centre c, radius r) because a ray m = R b meets the
// lamp plane at t + (a / m_z) m, whose offset from the centre times m_z is
// a m_xy + m_z d_xy, and F = |that|^2 - r^2 m_z^2. The residual is the Sampson
// distance F / |grad F|, the gradient taken with respect to the raw pixel.
#pragma once

#include <vlcloc/camera.hpp>
#include <vlcloc/common.hpp>

#include <Eigen/Core>
#include <Eigen/LU>

#include <cmath>
#include <optional>

namespace vlcloc::detail {

struct RimPoint {
  Eigen::Vector2d b;   // undistorted normalised coordinates
  Eigen::Matrix2d Mt;  // (d b / d raw pixel)^T: raw-pixel gradient = Mt * gradient in b
};

// A raw pixel as a RimPoint; nullopt outside the distortion model's invertible range.
inline std::optional<RimPoint> rim_point_from_pixel(const Camera& camera, const Eigen::Vector2d& px) {
  const auto xn = undistort_to_normalized(camera, px);
  if (!xn) return std::nullopt;
  const Eigen::Matrix2d K2 = camera.K.topLeftCorner<2, 2>();
  if (!camera.has_distortion()) return RimPoint{*xn, K2.inverse().transpose()};
  const Eigen::Matrix2d draw_db = K2 * distort_normalized_jacobian(camera.distortion, *xn);
  if (!(std::abs(draw_db.determinant()) > 1e-12)) return std::nullopt;
  return RimPoint{*xn, draw_db.inverse().transpose()};
}

// The six distinct entries (Q00, Q01, Q02, Q11, Q12, Q22) of the rim conic in
// normalised camera coordinates, for any scalar type (double, Dual of src/dual.hpp, ceres::Jet).
template <typename T>
Eigen::Matrix<T, 6, 1> rim_conic_entries(const Eigen::Matrix<T, 3, 3>& R, const Eigen::Matrix<T, 3, 1>& t,
                                         const Eigen::Matrix<T, 3, 1>& center, const T& radius) {
  const T a = center.z() - t.z();
  const T dx = t.x() - center.x();
  const T dy = t.y() - center.y();
  Eigen::Matrix<T, 3, 3> W;
  W << a * a, T(0.0), a * dx, T(0.0), a * a, a * dy, a * dx, a * dy, dx * dx + dy * dy - radius * radius;
  const Eigen::Matrix<T, 3, 3> Q = R.transpose() * W * R;
  Eigen::Matrix<T, 6, 1> q;
  q << Q(0, 0), Q(0, 1), Q(0, 2), Q(1, 1), Q(1, 2), Q(2, 2);
  return q;
}

// Whitened Sampson distance of one point and its derivative with respect to q.
// Returns false when the conic's gradient vanishes at the point.
inline bool point_residual(const RimPoint& p, const Eigen::Matrix<double, 6, 1>& q, double inv_sigma, double* e,
                           double* distance_px, Eigen::Matrix<double, 1, 6>* de_dq) {
  const double bx = p.b.x(), by = p.b.y();
  const double Qb0 = q[0] * bx + q[1] * by + q[2];
  const double Qb1 = q[1] * bx + q[3] * by + q[4];
  const double Qb2 = q[2] * bx + q[4] * by + q[5];
  const double F = bx * Qb0 + by * Qb1 + Qb2;
  const Eigen::Vector2d gb(2.0 * Qb0, 2.0 * Qb1);
  const Eigen::Vector2d g = p.Mt * gb;
  const double ng = g.norm();
  if (!(ng > 0.0) || !std::isfinite(ng) || !std::isfinite(F)) return false;
  const double one_over_ng = 1.0 / ng;
  const double d = F * one_over_ng;
  *distance_px = d;
  *e = d * inv_sigma;
  if (de_dq) {
    const Eigen::Vector2d w = p.Mt.transpose() * (g * one_over_ng);  // d|g| = w . d(gb)
    const double inv_ng = inv_sigma * one_over_ng, c = d * inv_ng * 2.0;
    // F = b^T Q b; gb0 = 2 (q0 bx + q1 by + q2), gb1 = 2 (q1 bx + q3 by + q4).
    (*de_dq) << bx * bx * inv_ng - c * w[0] * bx, 2.0 * bx * by * inv_ng - c * (w[0] * by + w[1] * bx),
        2.0 * bx * inv_ng - c * w[0], by * by * inv_ng - c * w[1] * by, 2.0 * by * inv_ng - c * w[1], inv_ng;
  }
  return true;
}

// Huber's loss applied per point as a residual transform: r^2 = rho(e^2), with
// rho = e^2 (|e| <= k), 2k|e| - k^2 beyond; *dr_de its derivative.
inline double huber_residual(double e, double k, double* dr_de) {
  const double ae = std::abs(e);
  if (ae <= k) {
    *dr_de = 1.0;
    return e;
  }
  const double r = std::sqrt(2.0 * k * ae - k * k);
  *dr_de = k / r;
  return e < 0.0 ? -r : r;
}

}  // namespace vlcloc::detail
