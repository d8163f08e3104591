// The Localizer's time model across frames (docs/localizer.md, "Time model"): the
// camera's motion over a frame's readout from the angle sensor's rotation and the
// velocity from the lamps seen one by one in consecutive frames (or the track's poses).
#include <vlcloc/localizer.hpp>

#include <vlcloc/conic_fit.hpp>

#include "localizer_motion.hpp"
#include "motion_local.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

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

// The velocity from lamp sightings: each lamp of this frame against its sighting in the
// track (the newest, at most max_gap_s before), pooled least squares over the lamps,
// v = sum ds_l dp_l / sum ds_l^2. Its covariance: the positions' range noise over
// sum ds^2, plus the acceleration over half the time apart (the difference is the
// velocity at the midpoint, the frame is ~ds/2 later). False when no lamp pairs up.
bool velocity_from_sightings(const std::vector<LocalizerTrack::LampSighting>& previous,
                             const std::vector<LocalizerTrack::LampSighting>& current, double max_gap_s,
                             double acceleration_sigma, Eigen::Vector3d* v, Eigen::Matrix3d* covariance, int* pairs) {
  Eigen::Vector3d num = Eigen::Vector3d::Zero();
  double den = 0.0, noise = 0.0, ds_mean = 0.0;
  *pairs = 0;
  for (const auto& c : current) {
    const LocalizerTrack::LampSighting* best = nullptr;
    for (const auto& p : previous)
      if (p.lamp_id == c.lamp_id && p.time_s < c.time_s && c.time_s - p.time_s <= max_gap_s &&
          (!best || p.time_s > best->time_s))
        best = &p;
    if (!best) continue;
    const double ds = c.time_s - best->time_s;
    num += ds * (c.camera_position_m - best->camera_position_m);
    den += ds * ds;
    noise += ds * ds * (c.sigma_m * c.sigma_m + best->sigma_m * best->sigma_m);
    ds_mean += ds;
    ++*pairs;
  }
  if (*pairs == 0 || !(den > 0.0)) return false;
  *v = num / den;
  ds_mean /= *pairs;
  const double sa = 0.5 * acceleration_sigma * ds_mean;
  *covariance = (noise / (den * den) + sa * sa) * Eigen::Matrix3d::Identity();
  return is_finite(*v) && is_finite(*covariance);
}

}  // namespace

std::optional<detail::RimAtOneTime> detail::rim_at_one_time(const Camera& camera,
                                                            const std::vector<Eigen::Vector2d>& rim_px,
                                                            const ReadoutMotion& motion, bool at_frame_time) {
  if (rim_px.size() < 5) return std::nullopt;
  RimAtOneTime out;
  double tau_min = 0.0, tau_max = 0.0;
  for (std::size_t i = 0; i < rim_px.size(); ++i) {
    const double t = readout_time_s(camera, rim_px[i]);
    out.tau_mean_s += t;
    tau_min = i == 0 ? t : std::min(tau_min, t);
    tau_max = i == 0 ? t : std::max(tau_max, t);
  }
  out.tau_mean_s /= static_cast<double>(rim_px.size());
  const detail::LocalRotation local(motion, 0.5 * (tau_min + tau_max), 0.5 * (tau_max - tau_min));
  out.R_rel_mean = local.at(out.tau_mean_s);
  const Eigen::Matrix3d R_ref_t =
      at_frame_time ? Eigen::Matrix3d::Identity().eval() : Eigen::Matrix3d(out.R_rel_mean.transpose());
  const Eigen::Matrix3d Kinv = camera.K.inverse();
  std::vector<Eigen::Vector2d> px;
  px.reserve(rim_px.size());
  for (const auto& p : rim_px) {
    const auto u = undistort_pixel(camera, p);
    if (!u) continue;
    const Eigen::Vector3d b = R_ref_t * (local.at(readout_time_s(camera, p)) * (Kinv * u->homogeneous()));
    if (b.z() > 0.0) px.push_back((camera.K * b).hnormalized());
  }
  if (px.size() < 5) return std::nullopt;
  const auto conic = fit_conic_direct(px);
  if (!conic) return std::nullopt;
  out.conic = *conic;
  out.points = px.size();
  return out;
}

