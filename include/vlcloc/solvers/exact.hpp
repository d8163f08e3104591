// Exact gravity-aware pose solvers: two or more lamps (no mirror ambiguity, no
// compass needed), one lamp with the compass. docs/exact-solver.md derives the
// steps; the comments below say where each one comes from.
//
// Per lamp, with the ceiling's normal known in the camera frame (gravity):
//  (a) The image of the disk's centre is the pole of the ceiling's vanishing
//      line with respect to the lamp's image conic (Hartley & Zisserman, 2nd ed.,
//      sec. 2.8.1 and 8.6: the centre of a circle is the pole of the line at
//      infinity of its plane, and pole-polar relations are projective invariants).
//  (b) Rotating the camera about its centre to a virtual camera whose optical axis
//      is the ceiling normal (the homography K R K^-1 of a pure rotation, H&Z
//      sec. 8.4) makes the plane fronto-parallel, so the lamp's rim images as a
//      circle of radius rho = r / depth (normalised units) centred on the image of
//      the lamp's centre: depth = r / rho and the lamp sits at depth * (c, 1)
//      relative to the camera, in a gravity-aligned frame.
// Then, over lamps, the camera's height follows from the lamps' depths (weighted
// by their expected precision; each lamp's vector is then rescaled along its ray
// to its map height), and yaw and horizontal position from a weighted 2-D
// Procrustes (Umeyama, PAMI 1991, restricted to rotations about gravity). Every
// step is exact for exact data.
#pragma once

#include <vlcloc/attitude.hpp>
#include <vlcloc/common.hpp>
#include <vlcloc/conic.hpp>
#include <vlcloc/observation.hpp>
#include <vlcloc/pose.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

