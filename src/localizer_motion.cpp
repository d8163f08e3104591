// The Localizer's time model across frames (docs/localizer.md, "Time model"): the
// camera's motion over a frame's readout from the angle sensor's rotation and the
// track's last two poses.
#include <vlcloc/localizer.hpp>

#include <Eigen/Cholesky>

#include <cmath>
#include <cstdio>

namespace vlcloc {

namespace {

// chi-square (3 dof) upper quantile: erfc(sqrt(x/2)) + sqrt(2x/pi) exp(-x/2) = p.
double chi2_3_quantile(double p) {
  const auto tail = [](double x) { return std::erfc(std::sqrt(0.5 * x)) + std::sqrt(2.0 * x / kPi) * std::exp(-0.5 * x); };
  double lo = 0.0, hi = 200.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (tail(mid) > p ? lo : hi) = mid;
  }
  return hi;
}

// x^T S^-1 x, or 0 when S is not invertible.
double mahalanobis2(const Eigen::Vector3d& x, const Eigen::Matrix3d& S) {
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(S);
  if (ldlt.info() != Eigen::Success || !(S.trace() > 0.0)) return 0.0;
  const double m = x.dot(ldlt.solve(x));
  return std::isfinite(m) ? m : 0.0;
}

}  // namespace

ReadoutMotion readout_motion_from_track(const LocalizerTrack& track, std::int64_t t_ns,
                                        const std::optional<ReadoutMotion>& sensor_rotation, const Camera& camera,
                                        const LocalizerOptions& opt) {
  ReadoutMotion m;
  std::string rotation_source = "no rotation over the readout";
  if (sensor_rotation && sensor_rotation->valid()) {
    m.rotation_tau_s = sensor_rotation->rotation_tau_s;
    m.rotation = sensor_rotation->rotation;
    m.angular_velocity_rad_s = sensor_rotation->angular_velocity_rad_s;
    rotation_source = sensor_rotation->source.empty() ? "the angle sensor's rotation" : sensor_rotation->source;
  }
  const double threshold = chi2_3_quantile(opt.motion_significance);
  // The track's last two poses, if they and this frame are close enough in time.
  const auto& P = track.poses;
  const bool usable = P.size() == 2 && P[1].timestamp_ns > P[0].timestamp_ns && t_ns > P[1].timestamp_ns &&
                      (P[1].timestamp_ns - P[0].timestamp_ns) * 1e-9 <= opt.track_max_gap_s &&
                      (t_ns - P[1].timestamp_ns) * 1e-9 <= opt.track_max_gap_s &&
                      (P[1].timestamp_ns - P[0].timestamp_ns) * 1e-9 + P[1].readout_time_s - P[0].readout_time_s > 0.0;
  const double sigma_new = opt.new_track_velocity_sigma_mps;
  m.velocity_covariance = sigma_new * sigma_new * Eigen::Matrix3d::Identity();
  std::string velocity_source = "new track: velocity 0";
  if (usable) {
    // Between the two poses at their lamps' times; the velocity at their midpoint,
    // applied at this frame's mid-readout.
    const double dt = (P[1].timestamp_ns - P[0].timestamp_ns) * 1e-9 + P[1].readout_time_s - P[0].readout_time_s;
    const double age = (t_ns - P[1].timestamp_ns) * 1e-9 - P[1].readout_time_s + 0.5 * dt + 0.5 * readout_duration_s(camera);
    const Eigen::Vector3d v = (P[1].map_from_cam.t - P[0].map_from_cam.t) / dt;
    const double sa = opt.acceleration_sigma_mps2 * age;
    m.velocity_covariance = (P[0].covariance.topLeftCorner<3, 3>() + P[1].covariance.topLeftCorner<3, 3>()) / (dt * dt) +
                            sa * sa * Eigen::Matrix3d::Identity();
    char buf[96];
    if (is_finite(v) && mahalanobis2(v, m.velocity_covariance) > threshold) {
      m.velocity_mps = v;
      std::snprintf(buf, sizeof buf, "velocity %.2f m/s from the track", v.norm());
    } else {
      std::snprintf(buf, sizeof buf, "track velocity %.2f m/s not significant: 0", is_finite(v) ? v.norm() : 0.0);
    }
    velocity_source = buf;
    if (!sensor_rotation) {
      // Without the sensor: the track's rotation rate, in the camera frame.
      const Eigen::AngleAxisd aa(P[0].map_from_cam.R.transpose() * P[1].map_from_cam.R);
      const Eigen::Vector3d w = aa.angle() * aa.axis() / dt;
      const Eigen::Matrix3d S = (P[0].covariance.bottomRightCorner<3, 3>() + P[1].covariance.bottomRightCorner<3, 3>()) / (dt * dt);
      // The covariance is of a rotation on the left (map frame): turn it to the camera's.
      const Eigen::Matrix3d Rt = P[1].map_from_cam.R.transpose();
      if (is_finite(w) && mahalanobis2(w, Rt * S * Rt.transpose()) > threshold) {
        m.angular_velocity_rad_s = w;
        std::snprintf(buf, sizeof buf, "rotation rate %.1f deg/s from the track", rad_to_deg(w.norm()));
        rotation_source = buf;
      }
    }
  }
  if (!is_finite(m.velocity_covariance)) m.velocity_covariance = sigma_new * sigma_new * Eigen::Matrix3d::Identity();
  m.source = rotation_source + "; " + velocity_source;
  return m;
}

}  // namespace vlcloc
