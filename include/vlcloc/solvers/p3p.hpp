// Full 6-DoF pose from three or more lamp centres, no attitude (PnP on the centres).
//
// Minimal case (three centres), after Lambda Twist (Persson & Nordberg, ECCV 2018):
// with unit bearings y_i and depths L = (l1, l2, l3), the three distance equations
//   l_i^2 + l_j^2 - 2 b_ij l_i l_j = a_ij,  b_ij = y_i . y_j,  a_ij = |X_i - X_j|^2,
// are quadrics L^T M_ij L = a_ij. Two homogeneous combinations, D1 = a23 M12 - a12 M23
// and D2 = a23 M13 - a13 M23, vanish on every solution, and so does D0 = D1 + g D2 for
// a root g of the cubic det(D1 + g D2) = 0, which makes D0 rank 2: L^T D0 L = 0 is a
// pair of planes through the origin (from D0's eigenvectors). On each plane the
// solutions are the two directions where D1 (or D2) vanishes too (a quadratic), scaled
// to satisfy one distance equation: at most four, all real ones found without a
// quartic. The depths are polished by Gauss-Newton on the three equations and the
// pose is the rigid fit of the camera points l_i y_i to the map points (Kabsch;
// Umeyama, PAMI 1991, without scale), exact on exact data.
//
// Three or more centres: every triple (up to P3pOptions::max_triples) is a
// hypothesis scored on all centres; the best consensus (most centres within
// outlier_threshold_px, then the smallest truncated miss) is polished by
// Gauss-Newton on all its centres' reprojection (pnp.hpp, detail::refine_centres),
// with the ellipse-centre correction of centres.hpp re-evaluated at the polished
// pose. Distinct hypotheses are polished too and returned with their errors.
//
// The lamps face down, so a pose with the camera above a lamp it uses is dropped
// (three coplanar points always have the camera's mirror image in their plane as a
// second solution: that is the one this removes).
#pragma once

#include <vlcloc/common.hpp>
#include <vlcloc/pose.hpp>
#include <vlcloc/solvers/centres.hpp>
#include <vlcloc/solvers/pnp.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace vlcloc {

struct P3pOptions {
  // n >= 4: a lamp whose centre misses a hypothesis by more than this (ideal pixels)
  // is not its inlier (a wrong ID is typically > 100 px off; noise ~1 px).
  double outlier_threshold_px = 10.0;
  std::size_t max_triples = 120;  // hypotheses tried for n >= 4 (all triples up to n = 9)
  int gn_iterations = 10;         // Gauss-Newton steps of each polish round
  int bias_rounds = 8;            // most rounds of the ellipse-centre correction (centres.hpp)
};