namespace vlcloc {

// Most lamps one call takes (the inlier mask is a 64-bit set).
constexpr std::size_t kMaxExactLamps = 64;

// One lamp located relative to the camera, in a gravity-aligned frame G
// (G's z axis is "up", i.e. map +z; its x/y axes are those of the rotation
// R_grav_cam passed in).
struct LampRelative {
  Reason reason = Reason::kInvalidInput;
  Eigen::Vector3d p_grav_m = Eigen::Vector3d::Zero();  // lamp centre minus optical centre, in G, metres
  double range_m = 0.0;                                // |p_grav_m|, metres
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero(); // image of the lamp centre (the pole), ideal pixels
  // Expected precisions, 1/sigma^2 up to a common factor (docs/exact-solver.md):
  double weight = 0.0;        // of the horizontal position once the depth is known, 1/m^2
  double depth_weight = 0.0;  // of the depth from the conic's size, 1/m^2
  bool ok() const noexcept { return reason == Reason::kOk; }
};

// A rotation taking camera-frame vectors to a gravity-aligned frame: the minimal
// rotation that turns up_cam onto +z (its yaw is arbitrary but deterministic).
// Rodrigues' formula for the rotation of a onto z, R = I + [v]x + [v]x^2 / (1 + c) with
// v = a x z, c = a . z: what Quaternion::FromTwoVectors computes, without the SVD it
// instantiates for the opposite case (up = -z here: a half turn about x).
inline Eigen::Matrix3d gravity_frame_from_up(const Eigen::Vector3d& up_cam) noexcept {
  const double n = up_cam.norm();
  if (!(n > 0.0)) return Eigen::Matrix3d::Identity();
  const Eigen::Vector3d a = up_cam / n;
  const double c = a.z();
  if (c < -1.0 + 1e-12) return Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  Eigen::Matrix3d V;  // [a x z]_x with a x z = (a_y, -a_x, 0)
  V << 0.0, 0.0, -a.x(), 0.0, 0.0, -a.y(), a.x(), a.y(), 0.0;
  return Eigen::Matrix3d::Identity() + V + V * V / (1.0 + c);
}

// Yaw of a camera-to-map rotation: heading of the camera's x axis in the map's
// horizontal plane, from map +X towards +Y. Rz(d) * R has yaw(R) + d exactly.
inline double yaw_of(const Eigen::Matrix3d& R_map_cam) noexcept { return std::atan2(R_map_cam(1, 0), R_map_cam(0, 0)); }

namespace detail {
// Pixel -> normalised-coordinate conic: x_px = K x_n, so C_n = K^T C K.
inline Eigen::Matrix3d normalized_conic(const Eigen::Matrix3d& K, const Eigen::Matrix3d& C) noexcept {
  return K.transpose() * C * K;
}
inline bool valid_K(const Eigen::Matrix3d& K) noexcept {
  return is_finite(K) && K(0, 0) > 0.0 && K(1, 1) > 0.0 && K(2, 0) == 0.0 && K(2, 1) == 0.0 && K(2, 2) == 1.0;
}
inline bool is_rotation(const Eigen::Matrix3d& R) noexcept {
  return is_finite(R) && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0.0;
}
}  // namespace detail

namespace detail {
// locate_lamp_gravity with P = K R_grav_cam^T precomputed (shared between lamps).
inline LampRelative locate_lamp_gravity_P(const Eigen::Matrix3d& K, const Eigen::Matrix3d& P, const ImageConic& conic,
                                          const Eigen::Matrix3d& R_grav_cam, double radius_m) noexcept {
  LampRelative out;
  if (!is_finite(conic.C) || !is_finite(radius_m) || !(radius_m > 0.0)) return out;  // kInvalidInput
  out.reason = Reason::kDegenerateGeometry;
  // Cone of rays through the rim, in the virtual camera G: a pixel x = K X of a
  // camera ray X = R^T Y, so Y^T (P^T C P) Y = 0 with P = K R^T. Its section by
  // the plane Y_z = 1 is the conic the virtual camera (optical axis up, focal 1)
  // sees (step b).
  const Eigen::Matrix3d Q = P.transpose() * (conic.C * P);
  double a = Q(0, 0), b = Q(0, 1), c = Q(1, 1), d = Q(0, 2), e = Q(1, 2), g = Q(2, 2);
  if (a + c < 0.0) a = -a, b = -b, c = -c, d = -d, e = -e, g = -g;  // orientation: A positive definite
  const double detA = a * c - b * b;
  const double scale2 = (a + c) * (a + c);
  if (!(detA > 1e-12 * scale2)) return out;  // not an ellipse in the virtual image
  // Centre of the section = pole of the line at infinity of the virtual image,
  // which is the ceiling's vanishing line (step a): c = -A^-1 (d, e).
  const double cx = (-c * d + b * e) / detA, cy = (b * d - a * e) / detA;
  // (y - c)^T A (y - c) = s; a circle for exact data, and in general semi-axes
  // with a1 * a2 = s / sqrt(det A): rho = sqrt(a1 a2), the area-equivalent radius.
  const double s = -(d * cx + e * cy) - g;
  if (!(s > 0.0)) return out;
  const double rho = std::sqrt(s / std::sqrt(detA));
  const double depth = radius_m / rho;
  const Eigen::Vector3d p(depth * cx, depth * cy, depth);
  // The lamp must be in front of the real camera; otherwise this is the cone's
  // other nappe (a lamp below the camera) or the camera lies in the lamp plane.
  const Eigen::Vector3d ray_cam = R_grav_cam.transpose() * Eigen::Vector3d(cx, cy, 1.0);
  if (!(ray_cam.z() > 1e-9 * ray_cam.norm()) || !is_finite(p) || !(depth > 0.0)) return out;
  const Eigen::Vector3d px = K * (ray_cam / ray_cam.z());
  out.p_grav_m = p;
  out.range_m = p.norm();
  out.center_px = px.head<2>();
  // Expected errors: the depth from the conic's size errs relatively as the
  // fit's size error over the ellipse's size (~ f r / range pixels), so
  // sigma_depth ~ depth * range / r; a direction error sigma moves the lamp
  // sideways by range * sigma / cos(off-vertical angle) = range^2 / depth * sigma.
  out.depth_weight = (radius_m / (depth * out.range_m)) * (radius_m / (depth * out.range_m));
  out.weight = (depth * depth) / (out.range_m * out.range_m * out.range_m * out.range_m);
  if (!is_finite(out.center_px) || !is_finite(out.weight) || !is_finite(out.depth_weight)) return out;
  out.reason = Reason::kOk;
  return out;
}
}  // namespace detail

// Locates one lamp from its image conic and the camera's attitude w.r.t. gravity.
// R_grav_cam maps camera vectors to a frame whose z axis is up (e.g. the angle
// sensor's R_map_cam, yaw included or not). Pure, no allocation.
inline LampRelative locate_lamp_gravity(const Eigen::Matrix3d& K, const ImageConic& conic,
                                        const Eigen::Matrix3d& R_grav_cam, double radius_m) noexcept {
  if (!detail::valid_K(K) || !is_finite(R_grav_cam)) return LampRelative{};
  return detail::locate_lamp_gravity_P(K, K * R_grav_cam.transpose(), conic, R_grav_cam, radius_m);
}

// Same, with only the up direction in the camera frame (gravity frame with an
// arbitrary but deterministic yaw, gravity_frame_from_up).
inline LampRelative locate_lamp_gravity(const Eigen::Matrix3d& K, const ImageConic& conic,
                                        const Eigen::Vector3d& up_cam, double radius_m) noexcept {
  if (!is_finite(up_cam) || !(up_cam.norm() > 0.0)) return LampRelative{};
  return locate_lamp_gravity(K, conic, gravity_frame_from_up(up_cam.normalized()), radius_m);
}

// RMS Sampson distance (pixels) of 8 rim points of a lamp, projected with the
// pose (an independent route: disk rim -> pixels), to the lamp's observed conic.
// +infinity when the lamp is not in front of the camera or the input is bad.
inline double conic_reprojection_residual_px(const Eigen::Matrix3d& K, const Pose& map_from_cam,
                                             const LampObservation& obs) noexcept {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (!is_finite(map_from_cam.R) || !is_finite(map_from_cam.t) || !is_finite(obs.lamp_position_m) ||
      !is_finite(obs.conic.C) || !(obs.lamp_radius_m > 0.0) || !is_finite(obs.lamp_radius_m))
    return kInf;
  // Rim X(th) = L + r (cos th, sin th, 0) images at H (cos th, sin th, 1),
  // H = K R^T [r e_x, r e_y, L - t].
  const Eigen::Matrix3d KRt = K * map_from_cam.R.transpose();
  Eigen::Matrix3d H;
  H.col(0) = obs.lamp_radius_m * KRt.col(0);
  H.col(1) = obs.lamp_radius_m * KRt.col(1);
  H.col(2) = KRt * (obs.lamp_position_m - map_from_cam.t);
  const Eigen::Matrix3d CH = obs.conic.C * H;
  // Eight rim points at 45 degree steps, in opposite pairs u = (+-c, +-s, 1).
  constexpr double kS = 0.70710678118654752440;  // cos 45 deg
  constexpr std::array<double, 4> kCos{1.0, kS, 0.0, -kS};
  constexpr std::array<double, 4> kSin{0.0, kS, 1.0, kS};
  double sum = 0.0;
  for (std::size_t k = 0; k < 4; ++k) {
    const Eigen::Vector3d hx = kCos[k] * H.col(0) + kSin[k] * H.col(1);
    const Eigen::Vector3d cx = kCos[k] * CH.col(0) + kSin[k] * CH.col(1);
    for (const double sign : {1.0, -1.0}) {
      const Eigen::Vector3d x = H.col(2) + sign * hx;
      if (!(x.z() > 0.0)) return kInf;
      const Eigen::Vector3d Cx = CH.col(2) + sign * cx;
      // Squared Sampson distance of the pixel x / w: (x^T C x / w^2)^2 / (4 |(C x)_12|^2 / w^2).
      const double g2 = Cx.head<2>().squaredNorm();
      if (!(g2 > 0.0)) return kInf;
      const double v = x.dot(Cx);
      sum += v * v / (4.0 * x.z() * x.z() * g2);
    }
  }
  const double r = std::sqrt(sum / 8.0);
  return is_finite(r) ? r : kInf;
}

// RMS over the lamps whose bit is set in `mask` (all by default).
inline double conic_reprojection_residual_px(const Eigen::Matrix3d& K, const Pose& map_from_cam,
                                             Span<const LampObservation> lamps,
                                             std::uint64_t mask = ~std::uint64_t{0}) noexcept {
  double sum = 0.0;
  int used = 0;
  for (std::size_t i = 0; i < lamps.size() && i < kMaxExactLamps; ++i) {
    if (!((mask >> i) & 1u)) continue;
    const double r = conic_reprojection_residual_px(K, map_from_cam, lamps[i]);
    sum += r * r;
    ++used;
  }
  if (used == 0) return std::numeric_limits<double>::infinity();
  return std::sqrt(sum / used);
}

struct ExactOptions {
  // A lamp whose located centre misses the fitted pose by more than this, seen
  // from the camera (metres * focal / range, i.e. pixels), is an outlier (e.g. a
  // wrong ID). Realistic noise gives ~1 px; a wrong ID >= 0.5 m away gives > 100 px.
  double outlier_threshold_px = 10.0;
  // For n >= 3: look for and drop lamps beyond the threshold (RANSAC over pairs).
  bool reject_outliers = true;
  // Sanity check against the compass: > 0 and att.has_yaw -> kOutlier when the
  // solved yaw differs from the compass's by more than this. Off by default.
  double max_compass_disagreement_rad = 0.0;
  // Fill ExactSolution::residual_px (costs ~8 projected rim points per lamp).
  bool compute_residual = true;
};

struct ExactSolution {
  Reason reason = Reason::kInvalidInput;
  std::string why;  // one sentence on the failure or the check that flagged it; empty when ok()
  // Camera-to-map pose. Filled also for kOutlier (the rejected estimate), zero otherwise.
  Pose map_from_cam;
  double residual_px = 0.0;   // RMS conic reprojection over the lamps used (conic_reprojection_residual_px)
  double yaw_rad = 0.0;       // yaw_of(map_from_cam.R)
  double compass_disagreement_rad = 0.0;  // solved yaw minus the sensor's, in (-pi, pi]
  int lamps_used = 0;
  std::uint64_t inlier_mask = 0;  // bit i set: observation i was used
  bool ok() const noexcept { return reason == Reason::kOk; }
};

namespace detail {

// Out of line and cold: the failures' message copies stay out of the solvers' hot paths.
[[gnu::cold, gnu::noinline]] inline ExactSolution exact_fail(Reason r, const char* why) noexcept {
  ExactSolution s;
  s.reason = r;
  s.why = why;
  return s;
}

// Yaw correction psi and translation t with L_i = Rz(psi) p_i + t over the lamps
// in `mask`.
// 1. Height: the lamps' heights are known (the map), so the camera's height is
//    the depth-precision-weighted mean of L_z - p_z, and each lamp's vector is
//    rescaled along its ray to the depth L_z - t_z. A far lamp's small conic
//    thus takes its depth from the better-measured lamps; exact data stay exact.
// 2. Yaw and horizontal position: weighted 2-D Procrustes (Umeyama 1991 with
//    rotations about z only; over centred points the optimum of
//    sum w |q_i - Rz p_i|^2 is psi = atan2(sum w (p x q), sum w (p . q))).
// Returns false when the lamps' horizontal spread is degenerate.
struct YawFit {
  double psi = 0.0, cos_psi = 1.0, sin_psi = 0.0;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

// The lamp vector rescaled to the fitted height; false if the lamp would be
// at or below the camera.
inline bool rescaled(const LampRelative& rel, const Eigen::Vector3d& L, double t_z, Eigen::Vector3d& p) noexcept {
  const double s = (L.z() - t_z) / rel.p_grav_m.z();
  if (!(s > 0.0)) return false;
  p = s * rel.p_grav_m;
  return true;
}

template <typename Position>
bool fit_yaw_translation(const LampRelative* rel, Position position, std::uint64_t mask, std::size_t n,
                         YawFit& fit) noexcept {
  double Wz = 0.0, tz = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!((mask >> i) & 1u)) continue;
    Wz += rel[i].depth_weight;
    tz += rel[i].depth_weight * (position(i).z() - rel[i].p_grav_m.z());
  }
  if (!(Wz > 0.0)) return false;
  tz /= Wz;
  double W = 0.0;
  Eigen::Vector2d pm = Eigen::Vector2d::Zero(), qm = Eigen::Vector2d::Zero();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    if (!((mask >> i) & 1u)) continue;
    if (!rescaled(rel[i], position(i), tz, p)) return false;
    W += rel[i].weight;
    pm += rel[i].weight * p.head<2>();
    qm += rel[i].weight * position(i).template head<2>();
  }
  if (!(W > 0.0)) return false;
  pm /= W;
  qm /= W;
  double sdot = 0.0, scross = 0.0, spp = 0.0, sqq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!((mask >> i) & 1u)) continue;
    rescaled(rel[i], position(i), tz, p);
    const Eigen::Vector2d pc = p.head<2>() - pm, qc = position(i).template head<2>() - qm;
    const double w = rel[i].weight;
    sdot += w * pc.dot(qc);
    scross += w * (pc.x() * qc.y() - pc.y() * qc.x());
    spp += w * pc.squaredNorm();
    sqq += w * qc.squaredNorm();
  }
  // Lamps (nearly) on one spot, in the image or in the map: yaw is undefined.
  if (!(spp > 1e-12 * W) || !(sqq > 1e-12 * W) || !(std::hypot(sdot, scross) > 0.0)) return false;
  const double h = std::hypot(sdot, scross);
  fit.psi = std::atan2(scross, sdot);
  fit.cos_psi = sdot / h;
  fit.sin_psi = scross / h;
  const double cs = fit.cos_psi, sn = fit.sin_psi;
  fit.t = Eigen::Vector3d(qm.x() - (cs * pm.x() - sn * pm.y()), qm.y() - (sn * pm.x() + cs * pm.y()), tz);
  return is_finite(fit.t) && is_finite(fit.psi);
}

