// The refinement's input (src/refinement_model.hpp): validation, undistortion of the
// rim points, the readout times of a moving camera, the closed-form start, and the
// residuals at a given pose (refinement_residuals).
#include "motion_local.hpp"
#include "refinement_model.hpp"

#include <vlcloc/conic_fit.hpp>
#include <vlcloc/solvers/exact.hpp>
#include <vlcloc/solvers/pnp.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <utility>

namespace vlcloc {
namespace refinement_detail {
namespace {

// A centre-only lamp (LampObservation::center_px) into `out`; the problem in words, or null.
const char* prepare_centre(const Camera& camera, const LampObservation& obs, const ReadoutMotion* motion,
                           const RefinementOptions& options, Prepared* out) {
  if (!is_finite(obs.lamp_position_m) || !(obs.lamp_radius_m >= 0.0) || !is_finite(obs.lamp_radius_m))
    return "lamp position/radius not finite or radius < 0";
  if (!is_finite(*obs.center_px)) return "lamp centre is NaN/Inf";
  LampData lamp;
  lamp.center = obs.lamp_position_m;
  lamp.radius = obs.lamp_radius_m;
  lamp.centre = CentrePoint{*obs.center_px, 1.0 / options.center_sigma_px, camera.K, camera.distortion};
  if (motion) {
    // Seen from the pose at its line's time (the centre's line: the disk's lines
    // straddle it, and the pose is linear in time to first order across them).
    const double tau = readout_time_s(camera, *obs.center_px);
    lamp.centre->R_rel = motion->rotation_at(tau);
    lamp.centre->tau_s = tau;
    lamp.velocity = motion->velocity_mps;
    lamp.mean_tau_s = tau;
  }
  out->mean_tau_s += lamp.mean_tau_s;
  out->lamps.push_back(std::move(lamp));
  ++out->centres_used;
  return nullptr;
}

// A moving camera's rim points (prepare, after undistortion): each point's ray turned
// into the camera at the frame's timestamp, b' = pi(R_rel(tau) (b, 1)) (R_rel to first
// order across the lamp's lines, detail::LocalRotation: two slerps per lamp, not one per
// point), the raw-pixel metric carried through that map, Mt' = Mt J^T with
// J = d b' / d b; the lamp marked moving when there is a velocity (conic_motion_terms).
// Points the turn puts behind the camera are dropped. `fit_velocity`: the lamp is moving
// whatever the motion's velocity (the fit may move it). Each kept point's time is also
// added to *frame_tau_sum, in order (the frame's mean time, Prepared::mean_tau_s).
// tau_min, tau_max: the range of the points' times (taken by prepare as it adds them).
void move_to_frame_time(const ReadoutMotion& motion, bool fit_velocity, double tau_min, double tau_max, LampData* lamp,
                        double* frame_tau_sum) {
  const detail::LocalRotation rotation(motion, 0.5 * (tau_min + tau_max), 0.5 * (tau_max - tau_min));
  lamp->split_tau_s = 0.5 * (tau_min + tau_max);
  // R_rel = R0 + (tau - tau0) R0_rate entry by entry, in scalars (the same operations in
  // the same order as the 3x3 expressions; Eigen's temporaries went through the stack).
  const Eigen::Matrix3d& R0 = rotation.R0;
  const Eigen::Matrix3d& Rr = rotation.R0_rate;
  const double tau0 = rotation.tau0_s, split = lamp->split_tau_s;
  double tau_sum = 0.0, frame_sum = *frame_tau_sum;
  double group_sum[2] = {0.0, 0.0};
  std::size_t group_count[2] = {0, 0};
  std::size_t kept = 0;  // the points kept, compacted in place
  LinePoint* points = lamp->points.data();
  const std::size_t n = lamp->points.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double bx = points[i].b.x(), by = points[i].b.y(), tau = points[i].tau_s, dt = tau - tau0;
    const double r00 = R0(0, 0) + dt * Rr(0, 0), r01 = R0(0, 1) + dt * Rr(0, 1), r02 = R0(0, 2) + dt * Rr(0, 2);
    const double r10 = R0(1, 0) + dt * Rr(1, 0), r11 = R0(1, 1) + dt * Rr(1, 1), r12 = R0(1, 2) + dt * Rr(1, 2);
    const double r20 = R0(2, 0) + dt * Rr(2, 0), r21 = R0(2, 1) + dt * Rr(2, 1), r22 = R0(2, 2) + dt * Rr(2, 2);
    const double z = (r20 * bx + r21 * by) + r22;
    if (!(z > 1e-9)) continue;
    // pi(x) = x.xy / x.z: d pi / dx = (I2, -b') / x.z, so J = (R_rel[0:2, 0:2] - b' R_rel[2, 0:2]) / x.z.
    const double inv_z = 1.0 / z;
    const double nx = ((r00 * bx + r01 * by) + r02) * inv_z, ny = ((r10 * bx + r11 * by) + r12) * inv_z;
    const double j00 = (r00 - nx * r20) * inv_z, j01 = (r01 - nx * r21) * inv_z;
    const double j10 = (r10 - ny * r20) * inv_z, j11 = (r11 - ny * r21) * inv_z;
    const Eigen::Matrix2d& Mt = points[i].Mt;
    const double m00 = Mt(0, 0), m01 = Mt(0, 1), m10 = Mt(1, 0), m11 = Mt(1, 1);
    LinePoint& out = points[kept++];  // kept <= i: point i is read before out is written
    out.b = Eigen::Vector2d(nx, ny);
    // Mt' = Mt J^T.
    out.Mt << m00 * j00 + m01 * j01, m00 * j10 + m01 * j11, m10 * j00 + m11 * j01, m10 * j10 + m11 * j11;
    out.tau_s = tau;
    tau_sum += tau;
    frame_sum += tau;
    const int g = tau < split ? 0 : 1;
    group_sum[g] += tau;
    ++group_count[g];
  }
  *frame_tau_sum = frame_sum;
  lamp->points.resize(kept);
  lamp->mean_tau_s = kept == 0 ? 0.0 : tau_sum / static_cast<double>(kept);
  for (int g = 0; g < 2; ++g)
    lamp->group_tau_s[g] = group_count[g] > 0 ? group_sum[g] / static_cast<double>(group_count[g]) : lamp->mean_tau_s;
  lamp->moving = fit_velocity || !motion.velocity_mps.isZero(0.0);
  lamp->velocity = motion.velocity_mps;
}

// Whether the lamps and priors fix all six pose parameters. A lamp's conic fixes
// five (one circle leaves the rotation about its vertical axis free), a centre two,
// gravity two, the compass one: a circle needs gravity and yaw or a second lamp;
// centres alone need three, or two and gravity.
bool enough_constraints(int conics, int centres, const Priors& pr) {
  if (conics >= 2) return true;
  if (conics == 1) return centres >= 1 || (pr.gravity && pr.yaw);
  return centres >= 3 || (centres == 2 && pr.gravity);
}

}  // namespace

Reason prepare(const Camera& camera, const std::vector<LampObservation>& lamps, const Pose& start,
               const AttitudeMeasurement* attitude, const ReadoutMotion* motion, const RefinementOptions& options,
               Prepared* out, std::string* why) {
  if (const auto w = validate(camera)) return *why = std::string(*w), Reason::kInvalidInput;
  if (motion && !motion->valid())
    return *why = "readout motion is not finite or its samples are not increasing", Reason::kInvalidInput;
  if (motion && motion->still()) motion = nullptr;  // one pose: exactly the still model
  if (!valid_rotation(start.R) || !is_finite(start.t))
    return *why = "start pose is not a finite rigid transform", Reason::kInvalidInput;
  if (!(options.rim_sigma_px > 0.0) || !is_finite(options.rim_sigma_px) || !(options.huber_px > 0.0) ||
      !(options.prior_bound_probability > 0.0) || !(options.prior_bound_probability < 1.0) || !(options.max_rms_px > 0.0) || options.max_iterations < 1 ||
      !(options.function_tolerance >= 0.0) || !(options.parameter_tolerance >= 0.0) ||
      !(options.center_sigma_px > 0.0) || !is_finite(options.center_sigma_px))
    return *why = "refinement options out of range", Reason::kInvalidInput;
  if (attitude) {
    if (!valid_rotation(attitude->R_map_cam) || !(attitude->gravity_sigma_rad > 0.0) ||
        !is_finite(attitude->gravity_sigma_rad) ||
        (attitude->has_yaw && (!(attitude->yaw_sigma_rad > 0.0) || !is_finite(attitude->yaw_sigma_rad))))
      return *why = "attitude measurement is not finite or has sigma <= 0", Reason::kInvalidInput;
  }
  Priors& pr = out->priors;
  pr.gravity = attitude != nullptr;
  pr.yaw = attitude && attitude->has_yaw && options.use_yaw_prior;
  if (attitude) {
    pr.R_sensor = attitude->R_map_cam;
    pr.up_cam_sensor = attitude->R_map_cam.transpose() * Eigen::Vector3d::UnitZ();
    pr.inv_gravity_sigma = 1.0 / attitude->gravity_sigma_rad;
    pr.inv_yaw_sigma = pr.yaw ? 1.0 / attitude->yaw_sigma_rad : 0.0;
  }
  // The velocity is fitted when the motion asks for it (fit_velocity) with a positive
  // definite velocity_covariance, the prior's.
  out->velocity = VelocityPrior{};
  if (motion && motion->fit_velocity && options.fit_velocity && options.backend == RefinementBackend::kDense) {
    const Eigen::LLT<Eigen::Matrix3d> llt(motion->velocity_covariance);
    const Eigen::Matrix3d info = llt.solve(Eigen::Matrix3d::Identity());
    if (llt.info() == Eigen::Success && motion->velocity_covariance.trace() > 0.0 && is_finite(info)) {
      out->velocity.fit = true;
      out->velocity.prior_mps = motion->velocity_mps;
      out->velocity.information = 0.5 * (info + info.transpose());
    }
  }
  out->lamps.clear();
  out->lamps.reserve(lamps.size());
  out->points_used = 0;
  out->centres_used = 0;
  out->mean_tau_s = 0.0;
  for (const LampObservation& obs : lamps) {
    if (obs.center_px) {
      if (const char* w = prepare_centre(camera, obs, motion, options, out)) return *why = w, Reason::kInvalidInput;
      continue;
    }
    if (!is_finite(obs.lamp_position_m) || !(obs.lamp_radius_m > 0.0) || !is_finite(obs.lamp_radius_m))
      return *why = "lamp position/radius not finite or radius <= 0", Reason::kInvalidInput;
    LampData lamp;
    lamp.center = obs.lamp_position_m;
    lamp.radius = obs.lamp_radius_m;
    lamp.points.reserve(obs.rim_points_px.size());
    double tau_min = 0.0, tau_max = 0.0;  // a moving camera's: the kept points' readout times
    for (const Eigen::Vector2d& px : obs.rim_points_px) {
      if (!is_finite(px)) return *why = "rim point is NaN/Inf", Reason::kInvalidInput;
      // Skipped outside the distortion model's invertible range.
      // The readout time only with a motion (a still camera's model has none).
      if (const auto rp = detail::rim_point_from_pixel(camera, px)) {
        const double tau = motion ? readout_time_s(camera, px) : 0.0;
        if (motion) {
          tau_min = lamp.points.empty() ? tau : std::min(tau_min, tau);
          tau_max = lamp.points.empty() ? tau : std::max(tau_max, tau);
        }
        lamp.points.push_back({*rp, tau});
      }
    }
    double tau_sum = out->mean_tau_s;  // committed with the lamp
    if (motion) move_to_frame_time(*motion, out->velocity.fit, tau_min, tau_max, &lamp, &tau_sum);
    if (static_cast<int>(lamp.points.size()) < options.min_rim_points_per_lamp) continue;
    out->points_used += static_cast<int>(lamp.points.size());
    out->mean_tau_s = tau_sum;
    out->lamps.push_back(std::move(lamp));
  }
  if (out->points_used + out->centres_used > 0) out->mean_tau_s /= out->points_used + out->centres_used;
  if (!enough_constraints(static_cast<int>(out->lamps.size()) - out->centres_used, out->centres_used, pr))
    return *why = "need two lamps with rim points (or one with gravity and yaw), or with centre-only lamps: "
                  "a conic and a centre, three centres, or two centres and gravity",
           Reason::kNotEnoughLamps;
  return Reason::kOk;
}

namespace {

// The closed form of the lamps' conics: the exact gravity solver (one lamp: with the
// compass) or, without a sensor, the lamp PnP. nullopt when it has no answer.
std::optional<Pose> closed_form_of(const Eigen::Matrix3d& K, const std::vector<LampObservation>& obs,
                                   const AttitudeMeasurement* attitude) {
  ExactSolution s;
  if (attitude && obs.size() == 1)
    s = solve_one_lamp_compass(K, obs, *attitude);
  else if (attitude && obs.size() >= 2)
    s = solve_multi_lamp_gravity(K, obs, *attitude);
  else if (!attitude && obs.size() >= 2)
    s = solve_pnp_lamps(K, obs);
  else
    return std::nullopt;
  if (!s.ok() || !valid_rotation(s.map_from_cam.R) || !is_finite(s.map_from_cam.t)) return std::nullopt;
  return s.map_from_cam;
}

// A moving lamp's rim points, seen from t + v tau (their lines' time), as the camera at
// t + v tau_m (the lamp's mean time) would see them: the ray (b, 1) meets the lamp's plane
// at depth s = (c_z - t_z - v_z tau) / m_z, m = R (b, 1), the rim point is X = s (b, 1) in
// the camera, and from t + v tau_m it is X + R^T v (tau - tau_m). `at` gives R, t: an
// estimate is enough (the correction is ~1 px at 1 m/s; a pose 5 cm off at 2 m changes it
// by ~3%). b unchanged where the geometry does not hold (e.g. a start above the lamps).
// With X m_z = h (b, 1) + m_z (tau - tau_m) R^T v, h = m_z s: one division. Written to
// px[i] as ideal pixels (K (b', 1), K's last row (0, 0, 1)), in scalars: the same
// operations in the same order as the vector expressions.
void seen_at_mean_time(const Eigen::Matrix3d& K, const LampData& lamp, const Pose& at, Eigen::Vector2d* px) {
  const double u0 = at.R(2, 0), u1 = at.R(2, 1), u2 = at.R(2, 2);  // R's last row: m_z = u . (b, 1)
  const Eigen::Vector3d shift = at.R.transpose() * lamp.velocity;
  const double height = lamp.center.z() - at.t.z(), vz = lamp.velocity.z(), mean_tau = lamp.mean_tau_s;
  const double k00 = K(0, 0), k01 = K(0, 1), k02 = K(0, 2), k10 = K(1, 0), k11 = K(1, 1), k12 = K(1, 2);
  const std::size_t n = lamp.points.size();
  for (std::size_t i = 0; i < n; ++i) {
    const LinePoint& p = lamp.points[i];
    double x = p.b.x(), y = p.b.y();
    const double mz = (u0 * x + u1 * y) + u2;
    const double h = height - vz * p.tau_s;
    const double c = mz * (p.tau_s - mean_tau);
    const double Xz = h + c * shift.z();
    if (mz > 0.0 && h > 0.0 && Xz > 0.0) {
      const double Xx = h * x + c * shift.x(), Xy = h * y + c * shift.y();
      x = Xx / Xz;
      y = Xy / Xz;
    }
    px[i] = Eigen::Vector2d((k00 * x + k01 * y) + k02, (k10 * x + k11 * y) + k12);
  }
}

// The lamps as the closed forms take them: a conic fitted to each lamp's undistorted
// points (ideal pixels). A moving lamp (its points turned to the frame time already) is
// moved by -velocity * its mean time and its points are first moved to that time
// (seen_at_mean_time, depths from `at`): the translation across its own lines (~1 px at
// 1 m/s, ~3 ms) shears the fitted conic otherwise, and the start then fits the rims at
// ~0.8 px rms where a still camera's fits them at the noise (0.3 px; bench_refinement's
// moving cases), which costs the tilt-held stage 1 and iterations.
std::vector<LampObservation> closed_form_input(const Eigen::Matrix3d& K, const std::vector<LampData>& data,
                                               const Pose& at) {
  std::vector<LampObservation> obs;
  obs.reserve(data.size());
  std::vector<Eigen::Vector2d> px;
  for (const LampData& lamp : data) {
    if (lamp.centre) continue;  // the closed forms take conics
    // K's last row is (0, 0, 1) (validate): the ideal pixel is the product's first two rows.
    if (lamp.moving) {
      px.resize(lamp.points.size());
      seen_at_mean_time(K, lamp, at, px.data());
    } else {
      px.clear();
      for (const LinePoint& p : lamp.points) px.push_back((K * p.b.homogeneous()).head<2>());
    }
    const auto conic = fit_conic_direct(px);
    if (!conic) continue;
    LampObservation o;
    o.conic = *conic;
    o.lamp_position_m = lamp.moving ? Eigen::Vector3d(lamp.center - lamp.velocity * lamp.mean_tau_s) : lamp.center;
    o.lamp_radius_m = lamp.radius;
    obs.push_back(std::move(o));
  }
  return obs;
}

}  // namespace

std::optional<Pose> closed_form_start(const Camera& camera, const std::vector<LampData>& data,
                                      const AttitudeMeasurement* attitude, const Pose& depths_from) {
  return closed_form_of(camera.K, closed_form_input(camera.K, data, depths_from), attitude);
}

}  // namespace refinement_detail

