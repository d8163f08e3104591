// Pose refinement over the lamps' rim points (docs/refinement.md), two backends
// minimising the same objective: a hand-written Levenberg-Marquardt on the 6x6
// normal equations (kDense, default) and Ceres (kCeres, the reference).
//
// Parameters: the optical centre t and a rotation vector dtheta applied on the left
// of a reference rotation: R_map_cam = Exp(dtheta) R_ref (map frame). The dense
// backend re-linearises after every accepted step (R_ref <- R, dtheta = 0); the
// Ceres backend keeps R_ref fixed per solve and differentiates Exp with Jets.
//
// Residual of one rim point b (undistorted, normalised coordinates (bx, by, 1)):
// the lamp's rim is the conic F(b) = b^T Q b = 0 with Q = R^T W R and, in the map frame,
//   W = [a^2 0 a dx; 0 a^2 a dy; a dx a dy |d|^2 - r^2],  a = c_z - t_z, d = t - c,
// because a ray m = R b meets the lamp plane at t + (a / m_z) m, whose offset from
// the centre times m_z is a m_xy + m_z d_xy, and F = |that|^2 - r^2 m_z^2. The
// residual is the Sampson distance F / |grad F| with the gradient taken with
// respect to the RAW pixel (chain rule through K and the distortion Jacobian at
// the observed point), i.e. the first-order distance to the distorted image of
// the rim, in raw pixels, whitened by rim_sigma_px. At 0.3 px noise on ellipses of
// >= 30 px radius the second-order term is below 0.01 px, far under the noise.
//
// Jacobians: the six distinct entries q of Q depend on the pose only. Dense:
// dQ/dt_i = R^T (dW/dt_i) R and, for dR = [dtheta]x R, dQ/dtheta_j = M + M^T with
// M = R^T W [e_j]x R; each point's d(residual)/dq is closed form, and the normal
// equations are accumulated in q-space per lamp (Hq += w de/dq^T de/dq) and mapped
// once, H += Jq^T Hq Jq. Ceres: Jq from ceres::Jet, one residual block per lamp.
#include <vlcloc/refinement.hpp>

#include <vlcloc/conic_fit.hpp>
#include <vlcloc/solvers/exact.hpp>
#include <vlcloc/solvers/pnp.hpp>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <utility>

namespace vlcloc {

bool refinement_available() noexcept { return true; }

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Row6 = Eigen::Matrix<double, 1, 6>;

struct RimPoint {
  Eigen::Vector2d b;   // undistorted normalised coordinates (with motion: turned to the frame time)
  Eigen::Matrix2d Mt;  // (d b / d raw pixel)^T: raw-pixel gradient = Mt * gradient in b
  double tau = 0.0;    // readout time of the point's line after the frame's timestamp, s
};

struct LampData {
  Eigen::Vector3d center;
  double radius = 0.0;
  std::vector<RimPoint> points;
  // Moving camera (ReadoutMotion with a velocity): point i is seen from t + velocity *
  // tau_i, i.e. by the camera at t the lamp looks moved by -velocity * tau_i.
  bool moving = false;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double mean_tau = 0.0;
};

Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d W;
  W << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return W;
}

// Exp of so(3) (Rodrigues), with the series near zero.
Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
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
  const Eigen::Matrix3d W = hat(w);
  return Eigen::Matrix3d::Identity() + A * W + B * (W * W);
}

Vec6 entries(const Eigen::Matrix3d& Q) {
  Vec6 q;
  q << Q(0, 0), Q(0, 1), Q(0, 2), Q(1, 1), Q(1, 2), Q(2, 2);
  return q;
}

// The lamp's conic entries q at (t, R) and, if Jq, dq/d(dt, dtheta) (left perturbation).
void conic_and_jacobian(const LampData& lamp, const Eigen::Vector3d& t, const Eigen::Matrix3d& R, Vec6* q,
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
    const Eigen::Matrix3d M = Rt * W * (hat(Eigen::Vector3d::Unit(j)) * R);
    Jq->col(3 + j) = entries(M + M.transpose());
  }
}

// A moving camera's conic at readout time tau (docs/refinement.md, "Moving camera"):
// with d(tau) = d + v tau and a(tau) = a - v_z tau, W(tau) = W + tau W1 + tau^2 W2
// exactly, so q(tau) = q + tau q1 + tau^2 q2 with q_k the entries of R^T W_k R. The
// Jacobians use q's (the velocity moves the lamp by ~1 cm of ~2 m: the first-order
// change of the Jacobian is ~0.5%, which slows Gauss-Newton a little, not its optimum
// on these exact residuals by more than that fraction of the noise).
void conic_motion_terms(const LampData& lamp, const Eigen::Vector3d& t, const Eigen::Matrix3d& R, Vec6* q1, Vec6* q2) {
  const double a = lamp.center.z() - t.z();
  const double dx = t.x() - lamp.center.x();
  const double dy = t.y() - lamp.center.y();
  const Eigen::Vector3d& v = lamp.velocity;
  Eigen::Matrix3d W1, W2;
  W1 << -2.0 * a * v.z(), 0.0, a * v.x() - v.z() * dx, 0.0, -2.0 * a * v.z(), a * v.y() - v.z() * dy,
      a * v.x() - v.z() * dx, a * v.y() - v.z() * dy, 2.0 * (dx * v.x() + dy * v.y());
  W2 << v.z() * v.z(), 0.0, -v.z() * v.x(), 0.0, v.z() * v.z(), -v.z() * v.y(), -v.z() * v.x(), -v.z() * v.y(),
      v.x() * v.x() + v.y() * v.y();
  const Eigen::Matrix3d Rt = R.transpose();
  *q1 = entries(Rt * W1 * R);
  *q2 = entries(Rt * W2 * R);
}

