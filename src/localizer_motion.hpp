// The Localizer's time model across frames (internal, not installed; src/localizer_motion.cpp).
#pragma once

#include <vlcloc/localizer.hpp>

#include <cstdint>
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

// The track's record of a localized frame: the pose at its lamps' mean readout time
// and its covariance without the velocity's share (else a velocity that starts
// uncertain would stay insignificant from frame to frame).
LocalizerTrack::Localized localized_record(const LocalizationResult& r);

}  // namespace vlcloc::detail
