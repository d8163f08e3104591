// The per-frame localizer: decoder -> matched lamps -> solver chosen by what is
// in view -> refinement (docs/localizer.md).
#include <vlcloc/localizer.hpp>

#include <vlcloc/solvers/p3p.hpp>
#include <vlcloc/solvers/pnp.hpp>
#include <vlcloc/solvers/up2p.hpp>

#include "clock.hpp"
#include "localizer_motion.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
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
    case LocalizationMethod::kPatent:
      return "patent-2led";
    case LocalizationMethod::kTwoLampGravity:
      return "exact-2led-gravity";
    case LocalizationMethod::kMultiLampGravity:
      return "exact-multi-led-gravity";
    case LocalizationMethod::kOneLampCompass:
      return "exact-1led-compass";
    case LocalizationMethod::kPnpNoAttitude: return "pnp-no-attitude";
    case LocalizationMethod::kMixedConicsCentres: return "mixed-conics-centres";
    case LocalizationMethod::kPnpCentres: return "pnp-centres";
    case LocalizationMethod::kUp2pCentres: return "up2p-centres-gravity";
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

using detail::Clock;
using detail::ms_since;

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
    depth += std::abs(l.obs.lamp_position_m.z() - pose.t.z());
    offset += (l.obs.lamp_position_m - pose.t).head<2>().norm();
    a += l.ellipse_undistorted.semi_major_px;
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
      baseline = std::max(baseline, (lamps[i].obs.lamp_position_m - lamps[j].obs.lamp_position_m).head<2>().norm());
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
  r.centre_lamps_used = 0;
  return r;
}

void fail_into(LocalizationResult& r, Reason reason, std::string why) { r = fail(std::move(r), reason, std::move(why)); }

// ---- The time model (docs/localizer.md, "Time model") ---------------------------------

// Mean readout time of a lamp's rim points (its conic's centre line without them).
double lamp_readout_time_s(const Camera& camera, const UsedLamp& l) {
  if (l.obs.rim_points_px.empty()) {
    const auto c = project(camera, camera.K.inverse() * l.ellipse_undistorted.center_px.homogeneous());
    return c ? readout_time_s(camera, *c) : readout_time_s(camera, l.ellipse_undistorted.center_px);
  }
  double tau = 0.0;
  for (const auto& p : l.obs.rim_points_px) tau += readout_time_s(camera, p);
  return tau / static_cast<double>(l.obs.rim_points_px.size());
}

// What a closed form sees of a lamp on a moving camera: its conic at the frame time
// (detail::rim_at_one_time; without rim points, turned by the rotation at its mean time
// tau) and its centre moved by -velocity * tau: the closed form solves the pose at the
// frame's timestamp with each lamp's own attitude (the sensor's gravity at its time).
LampObservation at_frame_time(const Camera& camera, const UsedLamp& l, const ReadoutMotion& motion) {
  LampObservation o = l.obs;
  const double tau = lamp_readout_time_s(camera, l);
  if (const auto rim = detail::rim_at_one_time(camera, l.obs.rim_points_px, motion, true))
    o.conic = rim->conic;
  else if (const auto C0 = normalize_conic(conic_at_frame_time(camera.K, l.obs.conic.C, motion.rotation_at(tau))))
    o.conic = *C0;
  o.lamp_position_m = l.obs.lamp_position_m - motion.velocity_mps * tau;
  return o;
}

// Mean readout time over the used lamps' rim points (each lamp's mean time where it
// has none, a centre-only lamp's at its centre), as the refinement weighs them.
double mean_readout_time_s(const Camera& camera, const std::vector<UsedLamp>& lamps,
                           const std::vector<Eigen::Vector2d>& centres_px = {}) {
  double tau = 0.0, n = 0.0;
  for (const auto& l : lamps) {
    const double w = static_cast<double>(std::max<std::size_t>(1, l.obs.rim_points_px.size()));
    tau += w * lamp_readout_time_s(camera, l);
    n += w;
  }
  for (const auto& c : centres_px) tau += readout_time_s(camera, c), n += 1.0;
  return n > 0.0 ? tau / n : 0.0;
}