// Whitened Sampson distance of one point and its derivative with respect to q.
// Returns false when the conic's gradient vanishes at the point.
inline bool point_residual(const RimPoint& p, const Vec6& q, double inv_sigma, double* e, double* distance_px,
                           Row6* de_dq) {
  const double bx = p.b.x(), by = p.b.y();
  const double Qb0 = q[0] * bx + q[1] * by + q[2];
  const double Qb1 = q[1] * bx + q[3] * by + q[4];
  const double Qb2 = q[2] * bx + q[4] * by + q[5];
  const double F = bx * Qb0 + by * Qb1 + Qb2;
  const Eigen::Vector2d gb(2.0 * Qb0, 2.0 * Qb1);
  const Eigen::Vector2d g = p.Mt * gb;
  const double ng = g.norm();
  if (!(ng > 0.0) || !std::isfinite(ng) || !std::isfinite(F)) return false;
  const double one_over_ng = 1.0 / ng;
  const double d = F * one_over_ng;
  *distance_px = d;
  *e = d * inv_sigma;
  if (de_dq) {
    const Eigen::Vector2d w = p.Mt.transpose() * (g * one_over_ng);  // d|g| = w . d(gb)
    const double inv_ng = inv_sigma * one_over_ng, c = d * inv_ng * 2.0;
    // F = b^T Q b; gb0 = 2 (q0 bx + q1 by + q2), gb1 = 2 (q1 bx + q3 by + q4).
    (*de_dq) << bx * bx * inv_ng - c * w[0] * bx, 2.0 * bx * by * inv_ng - c * (w[0] * by + w[1] * bx),
        2.0 * bx * inv_ng - c * w[0], by * by * inv_ng - c * w[1] * by, 2.0 * by * inv_ng - c * w[1], inv_ng;
  }
  return true;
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
void gravity_residual(const Priors& p, const Eigen::Matrix3d& R, Eigen::Vector2d* r,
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
void yaw_residual(const Priors& p, const Eigen::Matrix3d& R, double* r, Row6* J) {
  const Eigen::Matrix3d D = R * p.R_sensor.transpose();
  const double s = D(1, 0) - D(0, 1), c = D(0, 0) + D(1, 1);
  *r = std::atan2(s, c) * p.inv_yaw_sigma;
  if (J) {
    const double n = p.inv_yaw_sigma / (s * s + c * c);
    J->setZero();
    (*J)(3) = (c * -D(2, 0) - s * -D(2, 1)) * n;
    (*J)(4) = (c * -D(2, 1) - s * D(2, 0)) * n;
    (*J)(5) = (c * c + s * s) * n;
  }
}

double tilt_difference_rad(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_sensor) {
  const Eigen::Vector3d a = R.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d b = R_sensor.transpose() * Eigen::Vector3d::UnitZ();
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double yaw_difference_rad(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_sensor) {
  const Eigen::Matrix3d D = R * R_sensor.transpose();
  return std::atan2(D(1, 0) - D(0, 1), D(0, 0) + D(1, 1));
}

inline double square(double x) noexcept { return x * x; }

// x with P(chi^2_dof > x) = p, for dof 2 or 3 (the prior bound's quantile).
// dof 2: P = exp(-x/2). dof 3: P = erfc(sqrt(x/2)) + sqrt(2x/pi) exp(-x/2),
// decreasing in x: bisection to 1e-12 relative.
double chi_square_quantile_upper(int dof, double p) noexcept {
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

// ---- The objective and its Gauss-Newton normal equations (dense backend) --------

struct Evaluation {
  double cost = 0.0;       // 0.5 * (sum rho(e) + priors^2)
  double sum_sq_px = 0.0;  // sum of squared point distances, raw pixels (no robust loss)
  double max_abs_e = 0.0;  // largest whitened point distance
  Mat6 H = Mat6::Zero();   // sum w J^T J (IRLS weights), priors included
  Vec6 g = Vec6::Zero();   // sum w J^T e
};

// Per-lamp rows sqrt(w) de/dq and sqrt(w) e, so that Hq = B^T B is one small GEMM
// (3x faster than 200 rank-1 updates). Sized once per refine_pose call.
struct Workspace {
  Eigen::Matrix<double, Eigen::Dynamic, 6> B;
  Eigen::VectorXd r;
  void reserve(const std::vector<LampData>& lamps) {
    std::size_t n = 0;
    for (const LampData& l : lamps) n = std::max(n, l.points.size());
    B.resize(static_cast<Eigen::Index>(n), 6);
    r.resize(static_cast<Eigen::Index>(n));
  }
};

// huber_k: threshold on the whitened distance (infinity: plain least squares).
// With normal == false only the cost terms are computed (ws may then be null).
bool evaluate(const std::vector<LampData>& lamps, const Priors& priors, double inv_sigma, double huber_k,
              const Eigen::Vector3d& t, const Eigen::Matrix3d& R, bool normal, Evaluation* out,
              Workspace* ws) {
  Evaluation& ev = *out;
  ev.cost = ev.sum_sq_px = ev.max_abs_e = 0.0;
  ev.H.setZero();
  ev.g.setZero();
  double rho_sum = 0.0;
  for (const LampData& lamp : lamps) {
    Vec6 q, q1, q2;
    Mat6 Jq;
    conic_and_jacobian(lamp, t, R, &q, normal ? &Jq : nullptr);
    if (lamp.moving) conic_motion_terms(lamp, t, R, &q1, &q2);
    const Eigen::Index n = static_cast<Eigen::Index>(lamp.points.size());
    Row6 de_dq;
    for (Eigen::Index i = 0; i < n; ++i) {
      double e = 0.0, d = 0.0, w = 1.0;
      const RimPoint& pt = lamp.points[static_cast<std::size_t>(i)];
      const Vec6 qi = lamp.moving ? Vec6(q + pt.tau * (q1 + pt.tau * q2)) : q;
      if (!point_residual(pt, qi, inv_sigma, &e, &d, normal ? &de_dq : nullptr))
        return false;
      rho_sum += huber_rho(e, huber_k, &w);
      ev.sum_sq_px += d * d;
      ev.max_abs_e = std::max(ev.max_abs_e, std::abs(e));
      if (normal) {
        const double sw = w == 1.0 ? 1.0 : std::sqrt(w);
        ws->B.row(i) = sw * de_dq;
        ws->r[i] = sw * e;
      }
    }
    if (normal) {
      const Mat6 Hq = ws->B.topRows(n).transpose() * ws->B.topRows(n);
      const Vec6 gq = ws->B.topRows(n).transpose() * ws->r.head(n);
      ev.H.noalias() += Jq.transpose() * Hq * Jq;
      ev.g.noalias() += Jq.transpose() * gq;
    }
  }
  double prior_sq = 0.0;
  if (priors.gravity) {
    Eigen::Vector2d r;
    Eigen::Matrix<double, 2, 6> J;
    gravity_residual(priors, R, &r, normal ? &J : nullptr);
    prior_sq += r.squaredNorm();
    if (normal) ev.H.noalias() += J.transpose() * J, ev.g.noalias() += J.transpose() * r;
  }
  if (priors.yaw) {
    double r = 0.0;
    Row6 J;
    yaw_residual(priors, R, &r, normal ? &J : nullptr);
    prior_sq += r * r;
    if (normal) ev.H.noalias() += J.transpose() * J, ev.g.noalias() += J.transpose() * r;
  }
  ev.cost = 0.5 * (rho_sum + prior_sq);
  return std::isfinite(ev.cost) && (!normal || (is_finite(ev.H) && is_finite(ev.g)));
}

struct LmSettings {
  double huber_k = std::numeric_limits<double>::infinity();
  std::array<bool, 6> free{{true, true, true, true, true, true}};
  int max_iterations = 20;
  double function_tolerance = 1e-6, parameter_tolerance = 1e-7;
};

// The damped step (H + lambda diag(H)) dx = -g, held parameters zero, and the
// decrease of the cost it predicts, -(g.dx + 0.5 dx^T H dx). False if not finite.
bool lm_step(const Evaluation& ev, const std::array<bool, 6>& free, double lambda, Vec6* dx, double* predicted) {
  Mat6 A = ev.H;
  Vec6 g = ev.g;
  for (int i = 0; i < 6; ++i) {
    if (free[i]) {
      A(i, i) += lambda * std::clamp(ev.H(i, i), 1e-6, 1e32);
    } else {
      A.row(i).setZero();
      A.col(i).setZero();
      A(i, i) = 1.0;
      g[i] = 0.0;
    }
  }
  const Eigen::LDLT<Mat6> ldlt(A);
  *dx = -ldlt.solve(g);
  *predicted = -(g.dot(*dx) + 0.5 * dx->dot(ev.H * *dx));
  return ldlt.info() == Eigen::Success && is_finite(*dx);
}

// Levenberg-Marquardt with Ceres' defaults (initial lambda 1e-4 on the diagonal of
// J^T J clamped to [1e-6, 1e32], Nielsen's update, min relative decrease 1e-3),
// re-linearised about every accepted pose. Held parameters get a zero step.
// Stops when an accepted step, or the Gauss-Newton step predicted at the new pose
// (a 6x6 solve, no evaluation), lowers the cost by less than function_tolerance
// of it: the cheap prediction saves the evaluation of a last, useless candidate.
// On return *t, *R and *ev hold the best pose and its evaluation (with H, g).
bool levenberg_marquardt(const std::vector<LampData>& lamps, const Priors& priors, double inv_sigma,
                         const LmSettings& s, Eigen::Vector3d* t, Eigen::Matrix3d* R, Evaluation* ev,
                         int* iterations, Workspace* ws) {
  if (!evaluate(lamps, priors, inv_sigma, s.huber_k, *t, *R, true, ev, ws)) return false;
  double lambda = 1e-4, nu = 2.0;
  Evaluation cand;
  for (int it = 0; it < s.max_iterations; ++it) {
    if (ev->g.lpNorm<Eigen::Infinity>() <= 1e-10) break;  // stationary
    Vec6 dx;
    double predicted = 0.0;
    if (!lm_step(*ev, s.free, lambda, &dx, &predicted)) return false;
    if (dx.norm() <= s.parameter_tolerance * (t->norm() + s.parameter_tolerance)) break;
    ++*iterations;
    const Eigen::Vector3d t_new = *t + dx.head<3>();
    const Eigen::Matrix3d R_new = exp_so3(dx.tail<3>()) * *R;
    const bool ok = evaluate(lamps, priors, inv_sigma, s.huber_k, t_new, R_new, true, &cand, ws);
    const double actual = ok ? ev->cost - cand.cost : -1.0;
    const double rho = predicted > 0.0 ? actual / predicted : -1.0;
    if (ok && actual > 0.0 && rho > 1e-3) {
      bool converged = actual <= s.function_tolerance * ev->cost;
      *t = t_new;
      *R = R_new;
      std::swap(*ev, cand);
      lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      lambda = std::max(lambda, 1e-16);
      nu = 2.0;
      Vec6 next;
      double next_predicted = 0.0;
      if (!converged && lm_step(*ev, s.free, 0.0, &next, &next_predicted))
        converged = next_predicted <= s.function_tolerance * ev->cost;
      if (converged) break;
    } else {
      lambda *= nu;
      nu *= 2.0;
      if (lambda > 1e32) break;  // no descent left: at a minimum up to rounding
    }
  }
  return true;
}

// ---- Ceres backend: the same residuals as ceres::CostFunctions ---------------------

// R = Exp(dtheta) * R_ref for any scalar type (Jet or double).
template <typename T>
Eigen::Matrix<T, 3, 3> rotation_from(const T* dtheta, const Eigen::Matrix3d& R_ref) {
  T Rd[9];
  ceres::AngleAxisToRotationMatrix(dtheta, ceres::RowMajorAdapter3x3(Rd));
  const Eigen::Map<const Eigen::Matrix<T, 3, 3, Eigen::RowMajor>> E(Rd);
  return E * R_ref.cast<T>();
}

// The six distinct entries (Q00, Q01, Q02, Q11, Q12, Q22) of the lamp's conic in
// normalised camera coordinates, at x = (t, dtheta).
template <typename T>
Eigen::Matrix<T, 6, 1> conic_entries(const T* x, const Eigen::Matrix3d& R_ref, const LampData& lamp) {
  const Eigen::Matrix<T, 3, 3> R = rotation_from(x + 3, R_ref);
  const T a = T(lamp.center.z()) - x[2];
  const T dx = x[0] - T(lamp.center.x());
  const T dy = x[1] - T(lamp.center.y());
  Eigen::Matrix<T, 3, 3> W;
  W << a * a, T(0.0), a * dx, T(0.0), a * a, a * dy, a * dx, a * dy,
      dx * dx + dy * dy - T(lamp.radius * lamp.radius);
  const Eigen::Matrix<T, 3, 3> Q = R.transpose() * W * R;
  Eigen::Matrix<T, 6, 1> q;
  q << Q(0, 0), Q(0, 1), Q(0, 2), Q(1, 1), Q(1, 2), Q(2, 2);
  return q;
}

// Huber's loss applied per point as a residual transform: r^2 = rho(e^2), so the
// per-lamp block (whose squared norm Ceres sums) carries one robust term per point.
inline double huber_residual(double e, double k, double* dr_de) {
  const double ae = std::abs(e);
  if (ae <= k) {
    *dr_de = 1.0;
    return e;
  }
  const double r = std::sqrt(2.0 * k * ae - k * k);
  *dr_de = k / r;
  return e < 0.0 ? -r : r;
}

class LampRimCost final : public ceres::CostFunction {
 public:
  LampRimCost(const LampData* lamp, const Eigen::Matrix3d* R_ref, double inv_sigma, double huber_k)
      : lamp_(lamp), R_ref_(R_ref), inv_sigma_(inv_sigma), huber_k_(huber_k) {
    set_num_residuals(static_cast<int>(lamp->points.size()));
    mutable_parameter_block_sizes()->push_back(6);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* x = parameters[0];
    const bool want_j = jacobians != nullptr && jacobians[0] != nullptr;
    Vec6 q;
    Mat6 Jq;  // d q / d x
    if (want_j) {
      using Jet = ceres::Jet<double, 6>;
      Jet xj[6];
      for (int i = 0; i < 6; ++i) xj[i] = Jet(x[i], i);
      const Eigen::Matrix<Jet, 6, 1> qj = conic_entries(xj, *R_ref_, *lamp_);
      for (int i = 0; i < 6; ++i) {
        q[i] = qj[i].a;
        Jq.row(i) = qj[i].v.transpose();
      }
    } else {
      q = conic_entries(x, *R_ref_, *lamp_);
    }
    if (!is_finite(q)) return false;
    Vec6 q1 = Vec6::Zero(), q2 = Vec6::Zero();
    if (lamp_->moving)
      conic_motion_terms(*lamp_, Eigen::Vector3d(x[0], x[1], x[2]), rotation_from(x + 3, *R_ref_), &q1, &q2);
    const int n = num_residuals();
    for (int i = 0; i < n; ++i) {
      double e = 0.0, dist = 0.0;
      Row6 de_dq;
      const RimPoint& pt = lamp_->points[static_cast<std::size_t>(i)];
      const Vec6 qi = lamp_->moving ? Vec6(q + pt.tau * (q1 + pt.tau * q2)) : q;
      if (!point_residual(pt, qi, inv_sigma_, &e, &dist, want_j ? &de_dq : nullptr)) return false;
      double dr_de = 1.0;
      residuals[i] = huber_residual(e, huber_k_, &dr_de);
      if (want_j) Eigen::Map<Row6>(jacobians[0] + 6 * i) = (dr_de * de_dq) * Jq;
    }
    return true;
  }

 private:
  const LampData* lamp_;
  const Eigen::Matrix3d* R_ref_;
  double inv_sigma_;
  double huber_k_;
};

struct GravityPriorCost {
  const Eigen::Matrix3d* R_ref;
  Eigen::Vector3d up_cam_sensor;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    const Eigen::Matrix<T, 3, 1> v = rotation_from(x + 3, *R_ref) * up_cam_sensor.cast<T>();
    r[0] = v.x() * T(inv_sigma);
    r[1] = v.y() * T(inv_sigma);
    return true;
  }
};

struct YawPriorCost {
  const Eigen::Matrix3d* R_ref;
  Eigen::Matrix3d R_sensor;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    const Eigen::Matrix<T, 3, 3> D = rotation_from(x + 3, *R_ref) * R_sensor.transpose().cast<T>();
    using std::atan2;
    r[0] = atan2(D(1, 0) - D(0, 1), D(0, 0) + D(1, 1)) * T(inv_sigma);
    return true;
  }
};

// One Levenberg-Marquardt solve of all six parameters with Ceres (dense normal
// Cholesky), from (*t, *R); the result replaces them.
bool ceres_solve(const std::vector<LampData>& lamps, const Priors& priors, double inv_sigma, double huber_k,
                 const RefinementOptions& options, Eigen::Vector3d* t, Eigen::Matrix3d* R, int* iterations,
                 std::string* message) {
  const Eigen::Matrix3d R_ref = *R;
  double x[6] = {t->x(), t->y(), t->z(), 0.0, 0.0, 0.0};
  ceres::Problem::Options po;
  po.enable_fast_removal = false;
  po.disable_all_safety_checks = true;  // the blocks below are well formed by construction
  ceres::Problem problem(po);           // owns the cost functions
  for (const LampData& lamp : lamps) problem.AddResidualBlock(new LampRimCost(&lamp, &R_ref, inv_sigma, huber_k), nullptr, x);
  if (priors.gravity)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<GravityPriorCost, 2, 6>(new GravityPriorCost{
                                 &R_ref, priors.up_cam_sensor, priors.inv_gravity_sigma}),
                             nullptr, x);
  if (priors.yaw)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<YawPriorCost, 1, 6>(
                                 new YawPriorCost{&R_ref, priors.R_sensor, priors.inv_yaw_sigma}),
                             nullptr, x);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // 6 unknowns: J^T J is tiny
  so.max_num_iterations = options.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.function_tolerance = options.function_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.gradient_tolerance = 1e-10;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  *iterations += static_cast<int>(summary.iterations.size()) - 1;
  *message = summary.message;
  if (!summary.IsSolutionUsable() || !std::all_of(x, x + 6, [](double v) { return std::isfinite(v); })) return false;
  *t = Eigen::Vector3d(x[0], x[1], x[2]);
  *R = rotation_from(x + 3, R_ref);
  return true;
}