namespace detail {

// Real roots of c3 x^3 + c2 x^2 + c1 x + c0, each polished by two Newton steps.
inline int real_cubic_roots(double c3, double c2, double c1, double c0, std::array<double, 3>& roots) noexcept {
  const double scale = std::max({std::abs(c3), std::abs(c2), std::abs(c1), std::abs(c0)});
  if (!(scale > 0.0) || !is_finite(scale)) return 0;
  int n = 0;
  if (std::abs(c3) < 1e-14 * scale) {  // quadratic (or linear)
    if (std::abs(c2) < 1e-14 * scale) {
      if (!(std::abs(c1) > 0.0)) return 0;
      roots[n++] = -c0 / c1;
    } else {
      const double disc = c1 * c1 - 4.0 * c2 * c0;
      if (disc < 0.0) return 0;
      const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
      roots[n++] = q / c2;
      if (q != 0.0) roots[n++] = c0 / q;
    }
  } else {
    const double a = c2 / c3, b = c1 / c3, c = c0 / c3;
    // x = y - a/3: y^3 + p y + q = 0.
    const double p = b - a * a / 3.0, q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
    const double disc = q * q / 4.0 + p * p * p / 27.0;
    if (disc > 0.0) {
      const double s = std::sqrt(disc);
      roots[n++] = std::cbrt(-0.5 * q + s) + std::cbrt(-0.5 * q - s) - a / 3.0;
    } else if (p == 0.0) {
      roots[n++] = -a / 3.0;
    } else {
      const double m = 2.0 * std::sqrt(-p / 3.0);
      const double th = std::acos(std::clamp(3.0 * q / (p * m), -1.0, 1.0)) / 3.0;
      for (int k = 0; k < 3; ++k) roots[n++] = m * std::cos(th - 2.0 * kPi * k / 3.0) - a / 3.0;
    }
  }
  for (int k = 0; k < n; ++k)
    for (int it = 0; it < 2; ++it) {
      const double x = roots[k];
      const double f = ((c3 * x + c2) * x + c1) * x + c0, df = (3.0 * c3 * x + 2.0 * c2) * x + c1;
      if (std::abs(df) > 0.0 && is_finite(f / df)) roots[k] = x - f / df;
    }
  return n;
}

// Cofactor matrix (= adjugate for a symmetric matrix): columns a1 x a2, a2 x a0, a0 x a1.
inline Eigen::Matrix3d cofactor(const Eigen::Matrix3d& A) noexcept {
  Eigen::Matrix3d C;
  C.col(0) = A.col(1).cross(A.col(2));
  C.col(1) = A.col(2).cross(A.col(0));
  C.col(2) = A.col(0).cross(A.col(1));
  return C;
}

// Rigid fit X_i = R P_i + t of three or more point pairs (Kabsch).
inline bool rigid_fit(const Eigen::Vector3d* P, const Eigen::Vector3d* X, int n, Pose& pose) noexcept {
  Eigen::Vector3d pm = Eigen::Vector3d::Zero(), xm = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) pm += P[i], xm += X[i];
  pm /= n;
  xm /= n;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) H.noalias() += (P[i] - pm) * (X[i] - xm).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  Eigen::Vector3d d(1.0, 1.0, (V * U.transpose()).determinant() < 0.0 ? -1.0 : 1.0);
  pose.R = V * d.asDiagonal() * U.transpose();
  pose.t = xm - pose.R * pm;
  return is_finite(pose.R) && is_finite(pose.t);
}

