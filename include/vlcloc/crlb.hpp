// Cramer-Rao bound on the camera pose from the lamps' rim points plus the angle
// sensor, so accuracy can be stated as a ratio to the limit (docs/refinement.md).
//
// Measurement model (the one refine_pose assumes): rim point k of a lamp is the
// projection (with distortion) of c + r (cos th_k, sin th_k, 0) plus isotropic
// Gaussian noise of rim_sigma_px per image axis; th_k is a nuisance parameter.
// Eliminating th_k (Schur complement) leaves, per point, the information of the
// noise component along the projected rim's normal n_k only:
//   I += J_k^T n_k n_k^T J_k / sigma^2,  J_k = d pixel / d pose at fixed th_k.
// The angle sensor adds diag(1/sg^2, 1/sg^2, 1/sy^2) on the rotation (gravity on
// the two tilt axes, the compass on yaw). Pose perturbation as in
// RefinementResult::covariance: (x, y, z, rot x, rot y, rot z) in the map frame,
// rotation on the left: R = Exp(dtheta) R_truth.
#pragma once

#include <vlcloc/attitude.hpp>
#include <vlcloc/camera.hpp>
#include <vlcloc/common.hpp>
#include <vlcloc/pose.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <cmath>
#include <string>
#include <vector>

namespace vlcloc {

struct CrlbResult {
  Reason reason = Reason::kInvalidInput;  // kDegenerateGeometry: a rim point does not project, or the
  std::string why;                        // information is singular (the lamps and sensor leave the pose free)
  Eigen::Matrix<double, 6, 6> fisher_information = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> covariance_bound = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Vector3d position_sigma_bound_m = Eigen::Vector3d::Zero();  // per map axis
  double position_rmse_bound_m = 0.0;  // sqrt(trace of the position block)
  double rotation_rmse_bound_rad = 0.0;
  bool ok() const noexcept { return reason == Reason::kOk; }
};

// Bound for `rim_points_per_lamp` points at equal rim angles 2 pi k / n on each
// lamp (every lamp of radius `lamp_radius_m`). `prior` may be null (no sensor);
// its R_map_cam is not used (the information is evaluated at the truth), only
// its sigmas and has_yaw.
inline CrlbResult pose_crlb(const Camera& camera, const std::vector<Eigen::Vector3d>& lamp_positions,
                            double lamp_radius_m, const Pose& truth, int rim_points_per_lamp, double rim_sigma_px,
                            const AttitudeMeasurement* prior) {
  CrlbResult out;
  const auto fail = [&out](Reason r, const char* why) {
    out.reason = r;
    out.why = why;
    return out;
  };
  if (!(rim_sigma_px > 0.0) || !(lamp_radius_m > 0.0) || rim_points_per_lamp < 1 || !is_finite(truth.R) ||
      !is_finite(truth.t))
    return fail(Reason::kInvalidInput, "rim sigma, lamp radius and point count must be > 0, the pose finite");
  if (!is_finite(camera.K)) return fail(Reason::kInvalidInput, "camera matrix not finite");
  for (const Eigen::Vector3d& c : lamp_positions)
    if (!is_finite(c)) return fail(Reason::kInvalidInput, "a lamp position is not finite");
  if (prior && (std::isnan(prior->gravity_sigma_rad) || std::isnan(prior->yaw_sigma_rad)))
    return fail(Reason::kInvalidInput, "the prior's sigmas are NaN");
  const Eigen::Matrix2d K2 = camera.K.topLeftCorner<2, 2>();
  const Eigen::Matrix3d Rt = truth.R.transpose();
  Eigen::Matrix<double, 6, 6> I = Eigen::Matrix<double, 6, 6>::Zero();
  const double w = 1.0 / (rim_sigma_px * rim_sigma_px);
  for (const Eigen::Vector3d& c : lamp_positions) {
    for (int k = 0; k < rim_points_per_lamp; ++k) {
      const double th = 2.0 * kPi * k / rim_points_per_lamp;
      const Eigen::Vector3d X = c + lamp_radius_m * Eigen::Vector3d(std::cos(th), std::sin(th), 0.0);
      const Eigen::Vector3d v = X - truth.t;
      const Eigen::Vector3d Xc = Rt * v;
      if (!(Xc.z() > 0.0)) return fail(Reason::kDegenerateGeometry, "a rim point is behind the camera");
      const Eigen::Vector2d xn = Xc.head<2>() / Xc.z();
      Eigen::Matrix<double, 2, 3> dxn;
      dxn << 1.0 / Xc.z(), 0.0, -xn.x() / Xc.z(), 0.0, 1.0 / Xc.z(), -xn.y() / Xc.z();
      const Eigen::Matrix<double, 2, 3> dp_dXc = K2 * distort_normalized_jacobian(camera.distortion, xn) * dxn;
      // X_c = R^T (X - t): d/dt = -R^T; left rotation Exp(d) R: X_c += R^T [v]x d.
      const Eigen::Matrix3d vx = skew(v);
      Eigen::Matrix<double, 3, 6> dXc;
      dXc.leftCols<3>() = -Rt;
      dXc.rightCols<3>() = Rt * vx;
      const Eigen::Matrix<double, 2, 6> J = dp_dXc * dXc;
      // The rim's tangent in the image; the normal is its perpendicular.
      const Eigen::Vector3d dX_dth = lamp_radius_m * Eigen::Vector3d(-std::sin(th), std::cos(th), 0.0);
      const Eigen::Vector2d tangent = dp_dXc * (Rt * dX_dth);
      if (!(tangent.norm() > 0.0)) return fail(Reason::kDegenerateGeometry, "a rim is seen edge-on");
      const Eigen::Vector2d n = Eigen::Vector2d(-tangent.y(), tangent.x()).normalized();
      const Eigen::Matrix<double, 1, 6> row = n.transpose() * J;
      I.noalias() += w * row.transpose() * row;
    }
  }
  if (prior) {
    if (prior->gravity_sigma_rad > 0.0) {
      I(3, 3) += 1.0 / (prior->gravity_sigma_rad * prior->gravity_sigma_rad);
      I(4, 4) += 1.0 / (prior->gravity_sigma_rad * prior->gravity_sigma_rad);
    }
    if (prior->has_yaw && prior->yaw_sigma_rad > 0.0) I(5, 5) += 1.0 / (prior->yaw_sigma_rad * prior->yaw_sigma_rad);
  }
  out.fisher_information = I;
  if (!is_finite(I)) return fail(Reason::kDegenerateGeometry, "the information is not finite");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(I);
  const Eigen::Matrix<double, 6, 1> l = es.eigenvalues();
  if (es.info() != Eigen::Success || !(l.minCoeff() > 1e-12 * l.maxCoeff()))
    return fail(Reason::kDegenerateGeometry, "the information is singular: these lamps and sensor leave the pose free");
  out.covariance_bound = es.eigenvectors() * l.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  out.position_sigma_bound_m = out.covariance_bound.diagonal().head<3>().cwiseSqrt();
  out.position_rmse_bound_m = std::sqrt(out.covariance_bound.topLeftCorner<3, 3>().trace());
  out.rotation_rmse_bound_rad = std::sqrt(out.covariance_bound.bottomRightCorner<3, 3>().trace());
  out.reason = Reason::kOk;
  return out;
}

}  // namespace vlcloc
