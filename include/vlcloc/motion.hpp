// The camera's motion during one frame's rolling-shutter readout (docs/localizer.md,
// "Time model"). Line k of a frame is exposed from timestamp + k * line_time_s, so a
// lamp is seen from the pose at its own lines' time. Relative to the pose at the
// frame's timestamp (what groundtruth.csv and the replay report):
//   R_map_cam(tau) = R_map_cam(0) * rotation_at(tau),   t(tau) = t(0) + velocity_mps * tau,
// tau seconds after the start of exposure of line 0.
#pragma once

#include <vlcloc/camera.hpp>
#include <vlcloc/dataset.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vlcloc {

// Seconds from the frame's timestamp to the start of exposure of the line that holds
// raw pixel px: its row (Readout::kRows) or column times line_time_s.
inline double readout_time_s(const Camera& camera, const Eigen::Vector2d& px) noexcept {
  return (camera.readout == Readout::kRows ? px.y() : px.x()) * camera.line_time_s;
}

// Seconds from the start of exposure of line 0 to that of the last line.
inline double readout_duration_s(const Camera& camera) noexcept {
  return (camera.line_count() - 1) * camera.line_time_s;
}

struct ReadoutMotion {
  // The relative rotation R_cam(0)_cam(tau) at sample times (seconds, increasing),
  // slerped between them and held beyond them. Empty: Exp(angular_velocity * tau).
  std::vector<double> rotation_tau_s;
  std::vector<Eigen::Quaterniond> rotation;
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();  // camera frame
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();            // optical centre, map frame
  Eigen::Matrix3d velocity_covariance = Eigen::Matrix3d::Zero();     // (m/s)^2
  // true: velocity_mps and velocity_covariance are a prior (e.g. a new track's 0 and
  // 1 m/s) and the refinement fits the velocity with the pose (RefinementOptions::
  // fit_velocity); false: the velocity is measured (e.g. across frames) and held.
  bool fit_velocity = false;
  std::string source;  // how the rotation and the velocity were obtained (for `why`)

  Eigen::Matrix3d rotation_at(double tau_s) const;
  // True when the frame is one pose: no rotation, no velocity.
  bool still() const noexcept;
  // False for NaN/Inf, non-increasing sample times or mismatched sizes.
  bool valid() const noexcept;
};

struct ReadoutRotationOptions {
  // Above this per-sample jitter (estimated from the samples' departure from linear
  // interpolation of their neighbours) the samples are not interpolated: a constant
  // rate is fitted to them instead and used only when it is significant. A fused
  // phone attitude jitters by ~0.001 deg; 0.05 deg is ~1 px at a 1400 px focal length.
  double max_jitter_rad = deg_to_rad(0.05);
  // The constant rate's significance: chi-square (3 dof) upper tail probability.
  double rate_significance = 1e-3;
};

// The angle sensor's rotation over a frame's readout from imu.csv rows
// (R_enu_cam, increasing time): the rows from the last at or before the timestamp to
// the first at or after the last line's time, relative to the attitude slerped to the
// timestamp. Interpolated, never extrapolated: nullopt when the rows do not bracket
// the readout (within one sample period of the readout's ends, as the dataset contract
// allows for the frame's attitude). `source` says which model was used.
std::optional<ReadoutMotion> readout_rotation_from_imu(const std::vector<AttitudeSample>& imu,
                                                       std::int64_t frame_timestamp_ns, double readout_duration_s,
                                                       const ReadoutRotationOptions& options = {});

// The lamp's image conic (ideal pixels) seen at readout time tau, as the camera
// at the frame's timestamp would see it if only its rotation had changed:
// x0 = K R_rel(tau) K^-1 x, C0 = H^-T C H^-1. With the lamp's centre moved by
// -velocity * tau (what moving the camera by +velocity * tau does to the image)
// a closed form on the compensated conics gives the pose at the frame's timestamp.
Eigen::Matrix3d conic_at_frame_time(const Eigen::Matrix3d& K, const Eigen::Matrix3d& conic,
                                    const Eigen::Matrix3d& R_rel);

}  // namespace vlcloc