// ---- Input preparation ---------------------------------------------------------------

struct Prepared {
  std::vector<LampData> lamps;
  Priors priors;
  int points_used = 0;
  double mean_tau = 0.0;  // readout time of the used points, mean (s)
};

bool valid_rotation(const Eigen::Matrix3d& R) {
  return is_finite(R) && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         R.determinant() > 0.0;
}

// A moving camera's rim points (prepare, after undistortion): each point's readout
// time tau from its raw pixel's line, its ray turned into the camera at the frame's
// timestamp, b' = pi(R_rel(tau) (b, 1)) (exact for the rotation), the raw-pixel
// metric carried through that map, Mt' = Mt J^T with J = d b' / d b; the lamp
// marked moving when there is a velocity (conic_motion_terms). Points the turn puts
// behind the camera are dropped.
void move_to_frame_time(const ReadoutMotion& motion, LampData* lamp) {
  std::vector<RimPoint> kept;
  kept.reserve(lamp->points.size());
  double tau_sum = 0.0;
  for (RimPoint p : lamp->points) {
    const Eigen::Matrix3d R_rel = motion.rotation_at(p.tau);
    const Eigen::Vector3d b3 = R_rel * p.b.homogeneous();
    if (!(b3.z() > 1e-9)) continue;
    const Eigen::Vector2d b_new = b3.head<2>() / b3.z();
    Eigen::Matrix<double, 2, 3> dpi;
    dpi << 1.0, 0.0, -b_new.x(), 0.0, 1.0, -b_new.y();
    const Eigen::Matrix2d J = (dpi * R_rel.leftCols<2>()) / b3.z();
    p.b = b_new;
    p.Mt = p.Mt * J.transpose();
    tau_sum += p.tau;
    kept.push_back(p);
  }
  lamp->points = std::move(kept);
  lamp->mean_tau = lamp->points.empty() ? 0.0 : tau_sum / static_cast<double>(lamp->points.size());
  lamp->moving = !motion.velocity_mps.isZero(0.0);
  lamp->velocity = motion.velocity_mps;
}

