// The refinement's model, shared by its parts (src/refinement.cpp: the objective,
// the dense solver and refine_pose; src/refinement_ceres.cpp: the Ceres backend;
// src/refinement_prepare.cpp: the input, the closed-form start, the residuals):
// the lamps as prepared for the fit, the rim conic and its Jacobian, the centre-only
// lamps' point residual, the priors. No Ceres header: the dense backend is built
// without Ceres (tests/test_dual.cpp checks the includes). Internal: not installed.
#pragma once

#include <vlcloc/attitude.hpp>
#include <vlcloc/camera.hpp>
#include <vlcloc/motion.hpp>
#include <vlcloc/refinement.hpp>

#include "dual.hpp"
#include "rim_residual.hpp"
#include "rotation_vector.hpp"

#include <Eigen/Core>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace vlcloc::refinement_detail {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Row6 = Eigen::Matrix<double, 1, 6>;

// The rim point, its residual and the conic entries: src/rim_residual.hpp (shared
// with the survey).
using detail::huber_residual;
using detail::point_residual;
using detail::rim_residuals;
using detail::RimPoint;
using detail::RimScratch;
// Exp(dtheta) R_ref for any scalar type: src/rotation_vector.hpp (shared with the survey).
using detail::Dual;
using detail::rotation_from;

// A centre-only lamp's measurement (LampObservation::center_px) and what its
// residual needs of the camera.
struct CentrePoint {
  Eigen::Vector2d measured_px = Eigen::Vector2d::Zero();  // raw pixels
  double inv_sigma = 1.0;                                  // 1 / RefinementOptions::center_sigma_px
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  DistortionCoeffs distortion = DistortionCoeffs::Zero();
  // A moving camera sees the centre from the pose at its line's time tau_s:
  // R(tau) = R * R_rel, t(tau) = t + velocity * tau. Identity and 0: still.
  Eigen::Matrix3d R_rel = Eigen::Matrix3d::Identity();
  double tau_s = 0.0;
};

// A rim point with the readout time of its line (s after the frame's timestamp,
// readout_time_s; 0 without a readout motion, whose model has no time); with a readout
// motion its b and Mt are turned to the frame time.
struct LinePoint : RimPoint {
  double tau_s = 0.0;
};

struct LampData {
  Eigen::Vector3d center;
  double radius = 0.0;
  std::vector<LinePoint> points;
  std::optional<CentrePoint> centre;  // set: a centre-only lamp (no points)
  // Moving camera (ReadoutMotion with a velocity, or a velocity to fit): point i is seen
  // from t + v * tau_i, i.e. by the camera at t the lamp looks moved by -v * tau_i.
  // `velocity` is the motion's (the prior's mean when the velocity is fitted).
  bool moving = false;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double mean_tau_s = 0.0;
  // With a readout motion, the points in two groups by readout time: before the lamp's
  // middle line (tau_s < split_tau_s) and from it on; group_tau_s their mean times.
  // The dense backend's normal matrix takes each group's motion Jacobian at its mean time
  // (bench_refinement, 4 lamps moving: 3.42 iterations; one mean time per lamp 3.59, each
  // point's own time 3.41). Stage 1's subsampled lamps keep their lamp's groups.
  double split_tau_s = 0.0;
  double group_tau_s[2] = {0.0, 0.0};
};

// The velocity as three more parameters (docs/refinement.md, "Moving camera"): a
// Gaussian prior N(prior_mps, covariance) from the track; information = covariance^-1.
struct VelocityPrior {
  bool fit = false;
  Eigen::Vector3d prior_mps = Eigen::Vector3d::Zero();
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
};

// Exp of so(3) (Rodrigues), with the series near zero.
inline Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double th2 = w.squaredNorm();
  double A, B;
  if (th2 < 1e-10) {
    A = 1.0 - th2 / 6.0;
    B = 0.5 - th2 / 24.0;
  } else {
    const double th = std::sqrt(th2);
    A = std::sin(th) / th;
    B = (1.0 - std::cos(th)) / th2;
  }
  const Eigen::Matrix3d W = skew(w);
  return Eigen::Matrix3d::Identity() + A * W + B * (W * W);
}

inline Vec6 entries(const Eigen::Matrix3d& Q) {
  Vec6 q;
  q << Q(0, 0), Q(0, 1), Q(0, 2), Q(1, 1), Q(1, 2), Q(2, 2);
  return q;
}

