// Lamps seen only as points (no usable conic: a bare LED's glare halo): what the
// centre solvers take and return (solvers/p3p.hpp, solvers/up2p.hpp), and the
// model of the measured point. docs/exact-solver.md ("Centre-only lamps") has the math.
//
// Which point is measured. The centre the decoder reports for such a lamp is the
// centre of its image: of an ellipse fitted to its outline, or the centroid of a
// symmetric blob (a uniformly lit disk's image, or that image convolved with a
// glare PSF, whose centroid is the disk image's centroid shifted by the PSF's, 0).
// Under perspective that is the centre of the disk's image ellipse, which is not
// the image of the disk's centre: the ellipse's centre is the pole of the line at
// infinity, the centre's image the pole of the ceiling's vanishing line (Hartley &
// Zisserman, 2nd ed., sec. 8.6). The two differ by f (r / Z)^2 sin(tilt) to first
// order (r the lamp radius, Z its depth along the optical axis;
// lamp_image_center_px derives it): 0 for a camera facing the ceiling squarely,
// pixels for our presets' near lamps (docs/exact-solver.md has the numbers), far
// above the 0.1 px we care about. So a lamp with lamp_radius_m > 0 is modelled
// exactly (the centre of the disk's exact image ellipse) and the solvers correct
// the measured point by the modelled offset at the current pose, re-evaluated as
// the pose improves (it changes slowly with the pose: a few rounds reach rounding);
// lamp_radius_m = 0 models a point source (the bearing to the centre itself).
#pragma once

#include <vlcloc/common.hpp>
#include <vlcloc/conic.hpp>
#include <vlcloc/pose.hpp>

#include <Eigen/Core>
#include <Eigen/LU>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace vlcloc {

// One lamp seen as a point.
struct LampCentreObservation {
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();      // measured centre, ideal (undistorted) pixels
  Eigen::Vector3d lamp_position_m = Eigen::Vector3d::Zero();  // centre of the disk, map frame
  double lamp_radius_m = 0.0;  // metres; > 0: center_px is the centre of the disk's image ellipse; 0: a point source
};

// Most lamps one call takes (inlier masks are 64-bit sets) and most poses one returns.
constexpr std::size_t kMaxCentreLamps = 64;
constexpr int kMaxCentrePoses = 4;

struct CentrePose {
  Pose map_from_cam;         // camera-to-map
  double residual_px = 0.0;  // RMS centre reprojection over the lamps used, ideal pixels
  // Solved yaw minus the compass's, in (-pi, pi] (up2p with a compass; 0 otherwise).
  double compass_disagreement_rad = 0.0;
};

// Every pose the data allow, best first: poses[0] is the answer when ok().
struct CentreSolution {
  Reason reason = Reason::kInvalidInput;
  std::string why;  // one sentence on the failure or the decision; empty when ok() and nothing was left out
  std::array<CentrePose, kMaxCentrePoses> poses{};
  int count = 0;                  // poses filled (also for kAmbiguous: the candidates)
  std::uint64_t inlier_mask = 0;  // bit i set: observation i was used (by poses[0])
  int lamps_used = 0;
  bool ok() const noexcept { return reason == Reason::kOk; }
  const CentrePose& best() const noexcept { return poses[0]; }
};

// Centre of the exact image ellipse of a horizontal disk, ideal pixels; the image
// of the centre itself when radius == 0. nullopt when the disk is not wholly in
// front of the camera (its image is then no ellipse).
// Closed form: with H = K R^T [e1 e2 (L - t)] the disk's image conic is
// C = H^-T diag(1, 1, -r^2) H^-1 (conic.hpp), so its centre, the pole of the line at
// infinity, is C^-1 e3 = H diag(1, 1, -1/r^2) H^T e3, which is the image of the ray
//   X_c - (r^2 / Z) R^T a_h,   X_c = R^T (L - t), Z = X_c.z, a_h = (R02, R12, 0),
// a_h being the horizontal part of the optical axis R e3 in the map. The offset
// from the centre's image is thus f (r / Z)^2 |a_h| to first order: f (r/Z)^2 sin(tilt).
inline std::optional<Eigen::Vector2d> lamp_image_center_px(const Eigen::Matrix3d& K, const Pose& map_from_cam,
                                                           const Eigen::Vector3d& lamp_position_m,
                                                           double radius_m) noexcept {
  const Eigen::Matrix3d& R = map_from_cam.R;
  const Eigen::Vector3d X = R.transpose() * (lamp_position_m - map_from_cam.t);
  if (!(X.z() > 0.0) || !is_finite(X) || !is_finite(radius_m)) return std::nullopt;
  Eigen::Vector3d ray = X;
  if (radius_m > 0.0) {
    const Eigen::Vector3d a_h(R(0, 2), R(1, 2), 0.0);
    if (!(X.z() - radius_m * a_h.norm() > 0.0))
      return std::nullopt;  // the rim's nearest point is at or behind the camera
    ray -= (radius_m * radius_m / X.z()) * (R.transpose() * a_h);
  }
  if (!(ray.z() > 0.0)) return std::nullopt;
  const Eigen::Vector3d x = K * (ray / ray.z());
  if (!is_finite(x)) return std::nullopt;
  return Eigen::Vector2d(x.head<2>());
}