// Validates the input and undistorts the rim points once (the per-point Jacobian
// carries the raw-pixel metric). Returns kOk or the reason with *why.
Reason prepare(const Camera& camera, const std::vector<LampObservation>& lamps, const Pose& start,
               const AttitudeMeasurement* attitude, const ReadoutMotion* motion, const RefinementOptions& options,
               Prepared* out, std::string* why) {
  if (const auto w = validate(camera)) return *why = std::string(*w), Reason::kInvalidInput;
  if (motion && !motion->valid()) return *why = "readout motion is not finite or its samples are not increasing", Reason::kInvalidInput;
  if (motion && motion->still()) motion = nullptr;  // one pose: exactly the still model
  if (!valid_rotation(start.R) || !is_finite(start.t))
    return *why = "start pose is not a finite rigid transform", Reason::kInvalidInput;
  if (!(options.rim_sigma_px > 0.0) || !is_finite(options.rim_sigma_px) || !(options.huber_px > 0.0) ||
      !(options.prior_bound_probability > 0.0) || !(options.prior_bound_probability < 1.0) || !(options.max_rms_px > 0.0) || options.max_iterations < 1 ||
      !(options.function_tolerance >= 0.0) || !(options.parameter_tolerance >= 0.0))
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
  const Eigen::Matrix2d K2 = camera.K.topLeftCorner<2, 2>();
  const Eigen::Matrix2d K2_inv_t = K2.inverse().transpose();
  out->lamps.clear();
  out->lamps.reserve(lamps.size());
  out->points_used = 0;
  for (const LampObservation& obs : lamps) {
    if (!is_finite(obs.lamp_position) || !(obs.lamp_radius > 0.0) || !is_finite(obs.lamp_radius))
      return *why = "lamp position/radius not finite or radius <= 0", Reason::kInvalidInput;
    LampData lamp;
    lamp.center = obs.lamp_position;
    lamp.radius = obs.lamp_radius;
    lamp.points.reserve(obs.rim_points_px.size());
    for (const Eigen::Vector2d& px : obs.rim_points_px) {
      if (!is_finite(px)) return *why = "rim point is NaN/Inf", Reason::kInvalidInput;
      const auto xn = undistort_to_normalized(camera, px);
      if (!xn) continue;  // outside the distortion model's invertible range
      if (!camera.has_distortion()) {
        lamp.points.push_back({*xn, K2_inv_t, readout_time_s(camera, px)});
        continue;
      }
      const Eigen::Matrix2d draw_db = K2 * distort_normalized_jacobian(camera.distortion, *xn);
      if (!(std::abs(draw_db.determinant()) > 1e-12)) continue;
      lamp.points.push_back({*xn, draw_db.inverse().transpose(), readout_time_s(camera, px)});
    }
    if (motion) move_to_frame_time(*motion, &lamp);
    if (static_cast<int>(lamp.points.size()) < options.min_rim_points_per_lamp) continue;
    out->points_used += static_cast<int>(lamp.points.size());
    for (const RimPoint& p : lamp.points) out->mean_tau += p.tau;
    out->lamps.push_back(std::move(lamp));
  }
  if (out->points_used > 0) out->mean_tau /= out->points_used;
  // One circle leaves the rotation about its vertical axis free: it needs the
  // gravity and yaw priors; otherwise two lamps.
  if (out->lamps.empty() || (out->lamps.size() < 2 && !(pr.gravity && pr.yaw)))
    return *why = "need two lamps with rim points (or one with gravity and yaw)", Reason::kNotEnoughLamps;
  return Reason::kOk;
}

