// Direct least-squares ellipse fit to edge points.
//
// Fitzgibbon, Pilu & Fisher, "Direct least square fitting of ellipses" (PAMI 1999)
// minimise the algebraic distance sum (a x^2 + b xy + c y^2 + d x + e y + f)^2
// under the ellipse constraint 4ac - b^2 = 1. Halir & Flusser, "Numerically
// stable direct least squares fitting of ellipses" (WSCG 1998) split the scatter
// matrix into its quadratic and linear parts so that only a 3x3 eigenproblem
// remains; that is what this file implements. Points are first centred and
// scaled (Hartley-style) so that pixel coordinates of ~1000 do not ruin the
// conditioning of the 6x6 scatter matrix.
#pragma once

#include <vlcloc/common.hpp>
#include <vlcloc/conic.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

namespace vlcloc {

// Fits an ellipse to n >= 5 pixels. nullopt when the points are too few, not
// finite, (nearly) collinear, or no ellipse fits them. Pure, no allocation.
inline std::optional<ImageConic> fit_conic_direct(const Eigen::Vector2d* points, std::size_t n) noexcept {
  if (points == nullptr || n < 5) return std::nullopt;
  // Conditioning: centre on the mean, scale to unit RMS distance.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    if (!is_finite(points[i])) return std::nullopt;
    mean += points[i];
  }
  mean /= static_cast<double>(n);
  double ms = 0.0;
  for (std::size_t i = 0; i < n; ++i) ms += (points[i] - mean).squaredNorm();
  ms /= static_cast<double>(n);
  if (!(ms > 0.0) || !is_finite(ms)) return std::nullopt;
  const double scale = 1.0 / std::sqrt(ms);

  // Scatter matrices S1 = D1^T D1, S2 = D1^T D2, S3 = D2^T D2 with the quadratic
  // design rows D1 = (x^2, xy, y^2) and linear rows D2 = (x, y, 1) (H&F eq. 9).
  Eigen::Matrix3d S1 = Eigen::Matrix3d::Zero(), S2 = Eigen::Matrix3d::Zero(), S3 = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d q = (points[i] - mean) * scale;
    const Eigen::Vector3d d1(q.x() * q.x(), q.x() * q.y(), q.y() * q.y());
    const Eigen::Vector3d d2(q.x(), q.y(), 1.0);
    S1.noalias() += d1 * d1.transpose();
    S2.noalias() += d1 * d2.transpose();
    S3.noalias() += d2 * d2.transpose();
  }
  Eigen::FullPivLU<Eigen::Matrix3d> lu3(S3);
  if (!lu3.isInvertible()) return std::nullopt;  // collinear points
  // T = -S3^-1 S2^T gives the linear part a2 = T a1 (H&F eq. 14); the reduced
  // scatter matrix M = C1^-1 (S1 + S2 T) with C1 the constraint 4ac - b^2 (eq. 15-17).
  const Eigen::Matrix3d T = -lu3.solve(S2.transpose());
  const Eigen::Matrix3d Mr = S1 + S2 * T;
  Eigen::Matrix3d M;
  M.row(0) = 0.5 * Mr.row(2);
  M.row(1) = -Mr.row(1);
  M.row(2) = 0.5 * Mr.row(0);
  Eigen::EigenSolver<Eigen::Matrix3d> es(M);
  if (es.info() != Eigen::Success) return std::nullopt;
  // The ellipse is the (unique) eigenvector with 4ac - b^2 > 0 (H&F eq. 18).
  int best = -1;
  double best_cond = 0.0;
  Eigen::Vector3d a1 = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d v = es.eigenvectors().col(k).real();
    const double cond = 4.0 * v(0) * v(2) - v(1) * v(1);
    if (cond > best_cond && is_finite(v)) {
      best_cond = cond;
      best = k;
      a1 = v;
    }
  }
  if (best < 0) return std::nullopt;
  const Eigen::Vector3d a2 = T * a1;
  Eigen::Matrix3d Cn;
  Cn << a1(0), 0.5 * a1(1), 0.5 * a2(0),  //
      0.5 * a1(1), a1(2), 0.5 * a2(1),    //
      0.5 * a2(0), 0.5 * a2(1), a2(2);
  // Undo the conditioning: q = N x with N = [s 0 -s mx; 0 s -s my; 0 0 1], C = N^T Cn N.
  Eigen::Matrix3d N;
  N << scale, 0.0, -scale * mean.x(), 0.0, scale, -scale * mean.y(), 0.0, 0.0, 1.0;
  const auto conic = normalize_conic(N.transpose() * Cn * N);
  if (!conic || !ellipse_from_conic(*conic)) return std::nullopt;
  return conic;
}

inline std::optional<ImageConic> fit_conic_direct(const std::vector<Eigen::Vector2d>& points) noexcept {
  return fit_conic_direct(points.data(), points.size());
}

}  // namespace vlcloc
