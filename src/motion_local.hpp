// The readout rotation across one lamp's lines to first order (internal, not installed):
// the slerp of ReadoutMotion::rotation_at once per lamp instead of once per rim point.
#pragma once

#include <vlcloc/motion.hpp>
#include <vlcloc/pose.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vlcloc::detail {

// R_rel(tau) ~ R_rel(tau0) (I + [rate (tau - tau0)]x) for |tau - tau0| <= half_span_s,
// the rate (camera frame) that of the chord over [tau0 - half_span_s, tau0 + half_span_s].
// The neglected second order, (rate (tau - tau0))^2 / 2, is 3e-5 rad for a lamp of 300
// lines at 30 us per line turning at 100 deg/s (0.04 px at a 1400 px focal length).
struct LocalRotation {
  double tau0_s = 0.0;
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R0_rate = Eigen::Matrix3d::Zero();  // R0 [rate]x

  LocalRotation(const ReadoutMotion& motion, double tau0_s, double half_span_s) : tau0_s(tau0_s) {
    R0 = motion.rotation_at(tau0_s);
    if (half_span_s > 0.0) {
      const Eigen::AngleAxisd chord(motion.rotation_at(tau0_s - half_span_s).transpose() *
                                    motion.rotation_at(tau0_s + half_span_s));
      R0_rate = R0 * skew(chord.angle() / (2.0 * half_span_s) * chord.axis());
    }
  }
  Eigen::Matrix3d at(double tau_s) const { return R0 + (tau_s - tau0_s) * R0_rate; }
};

}  // namespace vlcloc::detail