// The minimal P3P: unit bearings y[3] (camera frame), map points X[3]. Fills up to
// four poses (camera-to-map), all with positive depths; returns their number.
inline int p3p_minimal(const Eigen::Vector3d* y, const Eigen::Vector3d* X, std::array<Pose, 4>& out) noexcept {
  const double a12 = (X[0] - X[1]).squaredNorm(), a13 = (X[0] - X[2]).squaredNorm(),
               a23 = (X[1] - X[2]).squaredNorm();
  const double b12 = y[0].dot(y[1]), b13 = y[0].dot(y[2]), b23 = y[1].dot(y[2]);
  Eigen::Matrix3d M12, M13, M23;
  M12 << 1.0, -b12, 0.0, -b12, 1.0, 0.0, 0.0, 0.0, 0.0;
  M13 << 1.0, 0.0, -b13, 0.0, 0.0, 0.0, -b13, 0.0, 1.0;
  M23 << 0.0, 0.0, 0.0, 0.0, 1.0, -b23, 0.0, -b23, 1.0;
  const Eigen::Matrix3d D1 = a23 * M12 - a12 * M23, D2 = a23 * M13 - a13 * M23;
  // det(D1 + g D2) = det D1 + g tr(adj(D1) D2) + g^2 tr(adj(D2) D1) + g^3 det D2.
  const Eigen::Matrix3d C1 = cofactor(D1), C2 = cofactor(D2);
  std::array<double, 3> roots{};
  const int nr = real_cubic_roots(D2.determinant(), (C2.array() * D1.array()).sum(), (C1.array() * D2.array()).sum(),
                                  D1.determinant(), roots);
  if (nr == 0) return 0;
  // Of the roots, the one whose D0 splits best into two real planes: eigenvalues
  // (0, s_a, s_b) with s_a s_b < 0 and |s_b| / |s_a| largest.
  double best_score = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d e0 = Eigen::Vector3d::Zero(), ea = e0, eb = e0;
  double sa = 0.0, sb = 0.0;
  for (int k = 0; k < nr; ++k) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(D1 + roots[k] * D2);
    if (es.info() != Eigen::Success) continue;
    std::array<int, 3> idx{0, 1, 2};
    const Eigen::Vector3d ev = es.eigenvalues();
    std::sort(idx.begin(), idx.end(), [&](int i, int j) { return std::abs(ev[i]) < std::abs(ev[j]); });
    const double s0 = ev[idx[0]], s1 = ev[idx[1]], s2 = ev[idx[2]];
    if (!(std::abs(s2) > 0.0)) continue;
    const double score = (s1 * s2 < 0.0 ? std::abs(s1) / std::abs(s2) : -std::abs(s1) / std::abs(s2)) -
                         std::abs(s0) / std::abs(s2);
    if (score > best_score) {
      best_score = score;
      e0 = es.eigenvectors().col(idx[0]);
      ea = es.eigenvectors().col(idx[2]);
      eb = es.eigenvectors().col(idx[1]);
      sa = s2;
      sb = s1;
    }
  }
  if (!(best_score > -std::numeric_limits<double>::infinity())) return 0;
  // Planes s_a (ea.L)^2 + s_b (eb.L)^2 = 0: ea.L = +-s eb.L. A semidefinite D0
  // (s = 0) leaves one double plane: the solutions are then where it is tangent.
  const double s = std::sqrt(std::max(0.0, -sb / sa));
  const double amax = std::max({a12, a13, a23});
  const Eigen::Matrix3d& Mk = amax == a12 ? M12 : (amax == a13 ? M13 : M23);
  std::array<Eigen::Vector3d, 4> found;
  int nf = 0;
  for (const double sign : {1.0, -1.0}) {
    if (sign < 0.0 && s == 0.0) break;
    const Eigen::Vector3d u = ea - sign * s * eb;
    Eigen::Vector3d w = u.cross(e0);
    if (!(w.norm() > 0.0)) continue;
    w.normalize();
    // L = alpha e0 + beta w on the plane; D1 or D2, whichever is larger there.
    double A = 0.0, B = 0.0, C = 0.0, size = -1.0;
    for (const Eigen::Matrix3d* D : {&D1, &D2}) {
      const double a = e0.dot(*D * e0), b = e0.dot(*D * w), c = w.dot(*D * w);
      const double sz = std::abs(a) + std::abs(b) + std::abs(c);
      if (sz > size) A = a, B = b, C = c, size = sz;
    }
    if (!(size > 0.0)) continue;
    const double disc = B * B - A * C;
    if (disc < -1e-12 * (B * B + std::abs(A * C))) continue;
    const double sq = std::sqrt(std::max(0.0, disc));
    std::array<Eigen::Vector3d, 2> dirs;
    int nd = 0;
    // A r^2 + 2 B r + C = 0 with the stable pair of root formulas.
    if (std::abs(A) >= std::abs(C)) {  // r = alpha / beta
      const double q = -(B + std::copysign(sq, B));
      dirs[nd++] = (q / A) * e0 + w;
      if (q != 0.0) dirs[nd++] = (C / q) * e0 + w;
    } else {  // r = beta / alpha
      const double q = -(B + std::copysign(sq, B));
      dirs[nd++] = e0 + (q / C) * w;
      if (q != 0.0) dirs[nd++] = e0 + (A / q) * w;
    }
    for (int k = 0; k < nd; ++k) {
      const double qk = dirs[k].dot(Mk * dirs[k]);
      if (!(qk > 0.0)) continue;
      Eigen::Vector3d L = std::sqrt(amax / qk) * dirs[k];
      if (L.sum() < 0.0) L = -L;
      if (!(L.minCoeff() > 0.0) || !is_finite(L)) continue;
      found[nf++] = L;
    }
  }
  int n = 0;
  for (int k = 0; k < nf; ++k) {
    Eigen::Vector3d L = found[k];
    // Gauss-Newton on the three distance equations (2-3 steps reach rounding).
    const auto residual = [&](const Eigen::Vector3d& l) {
      return Eigen::Vector3d(l[0] * l[0] + l[1] * l[1] - 2.0 * b12 * l[0] * l[1] - a12,
                             l[0] * l[0] + l[2] * l[2] - 2.0 * b13 * l[0] * l[2] - a13,
                             l[1] * l[1] + l[2] * l[2] - 2.0 * b23 * l[1] * l[2] - a23);
    };
    Eigen::Vector3d r = residual(L);
    for (int it = 0; it < 5 && r.squaredNorm() > 0.0; ++it) {
      Eigen::Matrix3d J;
      J << 2.0 * (L[0] - b12 * L[1]), 2.0 * (L[1] - b12 * L[0]), 0.0,  //
          2.0 * (L[0] - b13 * L[2]), 0.0, 2.0 * (L[2] - b13 * L[0]),   //
          0.0, 2.0 * (L[1] - b23 * L[2]), 2.0 * (L[2] - b23 * L[1]);
      const Eigen::FullPivLU<Eigen::Matrix3d> lu(J);
      if (!lu.isInvertible()) break;
      const Eigen::Vector3d next = L - lu.solve(r);
      const Eigen::Vector3d rn = residual(next);
      if (!(rn.squaredNorm() < r.squaredNorm()) || !(next.minCoeff() > 0.0)) break;
      L = next;
      r = rn;
    }
    // Distinct solutions only (a double root gives the same depths twice).
    bool duplicate = false;
    for (int j = 0; j < k; ++j)
      if ((found[j] - L).norm() <= 1e-9 * L.norm()) duplicate = true;
    found[k] = L;
    if (duplicate) continue;
    const std::array<Eigen::Vector3d, 3> P{L[0] * y[0], L[1] * y[1], L[2] * y[2]};
    if (rigid_fit(P.data(), X, 3, out[n])) ++n;
  }
  return n;
}

