// The Localizer's time model across frames (internal, not installed; src/localizer_motion.cpp).
#pragma once

#include <vlcloc/localizer.hpp>
#include <vlcloc/solvers/centres.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vlcloc::detail {

// A lamp's rim seen from the camera at one time (docs/localizer.md, "Time model"):
// each ideal rim point's ray turned from its own line's time tau_i to the reference,
// R_ref^T R_rel(tau_i) K^-1 u, and a conic fitted to them. One rotation for the whole
// lamp would leave the lamp's own rolling-shutter distortion in its conic: a lamp 60
// lines tall (1.8 ms) on a camera pitching at 100 deg/s is stretched or squeezed by
// 3 px along the readout axis (5%), which a closed form reads as a range 2-3% off.
// The reference is the frame's timestamp (at_frame_time, R_ref = I) or the rim
// points' mean time (R_ref = R_rel(tau_mean_s)). Points that do not undistort are left
// out; nullopt when fewer than 5 remain or the fit fails.
struct RimAtOneTime {
  ImageConic conic;  // ideal pixels (camera K)
  double tau_mean_s = 0.0;
  Eigen::Matrix3d R_rel_mean = Eigen::Matrix3d::Identity();  // R_rel(tau_mean_s)
  std::size_t points = 0;
};
std::optional<RimAtOneTime> rim_at_one_time(const Camera& camera, const std::vector<Eigen::Vector2d>& rim_px,
                                            const ReadoutMotion& motion, bool at_frame_time);

// What the centre solvers see of a bearing on a moving camera: the ideal pixel turned
// to the frame time by the rotation at its line's time tau (x0 ~ K R_rel(tau) K^-1 x)
// and the lamp moved by -velocity * tau (as at_frame_time does for a conic).
LampCentreObservation centre_at_frame_time(const Camera& camera, const LampCentreObservation& o, double tau,
                                           const ReadoutMotion& motion);

// The camera position from each matched lamp with a usable conic (not cut by the
// border) alone: its rim points turned to its mean readout time by the sensor's rotation
// (removing the shear of the rotation), a conic fitted to them and the one-lamp closed
// form with the attitude at that time, R_map_cam(timestamp) * rotation.rotation_at(tau).
std::vector<LocalizerTrack::LampSighting> lamp_sightings(const Camera& camera, const LedMap& map,
                                                         const DecodeResult& decoded, const Eigen::Matrix3d& R_map_cam,
                                                         const ReadoutMotion& rotation, std::int64_t timestamp_ns,
                                                         const LocalizerOptions& options);

// Whether the motion's velocity is a new track's: fitted from the wide prior (0,
// new_track_velocity_sigma_mps), three free parameters; not a measured one (the
// sightings', the track's), which is a prior of its own.
bool velocity_is_free(const ReadoutMotion& motion, const LocalizerOptions& options);

// The motion with its measured velocity dropped: fitted from a new track's prior.
ReadoutMotion with_velocity_refitted(ReadoutMotion motion, const LocalizerOptions& options);

// The track's record of a localized frame: the pose at its lamps' mean readout time
// and its covariance without the velocity's share (else a velocity that starts
// uncertain would stay insignificant from frame to frame).
LocalizerTrack::Localized localized_record(const LocalizationResult& r);

// The angle sensor's attitude with the track's compass offset (LocalizerOptions::
// carry_yaw_offset) and the yaw sigma that goes with it: the offset predicted to
// timestamp_ns when the track has one, the sensor's rotation is gyro grade and the
// offset is better than yaw_sigma_rad; else the sensor's own (applied false).
// Likewise the tilt offset (LocalizerOptions::carry_tilt_offset): applied first,
// q_enu_cam = Rz(yaw offset) R_enu_map Exp(tilt offset) R_map_enu q_sensor, with
// gravity_sigma_rad its covariance's larger axis.
struct CompassCorrection {
  std::optional<Eigen::Quaterniond> q_enu_cam;
  double yaw_sigma_rad = 0.0;
  bool applied = false;
  double offset_rad = 0.0;
  double gravity_sigma_rad = 0.0;
  bool tilt_applied = false;
  Eigen::Vector2d tilt_offset_rad = Eigen::Vector2d::Zero();
};
// What the correction applied, for LocalizationResult::why ("" when nothing).
std::string describe(const CompassCorrection& c);
// The options with the correction's yaw and gravity sigmas; nullopt when it applied
// nothing (the options as they are).
std::optional<LocalizerOptions> corrected_options(const CompassCorrection& c, const LocalizerOptions& options);
CompassCorrection compass_correction(const LocalizerTrack* track, std::int64_t timestamp_ns,
                                     const std::optional<Eigen::Quaterniond>& q_enu_cam, bool gyro_grade,
                                     double map_north_rad, const LocalizerOptions& options);

// The track's compass offset after a frame: a frame solved from two or more lamps with
// gravity measures it (its yaw without the yaw prior it was solved with, `used`, minus
// the sensor's), a Kalman update of the prediction; without a gyro-grade rotation
// (gyro_grade false) or a sensor attitude the offset is dropped.
void update_yaw_offset(LocalizerTrack& track, const LocalizationResult& r,
                       const std::optional<Eigen::Quaterniond>& q_enu_cam, const CompassCorrection& used,
                       bool gyro_grade, double map_north_rad, const LocalizerOptions& options);

// The track's tilt offset after a frame: a refined frame of two or more lamps with
// gravity measures it (its attitude without the gravity and yaw priors it was solved
// with: the priors' Gauss-Newton terms taken out of its normal matrix and estimate),
// a Kalman update of the prediction; without a gyro-grade rotation or a sensor
// attitude the offset is dropped.
void update_tilt_offset(LocalizerTrack& track, const LocalizationResult& r,
                        const std::optional<Eigen::Quaterniond>& q_enu_cam, const CompassCorrection& used,
                        bool gyro_grade, double map_north_rad, const LocalizerOptions& options);

}  // namespace vlcloc::detail