// Miss of lamp i under a fit, as seen from the camera (pixels at focal f): the
// lamp's direction, rescaled to its map height, against its map position.
inline double lamp_miss_px(const LampRelative& rel, const Eigen::Vector3d& L, const YawFit& fit, double f) noexcept {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  if (!rescaled(rel, L, fit.t.z(), p)) return std::numeric_limits<double>::infinity();
  const double cs = fit.cos_psi, sn = fit.sin_psi;
  const Eigen::Vector2d pred(cs * p.x() - sn * p.y() + fit.t.x(), sn * p.x() + cs * p.y() + fit.t.y());
  return (pred - L.head<2>()).norm() * f / p.norm();
}

inline ExactSolution finish(const Eigen::Matrix3d& K, const LampObservation* obs, std::size_t n,
                            const Eigen::Matrix3d& R_grav_cam, const YawFit& fit, std::uint64_t mask,
                            const AttitudeMeasurement& att, const ExactOptions& opt) noexcept {
  ExactSolution s;
  Eigen::Matrix3d Rz;
  Rz << fit.cos_psi, -fit.sin_psi, 0.0, fit.sin_psi, fit.cos_psi, 0.0, 0.0, 0.0, 1.0;
  s.map_from_cam.R = Rz * R_grav_cam;  // R_map_cam = Rz(yaw) * (gravity part)
  s.map_from_cam.t = fit.t;
  s.yaw_rad = yaw_of(s.map_from_cam.R);
  // R_grav_cam is the sensor's attitude (yaw included) or has no yaw meaning.
  s.compass_disagreement_rad = att.has_yaw ? fit.psi : 0.0;
  s.inlier_mask = mask;
  for (std::size_t i = 0; i < n; ++i) s.lamps_used += static_cast<int>((mask >> i) & 1u);
  if (opt.compute_residual)
    s.residual_px = conic_reprojection_residual_px(K, s.map_from_cam, Span<const LampObservation>(obs, n), mask);
  // Every exit returns `s` itself, so the solution is built in the caller's (no move).
  if (!is_finite(s.map_from_cam.R) || !is_finite(s.map_from_cam.t) || !is_finite(s.yaw_rad)) {
    s = exact_fail(Reason::kDegenerateGeometry, "non-finite pose");
    return s;
  }
  s.reason = Reason::kOk;
  if (opt.max_compass_disagreement_rad > 0.0 && att.has_yaw &&
      std::abs(s.compass_disagreement_rad) > opt.max_compass_disagreement_rad) {
    s.reason = Reason::kOutlier;
    s.why = "solved yaw disagrees with the compass";
  }
  return s;
}