// Unit bearings and map points of a triple, bias-corrected at `pose` (or not).
inline bool triple_inputs(const Eigen::Matrix3d& K, const Eigen::Matrix3d& K_inv, const LampCentreObservation* obs,
                          const std::array<std::size_t, 3>& ids, const Pose* pose, std::array<Eigen::Vector3d, 3>& y,
                          std::array<Eigen::Vector3d, 3>& X) noexcept {
  for (int k = 0; k < 3; ++k) {
    const LampCentreObservation& o = obs[ids[k]];
    y[k] = bearing_of(K_inv, pose ? bias_corrected_px(K, *pose, o) : o.center_px);
    X[k] = o.lamp_position_m;
  }
  // Collinear lamps (in the map, hence in the image) or coincident centres.
  const double area = (X[1] - X[0]).cross(X[2] - X[0]).norm();
  const double size = std::max((X[1] - X[0]).squaredNorm(), (X[2] - X[0]).squaredNorm());
  const double det = std::abs(y[0].dot(y[1].cross(y[2])));
  return area > 1e-9 * size && det > 1e-12 && is_finite(y[0]) && is_finite(y[1]) && is_finite(y[2]);
}

// Gauss-Newton on the reprojection of the lamps in `mask`, the measured centres
// corrected for the ellipse-centre offset at the current pose each round, until the
// correction moves by less than 1e-9 px (it changes by ~1e-3 of the pose's change:
// each round gains about three digits).
inline void polish_centres(const Eigen::Matrix3d& K, const Eigen::Matrix3d& K_inv, const LampCentreObservation* obs,
                           std::size_t n, std::uint64_t mask, const P3pOptions& opt, Pose& pose) noexcept {
  std::array<Eigen::Vector3d, kMaxCentreLamps> L;
  std::array<Eigen::Vector2d, kMaxCentreLamps> m, corrected;
  bool any_radius = false;
  for (std::size_t i = 0; i < n; ++i) any_radius = any_radius || obs[i].lamp_radius_m > 0.0;
  const int rounds = any_radius ? std::max(1, opt.bias_rounds) : 1;
  for (int round = 0; round < rounds; ++round) {
    std::size_t k = 0;
    double moved = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!((mask >> i) & 1u)) continue;
      const Eigen::Vector2d c = bias_corrected_px(K, pose, obs[i]);
      if (round > 0) moved = std::max(moved, (c - corrected[k]).norm());
      corrected[k] = c;
      const Eigen::Vector3d x = K_inv * c.homogeneous();
      L[k] = obs[i].lamp_position_m;
      m[k] = x.head<2>() / x.z();
      ++k;
    }
    if (k < 3 || (round > 0 && !(moved > 1e-9))) break;
    refine_centres(L.data(), m.data(), k, pose, opt.gn_iterations);
  }
}

