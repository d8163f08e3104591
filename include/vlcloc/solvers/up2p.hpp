// Upright two-point pose: two lamp centres + gravity (known roll and pitch), the
// yaw and the position unknown (PoseLib's `up2p`, here in the map frame with z up).
//
// With the sensor's attitude R_s (its yaw need not be right) each measured centre
// gives a ray v_i = R_s K^-1 (u_i, 1) in a gravity-aligned frame, and the lamp is at
//   L_i = t + Rz(psi) lambda_i v_i.
// Rotations about z keep heights and horizontal lengths, so with dL = L_1 - L_2:
//   lambda_1 v1_z - lambda_2 v2_z = dL_z              (linear)
//   |lambda_1 v1_xy - lambda_2 v2_xy|^2 = |dL_xy|^2    (quadratic)
// One depth from the first, the other from the quadratic: at most two solutions in
// closed form; then psi is the angle from lambda_1 v1_xy - lambda_2 v2_xy to dL_xy and
// t = L_1 - Rz(psi) lambda_1 v_1. Lamps at one height give one solution with positive
// depths (the other is the camera's mirror image above the ceiling); lamps at two
// heights may give two, decided by the compass (the smaller yaw correction) or left
// as kAmbiguous without one. The measured centres are corrected for the
// ellipse-centre offset (centres.hpp) at the solved pose and solved again
// (Up2pOptions::bias_rounds), exact on exact data.
#pragma once

#include <vlcloc/attitude.hpp>
#include <vlcloc/common.hpp>
#include <vlcloc/pose.hpp>
#include <vlcloc/solvers/centres.hpp>
#include <vlcloc/solvers/exact.hpp>

#include <Eigen/Core>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace vlcloc {

struct Up2pOptions {
  int bias_rounds = 8;  // most rounds of the ellipse-centre correction (centres.hpp)
  // > 0 and the attitude has_yaw: kOutlier when the chosen pose's yaw differs from
  // the compass's by more than this. Off by default.
  double max_compass_disagreement_rad = 0.0;
};