// The refinement with the time model (or as one pose without a motion). Fills r when
// accepted, with its cost (the frame's one-pose solution is compared by it,
// localize_lamps) and, when the refinement fitted the velocity, r.readout_motion's.
bool refine_timed(const Camera& camera, const std::vector<LampObservation>& obs, const Pose& start,
                  const std::optional<AttitudeMeasurement>& att, const ReadoutMotion* motion,
                  const RefinementOptions& ropt, LocalizationResult& r) {
  const RefinementResult ref = refine_pose(camera, obs, start, att ? &*att : nullptr, motion, ropt);
  if (ref.reason == Reason::kOk || ref.reason == Reason::kRejected) r.refinement_cost = ref.final_cost;
  if (ref.reason != Reason::kOk) {
    r.why += "; refinement kept the closed form: " + ref.why;
    return false;
  }
  r.map_from_cam = ref.map_from_cam;
  r.refined = true;
  r.residual_px = ref.rms_px;
  if (ref.has_covariance) r.covariance = ref.covariance;
  if (ref.velocity_fitted) {
    r.readout_motion.velocity_mps = ref.velocity_mps;
    r.readout_motion.velocity_covariance = ref.velocity_covariance;
    char buf[64];
    std::snprintf(buf, sizeof buf, "; velocity fitted: %.2f m/s", ref.velocity_mps.norm());
    r.readout_motion.source += buf;
  }
  r.why += "; refined";
  return true;
}

// A closed form's covariance plus the velocity's, tau^2 * velocity_covariance
// (the refinement adds its own); records tau in r.readout_time_s.
void add_velocity_covariance(const ReadoutMotion* motion, double tau, LocalizationResult& r) {
  r.readout_time_s = motion ? tau : 0.0;
  if (motion) r.covariance.topLeftCorner<3, 3>() += tau * tau * motion->velocity_covariance;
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
    s = solve_multi_lamp_gravity(K, obs, *att, opt.exact);
    r.method = lamps.size() == 2 ? LocalizationMethod::kTwoLampGravity : LocalizationMethod::kMultiLampGravity;
  } else if (att) {
    s = solve_one_lamp_compass(K, obs, *att, opt.exact);
    r.method = LocalizationMethod::kOneLampCompass;
  } else {
    PnpOptions po;
    po.exact = opt.exact;
    s = solve_pnp_lamps(K, obs, po);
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
                                        camera.fx(), r.method == LocalizationMethod::kOneLampCompass);
  add_velocity_covariance(motion, mean_readout_time_s(camera, used), r);
  r.why = std::string(to_string(r.method)) + (s.why.empty() ? std::string() : ": " + s.why);
  if (opt.solver == SolverChoice::kRefined) {
    // The start is the closed form of these lamps already: the refinement need not
    // compute its own (RefinementOptions::closed_form_start).
    RefinementOptions ropt = opt.refinement;
    ropt.closed_form_start = false;
    refine_timed(camera, used_obs, s.map_from_cam, att, motion, ropt, r);
  }
  r.reason = Reason::kOk;
}

// ---- Frames with centre-only lamps (docs/localizer.md, "Lamps without a usable conic") ----

// A matched lamp without a usable conic: its measured centre (the decoder's
// ellipse centre), raw and ideal pixels.
struct CentreLamp {
  LampCentreObservation obs;  // ideal pixels, for the solvers
  Eigen::Vector2d raw_px = Eigen::Vector2d::Zero();
  std::string id;
};

std::optional<CentreLamp> centre_lamp_of(const Camera& camera, const DetectedLamp& d, const Lamp& lamp) {
  const auto ideal = undistort_pixel(camera, d.ellipse.center_px);
  if (!ideal) return std::nullopt;
  return CentreLamp{{*ideal, lamp.position_m, lamp.radius_m}, d.ellipse.center_px, lamp.id};
}

// The refinement's observation of a centre-only lamp.
LampObservation centre_observation(const CentreLamp& c) {
  LampObservation o;
  o.lamp_position_m = c.obs.lamp_position_m;
  o.lamp_radius_m = c.obs.lamp_radius_m;
  o.center_px = c.raw_px;
  return o;
}

