// A pose's parameter block in the refinement and the survey, x = (t, dtheta), 6
// numbers: R_map_cam = Exp(dtheta) R_ref, the optical centre t (map frame). Exp for
// any scalar type (double, Dual from src/dual.hpp, ceres::Jet), with no Ceres header.
// Internal: not installed.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <limits>

namespace vlcloc::detail {

// Exp of the rotation vector w (Rodrigues: R = cos th I + sin th [u]x + (1 - cos th) u u^T,
// u = w / th), in the order of operations of ceres::AngleAxisToRotationMatrix, so the
// Ceres backend and the survey keep their numbers. Below th^2 = eps the first-order
// I + [w]x, whose derivative at 0 is exact (the dense backend differentiates at 0).
template <typename T>
Eigen::Matrix<T, 3, 3> rotation_from_vector(const T* w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T one(1.0);
  const T th2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
  Eigen::Matrix<T, 3, 3> R;
  if (th2 > T(std::numeric_limits<double>::epsilon())) {
    const T th = sqrt(th2);
    const T wx = w[0] / th, wy = w[1] / th, wz = w[2] / th;
    const T c = cos(th), s = sin(th);
    R(0, 0) = c + wx * wx * (one - c);
    R(1, 0) = wz * s + wx * wy * (one - c);
    R(2, 0) = -wy * s + wx * wz * (one - c);
    R(0, 1) = wx * wy * (one - c) - wz * s;
    R(1, 1) = c + wy * wy * (one - c);
    R(2, 1) = wx * s + wy * wz * (one - c);
    R(0, 2) = wy * s + wx * wz * (one - c);
    R(1, 2) = -wx * s + wy * wz * (one - c);
    R(2, 2) = c + wz * wz * (one - c);
  } else {
    R(0, 0) = one;
    R(1, 0) = w[2];
    R(2, 0) = -w[1];
    R(0, 1) = -w[2];
    R(1, 1) = one;
    R(2, 1) = w[0];
    R(0, 2) = w[1];
    R(1, 2) = -w[0];
    R(2, 2) = one;
  }
  return R;
}

// R = Exp(dtheta) * R_ref. Exp held row-major, as the Ceres code it replaces held it
// (a product's rounding depends on the operands' storage order).
template <typename T>
Eigen::Matrix<T, 3, 3> rotation_from(const T* dtheta, const Eigen::Matrix3d& R_ref) {
  const Eigen::Matrix<T, 3, 3, Eigen::RowMajor> E = rotation_from_vector(dtheta);
  return E * R_ref.cast<T>();
}

}  // namespace vlcloc::detail