// The closed-form pose of the prepared rim points: a conic fitted to each lamp's
// undistorted points (ideal pixels), then the exact gravity solver (one lamp: with
// the compass) or, without a sensor, the lamp PnP. nullopt when it has no answer.
std::optional<Pose> closed_form_start(const Camera& camera, const std::vector<LampData>& data,
                                      const AttitudeMeasurement* attitude) {
  const Eigen::Matrix3d& K = camera.K;
  std::vector<LampObservation> obs;
  obs.reserve(data.size());
  std::vector<Eigen::Vector2d> px;
  for (const LampData& lamp : data) {
    px.clear();
    for (const RimPoint& p : lamp.points) px.push_back((K * p.b.homogeneous()).hnormalized());
    const auto conic = fit_conic_direct(px);
    if (!conic) continue;
    LampObservation o;
    o.conic = *conic;
    // A moving camera's points are turned to the frame time already; its motion
    // moves the lamp by -velocity * tau (at the lamp's mean time, for the conic).
    o.lamp_position = lamp.moving ? Eigen::Vector3d(lamp.center - lamp.velocity * lamp.mean_tau) : lamp.center;
    o.lamp_radius = lamp.radius;
    obs.push_back(std::move(o));
  }
  ExactSolution s;
  if (attitude && obs.size() == 1) s = solve_one_led_compass(K, obs.front(), *attitude);
  else if (attitude && obs.size() >= 2) s = solve_multi_led_gravity(K, obs.data(), obs.size(), *attitude);
  else if (!attitude && obs.size() >= 2) s = solve_pnp_lamps(K, obs.data(), obs.size());
  else return std::nullopt;
  if (!s.ok() || !valid_rotation(s.map_from_cam.R) || !is_finite(s.map_from_cam.t)) return std::nullopt;
  return s.map_from_cam;
}