LampCentreObservation detail::centre_at_frame_time(const Camera& camera, const LampCentreObservation& o, double tau,
                                                   const ReadoutMotion& motion) {
  LampCentreObservation m = o;
  const Eigen::Vector3d x = camera.K * (motion.rotation_at(tau) * (camera.K.inverse() * o.center_px.homogeneous()));
  if (x.z() > 0.0 && is_finite(x)) m.center_px = x.hnormalized();
  m.lamp_position_m = o.lamp_position_m - motion.velocity_mps * tau;
  return m;
}

std::vector<LocalizerTrack::LampSighting> detail::lamp_sightings(
    const Camera& camera, const LedMap& map, const DecodeResult& decoded, const Eigen::Matrix3d& R_map_cam,
    const ReadoutMotion& rotation, std::int64_t timestamp_ns, const LocalizerOptions& opt) {
  std::vector<LocalizerTrack::LampSighting> out;
  for (const DetectedLamp& d : decoded.lamps) {
    if (d.reason != Reason::kOk || !d.map_index || *d.map_index >= map.lamps.size() || !d.conic_usable || d.on_border ||
        d.rim_points_px.size() < 16)
      continue;
    // The rim turned to the lamp's mean time: its attitude is the sensor's then.
    const auto rim = rim_at_one_time(camera, d.rim_points_px, rotation, false);
    if (!rim) continue;
    const ImageConic& conic = rim->conic;
    const double tau = rim->tau_mean_s;
    const Eigen::Matrix3d& R_lamp = rim->R_rel_mean;
    const auto e = ellipse_from_conic(conic);
    if (!e) continue;
    const Lamp& lamp = map.lamps[*d.map_index];
    AttitudeMeasurement att;
    att.R_map_cam = R_map_cam * R_lamp;
    att.gravity_sigma_rad = opt.gravity_sigma_rad;
    att.yaw_sigma_rad = opt.yaw_sigma_rad;
    att.has_yaw = true;
    const LampObservation obs{conic, lamp.position_m, lamp.radius_m, {}};
    const ExactSolution s = solve_one_lamp_compass(camera.K, Span<const LampObservation>(&obs, 1), att, opt.exact);
    if (!s.ok() || !is_finite(s.map_from_cam.t)) continue;
    // The range from the conic's size: sigma_rim / (a sqrt(M / 2)) relative (as closed_form_covariance).
    const double depth = std::abs(lamp.position_m.z() - s.map_from_cam.t.z());
    const double sigma =
        depth * (opt.refinement.rim_sigma_px / e->semi_major_px) / std::sqrt(0.5 * static_cast<double>(rim->points));
    out.push_back({lamp.id, static_cast<double>(timestamp_ns) * 1e-9 + tau, s.map_from_cam.t, sigma});
  }
  return out;
}

bool detail::velocity_is_free(const ReadoutMotion& motion, const LocalizerOptions& opt) {
  const double s = opt.new_track_velocity_sigma_mps;
  return motion.fit_velocity && motion.velocity_covariance.trace() >= 0.999 * 3.0 * s * s;
}

ReadoutMotion detail::with_velocity_refitted(ReadoutMotion m, const LocalizerOptions& opt) {
  const double s = opt.new_track_velocity_sigma_mps;
  m.velocity_mps.setZero();
  m.velocity_covariance = s * s * Eigen::Matrix3d::Identity();
  m.fit_velocity = true;
  m.source += "; its velocity failed the time model: fitted from 0";
  return m;
}