// Gauss-Newton covariance of a pose from lamp centres alone (each with its own
// pixel sigma), the angle sensor as a prior: (sum J^T J / sigma^2 + priors)^-1 with
// J the centre's ideal-pixel Jacobian (left rotation, as everywhere). nullopt when
// singular.
std::optional<Eigen::Matrix<double, 6, 6>> centre_covariance(const Camera& camera, const Pose& pose,
                                                             const std::vector<LampCentreObservation>& obs,
                                                             const std::vector<double>& sigma_px,
                                                             const std::optional<AttitudeMeasurement>& att) {
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  Mat6 I = Mat6::Zero();
  const Eigen::Matrix3d Rt = pose.R.transpose();
  const Eigen::Matrix2d K2 = camera.K.topLeftCorner<2, 2>();
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const Eigen::Vector3d v = obs[i].lamp_position_m - pose.t;
    const Eigen::Vector3d X = Rt * v;
    if (!(X.z() > 0.0)) return std::nullopt;
    Eigen::Matrix<double, 2, 3> dxn;
    dxn << 1.0 / X.z(), 0.0, -X.x() / (X.z() * X.z()), 0.0, 1.0 / X.z(), -X.y() / (X.z() * X.z());
    const Eigen::Matrix3d vx = skew(v);
    Eigen::Matrix<double, 3, 6> dX;
    dX.leftCols<3>() = -Rt;
    dX.rightCols<3>() = Rt * vx;
    const Eigen::Matrix<double, 2, 6> J = K2 * dxn * dX;
    I.noalias() += J.transpose() * J / (sigma_px[i] * sigma_px[i]);
  }
  if (att) {
    I(3, 3) += 1.0 / (att->gravity_sigma_rad * att->gravity_sigma_rad);
    I(4, 4) += 1.0 / (att->gravity_sigma_rad * att->gravity_sigma_rad);
    if (att->has_yaw) I(5, 5) += 1.0 / (att->yaw_sigma_rad * att->yaw_sigma_rad);
  }
  const Eigen::SelfAdjointEigenSolver<Mat6> es(I);
  const auto& l = es.eigenvalues();
  if (es.info() != Eigen::Success || !(l.minCoeff() > 1e-12 * l.maxCoeff()) || !(l.minCoeff() > 0.0)) return std::nullopt;
  Mat6 cov = es.eigenvectors() * l.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  cov = 0.5 * (cov + cov.transpose());
  if (!is_finite(cov)) return std::nullopt;
  return cov;
}

// The refinement over the conic lamps' rim points and the centre-only lamps'
// centres from r.map_from_cam (opt.solver kRefined); r keeps its
// closed form when the refinement is rejected.
void refine_with_centres(const Camera& camera, const std::vector<UsedLamp>& conics,
                         const std::vector<CentreLamp>& centres, const std::optional<AttitudeMeasurement>& att,
                         const ReadoutMotion* motion, const LocalizerOptions& opt, LocalizationResult& r) {
  if (opt.solver != SolverChoice::kRefined) {
    r.why += "; not refined (solver is not 'refined')";
    return;
  }
  std::vector<LampObservation> obs;
  obs.reserve(conics.size() + centres.size());
  for (const auto& l : conics) obs.push_back(l.obs);
  for (const auto& c : centres) obs.push_back(centre_observation(c));
  RefinementOptions ropt = opt.refinement;
  ropt.closed_form_start = false;  // the start is the closed form of these lamps
  refine_timed(camera, obs, r.map_from_cam, att, motion, ropt, r);
}