inline bool check_attitude(const AttitudeMeasurement& att) noexcept { return detail::is_rotation(att.R_map_cam); }

}  // namespace detail

// One lamp + the compass: the whole attitude comes from the sensor and the
// position is lamp - R p. Exact when the sensor is; the patent cannot do this.
inline ExactSolution solve_one_lamp_compass(const Eigen::Matrix3d& K, Span<const LampObservation> lamps,
                                            const AttitudeMeasurement& att, const ExactOptions& opt = {}) noexcept {
  if (lamps.size() != 1) return detail::exact_fail(Reason::kInvalidInput, "the one-lamp solver takes one lamp");
  const LampObservation& obs = lamps[0];
  if (!detail::check_attitude(att)) return detail::exact_fail(Reason::kInvalidInput, "attitude is not a rotation");
  if (!att.has_yaw) return detail::exact_fail(Reason::kNoAttitude, "one lamp needs the compass yaw");
  if (!is_finite(obs.lamp_position_m)) return detail::exact_fail(Reason::kInvalidInput, "lamp position not finite");
  const LampRelative rel = locate_lamp_gravity(K, obs.conic, att.R_map_cam, obs.lamp_radius_m);
  if (!rel.ok()) return detail::exact_fail(rel.reason, "the lamp's conic cannot be located");
  detail::YawFit fit;  // no yaw correction: the compass's
  fit.t = obs.lamp_position_m - rel.p_grav_m;
  ExactOptions o = opt;
  o.max_compass_disagreement_rad = 0.0;  // the yaw is the compass's
  return detail::finish(K, &obs, 1, att.R_map_cam, fit, 1u, att, o);
}

