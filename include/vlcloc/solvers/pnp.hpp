// Full 6-DoF pose from two or more lamps without an angle sensor.
//
// 1. Each lamp's image conic, back-projected, is a cone whose circular sections
//    have one of two plane normals (the classic "circle pose" two-fold ambiguity:
//    Safaee-Rad et al., IEEE T-RA 1992; Kanatani, "Geometric Computation for
//    Machine Vision", ch. 8). All lamps share the ceiling, so the candidate on
//    which the lamps agree is the ceiling's normal = "up" in the camera frame.
// 2. With that normal as gravity, solve_multi_lamp_gravity (solvers/exact.hpp)
//    gives yaw and position in closed form and drops a misidentified lamp.
//    With two lamps this is the answer: two centres give four equations for six
//    unknowns, so the tilt can only come from the conics' shapes (the rim-point
//    refinement, refinement.hpp, makes the most of them).
// 3. With three or more, the conic shape of a small lamp gives its normal only to
//    a few degrees, the spread of the lamps' centres much better; so the pose is refined by
//    Gauss-Newton on the lamps' centre reprojection, where each centre's image is
//    the pole of the current vanishing line (exact.hpp, step a), recomputed from
//    the current pose in an outer loop. All steps are exact on exact data.
#pragma once

#include <vlcloc/common.hpp>
#include <vlcloc/conic.hpp>
#include <vlcloc/observation.hpp>
#include <vlcloc/pose.hpp>
#include <vlcloc/solvers/exact.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace vlcloc {

// The two plane normals (unit, camera frame, pointing from the camera towards
// the disk's plane) for which the cone of a disk's image conic has circular
// sections. Equal when the camera looks squarely at the disk.
struct DiskNormals {
  Reason reason = Reason::kInvalidInput;
  std::array<Eigen::Vector3d, 2> n{{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}};
  bool ok() const noexcept { return reason == Reason::kOk; }
};

inline DiskNormals disk_plane_normals(const Eigen::Matrix3d& K, const ImageConic& conic) noexcept {
  DiskNormals out;
  if (!detail::valid_K(K) || !is_finite(conic.C)) return out;
  out.reason = Reason::kDegenerateGeometry;
  Eigen::Matrix3d Q = detail::normalized_conic(K, conic.C);
  const double scale = Q.norm();
  if (!(scale > 0.0)) return out;
  Q /= scale;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(Q);
  if (es.info() != Eigen::Success) return out;
  Eigen::Vector3d ev = es.eigenvalues();  // ascending
  Eigen::Matrix3d V = es.eigenvectors();
  // Signature (+, +, -): two eigenvalues of one sign; flip Q's sign so that the
  // odd one out is negative: l1 >= l2 > 0 > l3.
  if (ev(1) < 0.0) {
    ev = -ev;
    ev.reverseInPlace();
    V.rowwise().reverseInPlace();
  }
  const double l1 = ev(2), l2 = ev(1), l3 = ev(0);
  if (!(l2 > 1e-12) || !(l3 < -1e-12)) return out;  // not a real cone (not an ellipse)
  Eigen::Vector3d v1 = V.col(2), v3 = V.col(0);
  if (v3.z() < 0.0) v3 = -v3;  // the cone's axis points forward
  // Q - l2 I = (l1 - l2) x1^2 - (l2 - l3) x3^2 is a pair of planes through the
  // apex; the circular sections are parallel to them (the pencil's degenerate
  // member; Kanatani ch. 8), so n ~ (+-sqrt(l1 - l2), 0, sqrt(l2 - l3)) in the
  // eigenbasis.
  const double a = std::sqrt((l1 - l2) / (l1 - l3)), c = std::sqrt((l2 - l3) / (l1 - l3));
  out.n[0] = (a * v1 + c * v3).normalized();
  out.n[1] = (-a * v1 + c * v3).normalized();
  if (!is_finite(out.n[0]) || !is_finite(out.n[1])) return out;
  out.reason = Reason::kOk;
  return out;
}

struct PnpOptions {
  ExactOptions exact;         // outlier rejection and residual of the gravity step
  int outer_iterations = 3;   // poles recomputed from the current pose
  int gn_iterations = 10;     // Gauss-Newton steps per outer iteration
  bool refine = true;         // false: stop after the conic-normal closed form
};