// Fewer than two usable conics: every lamp is a bearing to its centre (a conic
// lamp's is its ellipse's centre). 3+ bearings: PnP on the centres; 2 + gravity:
// the upright two-point solve. Then the refinement with conics and centres. Fills r.
void solve_centre_path(const Camera& camera, const std::vector<UsedLamp>& conics,
                       const std::vector<CentreLamp>& centres, const std::optional<AttitudeMeasurement>& att,
                       const ReadoutMotion* motion, const LocalizerOptions& opt, LocalizationResult& r) {
  const Eigen::Matrix3d& K = camera.K;
  std::vector<LampCentreObservation> obs;
  std::vector<double> sigma_px;
  std::vector<std::string> ids;
  std::vector<double> tau;  // readout time of each bearing
  for (const auto& l : conics) {
    obs.push_back({l.ellipse_undistorted.center_px, l.obs.lamp_position_m, l.obs.lamp_radius_m});
    tau.push_back(lamp_readout_time_s(camera, l));
    // An ellipse fitted to N rim points places its centre to sigma_rim / sqrt(N / 2).
    const double n = static_cast<double>(std::max<std::size_t>(l.obs.rim_points_px.size(), 16));
    sigma_px.push_back(opt.refinement.rim_sigma_px / std::sqrt(n / 2.0));
    ids.push_back(l.id);
  }
  for (const auto& c : centres) {
    obs.push_back(c.obs);
    sigma_px.push_back(opt.refinement.center_sigma_px);
    ids.push_back(c.id);
    tau.push_back(readout_time_s(camera, c.raw_px));
  }
  if (obs.size() > kMaxCentreLamps) obs.resize(kMaxCentreLamps);
  if (motion)
    for (std::size_t i = 0; i < obs.size(); ++i) obs[i] = detail::centre_at_frame_time(camera, obs[i], tau[i], *motion);
  CentreSolution s;
  if (obs.size() >= 3) {
    r.method = LocalizationMethod::kPnpCentres;
    P3pOptions po;
    po.outlier_threshold_px = opt.exact.outlier_threshold_px;
    s = solve_p3p_centres(K, obs, po);
    // Three bearings may fit several poses: the angle sensor decides (the smallest tilt
    // difference), otherwise the frame is ambiguous.
    if (s.reason == Reason::kAmbiguous && att) {
      const Eigen::Vector3d up = up_in_camera(att->R_map_cam);
      int best = 0;
      for (int k = 1; k < s.count; ++k)
        if (up_in_camera(s.poses[k].map_from_cam.R).dot(up) > up_in_camera(s.poses[best].map_from_cam.R).dot(up)) best = k;
      std::swap(s.poses[0], s.poses[best]);
      s.reason = Reason::kOk;
      s.why = "three centres: the pose nearest the angle sensor's tilt";
    }
  } else if (obs.size() == 2 && att) {
    r.method = LocalizationMethod::kUp2pCentres;
    Up2pOptions uo;
    uo.max_compass_disagreement_rad = opt.exact.max_compass_disagreement_rad;
    s = solve_up2p_centres(K, obs, *att, uo);
  } else {
    r.method = LocalizationMethod::kNone;
    return fail_into(r, att ? Reason::kNotEnoughLamps : Reason::kNoAttitude,
                     att ? "one lamp without a usable conic: 2 are needed with the angle sensor"
                         : "lamps without a usable conic: 3 are needed without an angle sensor (or 2 with it), " +
                               std::to_string(obs.size()) + " in view");
  }
  if (!s.ok()) return fail_into(r, s.reason, std::string(to_string(r.method)) + ": " + s.why);
  std::vector<UsedLamp> used_conics;
  std::vector<CentreLamp> used_centres;
  std::vector<LampCentreObservation> used_obs;
  std::vector<double> used_sigma;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (!((s.inlier_mask >> i) & 1u)) continue;
    r.lamp_ids.push_back(ids[i]);
    used_obs.push_back(obs[i]);
    used_sigma.push_back(sigma_px[i]);
    if (i < conics.size()) used_conics.push_back(conics[i]);
    else used_centres.push_back(centres[i - conics.size()]);
  }
  r.centre_lamps_used = static_cast<int>(used_centres.size());
  r.map_from_cam = s.best().map_from_cam;
  r.residual_px = s.best().residual_px;
  const auto cov = centre_covariance(camera, r.map_from_cam, used_obs, used_sigma, att);
  if (!cov) return fail_into(r, Reason::kDegenerateGeometry, std::string(to_string(r.method)) + ": singular covariance");
  r.covariance = *cov;
  std::vector<Eigen::Vector2d> centre_px;
  for (const auto& c : used_centres) centre_px.push_back(c.raw_px);
  add_velocity_covariance(motion, mean_readout_time_s(camera, used_conics, centre_px), r);
  r.why = std::string(to_string(r.method)) + (s.why.empty() ? std::string() : ": " + s.why);
  refine_with_centres(camera, used_conics, used_centres, att, motion, opt, r);
  r.reason = Reason::kOk;
}