inline std::uint64_t centre_inliers(const Eigen::Matrix3d& K, const Pose& pose, const LampCentreObservation* obs,
                                    std::size_t n, double threshold_px, int& count, double& cost) noexcept {
  std::uint64_t mask = 0;
  count = 0;
  cost = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double miss = centre_reprojection_miss_px(K, pose, obs[i]);
    if (miss <= threshold_px) {
      mask |= std::uint64_t{1} << i;
      ++count;
      cost += miss * miss;
    } else {
      cost += threshold_px * threshold_px;
    }
  }
  return mask;
}

// Inserts a candidate into `s` (kept sorted by residual, distinct poses only).
inline void add_centre_pose(CentreSolution& s, std::array<std::uint64_t, kMaxCentrePoses>& masks, const CentrePose& p,
                            std::uint64_t mask) noexcept {
  for (int i = 0; i < s.count; ++i)
    if ((s.poses[i].map_from_cam.t - p.map_from_cam.t).norm() <= 1e-7 * (1.0 + p.map_from_cam.t.norm()) &&
        (s.poses[i].map_from_cam.R - p.map_from_cam.R).norm() <= 1e-7) {
      if (p.residual_px < s.poses[i].residual_px) s.poses[i] = p, masks[i] = mask;
      return;
    }
  int at = s.count;
  if (s.count < kMaxCentrePoses) {
    ++s.count;
  } else {
    at = kMaxCentrePoses - 1;
    if (!(p.residual_px < s.poses[at].residual_px)) return;
  }
  s.poses[at] = p;
  masks[at] = mask;
  for (; at > 0 && s.poses[at].residual_px < s.poses[at - 1].residual_px; --at) {
    std::swap(s.poses[at], s.poses[at - 1]);
    std::swap(masks[at], masks[at - 1]);
  }
}

}  // namespace detail

