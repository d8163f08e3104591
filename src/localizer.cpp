// The per-frame localizer: decoder -> matched lamps -> solver chosen by what is
// in view -> optional Ceres refinement (docs/localizer.md).
#include <vlcloc/localizer.hpp>

#include <vlcloc/solvers/pnp.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <stdexcept>

namespace vlcloc {

std::string_view to_string(SolverChoice s) noexcept {
  switch (s) {
    case SolverChoice::kPatent: return "patent";
    case SolverChoice::kExact: return "exact";
    case SolverChoice::kRefined: return "refined";
  }
  return "unknown";
}

std::string_view to_string(LocalizationMethod m) noexcept {
  switch (m) {
    case LocalizationMethod::kNone: return "none";
    case LocalizationMethod::kPatentTwoLed: return "patent-2led";
    case LocalizationMethod::kTwoLedGravity: return "exact-2led-gravity";
    case LocalizationMethod::kMultiLedGravity: return "exact-multi-led-gravity";
    case LocalizationMethod::kOneLedCompass: return "exact-1led-compass";
    case LocalizationMethod::kPnpNoAttitude: return "pnp-no-attitude";
  }
  return "unknown";
}

std::optional<SolverChoice> parse_solver_choice(std::string_view name) noexcept {
  if (name == "patent") return SolverChoice::kPatent;
  if (name == "exact") return SolverChoice::kExact;
  if (name == "refined") return SolverChoice::kRefined;
  return std::nullopt;
}

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct UsedLamp {
  LampObservation obs;
  std::string id;
  Ellipse ellipse_undistorted;
};

// First-order covariance of a gravity-trusting closed form (docs/localizer.md):
// a tilt error of sigma_g moves every lamp's horizontal offset by depth * sigma_g
// (the same for all lamps, so it does not average out); the range comes from the
// conic's size, good to sigma_rim / (a sqrt(M / 2)) relative; yaw from the lamps'
// baseline (or the compass for one lamp).
Eigen::Matrix<double, 6, 6> closed_form_covariance(const std::vector<UsedLamp>& lamps, const Pose& pose,
                                                   double sigma_g, double sigma_yaw, double rim_sigma_px,
                                                   double focal_px, bool yaw_from_compass) {
  double depth = 0.0, a = 0.0, points = 0.0, offset = 0.0;
  for (const auto& l : lamps) {
    depth += std::abs(l.obs.lamp_position.z() - pose.t.z());
    offset += (l.obs.lamp_position - pose.t).head<2>().norm();
    a += l.ellipse_undistorted.semi_major;
    points += static_cast<double>(std::max<std::size_t>(l.obs.rim_points_px.size(), 16));
  }
  const double n = static_cast<double>(lamps.size());
  depth /= n;
  offset /= n;
  a /= n;
  points /= n;
  double baseline = 0.0;
  for (std::size_t i = 0; i < lamps.size(); ++i)
    for (std::size_t j = i + 1; j < lamps.size(); ++j)
      baseline = std::max(baseline, (lamps[i].obs.lamp_position - lamps[j].obs.lamp_position).head<2>().norm());
  const double sigma_angle_px = rim_sigma_px / (focal_px * std::sqrt(points / 2.0));  // per-lamp direction, rad
  const double sigma_h = std::hypot(depth * sigma_g, depth * sigma_angle_px);
  const double sigma_z = depth * (rim_sigma_px / a) / std::sqrt(points / 2.0);
  const double sigma_rz = yaw_from_compass || baseline <= 0.0
                              ? sigma_yaw
                              : std::sqrt(2.0) * std::hypot(depth * sigma_g, depth * sigma_angle_px) / baseline;
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();
  // With the compass's yaw, the lamp's horizontal offset turns by the yaw error.
  const double sigma_yaw_h = yaw_from_compass ? offset * sigma_yaw : 0.0;
  cov(0, 0) = cov(1, 1) = sigma_h * sigma_h + sigma_yaw_h * sigma_yaw_h;
  cov(2, 2) = sigma_z * sigma_z;
  cov(3, 3) = cov(4, 4) = sigma_g * sigma_g;
  cov(5, 5) = sigma_rz * sigma_rz;
  return cov;
}

LocalizationResult fail(LocalizationResult r, Reason reason, std::string why) {
  r.reason = reason;
  r.why = std::move(why);
  r.map_from_cam = Pose{};
  r.covariance.setZero();
  r.position_sigma_m = 0.0;
  r.method = LocalizationMethod::kNone;
  r.refined = false;
  r.lamp_ids.clear();
  return r;
}

void fail_into(LocalizationResult& r, Reason reason, std::string why) { r = fail(std::move(r), reason, std::move(why)); }

// Mean readout time of a lamp's rim points (its conic's centre line without them).
double lamp_readout_time_s(const Camera& camera, const UsedLamp& l) {
  if (l.obs.rim_points_px.empty()) {
    const auto c = project(camera, camera.K.inverse() * l.ellipse_undistorted.center.homogeneous());
    return c ? readout_time_s(camera, *c) : readout_time_s(camera, l.ellipse_undistorted.center);
  }
  double tau = 0.0;
  for (const auto& p : l.obs.rim_points_px) tau += readout_time_s(camera, p);
  return tau / static_cast<double>(l.obs.rim_points_px.size());
}

// What a closed form sees of a lamp on a moving camera: its conic turned to the frame
// time by the rotation at the lamp's mean rim time tau (conic_at_frame_time) and its
// centre moved by -velocity * tau, so that the closed form solves the pose at the
// frame's timestamp with each lamp's own attitude (the sensor's gravity at its time).
LampObservation at_frame_time(const Camera& camera, const UsedLamp& l, const ReadoutMotion& motion) {
  LampObservation o = l.obs;
  const double tau = lamp_readout_time_s(camera, l);
  if (const auto C = normalize_conic(conic_at_frame_time(camera.K, l.obs.conic.C, motion.rotation_at(tau)))) o.conic = *C;
  o.lamp_position = l.obs.lamp_position - motion.velocity_mps * tau;
  return o;
}

// The closed forms' covariance plus the velocity's: mean(tau)^2 * velocity_covariance.
void add_velocity_covariance(const Camera& camera, const std::vector<UsedLamp>& lamps, const ReadoutMotion* motion,
                             Eigen::Matrix<double, 6, 6>& cov) {
  if (!motion || lamps.empty()) return;
  double tau = 0.0;
  for (const auto& l : lamps) tau += lamp_readout_time_s(camera, l);
  tau /= static_cast<double>(lamps.size());
  cov.topLeftCorner<3, 3>() += tau * tau * motion->velocity_covariance;
}

// Mean readout time over the used lamps' rim points (each lamp's mean time where it
// has none), as the refinement weighs them.
double mean_readout_time_s(const Camera& camera, const std::vector<UsedLamp>& lamps) {
  double tau = 0.0, n = 0.0;
  for (const auto& l : lamps) {
    const double w = static_cast<double>(std::max<std::size_t>(1, l.obs.rim_points_px.size()));
    tau += w * lamp_readout_time_s(camera, l);
    n += w;
  }
  return n > 0.0 ? tau / n : 0.0;
}

// The exact closed forms for what is in view, then the refinement. Fills r.
void solve_exact_path(const Camera& camera, const std::vector<UsedLamp>& lamps,
                      const std::optional<AttitudeMeasurement>& att, const ReadoutMotion* motion,
                      const LocalizerOptions& opt, LocalizationResult& r) {
  const Eigen::Matrix3d& K = camera.K;
  std::vector<LampObservation> obs;
  obs.reserve(lamps.size());
  for (const auto& l : lamps) obs.push_back(motion ? at_frame_time(camera, l, *motion) : l.obs);
  ExactSolution s;
  if (att && lamps.size() >= 2) {
    s = solve_multi_led_gravity(K, obs.data(), obs.size(), *att, opt.exact);
    r.method = lamps.size() == 2 ? LocalizationMethod::kTwoLedGravity : LocalizationMethod::kMultiLedGravity;
  } else if (att) {
    s = solve_one_led_compass(K, obs[0], *att, opt.exact);
    r.method = LocalizationMethod::kOneLedCompass;
  } else {
    PnpOptions po;
    po.exact = opt.exact;
    s = solve_pnp_lamps(K, obs.data(), obs.size(), po);
    r.method = LocalizationMethod::kPnpNoAttitude;
  }
  if (!s.ok()) return fail_into(r, s.reason, std::string(to_string(r.method)) + ": " + s.why);
  // Keep only the lamps the solver used (it rejects a misidentified one).
  std::vector<UsedLamp> used;
  std::vector<LampObservation> used_obs;
  for (std::size_t i = 0; i < lamps.size(); ++i)
    if ((s.inlier_mask >> i) & 1u) {
      used.push_back(lamps[i]);
      used_obs.push_back(lamps[i].obs);
      r.lamp_ids.push_back(lamps[i].id);
    }
  if (used.empty()) return fail_into(r, Reason::kOutlier, "the solver kept no lamp");
  r.map_from_cam = s.map_from_cam;
  r.residual_px = s.residual_px;
  const double sigma_g = att ? opt.gravity_sigma_rad : std::max(s.residual_px / camera.fx(), 1e-4);
  r.covariance = closed_form_covariance(used, r.map_from_cam, sigma_g, opt.yaw_sigma_rad, opt.refinement.rim_sigma_px,
                                        camera.fx(), r.method == LocalizationMethod::kOneLedCompass);
  add_velocity_covariance(camera, used, motion, r.covariance);
  r.readout_time_s = mean_readout_time_s(camera, used);
  r.why = std::string(to_string(r.method)) + (s.why && *s.why ? std::string(": ") + s.why : std::string());
  if (opt.solver == SolverChoice::kRefined && refinement_available()) {
    // The start is the closed form of these lamps already: the refinement need not
    // compute its own (RefinementOptions::closed_form_start).
    RefinementOptions ropt = opt.refinement;
    ropt.closed_form_start = false;
    const RefinementResult ref = refine_pose(camera, used_obs, s.map_from_cam, att ? &*att : nullptr, motion, ropt);
    if (ref.reason == Reason::kOk) {
      r.map_from_cam = ref.map_from_cam;
      r.refined = true;
      r.residual_px = ref.rms_px;
      if (ref.has_covariance) r.covariance = ref.covariance;
      r.why += "; refined";
    } else {
      r.why += "; refinement kept the closed form: " + ref.why;
    }
  }
  r.reason = Reason::kOk;
}
}  // namespace