// A frame with centre-only lamps: two or more usable conics take today's closed
// form and the centres join in the refinement; otherwise the centre path.
void solve_with_centres(const Camera& camera, const std::vector<UsedLamp>& inner, const std::vector<UsedLamp>& border,
                        const std::vector<CentreLamp>& centres, const std::optional<AttitudeMeasurement>& att,
                        const ReadoutMotion* motion, const LocalizerOptions& opt, LocalizationResult& r) {
  std::vector<UsedLamp> conics = inner;
  if (opt.use_border_lamps || conics.size() < 2) conics.insert(conics.end(), border.begin(), border.end());
  if (conics.size() > kMaxExactLamps) conics.resize(kMaxExactLamps);
  if (conics.size() < 2) return solve_centre_path(camera, conics, centres, att, motion, opt, r);
  LocalizerOptions closed = opt;
  closed.solver = SolverChoice::kExact;  // the refinement below takes the centres too
  solve_exact_path(camera, conics, att, motion, closed, r);
  if (!r.ok()) return;
  std::vector<UsedLamp> used;
  for (const auto& l : conics)
    if (std::find(r.lamp_ids.begin(), r.lamp_ids.end(), l.id) != r.lamp_ids.end()) used.push_back(l);
  if (opt.solver != SolverChoice::kRefined) {
    r.why += "; centre-only lamps unused (no refinement)";
    return;
  }
  refine_with_centres(camera, used, centres, att, motion, opt, r);
  if (r.refined) {  // the centres were used: the method says so
    r.method = LocalizationMethod::kMixedConicsCentres;
    for (const auto& c : centres) r.lamp_ids.push_back(c.id);
    r.centre_lamps_used = static_cast<int>(centres.size());
  }
}
}  // namespace

namespace {
// The checks and figures every successful path ends with.
LocalizationResult finish_result(LocalizationResult r, Clock::time_point t0, const ReadoutMotion* motion) {
  if (motion && !r.readout_motion.still() && r.method != LocalizationMethod::kPatent)
    r.why += "; readout motion: " + r.readout_motion.source;
  if (!is_finite(r.map_from_cam.t) || !is_finite(r.map_from_cam.R) || !is_finite(r.covariance))
    return fail(std::move(r), Reason::kDegenerateGeometry, "non-finite pose");
  r.position_sigma_m = std::sqrt(std::max(0.0, r.covariance.topLeftCorner<3, 3>().trace()));
  r.solve_ms = ms_since(t0);
  r.reason = Reason::kOk;
  return r;
}
}  // namespace

LocalizationResult localize_lamps(const Camera& camera, const LedMap& map, const DecodeResult& decoded,
                                  const std::optional<Eigen::Quaterniond>& q_enu_cam,
                                  const LocalizerOptions& opt) {
  return localize_lamps(camera, map, decoded, q_enu_cam, nullptr, opt);
}