namespace detail {

inline bool valid_centre_K(const Eigen::Matrix3d& K) noexcept {
  return is_finite(K) && K(0, 0) > 0.0 && K(1, 1) > 0.0 && K(2, 0) == 0.0 && K(2, 1) == 0.0 && K(2, 2) == 1.0;
}

inline bool valid_centre_obs(const LampCentreObservation& o) noexcept {
  return is_finite(o.center_px) && is_finite(o.lamp_position_m) && is_finite(o.lamp_radius_m) && o.lamp_radius_m >= 0.0;
}

// The measured centre moved to where the image of the lamp's centre is, by the
// offset (ellipse centre - centre's image) the model predicts at `pose`; the
// measurement unchanged for a point source or when the model has no answer.
inline Eigen::Vector2d bias_corrected_px(const Eigen::Matrix3d& K, const Pose& pose,
                                         const LampCentreObservation& o) noexcept {
  if (!(o.lamp_radius_m > 0.0)) return o.center_px;
  const auto e = lamp_image_center_px(K, pose, o.lamp_position_m, o.lamp_radius_m);
  const auto c = lamp_image_center_px(K, pose, o.lamp_position_m, 0.0);
  if (!e || !c) return o.center_px;
  return o.center_px - (*e - *c);
}

// Unit bearing of an ideal pixel.
inline Eigen::Vector3d bearing_of(const Eigen::Matrix3d& K_inv, const Eigen::Vector2d& px) noexcept {
  return (K_inv * Eigen::Vector3d(px.x(), px.y(), 1.0)).normalized();
}

// The lamps face down: a pose is physical when every lamp used is in front of the
// camera and above it.
inline bool lamps_above_and_in_front(const Pose& pose, const LampCentreObservation* obs, std::size_t n,
                                     std::uint64_t mask) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    if (!((mask >> i) & 1u)) continue;
    if (!(pose.to_camera(obs[i].lamp_position_m).z() > 0.0)) return false;
    if (!(obs[i].lamp_position_m.z() > pose.t.z())) return false;
  }
  return true;
}

// Out of line and cold, as exact_fail: the message copy stays out of the hot paths.
[[gnu::cold, gnu::noinline]] inline CentreSolution centre_fail(Reason r, const char* why) noexcept {
  CentreSolution s;
  s.reason = r;
  s.why = why;
  return s;
}

}  // namespace detail

// Reprojection miss of one lamp's centre at `pose`, ideal pixels (the model above);
// +infinity when the lamp is not in front of the camera.
inline double centre_reprojection_miss_px(const Eigen::Matrix3d& K, const Pose& map_from_cam,
                                          const LampCentreObservation& o) noexcept {
  const auto p = lamp_image_center_px(K, map_from_cam, o.lamp_position_m, o.lamp_radius_m);
  if (!p) return std::numeric_limits<double>::infinity();
  const double m = (*p - o.center_px).norm();
  return is_finite(m) ? m : std::numeric_limits<double>::infinity();
}

// RMS of the misses over the lamps whose bit is set in `mask`; +infinity if none.
inline double centre_reprojection_residual_px(const Eigen::Matrix3d& K, const Pose& map_from_cam,
                                              Span<const LampCentreObservation> lamps,
                                              std::uint64_t mask = ~std::uint64_t{0}) noexcept {
  double sum = 0.0;
  int used = 0;
  for (std::size_t i = 0; i < lamps.size() && i < kMaxCentreLamps; ++i) {
    if (!((mask >> i) & 1u)) continue;
    const double m = centre_reprojection_miss_px(K, map_from_cam, lamps[i]);
    sum += m * m;
    ++used;
  }
  if (used == 0) return std::numeric_limits<double>::infinity();
  const double r = std::sqrt(sum / used);
  return is_finite(r) ? r : std::numeric_limits<double>::infinity();
}

}  // namespace vlcloc