LocalizationResult localize_lamps(const Camera& camera, const LedMap& map, const DecodeResult& decoded,
                                  const std::optional<Eigen::Quaterniond>& q_enu_cam,
                                  const LocalizerOptions& opt) {
  return localize_lamps(camera, map, decoded, q_enu_cam, nullptr, opt);
}

LocalizationResult localize_lamps(const Camera& camera, const LedMap& map, const DecodeResult& decoded,
                                  const std::optional<Eigen::Quaterniond>& q_enu_cam, const ReadoutMotion* motion,
                                  const LocalizerOptions& opt) {
  const auto t0 = Clock::now();
  LocalizationResult r;
  if (motion && !motion->valid())
    return fail(std::move(r), Reason::kInvalidInput, "readout motion is not finite or its samples are not increasing");
  if (motion) r.readout_motion = *motion;
  r.decode_ms = decoded.decode_ms;
  r.lamps_detected = static_cast<int>(decoded.lamps.size());

  // Matched lamps with a usable conic; lamps cut by the border only if needed.
  std::vector<UsedLamp> inner, border;
  for (const auto& d : decoded.lamps) {
    if (d.reason != Reason::kOk || !d.map_index || *d.map_index >= map.lamps.size()) continue;
    ++r.lamps_matched;
    if (!d.conic_undistorted) continue;
    const auto e = ellipse_from_conic(*d.conic_undistorted);
    if (!e) continue;
    const Lamp& lamp = map.lamps[*d.map_index];
    UsedLamp u{{*d.conic_undistorted, lamp.position, lamp.radius, d.rim_points_px}, lamp.id, *e};
    (d.on_border ? border : inner).push_back(std::move(u));
  }
  if (r.lamps_detected == 0) return fail(std::move(r), Reason::kNoLamp, "no modulated lamp in view");
  if (r.lamps_matched == 0) return fail(std::move(r), Reason::kUnknownLamp, "lamps in view, none matched the map");

  std::optional<AttitudeMeasurement> att;
  if (q_enu_cam) {
    if (!is_finite(q_enu_cam->coeffs()) || !(q_enu_cam->norm() > 0.5))
      return fail(std::move(r), Reason::kInvalidInput, "attitude quaternion is not a rotation");
    AttitudeMeasurement a;
    a.R_map_cam = map_from_enu(map.map_north_rad) * q_enu_cam->normalized().toRotationMatrix();
    a.gravity_sigma_rad = opt.gravity_sigma_rad;
    a.yaw_sigma_rad = opt.yaw_sigma_rad;
    a.has_yaw = true;
    att = a;
  }
  // Without an angle sensor two lamps suffice: both conics give the ceiling's
  // normal (solvers/pnp.hpp), the pair gives yaw and position.
  const std::size_t needed = att ? 1 : 2;
  std::vector<UsedLamp> lamps = inner;
  if (opt.use_border_lamps || lamps.size() < std::max<std::size_t>(needed, 2))
    lamps.insert(lamps.end(), border.begin(), border.end());
  if (lamps.size() > kMaxExactLamps) lamps.resize(kMaxExactLamps);
  if (lamps.size() < needed)
    return fail(std::move(r), att ? Reason::kNotEnoughLamps : Reason::kNoAttitude,
                att ? "no matched lamp with a usable ellipse"
                    : "without an angle sensor 2 lamps are needed, " + std::to_string(lamps.size()) + " in view");

  std::vector<LampObservation> obs;
  obs.reserve(lamps.size());
  for (const auto& l : lamps) obs.push_back(l.obs);
  const Eigen::Matrix3d& K = camera.K;

  if (opt.solver == SolverChoice::kPatent) {
    if (!att) return fail(std::move(r), Reason::kNoAttitude, "the patent solver needs the angle sensor");
    if (lamps.size() < 2) return fail(std::move(r), Reason::kNotEnoughLamps, "the patent solver needs two lamps");
    // The two largest ellipses: the patent takes two lamps; the largest are the nearest.
    std::vector<std::size_t> order(lamps.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return lamps[a].ellipse_undistorted.semi_major > lamps[b].ellipse_undistorted.semi_major;
    });
    PatentProblem p;
    p.focal_px = 0.5 * (camera.fx() + camera.fy());
    p.principal_point = camera.principal_point();
    p.map_north_rad = map.map_north_rad;
    p.angles = patent_angles_from_attitude(q_enu_cam->normalized().toRotationMatrix());
    double radius = 0.0;
    for (int k = 0; k < 2; ++k) {
      const UsedLamp& l = lamps[order[k]];
      p.lamps[k] = {l.ellipse_undistorted.center, l.ellipse_undistorted.semi_major, l.obs.lamp_position};
      radius += 0.5 * l.obs.lamp_radius;
      r.lamp_ids.push_back(l.id);
    }
    p.lamp_radius = radius;
    const PatentSolution s = solve_two_led_patent(p, opt.patent);
    if (!s.ok()) return fail(std::move(r), s.reason, std::string("patent solver: ") + s.why);
    r.map_from_cam.R = att->R_map_cam;  // the patent gives a position; the attitude is the sensor's
    r.map_from_cam.t = s.position;
    r.method = LocalizationMethod::kPatentTwoLed;
    const std::vector<UsedLamp> two = {lamps[order[0]], lamps[order[1]]};
    r.residual_px = conic_reprojection_residual_px(K, r.map_from_cam, obs.data(), obs.size());
    r.covariance = closed_form_covariance(two, r.map_from_cam, opt.gravity_sigma_rad, opt.yaw_sigma_rad,
                                          opt.refinement.rim_sigma_px, p.focal_px, true);
    r.why = std::string("patent: ") + s.why;
  } else {
    LocalizationResult attempt = r;
    solve_exact_path(camera, lamps, att, motion, opt, attempt);
    // A lamp cut by the border has a less reliable ellipse: when it spoils the fit,
    // solve again from the lamps fully in view.
    if (!attempt.ok() && lamps.size() > inner.size() && inner.size() >= needed) {
      LocalizationResult retry = r;
      solve_exact_path(camera, inner, att, motion, opt, retry);
      if (retry.ok()) {
        retry.why += " (lamps cut by the border left out: " + attempt.why + ")";
        attempt = std::move(retry);
      }
    }
    if (!attempt.ok()) return attempt;
    r = std::move(attempt);
  }
  if (motion && !motion->still() && opt.solver != SolverChoice::kPatent) r.why += "; readout motion: " + motion->source;
  if (!is_finite(r.map_from_cam.t) || !is_finite(r.map_from_cam.R) || !is_finite(r.covariance))
    return fail(std::move(r), Reason::kDegenerateGeometry, "non-finite pose");
  r.position_sigma_m = std::sqrt(std::max(0.0, r.covariance.topLeftCorner<3, 3>().trace()));
  r.solve_ms = ms_since(t0);
  r.reason = Reason::kOk;
  return r;
}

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

