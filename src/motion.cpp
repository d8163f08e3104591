// The camera's motion over a frame's readout (include/vlcloc/motion.hpp).
#include <vlcloc/motion.hpp>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace vlcloc {
namespace {

Eigen::Matrix3d exp_rotation(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (!(a > 0.0)) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

Eigen::Vector3d log_rotation(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd aa(q.normalized());
  return aa.angle() * aa.axis();
}

}  // namespace

Eigen::Matrix3d ReadoutMotion::rotation_at(double tau_s) const {
  if (rotation.empty() || rotation.size() != rotation_tau_s.size()) return exp_rotation(angular_velocity_rad_s * tau_s);
  if (tau_s <= rotation_tau_s.front()) return rotation.front().toRotationMatrix();
  if (tau_s >= rotation_tau_s.back()) return rotation.back().toRotationMatrix();
  const auto it = std::upper_bound(rotation_tau_s.begin(), rotation_tau_s.end(), tau_s);
  const std::size_t i = static_cast<std::size_t>(it - rotation_tau_s.begin());  // 1 <= i < n
  const double u = (tau_s - rotation_tau_s[i - 1]) / (rotation_tau_s[i] - rotation_tau_s[i - 1]);
  return rotation[i - 1].slerp(u, rotation[i]).toRotationMatrix();
}

bool ReadoutMotion::still() const noexcept {
  if (!velocity_mps.isZero(0.0)) return false;
  if (rotation.empty()) return angular_velocity_rad_s.isZero(0.0);
  for (const auto& q : rotation)
    if (!(q.vec().isZero(0.0))) return false;
  return true;
}

bool ReadoutMotion::valid() const noexcept {
  if (!is_finite(angular_velocity_rad_s) || !is_finite(velocity_mps) || !is_finite(velocity_covariance)) return false;
  if (rotation.size() != rotation_tau_s.size()) return false;
  for (std::size_t i = 0; i < rotation.size(); ++i) {
    if (!is_finite(rotation[i].coeffs()) || !is_finite(rotation_tau_s[i]) || !(rotation[i].norm() > 0.5)) return false;
    if (i > 0 && !(rotation_tau_s[i] > rotation_tau_s[i - 1])) return false;
  }
  return true;
}

std::optional<ReadoutMotion> readout_rotation_from_imu(const std::vector<AttitudeSample>& imu,
                                                       std::int64_t frame_ns, double readout_s,
                                                       const ReadoutRotationOptions& options) {
  if (imu.size() < 2 || !is_finite(readout_s) || readout_s < 0.0) return std::nullopt;
  const std::int64_t end_ns = frame_ns + static_cast<std::int64_t>(std::llround(readout_s * 1e9));
  // The last row at or before the timestamp and the first at or after the last line.
  const auto after_start = std::upper_bound(imu.begin(), imu.end(), frame_ns,
                                            [](std::int64_t t, const AttitudeSample& a) { return t < a.timestamp_ns; });
  if (after_start == imu.begin()) return std::nullopt;
  const std::size_t first = static_cast<std::size_t>(after_start - imu.begin()) - 1;
  const auto at_end = std::lower_bound(imu.begin(), imu.end(), end_ns,
                                       [](const AttitudeSample& a, std::int64_t t) { return a.timestamp_ns < t; });
  if (at_end == imu.end()) return std::nullopt;
  const std::size_t last = static_cast<std::size_t>(at_end - imu.begin());
  if (last < first) return std::nullopt;
  for (std::size_t i = first; i <= last; ++i)
    if (!is_finite(imu[i].q_enu_cam.coeffs()) || !(imu[i].q_enu_cam.norm() > 0.5)) return std::nullopt;
  for (std::size_t i = first + 1; i <= last; ++i)
    if (!(imu[i].timestamp_ns > imu[i - 1].timestamp_ns)) return std::nullopt;
  // The attitude at the timestamp (slerp between the bracketing rows).
  Eigen::Quaterniond q0 = imu[first].q_enu_cam.normalized();
  if (first + 1 < imu.size() && imu[first].timestamp_ns < frame_ns) {
    const double u = static_cast<double>(frame_ns - imu[first].timestamp_ns) /
                     static_cast<double>(imu[first + 1].timestamp_ns - imu[first].timestamp_ns);
    q0 = q0.slerp(u, imu[first + 1].q_enu_cam.normalized());
  }
  const Eigen::Quaterniond q0_inv = q0.conjugate();
  const auto tau = [&](std::size_t i) { return static_cast<double>(imu[i].timestamp_ns - frame_ns) * 1e-9; };
  const auto rel = [&](std::size_t i) {
    Eigen::Quaterniond q = q0_inv * imu[i].q_enu_cam.normalized();
    if (q.w() < 0.0) q.coeffs() *= -1.0;
    return q;
  };

  // Jitter: each row's departure from the linear interpolation of its neighbours
  // (rotation vectors relative to q0, small over a readout); for white noise of sigma
  // per sample its variance is 1.5 sigma^2 on equally spaced rows. Up to 3 rows beyond
  // the bracket on each side, so that short readouts have enough rows.
  const std::size_t lo = first >= 3 ? first - 3 : 0, hi = std::min(imu.size() - 1, last + 3);
  std::vector<double> ts;
  std::vector<Eigen::Vector3d> rs;
  for (std::size_t i = lo; i <= hi; ++i) {
    if (i > lo && !(imu[i].timestamp_ns > imu[i - 1].timestamp_ns)) return std::nullopt;
    ts.push_back(tau(i));
    rs.push_back(log_rotation(rel(i)));
  }
  Eigen::Vector3d e2 = Eigen::Vector3d::Zero();
  int ne = 0;
  for (std::size_t k = 1; k + 1 < ts.size(); ++k) {
    const double u = (ts[k] - ts[k - 1]) / (ts[k + 1] - ts[k - 1]);
    const Eigen::Vector3d e = rs[k] - ((1.0 - u) * rs[k - 1] + u * rs[k + 1]);
    e2 += e.cwiseAbs2();
    ++ne;
  }
  const double jitter = ne > 0 ? std::sqrt(e2.maxCoeff() / (1.5 * ne)) : 0.0;

  ReadoutMotion m;
  char buf[160];
  if (ne == 0 || jitter <= options.max_jitter_rad) {
    for (std::size_t i = first; i <= last; ++i) {
      m.rotation_tau_s.push_back(tau(i));
      m.rotation.push_back(rel(i));
    }
    std::snprintf(buf, sizeof buf, "imu rotation over the readout interpolated (%zu rows, jitter %.4f deg)",
                  last - first + 1, rad_to_deg(jitter));
    m.source = buf;
    return m;
  }
  // Noisy rows: a constant rate fitted to the window (r = r0 + w tau per axis), used
  // when it differs from zero by more than the rate_significance quantile.
  double tm = 0.0;
  Eigen::Vector3d rm = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < ts.size(); ++k) tm += ts[k], rm += rs[k];
  tm /= static_cast<double>(ts.size());
  rm /= static_cast<double>(ts.size());
  double stt = 0.0;
  Eigen::Vector3d str = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < ts.size(); ++k) stt += (ts[k] - tm) * (ts[k] - tm), str += (ts[k] - tm) * (rs[k] - rm);
  if (!(stt > 0.0)) return std::nullopt;
  const Eigen::Vector3d w = str / stt;
  // Per-axis noise from the fit's residuals (n - 2 dof).
  Eigen::Vector3d res2 = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < ts.size(); ++k) res2 += (rs[k] - rm - w * (ts[k] - tm)).cwiseAbs2();
  const double dof = std::max<double>(1.0, static_cast<double>(ts.size()) - 2.0);
  const Eigen::Vector3d var_w = (res2 / dof) / stt;
  double chi2 = 0.0;
  for (int a = 0; a < 3; ++a) chi2 += var_w[a] > 0.0 ? w[a] * w[a] / var_w[a] : 0.0;
  // chi-square 3 dof upper quantile by bisection on erfc(sqrt(x/2)) + sqrt(2x/pi) exp(-x/2).
  const auto tail = [](double x) { return std::erfc(std::sqrt(0.5 * x)) + std::sqrt(2.0 * x / kPi) * std::exp(-0.5 * x); };
  double qlo = 0.0, qhi = 100.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (qlo + qhi);
    (tail(mid) > options.rate_significance ? qlo : qhi) = mid;
  }
  if (chi2 > qhi) {
    m.angular_velocity_rad_s = w;
    std::snprintf(buf, sizeof buf, "imu rows jitter by %.3f deg: a constant rate of %.1f deg/s fitted to %zu rows",
                  rad_to_deg(jitter), rad_to_deg(w.norm()), ts.size());
  } else {
    std::snprintf(buf, sizeof buf, "imu rows jitter by %.3f deg: no significant rotation over the readout",
                  rad_to_deg(jitter));
  }
  m.source = buf;
  return m;
}

Eigen::Matrix3d conic_at_frame_time(const Eigen::Matrix3d& K, const Eigen::Matrix3d& conic, const Eigen::Matrix3d& R_rel) {
  // x0 = H x with H = K R_rel K^-1, so H^-1 = K R_rel^T K^-1 and C0 = H^-T C H^-1.
  const Eigen::Matrix3d Kinv = K.inverse();
  const Eigen::Matrix3d H_inv = K * R_rel.transpose() * Kinv;
  const Eigen::Matrix3d C0 = H_inv.transpose() * conic * H_inv;
  return 0.5 * (C0 + C0.transpose());
}

}  // namespace vlcloc
