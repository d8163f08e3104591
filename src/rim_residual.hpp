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
#include <cstddef>
#include <optional>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

// The Sampson distance's two parts at one point (point_residual): the conic's value
// F = b^T Q b and its gradient with respect to the raw pixel, g = Mt (2 Q b)_xy.
struct RimGradient {
  double F = 0.0;
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
};
inline RimGradient rim_gradient(const RimPoint& p, const Eigen::Matrix<double, 6, 1>& q) {
  const double bx = p.b.x(), by = p.b.y();
  const double Qb0 = q[0] * bx + q[1] * by + q[2];
  const double Qb1 = q[1] * bx + q[3] * by + q[4];
  const double Qb2 = q[2] * bx + q[4] * by + q[5];
  RimGradient r;
  r.F = bx * Qb0 + by * Qb1 + Qb2;
  r.g = p.Mt * Eigen::Vector2d(2.0 * Qb0, 2.0 * Qb1);
  return r;
}

// point_residual from its parts: ng = |g| and one_over_ng = 1 / ng. Loops over many
// points take the square roots and divisions in a pass of their own (each point's
// chain through them is ~40 cycles; apart, they overlap). Same operations, same result.
inline bool point_residual_from(const RimPoint& p, const RimGradient& r, double ng, double one_over_ng,
                                double inv_sigma, double* e, double* distance_px, Eigen::Matrix<double, 1, 6>* de_dq) {
  if (!(ng > 0.0) || !std::isfinite(ng) || !std::isfinite(r.F)) return false;
  const double d = r.F * one_over_ng;
  *distance_px = d;
  *e = d * inv_sigma;
  if (de_dq) {
    const double bx = p.b.x(), by = p.b.y();
    const Eigen::Vector2d w = p.Mt.transpose() * (r.g * one_over_ng);  // d|g| = w . d(gb)
    const double inv_ng = inv_sigma * one_over_ng, c = d * inv_ng * 2.0;
    // F = b^T Q b; gb0 = 2 (q0 bx + q1 by + q2), gb1 = 2 (q1 bx + q3 by + q4).
    (*de_dq) << bx * bx * inv_ng - c * w[0] * bx, 2.0 * bx * by * inv_ng - c * (w[0] * by + w[1] * bx),
        2.0 * bx * inv_ng - c * w[0], by * by * inv_ng - c * w[1] * by, 2.0 * by * inv_ng - c * w[1], inv_ng;
  }
  return true;
}

// The scratch of rim_residuals: each point's RimGradient, |g|^2, |g| and 1 / |g|.
struct RimScratch {
  std::vector<RimGradient> grad;
  Eigen::VectorXd ng2, ng, inv_ng;
  void resize(std::size_t n) {
    grad.resize(n);
    ng2.resize(static_cast<Eigen::Index>(n));
    ng.resize(static_cast<Eigen::Index>(n));
    inv_ng.resize(static_cast<Eigen::Index>(n));
  }
};

// root[i] = sqrt(x[i]) and inv_root[i] = 1 / root[i], two at a time with SSE2: the
// same IEEE values as std::sqrt and 1.0 / r.
inline void sqrt_and_reciprocal(const double* x, std::size_t n, double* root, double* inv_root) {
  std::size_t i = 0;
#if defined(__SSE2__)
  const __m128d one = _mm_set1_pd(1.0);
  for (; i + 2 <= n; i += 2) {
    const __m128d r = _mm_sqrt_pd(_mm_loadu_pd(x + i));
    _mm_storeu_pd(root + i, r);
    _mm_storeu_pd(inv_root + i, _mm_div_pd(one, r));
  }
#endif
  for (; i < n; ++i) {
    root[i] = std::sqrt(x[i]);
    inv_root[i] = 1.0 / root[i];
  }
}

// point_residual over a lamp's points (anything with b and Mt), point i against the conic
// conic_at(points[i]), each result handed to use(i, e, distance_px, de_dq) in order. In
// three passes: the gradients, their norms and reciprocals, the residuals. In one loop
// each point's chain waits on its square root and division (~40 cycles); in a pass of
// their own they overlap (~15% of a refinement's time). Same operations, same values.
// False at the first point whose conic gradient vanishes (scratch: sized >= points).
// Jacobian: de_dq is computed (else use gets it unset).
template <bool Jacobian, typename Point, typename ConicAt, typename Use>
bool rim_residuals(const std::vector<Point>& points, ConicAt conic_at, double inv_sigma, RimScratch* scratch, Use use) {
  const std::size_t n = points.size();
  for (std::size_t i = 0; i < n; ++i) {
    scratch->grad[i] = rim_gradient(points[i], conic_at(points[i]));
    scratch->ng2[static_cast<Eigen::Index>(i)] = scratch->grad[i].g.squaredNorm();
  }
  sqrt_and_reciprocal(scratch->ng2.data(), n, scratch->ng.data(), scratch->inv_ng.data());
  Eigen::Matrix<double, 1, 6> de_dq;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Index k = static_cast<Eigen::Index>(i);
    double e = 0.0, d = 0.0;
    if (!point_residual_from(points[i], scratch->grad[i], scratch->ng[k], scratch->inv_ng[k], inv_sigma, &e, &d,
                             Jacobian ? &de_dq : nullptr))
      return false;
    use(i, e, d, de_dq);
  }
  return true;
}

// Whitened Sampson distance of one point and its derivative with respect to q.
// Returns false when the conic's gradient vanishes at the point.
inline bool point_residual(const RimPoint& p, const Eigen::Matrix<double, 6, 1>& q, double inv_sigma, double* e,
                           double* distance_px, Eigen::Matrix<double, 1, 6>* de_dq) {
  const RimGradient r = rim_gradient(p, q);
  const double ng = r.g.norm();
  return point_residual_from(p, r, ng, 1.0 / ng, inv_sigma, e, distance_px, de_dq);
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