namespace detail {

// The closed form for rays v_1, v_2 (gravity frame) and lamps L_1, L_2: up to two
// (psi, t) pairs with positive depths and both lamps above the camera.
struct UprightPose {
  double psi = 0.0;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

inline int up2p_minimal(const Eigen::Vector3d& v1, const Eigen::Vector3d& v2, const Eigen::Vector3d& L1,
                        const Eigen::Vector3d& L2, std::array<UprightPose, 2>& out) noexcept {
  const Eigen::Vector3d dL = L1 - L2;
  const double D2 = dL.head<2>().squaredNorm();
  // lambda_a = alpha lambda_b + beta; d = lambda_b p + q is lambda_1 v1_xy - lambda_2 v2_xy.
  const bool solve_for_1 = std::abs(v2.z()) >= std::abs(v1.z());  // lambda_1 is the free one
  double alpha, beta;
  Eigen::Vector2d p, q;
  if (solve_for_1) {  // lambda_2 = alpha lambda_1 + beta
    if (!(std::abs(v2.z()) > 0.0)) return 0;
    alpha = v1.z() / v2.z();
    beta = -dL.z() / v2.z();
    p = v1.head<2>() - alpha * v2.head<2>();
    q = -beta * v2.head<2>();
  } else {  // lambda_1 = alpha lambda_2 + beta
    alpha = v2.z() / v1.z();
    beta = dL.z() / v1.z();
    p = alpha * v1.head<2>() - v2.head<2>();
    q = beta * v1.head<2>();
  }
  const double a = p.squaredNorm(), b = p.dot(q), c = q.squaredNorm() - D2;
  if (!(a > 0.0)) return 0;
  const double disc = b * b - a * c;
  if (disc < -1e-12 * (b * b + std::abs(a * c))) return 0;
  const double sq = std::sqrt(std::max(0.0, disc));
  std::array<double, 2> roots{};
  int nr = 0;
  const double h = -(b + std::copysign(sq, b));
  if (h != 0.0) {
    roots[nr++] = h / a;
    roots[nr++] = c / h;
  } else {
    roots[nr++] = 0.0;  // b = 0 and c = 0
  }
  if (nr == 2 && sq == 0.0) nr = 1;  // a double root
  int n = 0;
  for (int k = 0; k < nr; ++k) {
    const double free_depth = roots[k];
    const double other = alpha * free_depth + beta;
    const double l1 = solve_for_1 ? free_depth : other, l2 = solve_for_1 ? other : free_depth;
    // In front of the camera, and each lamp above it (the lamps face down).
    if (!(l1 > 0.0) || !(l2 > 0.0) || !(l1 * v1.z() > 0.0) || !(l2 * v2.z() > 0.0)) continue;
    const Eigen::Vector2d d = (l1 * v1 - l2 * v2).head<2>();
    const double cross = d.x() * dL.y() - d.y() * dL.x(), dot = d.dot(dL.head<2>());
    if (!(std::hypot(cross, dot) > 0.0)) continue;
    UprightPose u;
    u.psi = std::atan2(cross, dot);
    u.t = L1 - rot_z(u.psi) * (l1 * v1);
    if (!is_finite(u.t) || !is_finite(u.psi)) continue;
    out[n++] = u;
  }
  return n;
}

inline Pose upright_pose(const UprightPose& u, const Eigen::Matrix3d& R_sensor) noexcept {
  return Pose{rot_z(u.psi) * R_sensor, u.t};
}

}  // namespace detail

// Two lamp centres + gravity. All solutions come back (at most two), best first:
// with a compass (att.has_yaw) the one needing the smaller yaw correction; without,
// two physical solutions are kAmbiguous (poses filled). Pure; no allocation when it succeeds.
inline CentreSolution solve_up2p_centres(const Eigen::Matrix3d& K, Span<const LampCentreObservation> lamps,
                                         const AttitudeMeasurement& att, const Up2pOptions& opt = {}) noexcept {
  if (lamps.size() != 2) return detail::centre_fail(Reason::kInvalidInput, "up2p takes two lamp centres");
  const LampCentreObservation &a = lamps[0], &b = lamps[1];
  if (!detail::is_rotation(att.R_map_cam)) return detail::centre_fail(Reason::kInvalidInput, "attitude is not a rotation");
  if (!detail::valid_centre_K(K)) return detail::centre_fail(Reason::kInvalidInput, "bad camera matrix");
  if (!detail::valid_centre_obs(a) || !detail::valid_centre_obs(b))
    return detail::centre_fail(Reason::kInvalidInput, "a centre, lamp position or radius is not finite (or radius < 0)");
  if (!((a.lamp_position_m - b.lamp_position_m).head<2>().squaredNorm() > 1e-12))
    return detail::centre_fail(Reason::kDegenerateGeometry, "the two lamps are on one vertical (yaw undefined)");
  const Eigen::Matrix3d K_inv = K.inverse();
  const Eigen::Matrix3d& Rs = att.R_map_cam;
  const auto rays = [&](const Pose* at, Eigen::Vector3d& v1, Eigen::Vector3d& v2) {
    const Eigen::Vector2d m1 = at ? detail::bias_corrected_px(K, *at, a) : a.center_px;
    const Eigen::Vector2d m2 = at ? detail::bias_corrected_px(K, *at, b) : b.center_px;
    v1 = Rs * (K_inv * m1.homogeneous());
    v2 = Rs * (K_inv * m2.homogeneous());
    return is_finite(v1) && is_finite(v2) && v1.normalized().cross(v2.normalized()).norm() > 1e-12;
  };
  Eigen::Vector3d v1, v2;
  if (!rays(nullptr, v1, v2)) return detail::centre_fail(Reason::kDegenerateGeometry, "the two centres coincide in the image");
  std::array<detail::UprightPose, 2> sol;
  const int ns = detail::up2p_minimal(v1, v2, a.lamp_position_m, b.lamp_position_m, sol);
  if (ns == 0) return detail::centre_fail(Reason::kDegenerateGeometry, "no pose puts the camera below both lamps");
  const bool any_radius = a.lamp_radius_m > 0.0 || b.lamp_radius_m > 0.0;
  CentreSolution s;
  for (int k = 0; k < ns; ++k) {
    detail::UprightPose u = sol[k];
    // Correct the centres at this solution and solve again; keep the nearest solution.
    for (int round = 0; any_radius && round < opt.bias_rounds; ++round) {
      const Pose at = detail::upright_pose(u, Rs);
      std::array<detail::UprightPose, 2> next;
      if (!rays(&at, v1, v2)) break;
      const int nn = detail::up2p_minimal(v1, v2, a.lamp_position_m, b.lamp_position_m, next);
      if (nn == 0) break;
      int pick = 0;
      if (nn == 2 && (next[1].t - u.t).norm() < (next[0].t - u.t).norm()) pick = 1;
      const double moved = (next[pick].t - u.t).norm();
      u = next[pick];
      if (!(moved > 1e-13 * (1.0 + u.t.norm()))) break;  // converged: each round gains ~3 digits
    }
    CentrePose cp;
    cp.map_from_cam = detail::upright_pose(u, Rs);
    cp.compass_disagreement_rad = att.has_yaw ? wrap_pi(u.psi) : 0.0;
    const double r1 = centre_reprojection_miss_px(K, cp.map_from_cam, a);
    const double r2 = centre_reprojection_miss_px(K, cp.map_from_cam, b);
    cp.residual_px = std::sqrt(0.5 * (r1 * r1 + r2 * r2));
    if (!is_finite(cp.residual_px) || !is_finite(cp.map_from_cam.R)) continue;
    s.poses[s.count++] = cp;
  }
  if (s.count == 0) return detail::centre_fail(Reason::kDegenerateGeometry, "no pose puts the camera below both lamps");
  if (s.count == 2 && std::abs(s.poses[1].compass_disagreement_rad) < std::abs(s.poses[0].compass_disagreement_rad))
    std::swap(s.poses[0], s.poses[1]);
  s.inlier_mask = 3u;
  s.lamps_used = 2;
  s.reason = Reason::kOk;
  if (s.count == 2 && !att.has_yaw) {
    s.reason = Reason::kAmbiguous;
    s.why = "two poses fit (lamps at two heights); the compass would decide";
  } else if (opt.max_compass_disagreement_rad > 0.0 && att.has_yaw &&
             std::abs(s.poses[0].compass_disagreement_rad) > opt.max_compass_disagreement_rad) {
    s.reason = Reason::kOutlier;
    s.why = "solved yaw disagrees with the compass";
  }
  return s;
}

}  // namespace vlcloc