// The lamp's conic entries q at (t, R) and, if Jq, dq/d(dt, dtheta) (left perturbation).
inline void conic_and_jacobian(const LampData& lamp, const Eigen::Vector3d& t, const Eigen::Matrix3d& R, Vec6* q,
                        Mat6* Jq) {
  const double a = lamp.center.z() - t.z();
  const double dx = t.x() - lamp.center.x();
  const double dy = t.y() - lamp.center.y();
  Eigen::Matrix3d W;
  W << a * a, 0.0, a * dx, 0.0, a * a, a * dy, a * dx, a * dy, dx * dx + dy * dy - lamp.radius * lamp.radius;
  const Eigen::Matrix3d Rt = R.transpose();
  const Eigen::Matrix3d WR = W * R;
  *q = entries(Rt * WR);
  if (!Jq) return;
  Eigen::Matrix3d dW;
  dW << 0.0, 0.0, a, 0.0, 0.0, 0.0, a, 0.0, 2.0 * dx;  // d/dt_x
  Jq->col(0) = entries(Rt * dW * R);
  dW << 0.0, 0.0, 0.0, 0.0, 0.0, a, 0.0, a, 2.0 * dy;  // d/dt_y
  Jq->col(1) = entries(Rt * dW * R);
  dW << -2.0 * a, 0.0, -dx, 0.0, -2.0 * a, -dy, -dx, -dy, 0.0;  // d/dt_z (da = -dt_z)
  Jq->col(2) = entries(Rt * dW * R);
  // W [e_j]x R = W (e_j x R): columns e_j x R.col(k).
  for (int j = 0; j < 3; ++j) {
    const Eigen::Matrix3d M = Rt * W * (skew(Eigen::Vector3d::Unit(j)) * R);
    Jq->col(3 + j) = entries(M + M.transpose());
  }
}

// W(tau) = W + tau W1 + tau^2 W2 of a lamp seen from a camera at t + v tau (below).
inline void conic_motion_w(const LampData& lamp, const Eigen::Vector3d& t, const Eigen::Vector3d& v,
                           Eigen::Matrix3d* W1_out, Eigen::Matrix3d* W2_out) {
  const double a = lamp.center.z() - t.z();
  const double dx = t.x() - lamp.center.x();
  const double dy = t.y() - lamp.center.y();
  Eigen::Matrix3d W1, W2;
  W1 << -2.0 * a * v.z(), 0.0, a * v.x() - v.z() * dx, 0.0, -2.0 * a * v.z(), a * v.y() - v.z() * dy,
      a * v.x() - v.z() * dx, a * v.y() - v.z() * dy, 2.0 * (dx * v.x() + dy * v.y());
  W2 << v.z() * v.z(), 0.0, -v.z() * v.x(), 0.0, v.z() * v.z(), -v.z() * v.y(), -v.z() * v.x(), -v.z() * v.y(),
      v.x() * v.x() + v.y() * v.y();
  *W1_out = W1;
  *W2_out = W2;
}

// A moving camera's conic at readout time tau (docs/refinement.md, "Moving camera"):
// with d(tau) = d + v tau and a(tau) = a - v_z tau, W(tau) = W + tau W1 + tau^2 W2
// exactly, so q(tau) = q + tau q1 + tau^2 q2 with q_k the entries of R^T W_k R. The
// Jacobians use q's (the velocity moves the lamp by ~1 cm of ~2 m: the first-order
// change of the Jacobian is ~0.5%, which slows Gauss-Newton a little, not its optimum
// on these exact residuals by more than that fraction of the noise).
inline void conic_motion_terms(const LampData& lamp, const Eigen::Vector3d& t, const Eigen::Matrix3d& R,
                               const Eigen::Vector3d& v, Vec6* q1, Vec6* q2) {
  Eigen::Matrix3d W1, W2;
  conic_motion_w(lamp, t, v, &W1, &W2);
  const Eigen::Matrix3d Rt = R.transpose();
  *q1 = entries(Rt * W1 * R);
  *q2 = entries(Rt * W2 * R);
}

// d q2 / d v (6x3): W2 is quadratic in v. With q1 = (dq/dt) v exactly (W1 is dW/dt
// applied to v), d q(tau) / d v = tau dq/dt + tau^2 dq2/dv.
inline Eigen::Matrix<double, 6, 3> conic_motion_velocity_jacobian(const Eigen::Matrix3d& R, const Eigen::Vector3d& v) {
  Eigen::Matrix<double, 6, 3> J;
  Eigen::Matrix3d dW;
  const Eigen::Matrix3d Rt = R.transpose();
  dW << 0.0, 0.0, -v.z(), 0.0, 0.0, 0.0, -v.z(), 0.0, 2.0 * v.x();
  J.col(0) = entries(Rt * dW * R);
  dW << 0.0, 0.0, 0.0, 0.0, 0.0, -v.z(), 0.0, -v.z(), 2.0 * v.y();
  J.col(1) = entries(Rt * dW * R);
  dW << 2.0 * v.z(), 0.0, -v.x(), 0.0, 2.0 * v.z(), -v.y(), -v.x(), -v.y(), 0.0;
  J.col(2) = entries(Rt * dW * R);
  return J;
}