// Camera pose from n >= 3 lamp centres, no attitude. All poses consistent with the
// data come back, best (smallest residual) first; with three centres they fit
// exactly, so more than one means the data cannot decide: reason is then kAmbiguous
// (poses filled), and an attitude or a fourth lamp decides. Pure; only `why` allocates.
inline CentreSolution solve_p3p_centres(const Eigen::Matrix3d& K, Span<const LampCentreObservation> lamps,
                                        const P3pOptions& opt = {}) noexcept {
  const LampCentreObservation* obs = lamps.data();
  const std::size_t n = lamps.size();
  if (n < 3) return detail::centre_fail(Reason::kNotEnoughLamps, "PnP on centres needs 3 or more lamps");
  if (n > kMaxCentreLamps) return detail::centre_fail(Reason::kInvalidInput, "more than 64 lamps");
  if (!detail::valid_centre_K(K)) return detail::centre_fail(Reason::kInvalidInput, "bad camera matrix");
  for (std::size_t i = 0; i < n; ++i)
    if (!detail::valid_centre_obs(obs[i]))
      return detail::centre_fail(Reason::kInvalidInput, "a centre, lamp position or radius is not finite (or radius < 0)");
  if (!(opt.outlier_threshold_px > 0.0) || opt.max_triples < 1)
    return detail::centre_fail(Reason::kInvalidInput, "P3P options out of range");
  const Eigen::Matrix3d K_inv = K.inverse();

  // Hypotheses: the minimal solutions of every triple, scored on all centres.
  struct Hypothesis {
    Pose pose;
    std::uint64_t mask = 0;
    int inliers = -1;
    double cost = std::numeric_limits<double>::infinity();
  };
  std::array<Hypothesis, kMaxCentrePoses> top;  // best first
  std::size_t tried = 0;
  bool any_triple = false, any_physical = false;
  for (std::size_t i = 0; i < n && tried < opt.max_triples; ++i)
    for (std::size_t j = i + 1; j < n && tried < opt.max_triples; ++j)
      for (std::size_t k = j + 1; k < n && tried < opt.max_triples; ++k) {
        const std::array<std::size_t, 3> ids{i, j, k};
        std::array<Eigen::Vector3d, 3> y, X;
        if (!detail::triple_inputs(K, K_inv, obs, ids, nullptr, y, X)) continue;
        any_triple = true;
        ++tried;
        std::array<Pose, 4> poses;
        const int np = detail::p3p_minimal(y.data(), X.data(), poses);
        const std::uint64_t triple_mask = (std::uint64_t{1} << i) | (std::uint64_t{1} << j) | (std::uint64_t{1} << k);
        for (int p = 0; p < np; ++p) {
          if (!detail::lamps_above_and_in_front(poses[p], obs, n, triple_mask)) continue;
          any_physical = true;
          Hypothesis h;
          h.pose = poses[p];
          h.mask = detail::centre_inliers(K, h.pose, obs, n, opt.outlier_threshold_px, h.inliers, h.cost);
          // Keep the best few distinct consensus sets.
          int at = -1;
          for (int q = 0; q < kMaxCentrePoses; ++q)
            if (top[q].inliers >= 0 && top[q].mask == h.mask &&
                (top[q].pose.t - h.pose.t).norm() < 1e-3 * (1.0 + h.pose.t.norm())) {
              at = q;
              break;
            }
          const auto better = [](const Hypothesis& a, const Hypothesis& b) {
            return a.inliers > b.inliers || (a.inliers == b.inliers && a.cost < b.cost);
          };
          if (at >= 0) {
            if (better(h, top[at])) top[at] = h;
          } else if (better(h, top[kMaxCentrePoses - 1])) {
            top[kMaxCentrePoses - 1] = h;
          } else {
            continue;
          }
          std::sort(top.begin(), top.end(), better);
        }
      }
  if (!any_triple) return detail::centre_fail(Reason::kDegenerateGeometry, "the lamps are collinear or their centres coincide");
  if (!any_physical) return detail::centre_fail(Reason::kDegenerateGeometry, "no pose puts the camera below the lamps");

  CentreSolution s;
  std::array<std::uint64_t, kMaxCentrePoses> masks{};
  const int best_inliers = top[0].inliers;
  for (const Hypothesis& h : top) {
    if (h.inliers < 3 || h.inliers < best_inliers) continue;  // only the best consensus size competes
    Pose pose = h.pose;
    std::uint64_t mask = h.mask;
    for (int round = 0; round < 2; ++round) {
      detail::polish_centres(K, K_inv, obs, n, mask, opt, pose);
      int count = 0;
      double cost = 0.0;
      const std::uint64_t m = detail::centre_inliers(K, pose, obs, n, opt.outlier_threshold_px, count, cost);
      if (m == mask || count < 3) break;
      mask = m;
    }
    if (!is_finite(pose.R) || !is_finite(pose.t) || !detail::lamps_above_and_in_front(pose, obs, n, mask)) continue;
    CentrePose cp;
    cp.map_from_cam = pose;
    cp.residual_px = centre_reprojection_residual_px(K, pose, lamps, mask);
    if (!is_finite(cp.residual_px)) continue;
    detail::add_centre_pose(s, masks, cp, mask);
  }
  if (s.count == 0) return detail::centre_fail(Reason::kDegenerateGeometry, "no pose puts the camera below the lamps");
  s.inlier_mask = masks[0];
  for (std::size_t i = 0; i < n; ++i) s.lamps_used += static_cast<int>((s.inlier_mask >> i) & 1u);
  s.reason = Reason::kOk;
  if (s.count > 1 && s.lamps_used == 3) {
    s.reason = Reason::kAmbiguous;
    s.why = "three centres fit more than one pose (an attitude or a fourth lamp decides)";
  } else if (s.lamps_used < static_cast<int>(n)) {
    s.why = "centres beyond outlier_threshold_px left out (wrong ID?)";
  }
  return s;
}

}  // namespace vlcloc