namespace {
LocalizationResult solve_frame(const Camera& camera, const LedMap& map, const DecodeResult& decoded,
                               const std::optional<Eigen::Quaterniond>& q_enu_cam, const ReadoutMotion* motion,
                               const LocalizerOptions& opt) {
  const auto t0 = Clock::now();
  LocalizationResult r;
  if (motion && !motion->valid())
    return fail(std::move(r), Reason::kInvalidInput, "readout motion is not finite or its samples are not increasing");
  if (motion) r.readout_motion = *motion;
  if (motion && motion->still()) motion = nullptr;  // one pose: exactly the still model
  r.decode_ms = decoded.decode_ms;
  r.lamps_detected = static_cast<int>(decoded.lamps.size());

  // Matched lamps with a usable conic; lamps cut by the border only if needed.
  std::vector<UsedLamp> inner, border;
  std::vector<CentreLamp> centres;  // matched, without a usable conic
  for (const auto& d : decoded.lamps) {
    if (d.reason != Reason::kOk || !d.map_index || *d.map_index >= map.lamps.size()) continue;
    ++r.lamps_matched;
    if (!d.conic_usable) {
      if (auto c = centre_lamp_of(camera, d, map.lamps[*d.map_index])) centres.push_back(std::move(*c));
      continue;
    }
    if (!d.conic_undistorted) continue;
    const auto e = ellipse_from_conic(*d.conic_undistorted);
    if (!e) continue;
    const Lamp& lamp = map.lamps[*d.map_index];
    UsedLamp u{{*d.conic_undistorted, lamp.position_m, lamp.radius_m, d.rim_points_px}, lamp.id, *e};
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
  if (!centres.empty() && opt.solver != SolverChoice::kPatent) {
    solve_with_centres(camera, inner, border, centres, att, motion, opt, r);
    if (!r.ok()) return r;
    return finish_result(std::move(r), t0, motion);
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
      return lamps[a].ellipse_undistorted.semi_major_px > lamps[b].ellipse_undistorted.semi_major_px;
    });
    const std::array<LampObservation, 2> pair{lamps[order[0]].obs, lamps[order[1]].obs};
    for (int k = 0; k < 2; ++k) r.lamp_ids.push_back(lamps[order[k]].id);
    const PatentSolution s = solve_two_led_patent(K, pair, *att, map.map_north_rad, opt.patent);
    if (!s.ok()) return fail(std::move(r), s.reason, std::string("patent solver: ") + s.why);
    r.map_from_cam.R = att->R_map_cam;  // the patent gives a position; the attitude is the sensor's
    r.map_from_cam.t = s.position_m;
    r.method = LocalizationMethod::kPatent;
    const std::vector<UsedLamp> two = {lamps[order[0]], lamps[order[1]]};
    r.residual_px = conic_reprojection_residual_px(K, r.map_from_cam, obs);
    r.covariance = closed_form_covariance(two, r.map_from_cam, opt.gravity_sigma_rad, opt.yaw_sigma_rad,
                                          opt.refinement.rim_sigma_px, 0.5 * (camera.fx() + camera.fy()), true);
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
  return finish_result(std::move(r), t0, motion);
}

}  // namespace

