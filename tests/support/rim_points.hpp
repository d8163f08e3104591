// Rim points as a decoder reports them, built independently of the refinement:
// 3-D points on the lamp's rim projected through the full camera model
// (vlcloc::project, distortion included), plus isotropic Gaussian pixel noise;
// and an angle-sensor reading with Gaussian tilt and yaw errors.
#pragma once

#include <vlcloc/attitude.hpp>
#include <vlcloc/camera.hpp>
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/observation.hpp>
#include <vlcloc/pose.hpp>

#include <Eigen/Geometry>

#include <cmath>

#include <random>
#include <vector>

namespace vlcloc::testing {

// n points at rim angles 2 pi k / n + phase; noise sigma_px per image axis.
template <typename Rng>
std::vector<Eigen::Vector2d> noisy_rim_pixels(const Camera& cam, const Pose& map_from_cam,
                                              const Eigen::Vector3d& center, double radius, int n,
                                              double sigma_px, Rng& rng, double phase = 0.0) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<Eigen::Vector2d> out;
  out.reserve(n);
  for (int k = 0; k < n; ++k) {
    const double th = phase + 2.0 * kPi * k / n;
    const Eigen::Vector3d X = center + radius * Eigen::Vector3d(std::cos(th), std::sin(th), 0.0);
    const auto px = project(cam, map_from_cam.to_camera(X));
    if (!px) continue;
    out.push_back(*px + sigma_px * Eigen::Vector2d(N(rng), N(rng)));
  }
  return out;
}

// One observation per lamp: noisy rim points (raw pixels) and the direct conic
// fit of those points (an undistorted camera: raw = ideal pixels). False when a
// conic cannot be fitted. The random draws are those of noisy_rim_pixels, lamp by lamp.
template <typename Rng>
bool noisy_observations(const Camera& cam, const Pose& map_from_cam, const std::vector<Eigen::Vector3d>& lamps,
                        double radius, int points, double sigma_px, Rng& rng, std::vector<LampObservation>* out) {
  out->assign(lamps.size(), LampObservation{});
  bool fitted = true;
  for (std::size_t k = 0; k < lamps.size(); ++k) {
    LampObservation& o = (*out)[k];
    o.lamp_position_m = lamps[k];
    o.lamp_radius_m = radius;
    o.rim_points_px = noisy_rim_pixels(cam, map_from_cam, lamps[k], radius, points, sigma_px, rng);
    const auto c = fit_conic_direct(o.rim_points_px);
    if (!c) fitted = false;
    else o.conic = *c;
  }
  return fitted;
}

// R_sensor = Exp(n) R_true, n = (gx, gy, yz) in the map frame with gx, gy ~ N(0, g^2)
// (tilt about map x and y) and yz ~ N(0, y^2) (compass yaw).
template <typename Rng>
AttitudeMeasurement noisy_attitude(const Eigen::Matrix3d& R_true, double gravity_sigma_rad, double yaw_sigma_rad,
                                   Rng& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  const Eigen::Vector3d n(gravity_sigma_rad * N(rng), gravity_sigma_rad * N(rng), yaw_sigma_rad * N(rng));
  AttitudeMeasurement a;
  a.R_map_cam = (n.norm() > 0.0 ? Eigen::AngleAxisd(n.norm(), n.normalized()).toRotationMatrix()
                                : Eigen::Matrix3d::Identity()) *
                R_true;
  a.gravity_sigma_rad = gravity_sigma_rad;
  a.yaw_sigma_rad = yaw_sigma_rad;
  a.has_yaw = true;
  return a;
}

inline Eigen::Matrix3d small_rotation(const Eigen::Vector3d& v) {
  return v.norm() > 0.0 ? Eigen::AngleAxisd(v.norm(), v.normalized()).toRotationMatrix()
                        : Eigen::Matrix3d::Identity();
}

// p turned by rot_rad about a random axis and moved by pos_m in a random direction.
inline Pose perturbed(const Pose& p, double rot_rad, double pos_m, std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  const Eigen::Vector3d w(N(rng), N(rng), N(rng)), d(N(rng), N(rng), N(rng));
  return Pose{small_rotation(rot_rad * w.normalized()) * p.R, p.t + pos_m * d.normalized()};
}

}  // namespace vlcloc::testing