// A moving lamp's motion terms at (t, R): q1, q2 (conic_motion_terms) and their pose
// derivatives J1, J2, so that d q(tau) / dx = Jq + tau J1 + tau^2 J2. W1's derivative in t
// is W2's in v (W is quadratic in t + v tau: conic_motion_velocity_jacobian); W2 does not
// depend on t. Rotation columns as in conic_and_jacobian, with R^T W_k formed once.
// The gradient takes them exactly (sum tau w b e and sum tau^2 w b e), the normal matrix
// at each time group's mean tau (LampData::split_tau_s): with Jq alone the weakest
// direction of a two-lamp fit (where a ~1% change of Jq is ~30%) converged linearly, 2-3x
// the iterations.
struct MotionTerms {
  Vec6 q1, q2;
  Mat6 J1, J2;
};

inline void motion_terms(const LampData& lamp, const Eigen::Vector3d& t, const Eigen::Matrix3d& R,
                         const Eigen::Vector3d& v, bool jacobians, MotionTerms* m) {
  Eigen::Matrix3d W1, W2;
  conic_motion_w(lamp, t, v, &W1, &W2);
  const Eigen::Matrix3d P1 = R.transpose() * W1, P2 = R.transpose() * W2;
  m->q1 = entries(P1 * R);
  m->q2 = entries(P2 * R);
  if (!jacobians) return;
  m->J1.leftCols<3>() = conic_motion_velocity_jacobian(R, v);
  m->J2.leftCols<3>().setZero();
  for (int j = 0; j < 3; ++j) {
    const Eigen::Matrix3d S = skew(Eigen::Vector3d::Unit(j)) * R;
    const Eigen::Matrix3d M1 = P1 * S, M2 = P2 * S;
    m->J1.col(3 + j) = entries(M1 + M1.transpose());
    m->J2.col(3 + j) = entries(M2 + M2.transpose());
  }
}

// The conic entries for one point: q, or with motion q + tau q1 + tau^2 q2.
inline Vec6 conic_at_point(const LampData& lamp, const LinePoint& p, const Vec6& q, const Vec6& q1, const Vec6& q2) {
  return lamp.moving ? Vec6(q + p.tau_s * (q1 + p.tau_s * q2)) : q;
}

// ---- Centre-only lamps: a 2-D point residual -----------------------------------------
//
// The measured point is the centre of the disk's image ellipse (solvers/centres.hpp):
// the image of the camera ray X_c - (r^2 / Z) R^T a_h, X_c = R^T (c - t), Z = X_c.z,
// a_h = (R02, R12, 0), mapped to raw pixels by the distortion model: the distorted
// image's centre to first order only; the second-order term (the distortion's
// curvature times the ellipse's size squared) is left out: on a barrel lens with
// k1 = -0.12 it moves the fitted pose by up to 2.1 mm (tests/test_refinement_centres.cpp).
// Residual: (predicted - measured) / center_sigma_px per axis, plain least squares
// (the solvers drop a wrong ID before). Its Jacobian by forward-mode automatic
// differentiation of this small function, in both backends (dense: Dual<6> of
// src/dual.hpp; Ceres: ceres::Jet): exact, and one code path for the model.
// Raw pixel of the lamp's image-ellipse centre at x = (t, dtheta), R = Exp(dtheta) R_ref.
// False when the lamp is not in front of the camera.
// With velocity v the camera at the centre's line is at t + v tau_s: the lamp looks moved
// by -v tau_s (so d px / d v = tau_s d px / d t).
template <typename T>
bool centre_pixel(const T* x, const Eigen::Matrix3d& R_ref, const LampData& lamp, const Eigen::Vector3d& velocity,
                  T* px) {
  const CentrePoint& c = *lamp.centre;
  const Eigen::Matrix<T, 3, 3> R = rotation_from(x + 3, R_ref) * c.R_rel.cast<T>();  // the pose at its line
  const Eigen::Vector3d p = lamp.center - velocity * c.tau_s;
  const Eigen::Matrix<T, 3, 1> v(T(p.x()) - x[0], T(p.y()) - x[1], T(p.z()) - x[2]);
  const Eigen::Matrix<T, 3, 1> X = R.transpose() * v;
  if (!(X.z() > T(0.0))) return false;
  const Eigen::Matrix<T, 3, 1> a_h(R(0, 2), R(1, 2), T(0.0));
  const Eigen::Matrix<T, 3, 1> y = X - (T(lamp.radius * lamp.radius) / X.z()) * (R.transpose() * a_h);
  if (!(y.z() > T(0.0))) return false;
  const T xn = y.x() / y.z(), yn = y.y() / y.z();
  const DistortionCoeffs& d = c.distortion;
  const T r2 = xn * xn + yn * yn, r4 = r2 * r2, r6 = r4 * r2;
  const T radial = (T(1.0) + d[0] * r2 + d[1] * r4 + d[4] * r6) / (T(1.0) + d[5] * r2 + d[6] * r4 + d[7] * r6);
  const T xd = xn * radial + T(2.0 * d[2]) * xn * yn + T(d[3]) * (r2 + T(2.0) * xn * xn);
  const T yd = yn * radial + T(d[2]) * (r2 + T(2.0) * yn * yn) + T(2.0 * d[3]) * xn * yn;
  px[0] = T(c.K(0, 0)) * xd + T(c.K(0, 1)) * yd + T(c.K(0, 2));
  px[1] = T(c.K(1, 1)) * yd + T(c.K(1, 2));
  return true;
}