ReadoutMotion readout_motion_from_track(const LocalizerTrack& track, std::int64_t t_ns,
                                        const std::optional<ReadoutMotion>& sensor_rotation, const Camera& camera,
                                        const LocalizerOptions& opt,
                                        const std::vector<LocalizerTrack::LampSighting>& sightings) {
  ReadoutMotion m;
  std::string rotation_source = "no rotation over the readout";
  if (sensor_rotation && sensor_rotation->valid()) {
    m.rotation_tau_s = sensor_rotation->rotation_tau_s;
    m.rotation = sensor_rotation->rotation;
    m.angular_velocity_rad_s = sensor_rotation->angular_velocity_rad_s;
    rotation_source = sensor_rotation->source.empty() ? "the angle sensor's rotation" : sensor_rotation->source;
  }
  const double threshold = chi2_3_quantile(opt.motion_significance);
  // The track's usable tail: the newest pose at most track_max_gap_s before this frame,
  // each older one at most that before the next. Times s_i are of the poses' lamps,
  // relative to this frame's timestamp.
  const auto& P = track.poses;
  const std::size_t n = P.size();
  std::size_t first = n;
  if (n >= 1 && t_ns > P[n - 1].timestamp_ns && (t_ns - P[n - 1].timestamp_ns) * 1e-9 <= opt.track_max_gap_s) {
    first = n - 1;
    while (first > 0 && P[first].timestamp_ns > P[first - 1].timestamp_ns &&
           (P[first].timestamp_ns - P[first - 1].timestamp_ns) * 1e-9 <= opt.track_max_gap_s)
      --first;
  }
  const auto s_of = [&](std::size_t i) { return (P[i].timestamp_ns - t_ns) * 1e-9 + P[i].readout_time_s; };
  double s_mean = 0.0, s_var = 0.0;
  for (std::size_t i = first; i < n; ++i) s_mean += s_of(i);
  if (n > first) s_mean /= static_cast<double>(n - first);
  for (std::size_t i = first; i < n; ++i) s_var += (s_of(i) - s_mean) * (s_of(i) - s_mean);
  const bool usable = n - first >= 2 && s_var > 0.0 && s_of(n - 1) > s_of(n - 2);
  const double sigma_new = opt.new_track_velocity_sigma_mps;
  m.velocity_covariance = sigma_new * sigma_new * Eigen::Matrix3d::Identity();
  // A new track: the velocity fitted (prior 0) when the rotation is the sensor's rows
  // interpolated (gyro grade). A rotation fitted to jittery rows is uncertain, and a free
  // velocity would absorb its error (hard, seed 1: 2 frames held at one pose then chose the
  // time model, 8 and 29 mm off): then 0, held.
  m.fit_velocity = !m.rotation.empty();
  std::string velocity_source = m.fit_velocity ? "new track: velocity fitted (prior 0)" : "new track: velocity 0";
  if (usable) {
    // The least-squares line through the tail's positions (two poses: their difference
    // over their time apart): the velocity at their mean time, applied at this frame's
    // mid-readout. Its covariance: the poses' mean over sum (s_i - mean)^2, plus the
    // acceleration over its age.
    Eigen::Vector3d p_mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d C_mean = Eigen::Matrix3d::Zero();
    for (std::size_t i = first; i < n; ++i) p_mean += P[i].map_from_cam.t, C_mean += P[i].covariance.topLeftCorner<3, 3>();
    p_mean /= static_cast<double>(n - first);
    C_mean /= static_cast<double>(n - first);
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (std::size_t i = first; i < n; ++i) v += (s_of(i) - s_mean) * (P[i].map_from_cam.t - p_mean);
    v /= s_var;
    const double age = -s_mean + 0.5 * readout_duration_s(camera);
    const double sa = opt.acceleration_sigma_mps2 * age;
    m.velocity_covariance = C_mean / s_var + sa * sa * Eigen::Matrix3d::Identity();
    const double dt = s_of(n - 1) - s_of(n - 2);
    // Not gated by its stated significance: the poses' covariances hold the sensor's
    // tilt error (0.3 deg: ~1 cm at 2 m), which two poses 1/30 s apart share, so the
    // difference is far better than they say (a 1 m/s walk looked insignificant). A
    // wrong velocity is caught by the fit instead (refine_timed in src/localizer.cpp).
    char buf[96];
    m.fit_velocity = false;
    if (is_finite(v)) {
      m.velocity_mps = v;
      std::snprintf(buf, sizeof buf, "velocity %.2f m/s from the track's last %zu poses", v.norm(), n - first);
    } else {
      std::snprintf(buf, sizeof buf, "track velocity not finite: 0");
    }
    velocity_source = buf;
    if (!sensor_rotation) {
      // Without the sensor: the rotation rate between the last two poses, in the camera frame.
      const Eigen::AngleAxisd aa(P[n - 2].map_from_cam.R.transpose() * P[n - 1].map_from_cam.R);
      const Eigen::Vector3d w = aa.angle() * aa.axis() / dt;
      const Eigen::Matrix3d S =
          (P[n - 2].covariance.bottomRightCorner<3, 3>() + P[n - 1].covariance.bottomRightCorner<3, 3>()) / (dt * dt);
      // The covariance is of a rotation on the left (map frame): turn it to the camera's.
      const Eigen::Matrix3d Rt = P[n - 1].map_from_cam.R.transpose();
      if (is_finite(w) && mahalanobis2(w, Rt * S * Rt.transpose()) > threshold) {
        m.angular_velocity_rad_s = w;
        std::snprintf(buf, sizeof buf, "rotation rate %.1f deg/s from the track", rad_to_deg(w.norm()));
        rotation_source = buf;
      }
    }
  }
  // The lamps seen one by one in this frame and the previous: preferred to the poses'
  // line (docs/localizer.md, "Time model": a pose's position depends on the velocity
  // assumed in its fit, ~2.5x the readout time per m/s, which a line through poses
  // feeds back; a lamp's own position does not).
  Eigen::Vector3d v_lamps;
  Eigen::Matrix3d C_lamps;
  int pairs = 0;
  if (velocity_from_sightings(track.sightings, sightings, opt.track_max_gap_s, opt.acceleration_sigma_mps2, &v_lamps,
                              &C_lamps, &pairs)) {
    m.velocity_mps = v_lamps;
    m.velocity_covariance = C_lamps;
    m.fit_velocity = opt.min_lamps_to_fit_velocity > 0 &&
                     sightings.size() >= static_cast<std::size_t>(opt.min_lamps_to_fit_velocity);
    char buf[128];
    std::snprintf(buf, sizeof buf, "velocity %.2f m/s from %d lamp%s seen in the previous frame%s", v_lamps.norm(),
                  pairs, pairs == 1 ? "" : "s", m.fit_velocity ? " (the prior of the fitted one)" : "");
    velocity_source = buf;
  }
  if (!is_finite(m.velocity_covariance)) m.velocity_covariance = sigma_new * sigma_new * Eigen::Matrix3d::Identity();
  m.source = rotation_source + "; " + velocity_source;
  return m;
}

