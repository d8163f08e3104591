// A camera pose, camera-to-map as in the dataset contract: a point X_c in the
// camera frame is at R * X_c + t in the map frame; t is the optical centre.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vlcloc {

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // R_map_cam
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      // optical centre in the map frame

  static Pose from_quaternion(const Eigen::Quaterniond& q_map_cam, const Eigen::Vector3d& t_map) {
    return Pose{q_map_cam.normalized().toRotationMatrix(), t_map};
  }
  Eigen::Quaterniond quaternion() const { return Eigen::Quaterniond(R).normalized(); }
  // Map point -> camera frame.
  Eigen::Vector3d to_camera(const Eigen::Vector3d& X_map) const { return R.transpose() * (X_map - t); }
  // Camera point -> map frame.
  Eigen::Vector3d to_map(const Eigen::Vector3d& X_cam) const { return R * X_cam + t; }
};

// The cross-product matrix: skew(w) * x = w x x.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d W;
  W << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return W;
}

}  // namespace vlcloc