// A frame with a motion that is not still is solved with the time model and as one pose;
// the lower refinement cost (the closed form's where the refinement kept it; without
// refinement the lower residual) wins. Both fit the same points, so the cost difference
// is the log-likelihood ratio of "the camera moved as the sensor and the track say"
// against "the frame is one pose": a moving camera fits the time model by pixels better,
// a frame held at one pose (or a wrong motion) fits one pose better.
LocalizationResult localize_lamps(const Camera& camera, const LedMap& map, const DecodeResult& decoded,
                                  const std::optional<Eigen::Quaterniond>& q_enu_cam, const ReadoutMotion* motion,
                                  const LocalizerOptions& opt) {
  LocalizationResult timed = solve_frame(camera, map, decoded, q_enu_cam, motion, opt);
  if (!motion || !motion->valid() || motion->still() || opt.solver == SolverChoice::kPatent) return timed;
  LocalizationResult one = solve_frame(camera, map, decoded, q_enu_cam, nullptr, opt);
  const auto lamps_of = [](const LocalizationResult& r) { return r.ok() ? r.lamp_ids.size() : std::size_t{0}; };
  // A wrong measured velocity (a misread sighting, a turn) makes the time model's closed form
  // reject lamps: solve again as a new track would (velocity from 0, readout_motion_from_track).
  ReadoutMotion refitted;
  if ((!timed.ok() || lamps_of(timed) < lamps_of(one)) && !detail::velocity_is_free(*motion, opt) &&
      !motion->rotation.empty()) {
    refitted = detail::with_velocity_refitted(*motion, opt);
    LocalizationResult again = solve_frame(camera, map, decoded, q_enu_cam, &refitted, opt);
    again.solve_ms += timed.solve_ms;
    if (again.ok() && lamps_of(again) >= lamps_of(timed)) timed = std::move(again), motion = &refitted;
  }
  const bool costs = timed.refinement_cost > 0.0 && one.refinement_cost > 0.0;
  // Schwarz's criterion charges each free parameter ln(N) / 2 in cost (N the rim points),
  // so that a wrong motion cannot win by them. A measured prior is in the cost already, as
  // its own term.
  double n_points = 1.0;
  for (const auto& d : decoded.lamps) n_points += static_cast<double>(d.rim_points_px.size());
  const double penalty = detail::velocity_is_free(*motion, opt) ? 1.5 * std::log(n_points) : 0.0;
  const auto one_fits_better = [&] {
    if (costs) return one.refinement_cost < timed.refinement_cost + penalty;
    return one.refined == timed.refined ? one.residual_px < timed.residual_px : one.refined;
  };
  // The costs compare the same points only. Where the two kept different lamps (the
  // other's closed form found some missing, as for a wrong ID), the one that keeps more
  // wins, unless the refinement rejected it and not the other.
  const auto keeps_more = [&](const LocalizationResult& a, const LocalizationResult& b) {
    return lamps_of(a) > lamps_of(b) && (a.refined || !b.refined);
  };
  const bool use_one =
      one.ok() && (!timed.ok() || keeps_more(one, timed) || (!keeps_more(timed, one) && one_fits_better()));
  if (!use_one) {
    timed.solve_ms += one.solve_ms;
    return timed;
  }
  char buf[128];
  if (timed.ok() && keeps_more(one, timed))
    std::snprintf(buf, sizeof buf, "; one pose keeps more lamps (%zu, time model %zu)", lamps_of(one), lamps_of(timed));
  else
    std::snprintf(buf, sizeof buf, "; one pose fits better (cost %.4g, time model %.4g)", one.refinement_cost,
                  timed.ok() ? timed.refinement_cost : std::nan(""));
  one.why += buf;
  one.solve_ms += timed.solve_ms;
  one.readout_motion = ReadoutMotion{};
  one.readout_motion.source = "one pose (fits better than the time model)";
  return one;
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
  std::vector<LocalizerTrack::LampSighting> sightings;
  if (options_.per_line_motion) {
    if (q_enu_cam && sensor_rotation && sensor_rotation->valid() && is_finite(q_enu_cam->coeffs()) &&
        q_enu_cam->norm() > 0.5)
      sightings = detail::lamp_sightings(
          decoder_.camera(), decoder_.map(), decoded,
          map_from_enu(decoder_.map().map_north_rad) * q_enu_cam->normalized().toRotationMatrix(), *sensor_rotation,
          timestamp_ns, options_);
    motion = readout_motion_from_track(track ? *track : LocalizerTrack{}, timestamp_ns, sensor_rotation,
                                       decoder_.camera(), options_, sightings);
  }
  // The compass's yaw offset from the track (LocalizerOptions::carry_yaw_offset); the
  // sightings above keep the sensor's own yaw, whose bias cancels between frames.
  const bool gyro_grade = sensor_rotation && sensor_rotation->valid() && !sensor_rotation->rotation.empty();
  const double north = decoder_.map().map_north_rad;
  const auto compass = detail::compass_correction(track, timestamp_ns, q_enu_cam, gyro_grade, north, options_);
  const std::optional<LocalizerOptions> corrected = detail::corrected_options(compass, options_);
  LocalizationResult r = localize_lamps(decoder_.camera(), decoder_.map(), decoded, compass.q_enu_cam,
                                        motion ? &*motion : nullptr, corrected ? *corrected : options_);
  r.timestamp_ns = timestamp_ns;
  if (r.ok()) r.why += detail::describe(compass);
  if (track) {
    detail::update_yaw_offset(*track, r, q_enu_cam, compass, gyro_grade, north, options_);
    detail::update_tilt_offset(*track, r, q_enu_cam, compass, gyro_grade, north, options_);
    track->previous = decoded;
    // This frame's sightings, and the older ones of lamps not seen again (within the gap).
    for (const auto& p : track->sightings)
      if (timestamp_ns * 1e-9 - p.time_s <= options_.track_max_gap_s &&
          std::none_of(sightings.begin(), sightings.end(), [&](const auto& c) { return c.lamp_id == p.lamp_id; }))
        sightings.push_back(p);
    track->sightings = std::move(sightings);
  }
  if (track && r.ok()) {
    track->poses.push_back(detail::localized_record(r));
    if (track->poses.size() > LocalizerTrack::kMaxPoses) track->poses.erase(track->poses.begin());
  }
  r.decode = std::move(decoded);
  return r;
}

}  // namespace vlcloc
