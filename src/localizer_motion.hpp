// The Localizer's lamp sightings (internal, not installed; src/localizer_motion.cpp).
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

}  // namespace vlcloc::detail
