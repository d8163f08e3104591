// The angle sensor's priors on a pose as Ceres cost functors, shared by the pose
// refinement's Ceres backend (src/refinement_ceres.cpp) and the map survey
// (src/survey_fit.cpp). A pose's parameter block is x = (t, dtheta), 6 numbers:
// R_map_cam = Exp(dtheta) R_ref, the optical centre t (map frame; src/rotation_vector.hpp).
// (The dense backend's priors are closed form: src/refinement_model.hpp.)
#pragma once

#include <vlcloc/attitude.hpp>

#include "rotation_vector.hpp"

#include <Eigen/Core>

#include <cmath>

namespace vlcloc::detail {

// Gravity prior: the sensor's "up" (map +z seen in the camera frame), mapped into
// the map by the estimate, must be vertical; its horizontal components are, to
// first order, the two tilt errors.
struct GravityPriorCost {
  const Eigen::Matrix3d* R_ref;
  Eigen::Vector3d up_cam_sensor;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    const Eigen::Matrix<T, 3, 1> v = rotation_from(x + 3, *R_ref) * up_cam_sensor.cast<T>();
    r[0] = v.x() * T(inv_sigma);
    r[1] = v.y() * T(inv_sigma);
    return true;
  }
};

// Compass prior: the angle about map z of R R_sensor^T.
struct YawPriorCost {
  const Eigen::Matrix3d* R_ref;
  Eigen::Matrix3d R_sensor;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    const Eigen::Matrix<T, 3, 3> R_sensor_t = R_sensor.cast<T>();
    r[0] = yaw_difference_rad<T>(rotation_from(x + 3, *R_ref), R_sensor_t) * T(inv_sigma);
    return true;
  }
};

}  // namespace vlcloc::detail