RefinementResult fail(Reason reason, std::string why, const Pose& start) {
  RefinementResult r;
  r.reason = reason;
  r.why = std::move(why);
  r.map_from_cam = start;
  return r;
}

}  // namespace

RefinementResult refine_pose(const Camera& camera, const std::vector<LampObservation>& lamps,
                             const Pose& start, const AttitudeMeasurement* attitude,
                             const RefinementOptions& options) {
  return refine_pose(camera, lamps, start, attitude, nullptr, options);
}

RefinementResult refine_pose(const Camera& camera, const std::vector<LampObservation>& lamps,
                             const Pose& start, const AttitudeMeasurement* attitude, const ReadoutMotion* motion,
                             const RefinementOptions& options) {
  // ---- Validate (no NaN in, no NaN out) ----------------------------------------
  const Pose safe_start = is_finite(start.R) && is_finite(start.t) ? start : Pose{};
  Prepared prep;
  std::string why;
  if (const Reason r = prepare(camera, lamps, start, attitude, motion, options, &prep, &why); r != Reason::kOk)
    return fail(r, why, safe_start);
  const std::vector<LampData>& data = prep.lamps;
  const Priors& priors = prep.priors;
  const double inv_sigma = 1.0 / options.rim_sigma_px;
  const double huber_k = options.huber_px / options.rim_sigma_px;

  RefinementResult result;
  result.map_from_cam = start;
  result.rim_points_used = prep.points_used;
  const auto rms_of = [&](const Evaluation& ev) { return std::sqrt(ev.sum_sq_px / std::max(1, prep.points_used)); };
  // The objective is the Huber cost plus the priors. Its value at the start is
  // what the result must not exceed.
  Evaluation start_eval;
  Workspace ws;
  ws.reserve(data);
  if (!evaluate(data, priors, inv_sigma, huber_k, start.t, start.R, false, &start_eval, nullptr)) {
    result.reason = Reason::kRejected;
    result.why = "cost undefined at the start";
    return result;
  }
  result.initial_cost = start_eval.cost;
  result.final_cost = start_eval.cost;
  result.rms_px = rms_of(start_eval);
  const auto solver_failed = [&](const std::string& message) {
    result.reason = Reason::kNotConverged;
    result.why = "solver failed: " + message;
    return false;
  };
  const auto reject = [&](std::string w) {
    result.reason = Reason::kRejected;
    result.why = std::move(w);
    return false;
  };
  Evaluation ev;
  Pose refined;
  double refined_rms = 0.0;
  // The staged solve from `from` and the acceptance test; false (result.reason/why
  // set) when it fails or the refined pose is not acceptable.
  const auto attempt = [&](const Pose& from, double from_rms_px) -> bool {

    LmSettings lm;
    lm.function_tolerance = options.function_tolerance;
    lm.parameter_tolerance = options.parameter_tolerance;
    Eigen::Vector3d t = from.t;
    Eigen::Matrix3d R = from.R;
      // Stage 1 (with a sensor): the tilt held at the sensor's, position and yaw free.
    // One circle's pose is two-fold ambiguous and nearly so for two distant lamps; a
    // 6-DoF fit started a few pixels off falls into the mirrored basin in ~10% of
    // cases, trading a few gravity sigmas for image fit on the way. With gravity
    // held the fit is well posed; stage 2 then only moves the tilt by ~sigma.
    // Only to reach the right basin, so on every k-th point: ~kCoarsePoints per lamp.
    // Skipped when the start already fits the rims to twice the stated noise (e.g. the
    // previous frame's refined pose): it is in its basin, and holding the tilt at a
    // sensor that is a few sigma off would move it out (~height * tilt of position).
    const bool start_fits = from_rms_px <= 2.0 * options.rim_sigma_px;
    if (attitude && !start_fits) {
      constexpr std::size_t kCoarsePoints = 40;
      std::vector<LampData> coarse;
      coarse.reserve(data.size());
      for (const LampData& lamp : data) {
        LampData c = lamp;
        c.points.clear();
        const std::size_t stride = std::max<std::size_t>(1, lamp.points.size() / kCoarsePoints);
        c.points.reserve(lamp.points.size() / stride + 1);
        for (std::size_t i = 0; i < lamp.points.size(); i += stride) c.points.push_back(lamp.points[i]);
        coarse.push_back(std::move(c));
      }
      R = rot_z(yaw_difference_rad(from.R, attitude->R_map_cam)) * attitude->R_map_cam;
      LmSettings held = lm;
      held.free = {{true, true, true, false, false, true}};
      held.max_iterations = 10;
      if (!levenberg_marquardt(coarse, priors, inv_sigma, held, &t, &R, &ev, &result.iterations, &ws))
        return solver_failed("tilt-held alignment failed");
    }
    // Stage 2, plain least squares over all six: a start a few pixels off (the
    // closed forms are ~1 cm off, 5-10 px) would put every point in Huber's linear
    // regime, where Gauss-Newton crawls. Stage 3 switches the robust loss on only if
    // some point is still beyond the threshold at the least-squares optimum.
    lm.max_iterations = options.max_iterations;
    std::string message;
    const auto stage = [&](double k) {
      if (options.backend == RefinementBackend::kCeres)
        return ceres_solve(data, priors, inv_sigma, k, options, &t, &R, &result.iterations, &message);
      lm.huber_k = k;
      message = "numerical failure";
      return levenberg_marquardt(data, priors, inv_sigma, lm, &t, &R, &ev, &result.iterations, &ws);
    };
    if (!stage(std::numeric_limits<double>::infinity())) return solver_failed(message);
    // The objective (Huber) with its normal equations at the stage-2 pose; the dense
    // backend's last evaluation is that already when no point is beyond k.
    if (options.backend == RefinementBackend::kCeres || ev.max_abs_e > huber_k) {
      if (!evaluate(data, priors, inv_sigma, huber_k, t, R, true, &ev, &ws)) return solver_failed("conic gradient vanishes");
    }
    if (ev.max_abs_e > huber_k) {
      if (!stage(huber_k)) return solver_failed(message);
      if (options.backend == RefinementBackend::kCeres &&
          !evaluate(data, priors, inv_sigma, huber_k, t, R, true, &ev, &ws))
        return solver_failed("conic gradient vanishes");
    }
    refined.R = R;
    refined.t = t;

    // ---- Acceptance: lower cost, geometry valid, inside the priors, a good fit ----
    if (!valid_rotation(refined.R) || !is_finite(refined.t)) return solver_failed("pose not finite");
    if (!(ev.cost <= start_eval.cost)) return reject("cost did not decrease");
    for (const LampData& lamp : data) {
      if (!(refined.to_camera(lamp.center).z() > 0.0)) return reject("refined pose puts a lamp behind the camera");
      if (!(lamp.center.z() - refined.t.z() > 0.0)) return reject("refined pose is not below the lamps");
    }
    if (attitude) {
      const double tilt = tilt_difference_rad(refined.R, attitude->R_map_cam);
      const double yaw = priors.yaw ? std::abs(yaw_difference_rad(refined.R, attitude->R_map_cam)) : 0.0;
      const double m2 = square(tilt / attitude->gravity_sigma_rad) +
                        (priors.yaw ? square(yaw / attitude->yaw_sigma_rad) : 0.0);
      const double bound2 = chi_square_quantile_upper(priors.yaw ? 3 : 2, options.prior_bound_probability);
      if (!(m2 <= bound2)) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "refined attitude is %.2f sigma from the sensor (tilt %.3f deg, yaw %.2f deg); bound %.2f sigma",
                      std::sqrt(m2), rad_to_deg(tilt), rad_to_deg(yaw), std::sqrt(bound2));
        return reject(buf);
      }
    }
    refined_rms = rms_of(ev);
    if (!(refined_rms <= options.max_rms_px))
      return reject("refined rms " + std::to_string(refined_rms) + " px exceeds max_rms_px");
    return true;
  };
  // A start pixels off the rims is outside the basin of the Sampson distance (about
  // half the lamp's image radius: from starts 5 cm off at 2 m, ~10% end in a wrong
  // minimum). So the solve also considers the closed form of the same rim points (the
  // conics fitted to the undistorted points and the exact gravity solver, or PnP
  // without a sensor): it starts from whichever of the two fits the rims better and
  // retries from the other one if that fails. The acceptance test, incl. "no worse
  // than the given start", is the same for both. ~5 us (a conic fit per lamp, the
  // closed form, one evaluation).
  Pose first = start, second = start;
  double first_rms = result.rms_px, second_rms = result.rms_px;
  bool have_second = false;
  if (const auto closed = options.closed_form_start ? closed_form_start(camera, data, attitude) : std::nullopt) {
    Evaluation closed_eval;
    if (evaluate(data, priors, inv_sigma, huber_k, closed->t, closed->R, false, &closed_eval, nullptr)) {
      have_second = true;
      second = *closed;
      second_rms = rms_of(closed_eval);
      if (closed_eval.cost < start_eval.cost) {
        std::swap(first, second);
        std::swap(first_rms, second_rms);
      }
    }
  }
  const bool first_is_start = first.t == start.t && first.R == start.R;
  bool accepted = attempt(first, first_rms);
  if (accepted && !first_is_start) result.why = "started from the closed form of the rims (it fits them better)";
  if (!accepted && have_second) {
    const std::string first_why = result.why;
    const char* first_name = first_is_start ? "the given start" : "the closed form of the rims";
    const char* second_name = first_is_start ? "the closed form of the rims" : "the given start";
    accepted = attempt(second, second_rms);
    if (accepted) result.why = std::string("from ") + second_name + " (from " + first_name + ": " + first_why + ")";
    else result.why = std::string("from ") + first_name + ": " + first_why + "; from " + second_name + ": " + result.why;
  }
  if (!accepted) return result;

  result.reason = Reason::kOk;
  result.map_from_cam = refined;
  result.final_cost = ev.cost;
  result.rms_px = refined_rms;

  // ---- Covariance: the inverse Gauss-Newton matrix of the whitened residuals at
  // the solution (IRLS weights of the robust loss; all 1 without stray points),
  // rotation perturbation on the left of the refined rotation.
  if (options.estimate_covariance) {
    const Eigen::SelfAdjointEigenSolver<Mat6> es(ev.H);
    const auto& l = es.eigenvalues();
    if (es.info() == Eigen::Success && l.minCoeff() > 1e-12 * l.maxCoeff() && l.minCoeff() > 0.0) {
      Mat6 cov = es.eigenvectors() * l.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
      cov = 0.5 * (cov + cov.transpose());
      // The velocity's uncertainty: an error dv makes the points look as seen from
      // t + dv tau_i, which the fit absorbs as dt ~ dv * mean(tau) (first order).
      if (motion && !motion->still()) cov.topLeftCorner<3, 3>() += square(prep.mean_tau) * motion->velocity_covariance;
      if (is_finite(cov)) {
        result.covariance = cov;
        result.has_covariance = true;
      }
    }
  }
  return result;
}