namespace detail {

// Gauss-Newton on sum_i |pi(R^T (L_i - t)) - m_i|^2 (normalised image units),
// R <- R exp([w]), t <- t + dt. Camera point X = R^T (L - t) moves by
// [X]x w - R^T dt. Keeps a step only if it lowers the cost.
inline void refine_centres(const Eigen::Vector3d* L, const Eigen::Vector2d* m, std::size_t k, Pose& pose,
                           int iterations) noexcept {
  const auto cost_of = [&](const Pose& p) {
    double c = 0.0;
    for (std::size_t i = 0; i < k; ++i) {
      const Eigen::Vector3d X = p.to_camera(L[i]);
      if (!(X.z() > 0.0)) return std::numeric_limits<double>::infinity();
      c += (X.head<2>() / X.z() - m[i]).squaredNorm();
    }
    return c;
  };
  double cost = cost_of(pose);
  for (int it = 0; it < iterations && cost > 0.0; ++it) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    const Eigen::Matrix3d Rt = pose.R.transpose();
    for (std::size_t i = 0; i < k; ++i) {
      const Eigen::Vector3d X = Rt * (L[i] - pose.t);
      const double iz = 1.0 / X.z();
      const Eigen::Vector2d r = X.head<2>() * iz - m[i];
      Eigen::Matrix<double, 2, 3> Jp;
      Jp << iz, 0.0, -X.x() * iz * iz, 0.0, iz, -X.y() * iz * iz;
      Eigen::Matrix3d Xx;
      Xx << 0.0, -X.z(), X.y(), X.z(), 0.0, -X.x(), -X.y(), X.x(), 0.0;
      Eigen::Matrix<double, 2, 6> J;
      J.leftCols<3>() = Jp * Xx;
      J.rightCols<3>() = -Jp * Rt;
      H.noalias() += J.transpose() * J;
      g.noalias() += J.transpose() * r;
    }
    Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(H);
    if (ldlt.info() != Eigen::Success) return;
    const Eigen::Matrix<double, 6, 1> d = -ldlt.solve(g);
    if (!is_finite(d)) return;
    Pose next = pose;
    const Eigen::Vector3d w = d.head<3>();
    if (w.norm() > 0.0) next.R = pose.R * Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    next.t = pose.t + d.tail<3>();
    const double c = cost_of(next);
    if (!(c < cost)) return;  // converged (or a degenerate direction, e.g. collinear lamps)
    pose = next;
    cost = c;
  }
}

}  // namespace detail

// 6-DoF pose of the camera from n >= 3 lamps' conics, no attitude. The returned
// yaw_rad is the solved one; compass_disagreement_rad is meaningless (no compass).
inline ExactSolution solve_pnp_lamps(const Eigen::Matrix3d& K, Span<const LampObservation> lamps,
                                     const PnpOptions& opt = {}) noexcept {
  const LampObservation* obs = lamps.data();
  const std::size_t n = lamps.size();
  if (n < 2) return detail::exact_fail(Reason::kNotEnoughLamps, "PnP needs 2 or more lamps");
  if (n > kMaxExactLamps) return detail::exact_fail(Reason::kInvalidInput, "more than 64 lamps");
  if (!detail::valid_K(K)) return detail::exact_fail(Reason::kInvalidInput, "bad camera matrix");
  // Step 1: the ceiling normal the lamps agree on.
  std::array<DiskNormals, kMaxExactLamps> normals;
  std::size_t usable = 0;
  for (std::size_t i = 0; i < n; ++i) {
    normals[i] = disk_plane_normals(K, obs[i].conic);
    usable += normals[i].ok();
  }
  if (usable < 2) return detail::exact_fail(Reason::kDegenerateGeometry, "fewer than two lamps have a usable conic");
  const auto closest = [&](std::size_t j, const Eigen::Vector3d& seed) {
    const auto& c = normals[j].n;
    return (c[0] - seed).squaredNorm() <= (c[1] - seed).squaredNorm() ? c[0] : c[1];
  };
  double best_cost = std::numeric_limits<double>::infinity();
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    if (!normals[i].ok()) continue;
    for (const auto& seed : normals[i].n) {
      double cost = 0.0;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (std::size_t j = 0; j < n; ++j) {
        if (!normals[j].ok()) continue;
        const Eigen::Vector3d c = closest(j, seed);
        cost += (c - seed).squaredNorm();
        sum += c;
      }
      if (cost < best_cost) {
        best_cost = cost;
        up = sum.normalized();
      }
    }
  }
  if (!is_finite(up) || !(up.norm() > 0.5)) return detail::exact_fail(Reason::kDegenerateGeometry, "no common normal");
  // Step 2: closed form with that normal as gravity, yaw free.
  AttitudeMeasurement att;
  att.R_map_cam = gravity_frame_from_up(up);
  att.has_yaw = false;
  ExactOptions eo = opt.exact;
  eo.max_compass_disagreement_rad = 0.0;
  ExactSolution s = solve_multi_lamp_gravity(K, lamps, att, eo);
  if (!s.ok()) return s;
  if (s.lamps_used < 3 || !opt.refine) {
    s.compass_disagreement_rad = 0.0;
    return s;
  }
  // Step 3: refine on the centres (poles of the current vanishing line).
  std::array<Eigen::Vector3d, kMaxExactLamps> L;
  std::array<Eigen::Vector2d, kMaxExactLamps> m;
  Pose pose = s.map_from_cam;
  for (int outer = 0; outer < opt.outer_iterations; ++outer) {
    const Eigen::Vector3d up_cam = up_in_camera(pose.R);
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!((s.inlier_mask >> i) & 1u)) continue;
      // Pole of the vanishing line (normalised coordinates: the line is up_cam).
      const Eigen::Vector3d x = detail::normalized_conic(K, obs[i].conic.C).fullPivLu().solve(up_cam);
      if (!(std::abs(x.z()) > 0.0) || !is_finite(x)) continue;
      L[k] = obs[i].lamp_position_m;
      m[k] = x.head<2>() / x.z();
      ++k;
    }
    if (k < 3) break;
    detail::refine_centres(L.data(), m.data(), k, pose, opt.gn_iterations);
  }
  if (!is_finite(pose.R) || !is_finite(pose.t)) return s;  // keep the closed form
  s.map_from_cam = pose;
  s.yaw_rad = yaw_of(pose.R);
  s.compass_disagreement_rad = 0.0;
  if (opt.exact.compute_residual)
    s.residual_px = conic_reprojection_residual_px(K, s.map_from_cam, lamps, s.inlier_mask);
  return s;
}

}  // namespace vlcloc
