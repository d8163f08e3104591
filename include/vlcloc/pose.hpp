// A rigid transform a_from_b: a point X_b in frame b is at R * X_b + t in frame a.
// vlcloc's poses are camera-to-map, map_from_cam, as in the dataset contract: R is
// R_map_cam and t the optical centre in the map frame.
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

  // a_from_b * X_b = X_a.
  Eigen::Vector3d operator*(const Eigen::Vector3d& X_b) const { return R * X_b + t; }
  // a_from_b * b_from_c = a_from_c.
  Pose operator*(const Pose& b_from_c) const { return Pose{R * b_from_c.R, R * b_from_c.t + t}; }
  // b_from_a.
  Pose inverse() const { return Pose{R.transpose(), -(R.transpose() * t)}; }
};

// The cross-product matrix: skew(w) * x = w x x.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d W;
  W << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return W;
}

}  // namespace vlcloc