Localizer::Localizer(Camera camera, LedMap map, LocalizerOptions options)
    : options_(std::move(options)), decoder_(std::move(camera), std::move(map), options_.decoder) {}

LocalizationResult Localizer::localize(const ImageView& image, std::int64_t timestamp_ns,
                                       const std::optional<Eigen::Quaterniond>& q_enu_cam,
                                       LocalizerTrack* track) const {
  return localize(image, timestamp_ns, q_enu_cam, std::nullopt, track);
}

LocalizationResult Localizer::localize(const ImageView& image, std::int64_t timestamp_ns,
                                       const std::optional<Eigen::Quaterniond>& q_enu_cam,
                                       const std::optional<ReadoutMotion>& sensor_rotation,
                                       LocalizerTrack* track) const {
  DecodeResult decoded;
  const bool tracking = options_.use_tracking && track && track->previous && !track->previous->lamps.empty() &&
                        track->frames_since_full_search + 1 < std::max(1, options_.full_search_every);
  if (tracking) {
    decoded = decoder_.track(image, *track->previous);
    ++track->frames_since_full_search;
  } else {
    decoded = decoder_.decode(image);
    if (track) track->frames_since_full_search = 0;
  }
  std::optional<ReadoutMotion> motion;
  if (options_.per_line_motion)
    motion = readout_motion_from_track(track ? *track : LocalizerTrack{}, timestamp_ns, sensor_rotation,
                                       decoder_.camera(), options_);
  LocalizationResult r =
      localize_lamps(decoder_.camera(), decoder_.map(), decoded, q_enu_cam, motion ? &*motion : nullptr, options_);
  r.timestamp_ns = timestamp_ns;
  if (track) track->previous = decoded;
  if (track && r.ok()) {
    // The pose's own uncertainty, without the velocity's (else a velocity that starts
    // uncertain would stay insignificant from frame to frame).
    Eigen::Matrix<double, 6, 6> cov = r.covariance;
    Pose at_lamps = r.map_from_cam;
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
    track->poses.push_back({timestamp_ns, motion ? r.readout_time_s : 0.0, at_lamps, cov});
    if (track->poses.size() > 2) track->poses.erase(track->poses.begin());
  }
  r.decode = std::move(decoded);
  return r;
}

}  // namespace vlcloc
