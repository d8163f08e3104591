// What the solvers and the refinement take per lamp: the lamp's image conic in
// ideal (undistorted) pixels, the lamp it was matched to, and optionally the
// sub-pixel rim points it was fitted to (raw, distorted pixels).
#pragma once

#include <vlcloc/conic.hpp>

#include <Eigen/Core>

#include <vector>

namespace vlcloc {

struct LampObservation {
  ImageConic conic;                                      // undistorted pixels (ideal camera K)
  Eigen::Vector3d lamp_position = Eigen::Vector3d::Zero();  // map frame
  double lamp_radius = 0.0;                              // metres
  std::vector<Eigen::Vector2d> rim_points_px;            // raw image pixels (with distortion); may be empty
};

}  // namespace vlcloc