bool refinement_residuals(const Camera& camera, const std::vector<LampObservation>& lamps, const Pose& pose,
                          const AttitudeMeasurement* attitude, const RefinementOptions& options,
                          Eigen::VectorXd* residuals, Eigen::Matrix<double, Eigen::Dynamic, 6>* jacobian) {
  return refinement_residuals(camera, lamps, pose, attitude, nullptr, options, residuals, jacobian);
}

bool refinement_residuals(const Camera& camera, const std::vector<LampObservation>& lamps, const Pose& pose,
                          const AttitudeMeasurement* attitude, const ReadoutMotion* motion,
                          const RefinementOptions& options, Eigen::VectorXd* residuals,
                          Eigen::Matrix<double, Eigen::Dynamic, 6>* jacobian) {
  Prepared prep;
  std::string why;
  if (!residuals || prepare(camera, lamps, pose, attitude, motion, options, &prep, &why) != Reason::kOk) return false;
  const Priors& pr = prep.priors;
  const int rows = prep.points_used + (pr.gravity ? 2 : 0) + (pr.yaw ? 1 : 0);
  residuals->resize(rows);
  if (jacobian) jacobian->resize(rows, 6);
  const double inv_sigma = 1.0 / options.rim_sigma_px;
  int row = 0;
  for (const LampData& lamp : prep.lamps) {
    Vec6 q, q1, q2;
    Mat6 Jq;
    conic_and_jacobian(lamp, pose.t, pose.R, &q, jacobian ? &Jq : nullptr);
    if (lamp.moving) conic_motion_terms(lamp, pose.t, pose.R, &q1, &q2);
    for (const RimPoint& p : lamp.points) {
      double e = 0.0, d = 0.0;
      Row6 de_dq;
      const Vec6 qi = lamp.moving ? Vec6(q + p.tau * (q1 + p.tau * q2)) : q;
      if (!point_residual(p, qi, inv_sigma, &e, &d, jacobian ? &de_dq : nullptr)) return false;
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