// Whitened residual of a centre-only lamp at (t, R) and, if J, its Jacobian with
// respect to (dt, dtheta) (left perturbation); *distance_px the miss in raw pixels.
inline bool centre_residual(const LampData& lamp, const Eigen::Vector3d& t, const Eigen::Matrix3d& R,
                            const Eigen::Vector3d& v, Eigen::Vector2d* r, Eigen::Matrix<double, 2, 6>* J,
                            double* distance_px) {
  const CentrePoint& c = *lamp.centre;
  if (J) {
    Dual<6> x[6];
    for (int i = 0; i < 3; ++i) x[i] = Dual<6>(t[i], i);
    for (int i = 3; i < 6; ++i) x[i] = Dual<6>(0.0, i);
    Dual<6> px[2];
    if (!centre_pixel(x, R, lamp, v, px)) return false;
    for (int k = 0; k < 2; ++k) {
      (*r)[k] = (px[k].a - c.measured_px[k]) * c.inv_sigma;
      J->row(k) = px[k].v.transpose() * c.inv_sigma;
    }
  } else {
    const double x[6] = {t.x(), t.y(), t.z(), 0.0, 0.0, 0.0};
    double px[2];
    if (!centre_pixel(x, R, lamp, v, px)) return false;
    *r = (Eigen::Vector2d(px[0], px[1]) - c.measured_px) * c.inv_sigma;
  }
  *distance_px = r->norm() / c.inv_sigma;
  return is_finite(*r) && (!J || is_finite(*J));
}

// Huber's loss on a whitened distance e: rho = e^2 (|e| <= k), 2k|e| - k^2 beyond;
// the objective is 0.5 * sum rho. IRLS weight rho'(e^2) = 1 or k/|e|.
inline double huber_rho(double e, double k, double* weight) {
  const double ae = std::abs(e);
  if (ae <= k) {
    *weight = 1.0;
    return e * e;
  }
  *weight = k / ae;
  return 2.0 * k * ae - k * k;
}

// The priors, shared by both backends' objective.
struct Priors {
  bool gravity = false, yaw = false;
  Eigen::Vector3d up_cam_sensor = Eigen::Vector3d::UnitZ();  // R_sensor^T e_z
  Eigen::Matrix3d R_sensor = Eigen::Matrix3d::Identity();
  double inv_gravity_sigma = 0.0, inv_yaw_sigma = 0.0;
};

// Gravity prior: the sensor's "up" (map +z seen in the camera frame), mapped into
// the map by the estimate, must be vertical. Its horizontal components are, to
// first order, the two tilt errors (rotations about map x and y); invariant to yaw.
// d(R u) = dtheta x (R u): rows (0, v_z, -v_y) and (-v_z, 0, v_x).
inline void gravity_residual(const Priors& p, const Eigen::Matrix3d& R, Eigen::Vector2d* r,
                      Eigen::Matrix<double, 2, 6>* J) {
  const Eigen::Vector3d v = R * p.up_cam_sensor;
  *r = v.head<2>() * p.inv_gravity_sigma;
  if (J) {
    J->setZero();
    (*J)(0, 4) = v.z(), (*J)(0, 5) = -v.y();
    (*J)(1, 3) = -v.z(), (*J)(1, 5) = v.x();
    *J *= p.inv_gravity_sigma;
  }
}