// The track's record of a localized frame: the pose at its lamps' mean readout time
// and its covariance without the velocity's share (else a velocity that starts
// uncertain would stay insignificant from frame to frame).
LocalizerTrack::Localized detail::localized_record(const LocalizationResult& r) {
  Eigen::Matrix<double, 6, 6> cov = r.covariance;
  Pose at_lamps = r.map_from_cam;
  const ReadoutMotion* motion = r.readout_motion.still() ? nullptr : &r.readout_motion;
  if (motion) {
    // Less the velocity's share; kept positive definite (the refinement's share was
    // weighted by the points it used, which may differ slightly).
    Eigen::Matrix3d P = cov.topLeftCorner<3, 3>() - r.readout_time_s * r.readout_time_s * motion->velocity_covariance;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (P + P.transpose()));
    P = es.eigenvectors() * es.eigenvalues().cwiseMax(1e-8).asDiagonal() * es.eigenvectors().transpose();
    cov.topLeftCorner<3, 3>() = P;
    at_lamps.t += motion->velocity_mps * r.readout_time_s;
    at_lamps.R = at_lamps.R * motion->rotation_at(r.readout_time_s);
  }
  return {r.timestamp_ns, motion ? r.readout_time_s : 0.0, at_lamps, cov};
}

namespace {
// The track's offset predicted to t_ns: its variance grown by the drift's random walk.
std::optional<LocalizerTrack::YawOffset> predicted_offset(const LocalizerTrack& track, std::int64_t t_ns,
                                                          const LocalizerOptions& opt) {
  if (!track.yaw_offset || t_ns <= track.yaw_offset->timestamp_ns) return std::nullopt;
  LocalizerTrack::YawOffset o = *track.yaw_offset;
  const double q = opt.yaw_offset_drift_rad_per_sqrt_s;
  o.variance_rad2 += q * q * (t_ns - o.timestamp_ns) * 1e-9;
  o.timestamp_ns = t_ns;
  if (!(o.variance_rad2 < opt.yaw_sigma_rad * opt.yaw_sigma_rad) || !std::isfinite(o.offset_rad)) return std::nullopt;
  return o;
}
// The larger axis of the tilt offset's covariance (its 1-sigma cone, conservatively
// isotropic: the refinement's gravity prior has one sigma).
double tilt_sigma(const LocalizerTrack::TiltOffset& o) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(o.covariance_rad2);
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
}

