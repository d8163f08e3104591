// Attitude conventions: the map, ENU and camera frames, the Android angle
// sensor's device frame and angles, and the patent's angles (tilt, AZIMUTH, ROLL).
// docs/conventions.md states all of this with a sketch.
#pragma once

#include <vlcloc/common.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace vlcloc {

inline Eigen::Matrix3d rot_x(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
inline Eigen::Matrix3d rot_y(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
inline Eigen::Matrix3d rot_z(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Wraps an angle to [0, 2 pi).
inline double wrap_2pi(double a) {
  double w = std::fmod(a, 2.0 * kPi);
  if (w < 0.0) w += 2.0 * kPi;
  if (w >= 2.0 * kPi) w -= 2.0 * kPi;
  return w;
}
// Wraps an angle to (-pi, pi].
inline double wrap_pi(double a) {
  double w = wrap_2pi(a);
  if (w > kPi) w -= 2.0 * kPi;
  return w;
}

// The map frame is the ENU frame turned about z so that the map's +Y axis points
// at bearing map_north (from geographic north, eastward positive; the patent's
// "angle 3"): R_enu_map = Rz(-map_north).
inline Eigen::Matrix3d enu_from_map(double map_north_rad) { return rot_z(-map_north_rad); }
inline Eigen::Matrix3d map_from_enu(double map_north_rad) { return rot_z(map_north_rad); }

// Bearing of a horizontal direction given in the ENU frame: clockwise from north
// (east positive), in [0, 2 pi).
inline double bearing_enu(const Eigen::Vector3d& d_enu) { return wrap_2pi(std::atan2(d_enu.x(), d_enu.y())); }

// --- Android angle sensor ----------------------------------------------------
// Device frame: x to the right of the screen, y to its top, z out of the screen.
// SensorManager.getRotationMatrix gives R_enu_dev; getOrientation returns
//   azimuth = atan2(R01, R11), pitch = asin(-R21), roll = atan2(-R20, R22),
// which is R_enu_dev = Rz(-azimuth) Rx(-pitch) Ry(roll).
struct AndroidOrientation {
  double azimuth_rad = 0.0;  // heading of the device's +y axis, clockwise from north
  double pitch_rad = 0.0;    // about -x, in [-pi/2, pi/2]
  double roll_rad = 0.0;     // about y, in (-pi, pi]
};

inline AndroidOrientation android_orientation(const Eigen::Matrix3d& R_enu_dev) {
  const Eigen::Matrix3d& R = R_enu_dev;
  AndroidOrientation o;
  o.azimuth_rad = std::atan2(R(0, 1), R(1, 1));
  o.pitch_rad = std::asin(std::clamp(-R(2, 1), -1.0, 1.0));
  o.roll_rad = std::atan2(-R(2, 0), R(2, 2));
  return o;
}

inline Eigen::Matrix3d enu_from_android(const AndroidOrientation& o) {
  return rot_z(-o.azimuth_rad) * rot_x(-o.pitch_rad) * rot_y(o.roll_rad);
}

// How the camera sits in the device: R_dev_cam maps camera-frame vectors to
// device-frame vectors. The default is the screen-side camera of a phone lying
// screen-up under the ceiling: optical axis along device +z, image x along device
// +x and image y along device +y (the sensor's un-mirrored image). A right-handed
// optical frame with z out of the screen has exactly this or its 180-degree turn.
struct DeviceMounting {
  Eigen::Matrix3d R_dev_cam = Eigen::Matrix3d::Identity();

  static DeviceMounting screen_camera() { return {}; }
  // The back camera of a phone held screen-down: optical axis along device -z,
  // image x along device +x, image y along device -y.
  static DeviceMounting back_camera() {
    DeviceMounting m;
    m.R_dev_cam = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
    return m;
  }
};

// --- The patent's angles -------------------------------------------------------
// tilt: angle between the image plane and the horizontal (= between the optical
// axis and the vertical), AZIMUTH and ROLL as the Android angle sensor reports
// them for the device carrying the camera.
struct PatentAngles {
  double tilt_rad = 0.0;
  double azimuth_rad = 0.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;  // not used by the patent, kept so the attitude round-trips
};

inline PatentAngles patent_angles_from_attitude(const Eigen::Matrix3d& R_enu_cam,
                                                const DeviceMounting& mount = {}) {
  const Eigen::Matrix3d R_enu_dev = R_enu_cam * mount.R_dev_cam.transpose();
  const AndroidOrientation o = android_orientation(R_enu_dev);
  PatentAngles a;
  const double cz = std::clamp(R_enu_cam(2, 2), -1.0, 1.0);  // optical axis . up
  a.tilt_rad = std::acos(std::abs(cz));
  a.azimuth_rad = wrap_2pi(o.azimuth_rad);
  a.roll_rad = o.roll_rad;
  a.pitch_rad = o.pitch_rad;
  return a;
}

inline Eigen::Matrix3d attitude_from_patent_angles(const PatentAngles& a, const DeviceMounting& mount = {}) {
  AndroidOrientation o{a.azimuth_rad, a.pitch_rad, a.roll_rad};
  return enu_from_android(o) * mount.R_dev_cam;
}

// What the angle sensor says about the camera's attitude, in the map frame: the
// gravity part (tilt) is accurate, the yaw comes from a compass and is noisy.
struct AttitudeMeasurement {
  Eigen::Matrix3d R_map_cam = Eigen::Matrix3d::Identity();
  double gravity_sigma_rad = deg_to_rad(0.3);  // 1 sigma per tilt axis
  double yaw_sigma_rad = deg_to_rad(3.0);      // 1 sigma of the compass
  bool has_yaw = true;                         // false: only gravity is meaningful
};

// Gravity direction helpers. "Up" (map/ENU +z) expressed in the camera frame.
inline Eigen::Vector3d up_in_camera(const Eigen::Matrix3d& R_map_cam) {
  return R_map_cam.transpose() * Eigen::Vector3d::UnitZ();
}

// The heading difference of two camera-to-map rotations: the angle about map z of
// D = R_a R_b^T, atan2(D10 - D01, D00 + D11) (exact for a pure yaw difference, first
// order otherwise). Templated for automatic differentiation (a dual number, ceres::Jet).
template <typename T>
T yaw_difference_rad(const Eigen::Matrix<T, 3, 3>& R_a, const Eigen::Matrix<T, 3, 3>& R_b) {
  using std::atan2;
  const Eigen::Matrix<T, 3, 3> D = R_a * R_b.transpose();
  return atan2(D(1, 0) - D(0, 1), D(0, 0) + D(1, 1));
}

}  // namespace vlcloc