// Two lamps + gravity: exact closed form, compass not needed. The pose is
// returned with Reason::kOutlier when a lamp misses the fit by more than
// opt.outlier_threshold_px (inconsistent IDs or conics). No allocation when it succeeds.
inline ExactSolution solve_two_lamp_exact(const Eigen::Matrix3d& K, Span<const LampObservation> lamps,
                                          const AttitudeMeasurement& att, const ExactOptions& opt = {}) noexcept {
  if (lamps.size() != 2) return detail::exact_fail(Reason::kInvalidInput, "the two-lamp solver takes two lamps");
  const LampObservation &a = lamps[0], &b = lamps[1];
  if (!detail::check_attitude(att)) return detail::exact_fail(Reason::kInvalidInput, "attitude is not a rotation");
  if (!is_finite(a.lamp_position_m) || !is_finite(b.lamp_position_m))
    return detail::exact_fail(Reason::kInvalidInput, "lamp position not finite");
  if (!detail::valid_K(K)) return detail::exact_fail(Reason::kInvalidInput, "bad camera matrix");
  const Eigen::Matrix3d P = K * att.R_map_cam.transpose();
  const std::array<LampRelative, 2> rel{detail::locate_lamp_gravity_P(K, P, a.conic, att.R_map_cam, a.lamp_radius_m),
                                        detail::locate_lamp_gravity_P(K, P, b.conic, att.R_map_cam, b.lamp_radius_m)};
  for (const auto& r : rel)
    if (!r.ok()) return detail::exact_fail(r.reason, "a lamp's conic cannot be located");
  const std::array<const Eigen::Vector3d*, 2> L{&a.lamp_position_m, &b.lamp_position_m};
  if (!((*L[1] - *L[0]).head<2>().squaredNorm() > 1e-12))
    return detail::exact_fail(Reason::kDegenerateGeometry, "the two lamps coincide");
  // fit_yaw_translation for two lamps, unrolled (same steps, same numbers).
  detail::YawFit fit;
  const double tz = (rel[0].depth_weight * (L[0]->z() - rel[0].p_grav_m.z()) +
                     rel[1].depth_weight * (L[1]->z() - rel[1].p_grav_m.z())) /
                    (rel[0].depth_weight + rel[1].depth_weight);
  std::array<Eigen::Vector3d, 2> p;
  if (!detail::rescaled(rel[0], *L[0], tz, p[0]) || !detail::rescaled(rel[1], *L[1], tz, p[1]))
    return detail::exact_fail(Reason::kDegenerateGeometry, "a lamp is not above the camera");
  // With two points the rotation is the angle between the difference vectors,
  // whatever the weights; the weights place the translation.
  const Eigen::Vector2d dp = (p[1] - p[0]).head<2>(), dq = (*L[1] - *L[0]).head<2>();
  const double cross = dp.x() * dq.y() - dp.y() * dq.x(), dot = dp.dot(dq), h = std::hypot(dot, cross);
  if (!(dp.squaredNorm() > 1e-12) || !(h > 0.0))
    return detail::exact_fail(Reason::kDegenerateGeometry, "the two lamps coincide in the image");
  fit.psi = std::atan2(cross, dot);
  fit.cos_psi = dot / h;
  fit.sin_psi = cross / h;
  const double w0 = rel[0].weight / (rel[0].weight + rel[1].weight), w1 = 1.0 - w0;
  const Eigen::Vector2d pm = w0 * p[0].head<2>() + w1 * p[1].head<2>();
  const Eigen::Vector2d qm = w0 * L[0]->head<2>() + w1 * L[1]->head<2>();
  fit.t = Eigen::Vector3d(qm.x() - (fit.cos_psi * pm.x() - fit.sin_psi * pm.y()),
                          qm.y() - (fit.sin_psi * pm.x() + fit.cos_psi * pm.y()), tz);
  ExactOptions o = opt;
  o.compute_residual = false;  // over both lamps: done below
  ExactSolution s = detail::finish(K, &a, 1, att.R_map_cam, fit, 1u, att, o);
  if (s.reason != Reason::kOk && s.reason != Reason::kOutlier) return s;
  s.inlier_mask = 3u;
  s.lamps_used = 2;
  if (opt.compute_residual && s.reason != Reason::kDegenerateGeometry) {
    const double r0 = conic_reprojection_residual_px(K, s.map_from_cam, a);
    const double r1 = conic_reprojection_residual_px(K, s.map_from_cam, b);
    s.residual_px = std::sqrt(0.5 * (r0 * r0 + r1 * r1));
  }
  if (s.reason == Reason::kOk) {
    const double f = K(0, 0);
    if (detail::lamp_miss_px(rel[0], a.lamp_position_m, fit, f) > opt.outlier_threshold_px ||
        detail::lamp_miss_px(rel[1], b.lamp_position_m, fit, f) > opt.outlier_threshold_px) {
      s.reason = Reason::kOutlier;
      s.why = "the lamps' distance in the map and in the image disagree (wrong ID?)";
    }
  }
  return s;
}