// The track's tilt offset predicted to t_ns: its covariance grown by the drift's random walk.
std::optional<LocalizerTrack::TiltOffset> predicted_tilt(const LocalizerTrack& track, std::int64_t t_ns,
                                                         const LocalizerOptions& opt) {
  if (!track.tilt_offset || t_ns <= track.tilt_offset->timestamp_ns) return std::nullopt;
  LocalizerTrack::TiltOffset o = *track.tilt_offset;
  const double q = opt.tilt_offset_drift_rad_per_sqrt_s;
  o.covariance_rad2 += q * q * (t_ns - o.timestamp_ns) * 1e-9 * Eigen::Matrix2d::Identity();
  o.timestamp_ns = t_ns;
  if (!(tilt_sigma(o) < opt.gravity_sigma_rad) || !is_finite(o.offset_rad)) return std::nullopt;
  return o;
}
}  // namespace

std::string detail::describe(const CompassCorrection& c) {
  std::string out;
  char buf[96];
  if (c.applied) {
    std::snprintf(buf, sizeof buf, "; compass yaw offset %+.2f deg (sigma %.2f deg) from the track",
                  rad_to_deg(c.offset_rad), rad_to_deg(c.yaw_sigma_rad));
    out += buf;
  }
  if (c.tilt_applied) {
    std::snprintf(buf, sizeof buf, "; tilt offset (%+.3f, %+.3f) deg (sigma %.3f deg) from the track",
                  rad_to_deg(c.tilt_offset_rad.x()), rad_to_deg(c.tilt_offset_rad.y()),
                  rad_to_deg(c.gravity_sigma_rad));
    out += buf;
  }
  return out;
}

std::optional<LocalizerOptions> detail::corrected_options(const CompassCorrection& c, const LocalizerOptions& opt) {
  if (!c.applied && !c.tilt_applied) return std::nullopt;
  LocalizerOptions o = opt;
  o.yaw_sigma_rad = c.yaw_sigma_rad;
  o.gravity_sigma_rad = c.gravity_sigma_rad;
  return o;
}