bool refinement_residuals(const Camera& camera, const std::vector<LampObservation>& lamps, const Pose& pose,
                          const AttitudeMeasurement* attitude, const RefinementOptions& options,
                          Eigen::VectorXd* residuals, Eigen::Matrix<double, Eigen::Dynamic, 6>* jacobian) {
  return refinement_residuals(camera, lamps, pose, attitude, nullptr, options, residuals, jacobian);
}

bool refinement_residuals(const Camera& camera, const std::vector<LampObservation>& lamps, const Pose& pose,
                          const AttitudeMeasurement* attitude, const ReadoutMotion* motion,
                          const RefinementOptions& options, Eigen::VectorXd* residuals,
                          Eigen::Matrix<double, Eigen::Dynamic, 6>* jacobian) {
  using namespace refinement_detail;
  Prepared prep;
  std::string why;
  if (!residuals || prepare(camera, lamps, pose, attitude, motion, options, &prep, &why) != Reason::kOk) return false;
  const Priors& pr = prep.priors;
  const int rows = prep.points_used + 2 * prep.centres_used + (pr.gravity ? 2 : 0) + (pr.yaw ? 1 : 0);
  residuals->resize(rows);
  if (jacobian) jacobian->resize(rows, 6);
  const double inv_sigma = 1.0 / options.rim_sigma_px;
  int row = 0;
  for (const LampData& lamp : prep.lamps) {
    if (lamp.centre) {
      Eigen::Vector2d r;
      Eigen::Matrix<double, 2, 6> J;
      double d = 0.0;
      if (!centre_residual(lamp, pose.t, pose.R, lamp.velocity, &r, jacobian ? &J : nullptr, &d)) return false;
      residuals->segment<2>(row) = r;
      if (jacobian) jacobian->middleRows<2>(row) = J;
      row += 2;
      continue;
    }
    Vec6 q, q1, q2;
    Mat6 Jq;
    conic_and_jacobian(lamp, pose.t, pose.R, &q, jacobian ? &Jq : nullptr);
    if (lamp.moving) conic_motion_terms(lamp, pose.t, pose.R, lamp.velocity, &q1, &q2);
    for (const LinePoint& p : lamp.points) {
      double e = 0.0, d = 0.0;
      Row6 de_dq;
      if (!point_residual(p, conic_at_point(lamp, p, q, q1, q2), inv_sigma, &e, &d, jacobian ? &de_dq : nullptr))
        return false;
      (*residuals)[row] = e;
      if (jacobian) jacobian->row(row) = de_dq * Jq;
      ++row;
    }
  }
  if (pr.gravity) {
    Eigen::Vector2d r;
    Eigen::Matrix<double, 2, 6> J;
    gravity_residual(pr, pose.R, &r, jacobian ? &J : nullptr);
    residuals->segment<2>(row) = r;
    if (jacobian) jacobian->middleRows<2>(row) = J;
    row += 2;
  }
  if (pr.yaw) {
    double r = 0.0;
    Row6 J;
    yaw_residual(pr, pose.R, &r, jacobian ? &J : nullptr);
    (*residuals)[row] = r;
    if (jacobian) jacobian->row(row) = J;
  }
  return is_finite(*residuals) && (!jacobian || is_finite(*jacobian));
}

}  // namespace vlcloc