// N lamps + gravity: weighted 2-D Procrustes over all lamps; for n >= 3 a lamp
// whose located centre misses the fit by more than opt.outlier_threshold_px is
// dropped (every pair of lamps is a hypothesis; the one with most inliers, then
// the smallest truncated miss, wins and is refitted on its inliers). Lamps whose
// conic cannot be located are left out. n = 1 falls back to the compass.
inline ExactSolution solve_multi_lamp_gravity(const Eigen::Matrix3d& K, Span<const LampObservation> lamps,
                                              const AttitudeMeasurement& att, const ExactOptions& opt = {}) noexcept {
  const LampObservation* obs = lamps.data();
  const std::size_t n = lamps.size();
  if (!detail::check_attitude(att)) return detail::exact_fail(Reason::kInvalidInput, "attitude is not a rotation");
  if (n == 0) return detail::exact_fail(Reason::kNotEnoughLamps, "no lamps");
  if (n > kMaxExactLamps) return detail::exact_fail(Reason::kInvalidInput, "more than 64 lamps");
  if (n == 1) return solve_one_lamp_compass(K, lamps, att, opt);
  if (!detail::valid_K(K)) return detail::exact_fail(Reason::kInvalidInput, "bad camera matrix");
  const Eigen::Matrix3d P = K * att.R_map_cam.transpose();
  std::array<LampRelative, kMaxExactLamps> rel;
  std::uint64_t valid = 0;
  std::size_t n_valid = 0;
  Reason first_failure = Reason::kOk;
  for (std::size_t i = 0; i < n; ++i) {
    if (!is_finite(obs[i].lamp_position_m)) {
      if (first_failure == Reason::kOk) first_failure = Reason::kInvalidInput;
      continue;
    }
    rel[i] = detail::locate_lamp_gravity_P(K, P, obs[i].conic, att.R_map_cam, obs[i].lamp_radius_m);
    if (rel[i].ok()) {
      valid |= std::uint64_t{1} << i;
      ++n_valid;
    } else if (first_failure == Reason::kOk) {
      first_failure = rel[i].reason;
    }
  }
  if (n_valid == 0) return detail::exact_fail(first_failure, "no lamp's conic can be located");
  if (n_valid == 1) {
    for (std::size_t i = 0; i < n; ++i)
      if ((valid >> i) & 1u) {
        ExactSolution s = solve_one_lamp_compass(K, Span<const LampObservation>(obs + i, 1), att, opt);
        s.inlier_mask = std::uint64_t{1} << i;
        return s;
      }
  }
  const double f = K(0, 0);
  const auto pos = [obs](std::size_t i) -> const Eigen::Vector3d& { return obs[i].lamp_position_m; };
  const auto count_inliers = [&](const detail::YawFit& fit, std::uint64_t& mask, double& cost) {
    mask = 0;
    cost = 0.0;
    int k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!((valid >> i) & 1u)) continue;
      const double m = detail::lamp_miss_px(rel[i], obs[i].lamp_position_m, fit, f);
      if (m <= opt.outlier_threshold_px) {
        mask |= std::uint64_t{1} << i;
        ++k;
        cost += m * m;
      } else {
        cost += opt.outlier_threshold_px * opt.outlier_threshold_px;
      }
    }
    return k;
  };
  detail::YawFit fit;
  if (!detail::fit_yaw_translation(rel.data(), pos, valid, n, fit))
    return detail::exact_fail(Reason::kDegenerateGeometry, "the lamps coincide");
  std::uint64_t mask = 0;
  double cost = 0.0;
  int inliers = count_inliers(fit, mask, cost);
  if (static_cast<std::size_t>(inliers) < n_valid) {
    if (n_valid >= 3 && opt.reject_outliers) {
      // Hypotheses from every pair; keep the best consensus, then refit on it.
      int best_k = -1;
      double best_cost = std::numeric_limits<double>::infinity();
      std::uint64_t best_mask = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (!((valid >> i) & 1u)) continue;
        for (std::size_t j = i + 1; j < n; ++j) {
          if (!((valid >> j) & 1u)) continue;
          detail::YawFit h;
          if (!detail::fit_yaw_translation(rel.data(), pos, (std::uint64_t{1} << i) | (std::uint64_t{1} << j), n, h))
            continue;
          std::uint64_t m = 0;
          double c = 0.0;
          const int k = count_inliers(h, m, c);
          if (k > best_k || (k == best_k && c < best_cost)) {
            best_k = k;
            best_cost = c;
            best_mask = m;
          }
        }
      }
      if (best_k < 2) {
        ExactSolution s = detail::finish(K, obs, n, att.R_map_cam, fit, valid, att, opt);
        if (s.ok()) {
          s.reason = Reason::kOutlier;
          s.why = "no two lamps agree";
        }
        return s;
      }
      // Refit on the consensus, re-collect its inliers, refit once more.
      for (int round = 0; round < 2; ++round) {
        if (!detail::fit_yaw_translation(rel.data(), pos, best_mask, n, fit))
          return detail::exact_fail(Reason::kDegenerateGeometry, "the lamps coincide");
        std::uint64_t m = 0;
        double c = 0.0;
        if (count_inliers(fit, m, c) < 2 || m == best_mask) break;
        best_mask = m;
      }
      mask = best_mask;
    } else {
      ExactSolution s = detail::finish(K, obs, n, att.R_map_cam, fit, valid, att, opt);
      if (s.ok()) {
        s.reason = Reason::kOutlier;
        s.why = "a lamp misses the fit (wrong ID?)";
      }
      return s;
    }
  } else {
    mask = valid;
  }
  return detail::finish(K, obs, n, att.R_map_cam, fit, mask, att, opt);
}

}  // namespace vlcloc