detail::CompassCorrection detail::compass_correction(const LocalizerTrack* track, std::int64_t t_ns,
                                                     const std::optional<Eigen::Quaterniond>& q, bool gyro_grade,
                                                     double map_north_rad, const LocalizerOptions& opt) {
  CompassCorrection c;
  c.q_enu_cam = q;
  c.yaw_sigma_rad = opt.yaw_sigma_rad;
  c.gravity_sigma_rad = opt.gravity_sigma_rad;
  if (!track || !gyro_grade || !q || !is_finite(q->coeffs()) || !(q->norm() > 0.5)) return c;
  if (opt.carry_tilt_offset) {
    if (const auto o = predicted_tilt(*track, t_ns, opt)) {
      // The tilt about the map's horizontal axes, turned into ENU.
      const Eigen::Vector3d w =
          enu_from_map(map_north_rad) * Eigen::Vector3d(o->offset_rad.x(), o->offset_rad.y(), 0.0);
      const double angle = w.norm();
      const Eigen::Quaterniond tilt =
          angle > 0.0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle)) : Eigen::Quaterniond::Identity();
      c.q_enu_cam = (tilt * q->normalized()).normalized();
      c.gravity_sigma_rad = tilt_sigma(*o);
      c.tilt_applied = true;
      c.tilt_offset_rad = o->offset_rad;
    }
  }
  if (!opt.carry_yaw_offset) return c;
  const auto o = predicted_offset(*track, t_ns, opt);
  if (!o) return c;
  // Map and ENU differ by a turn about the vertical, so the offset turns either.
  c.q_enu_cam =
      Eigen::Quaterniond(Eigen::AngleAxisd(o->offset_rad, Eigen::Vector3d::UnitZ())) * c.q_enu_cam->normalized();
  c.yaw_sigma_rad = std::sqrt(o->variance_rad2);
  c.applied = true;
  c.offset_rad = o->offset_rad;
  return c;
}

void detail::update_yaw_offset(LocalizerTrack& track, const LocalizationResult& r,
                               const std::optional<Eigen::Quaterniond>& q, const CompassCorrection& used,
                               bool gyro_grade, double map_north_rad, const LocalizerOptions& opt) {
  if (!opt.carry_yaw_offset || !gyro_grade || !q || !used.q_enu_cam) {
    track.yaw_offset.reset();
    return;
  }
  const auto predicted = predicted_offset(track, r.timestamp_ns, opt);
  if (!predicted) track.yaw_offset.reset();
  const bool measures =
      r.ok() && (r.method == LocalizationMethod::kTwoLampGravity || r.method == LocalizationMethod::kMultiLampGravity);
  if (!measures) return;
  const Eigen::Matrix3d R_enu_map = enu_from_map(map_north_rad);
  const Eigen::Matrix3d R_sensor = R_enu_map.transpose() * q->normalized().toRotationMatrix();
  const Eigen::Matrix3d R_prior = R_enu_map.transpose() * used.q_enu_cam->normalized().toRotationMatrix();
  // The lamps' own yaw: the refinement's yaw prior (sigma_p) taken out of its normal
  // matrix, I_l = Cov^-1 - e_rz e_rz^T / sigma_p^2, and out of its estimate,
  // x_l = x + I_l^-1 e_rz (yaw - yaw_prior) / sigma_p^2 (a Gaussian posterior's
  // factors). A closed form's yaw is its lamps' alone.
  double yaw = yaw_difference_rad(r.map_from_cam.R, R_sensor);
  double variance = r.covariance(5, 5);
  if (r.refined && opt.refinement.use_yaw_prior) {
    const double w = 1.0 / (used.yaw_sigma_rad * used.yaw_sigma_rad);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(r.covariance);
    const auto& l = es.eigenvalues();
    if (es.info() != Eigen::Success || !(l.minCoeff() > 1e-12 * l.maxCoeff()) || !(l.minCoeff() > 0.0)) return;
    Eigen::Matrix<double, 6, 6> I = es.eigenvectors() * l.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
    I(5, 5) -= w;
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(0.5 * (I + I.transpose()));
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return;
    const Eigen::Matrix<double, 6, 1> cov_rz = ldlt.solve(Eigen::Matrix<double, 6, 1>::Unit(5));
    variance = cov_rz(5);
    yaw += variance * w * yaw_difference_rad(r.map_from_cam.R, R_prior);
  }
  if (!(variance > 0.0) || !std::isfinite(variance) || !std::isfinite(yaw)) return;
  // Kalman update of the prediction (without one: the compass's error, N(0, sigma^2)).
  LocalizerTrack::YawOffset o =
      predicted ? *predicted : LocalizerTrack::YawOffset{r.timestamp_ns, 0.0, opt.yaw_sigma_rad * opt.yaw_sigma_rad};
  // Innovation gate: a frame whose lamps' yaw disagrees with the prediction beyond the
  // chi-square (1 dof) 1e-3 quantile of their summed variance is an outlier (a wrong
  // fit: walk-turn, seed 3, frame 121, two lamps, 6 deg off, moved the offset by 3 deg
  // for the next 22 one-lamp frames) and leaves the offset as predicted; a true change
  // passes once the prediction's variance has grown (its drift) to cover it.
  constexpr double kGateChi2 = 10.828;
  const double innovation = std::remainder(yaw - o.offset_rad, 2.0 * kPi);
  if (innovation * innovation > kGateChi2 * (o.variance_rad2 + variance)) return;
  const double gain = o.variance_rad2 / (o.variance_rad2 + variance);
  o.offset_rad += gain * innovation;
  o.variance_rad2 *= 1.0 - gain;
  o.timestamp_ns = r.timestamp_ns;
  track.yaw_offset = o;
}

