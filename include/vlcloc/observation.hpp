// What the solvers and the refinement take per lamp: the lamp's image conic in
// ideal (undistorted) pixels, the lamp it was matched to, and optionally the
// sub-pixel rim points it was fitted to (raw, distorted pixels). A lamp without a
// usable conic (DetectedLamp::conic_usable false) is given by its measured centre
// instead (center_px): the refinement then fits that point and ignores the rest.
#pragma once

#include <vlcloc/conic.hpp>

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace vlcloc {

struct LampObservation {
  ImageConic conic;                                      // undistorted pixels (ideal camera K)
  Eigen::Vector3d lamp_position_m = Eigen::Vector3d::Zero();  // map frame
  double lamp_radius_m = 0.0;                                 // metres
  std::vector<Eigen::Vector2d> rim_points_px;            // raw image pixels (with distortion); may be empty
  // Set for a centre-only lamp: the measured centre of its image, raw pixels (the
  // centre of the disk's image ellipse, solvers/centres.hpp; conic and rim points unused).
  std::optional<Eigen::Vector2d> center_px = std::nullopt;
};

}  // namespace vlcloc
