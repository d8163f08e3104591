// The Localizer's time model across frames (internal, not installed; src/localizer_motion.cpp).
#pragma once

#include <vlcloc/localizer.hpp>

#include <cstdint>
#include <optional>
#include <vector>

namespace vlcloc::detail {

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
struct CompassCorrection {
  std::optional<Eigen::Quaterniond> q_enu_cam;
  double yaw_sigma_rad = 0.0;
  bool applied = false;
  double offset_rad = 0.0;
};
CompassCorrection compass_correction(const LocalizerTrack* track, std::int64_t timestamp_ns,
                                     const std::optional<Eigen::Quaterniond>& q_enu_cam, bool gyro_grade,
                                     const LocalizerOptions& options);

// The track's compass offset after a frame: a frame solved from two or more lamps with
// gravity measures it (its yaw without the yaw prior it was solved with, `used`, minus
// the sensor's), a Kalman update of the prediction; without a gyro-grade rotation
// (gyro_grade false) or a sensor attitude the offset is dropped.
void update_yaw_offset(LocalizerTrack& track, const LocalizationResult& r,
                       const std::optional<Eigen::Quaterniond>& q_enu_cam, const CompassCorrection& used,
                       bool gyro_grade, double map_north_rad, const LocalizerOptions& options);

}  // namespace vlcloc::detail