void detail::update_tilt_offset(LocalizerTrack& track, const LocalizationResult& r,
                                const std::optional<Eigen::Quaterniond>& q, const CompassCorrection& used,
                                bool gyro_grade, double map_north_rad, const LocalizerOptions& opt) {
  if (!opt.carry_tilt_offset || !gyro_grade || !q || !used.q_enu_cam) {
    track.tilt_offset.reset();
    return;
  }
  const auto predicted = predicted_tilt(track, r.timestamp_ns, opt);
  if (!predicted) track.tilt_offset.reset();
  // A closed form with gravity takes the sensor's tilt: only the refinement measures it.
  const bool measures =
      r.ok() && r.refined &&
      (r.method == LocalizationMethod::kTwoLampGravity || r.method == LocalizationMethod::kMultiLampGravity);
  if (!measures) return;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  const Eigen::Matrix3d R_enu_map = enu_from_map(map_north_rad);
  const Eigen::Matrix3d R_sensor = R_enu_map.transpose() * q->normalized().toRotationMatrix();
  const Eigen::Matrix3d R_prior = R_enu_map.transpose() * used.q_enu_cam->normalized().toRotationMatrix();
  const Eigen::Matrix3d& R = r.map_from_cam.R;
  // The priors' Gauss-Newton terms at the solution (as src/refinement_model.hpp's
  // gravity_residual and yaw_residual): J^T J out of the normal matrix, J^T r out of
  // the estimate, x_l = x + I_l^-1 J^T r (at the optimum the lamps' gradient is -J^T r).
  Mat6 W = Mat6::Zero();
  Vec6 g = Vec6::Zero();
  {
    const Eigen::Vector3d v = R * (R_prior.transpose() * Eigen::Vector3d::UnitZ());
    const double w = 1.0 / used.gravity_sigma_rad;
    Eigen::Matrix<double, 2, 6> J = Eigen::Matrix<double, 2, 6>::Zero();
    J(0, 4) = v.z(), J(0, 5) = -v.y();
    J(1, 3) = -v.z(), J(1, 5) = v.x();
    J *= w;
    W += J.transpose() * J;
    g += J.transpose() * (v.head<2>() * w);
  }
  if (opt.refinement.use_yaw_prior) {
    const Eigen::Matrix3d D = R * R_prior.transpose();
    const double s = D(1, 0) - D(0, 1), c = D(0, 0) + D(1, 1);
    const double w = 1.0 / used.yaw_sigma_rad;
    const double n = w / (s * s + c * c);
    Vec6 J = Vec6::Zero();
    J(3) = (c * -D(2, 0) - s * -D(2, 1)) * n;
    J(4) = (c * -D(2, 1) - s * D(2, 0)) * n;
    J(5) = (c * c + s * s) * n;
    W += J * J.transpose();
    g += J * (yaw_difference_rad(R, R_prior) * w);
  }
  const Eigen::SelfAdjointEigenSolver<Mat6> es(r.covariance);
  const auto& l = es.eigenvalues();
  if (es.info() != Eigen::Success || !(l.minCoeff() > 1e-12 * l.maxCoeff()) || !(l.minCoeff() > 0.0)) return;
  const Mat6 I = es.eigenvectors() * l.cwiseInverse().asDiagonal() * es.eigenvectors().transpose() - W;
  const Eigen::LDLT<Mat6> ldlt(0.5 * (I + I.transpose()));
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return;
  const Vec6 dx = ldlt.solve(g);
  const Mat6 C = ldlt.solve(Mat6::Identity());
  if (!is_finite(dx) || !is_finite(C)) return;
  // The lamps' own attitude (a left rotation in the map frame), and the tilt that takes
  // the sensor's "up" to theirs: Exp(o)^T e_z = R_sensor R_l^T e_z = u, o = the rotation
  // from u to e_z, about the horizontal axis u x e_z.
  const Eigen::Vector3d d = dx.tail<3>();
  const Eigen::Matrix3d R_l =
      (d.norm() > 0.0 ? Eigen::Matrix3d(Eigen::AngleAxisd(d.norm(), d.normalized())) : Eigen::Matrix3d::Identity()) * R;
  const Eigen::Vector3d u = (R_sensor * R_l.transpose()).col(2);
  const double h = u.head<2>().norm();
  const Eigen::Vector2d z =
      h > 0.0 ? Eigen::Vector2d(std::atan2(h, u.z()) * Eigen::Vector2d(u.y(), -u.x()) / h) : Eigen::Vector2d::Zero();
  Eigen::Matrix2d S = C.block<2, 2>(3, 3);
  S = 0.5 * (S + S.transpose());
  if (!is_finite(z) || !(S.determinant() > 0.0) || !(S.trace() > 0.0)) return;
  // Kalman update of the prediction (without one: the sensor's error, N(0, sigma_g^2 I)),
  // gated as the yaw offset's (chi-square, 2 dof, 1e-3).
  LocalizerTrack::TiltOffset o =
      predicted
          ? *predicted
          : LocalizerTrack::TiltOffset{r.timestamp_ns, Eigen::Vector2d::Zero(),
                                       opt.gravity_sigma_rad * opt.gravity_sigma_rad * Eigen::Matrix2d::Identity()};
  constexpr double kGateChi2 = 13.816;
  const Eigen::Vector2d innovation = z - o.offset_rad;
  const Eigen::Matrix2d T = o.covariance_rad2 + S;
  const Eigen::LDLT<Eigen::Matrix2d> t_ldlt(T);
  if (t_ldlt.info() != Eigen::Success || !(innovation.dot(t_ldlt.solve(innovation)) <= kGateChi2)) return;
  const Eigen::Matrix2d gain = o.covariance_rad2 * T.inverse();
  o.offset_rad += gain * innovation;
  o.covariance_rad2 = (Eigen::Matrix2d::Identity() - gain) * o.covariance_rad2;
  o.covariance_rad2 = 0.5 * (o.covariance_rad2 + o.covariance_rad2.transpose()).eval();
  o.timestamp_ns = r.timestamp_ns;
  if (is_finite(o.offset_rad) && is_finite(o.covariance_rad2)) track.tilt_offset = o;
}

}  // namespace vlcloc