// Compass prior: the angle about map z of D = R R_sensor^T (exact for a pure yaw
// difference, first order otherwise). With dD = [dtheta]x D, s = D10 - D01 and
// c = D00 + D11: ds = (-D20, -D21, c) . dtheta, dc = (-D21, D20, -s) . dtheta.
inline void yaw_residual(const Priors& p, const Eigen::Matrix3d& R, double* r, Row6* J) {
  const Eigen::Matrix3d D = R * p.R_sensor.transpose();
  const double s = D(1, 0) - D(0, 1), c = D(0, 0) + D(1, 1);
  *r = yaw_difference_rad(R, p.R_sensor) * p.inv_yaw_sigma;
  if (J) {
    const double n = p.inv_yaw_sigma / (s * s + c * c);
    J->setZero();
    (*J)(3) = (c * -D(2, 0) - s * -D(2, 1)) * n;
    (*J)(4) = (c * -D(2, 1) - s * D(2, 0)) * n;
    (*J)(5) = (c * c + s * s) * n;
  }
}

inline double tilt_difference_rad(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_sensor) {
  const Eigen::Vector3d a = R.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d b = R_sensor.transpose() * Eigen::Vector3d::UnitZ();
  return std::atan2(a.cross(b).norm(), a.dot(b));
}


inline double square(double x) noexcept { return x * x; }

// x with P(chi^2_dof > x) = p, for dof 2 or 3 (the prior bound's quantile).
// dof 2: P = exp(-x/2). dof 3: P = erfc(sqrt(x/2)) + sqrt(2x/pi) exp(-x/2),
// decreasing in x: bisection to 1e-12 relative.
inline double chi_square_quantile_upper(int dof, double p) noexcept {
  if (dof == 2) return -2.0 * std::log(p);
  const auto tail = [](double x) { return std::erfc(std::sqrt(0.5 * x)) + std::sqrt(2.0 * x / kPi) * std::exp(-0.5 * x); };
  double lo = 0.0, hi = 1.0;
  while (tail(hi) > p && hi < 1e4) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (tail(mid) > p ? lo : hi) = mid;
  }
  return hi;
}

// ---- Prepared input (src/refinement_prepare.cpp) ------------------------------------

struct Prepared {
  std::vector<LampData> lamps;
  Priors priors;
  int points_used = 0;
  int centres_used = 0;     // centre-only lamps
  double mean_tau_s = 0.0;  // readout time of the used points and centres, mean (s)
  VelocityPrior velocity;   // fit: the velocity is estimated too (dense backend)
};

inline bool valid_rotation(const Eigen::Matrix3d& R) {
  return is_finite(R) && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0.0;
}

// Validates the input and undistorts the rim points once (the per-point Jacobian
// carries the raw-pixel metric); with a (not still) motion, ties each point and
// centre to its line's pose. Returns kOk or the reason with *why.
Reason prepare(const Camera& camera, const std::vector<LampObservation>& lamps, const Pose& start,
               const AttitudeMeasurement* attitude, const ReadoutMotion* motion, const RefinementOptions& options,
               Prepared* out, std::string* why);

// The closed-form pose of the prepared rim points: a conic fitted to each lamp's
// undistorted points (ideal pixels), then the exact gravity solver (one lamp: with
// the compass) or, without a sensor, the lamp PnP. nullopt when it has no answer.
// A moving lamp's points are first moved to the lamp's mean time, at the depths
// `depths_from` gives (the caller's start).
std::optional<Pose> closed_form_start(const Camera& camera, const std::vector<LampData>& data,
                                      const AttitudeMeasurement* attitude, const Pose& depths_from);

// One Levenberg-Marquardt solve of all six parameters with Ceres (dense normal
// Cholesky), from (*t, *R); the result replaces them (src/refinement_ceres.cpp, compiled
// only with Ceres: refine_pose answers kUnavailable for kCeres otherwise).
bool ceres_solve(const std::vector<LampData>& lamps, const Priors& priors, double inv_sigma, double huber_k,
                 const RefinementOptions& options, Eigen::Vector3d* t, Eigen::Matrix3d* R, int* iterations,
                 std::string* message);

}  // namespace vlcloc::refinement_detail
