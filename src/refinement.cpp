// Pose refinement over the lamps' rim points (docs/refinement.md), two backends
// minimising the same objective: a hand-written Levenberg-Marquardt on the 6x6
// normal equations (kDense, default; always built, no Ceres: the centre-only lamps'
// Jacobian comes from Dual, src/dual.hpp) and Ceres (kCeres, the reference; compiled
// in when Ceres is found, VLCLOC_HAVE_CERES, else it answers Reason::kUnavailable).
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
//
// Parts: the model (src/refinement_model.hpp), the input and the closed-form start
// (src/refinement_prepare.cpp), the Ceres backend (src/refinement_ceres.cpp); here the
// dense backend and refine_pose.
#include <vlcloc/refinement.hpp>

#include "column_dots.hpp"
#include "refinement_model.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <utility>

namespace vlcloc {

bool refinement_backend_available(RefinementBackend backend) noexcept {
#ifdef VLCLOC_HAVE_CERES
  constexpr bool kWithCeres = true;
#else
  constexpr bool kWithCeres = false;
#endif
  return backend == RefinementBackend::kDense || (backend == RefinementBackend::kCeres && kWithCeres);
}

// The model, the input and the Ceres backend: src/refinement_model.hpp.
using namespace refinement_detail;

namespace {

// ---- The objective and its Gauss-Newton normal equations (dense backend) --------

// Parameters x = (dt, dtheta, dv): the pose update and, when the velocity is fitted
// (VelocityPrior::fit), the velocity's. N = 9 then; otherwise N = 6, the pose alone: the
// velocity's rows would be zero, and a 6x6 system is ~10% of a still refinement's time
// cheaper to clear, swap and factor than a 9x9 one with three rows held (same numbers:
// the held rows add exact zeros).
using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

template <int N>
struct EvaluationN {
  static_assert(N == 6 || N == 9, "the pose, or the pose and the velocity");
  double cost = 0.0;       // 0.5 * (sum rho(e) + priors^2)
  double sum_sq_px = 0.0;  // sum of squared point distances, raw pixels (no robust loss)
  double max_abs_e = 0.0;  // largest whitened point distance
  Eigen::Matrix<double, N, N> H = Eigen::Matrix<double, N, N>::Zero();  // sum w J^T J (IRLS weights), priors included
  Eigen::Matrix<double, N, 1> g = Eigen::Matrix<double, N, 1>::Zero();  // sum w J^T e
};
// What refine_pose keeps of a solve (the covariance reads H): the 9-parameter form.
using Evaluation = EvaluationN<9>;

// A pose-only evaluation as the 9-parameter form (the velocity's rows zero).
void widen(const EvaluationN<6>& e, Evaluation* out) {
  out->cost = e.cost;
  out->sum_sq_px = e.sum_sq_px;
  out->max_abs_e = e.max_abs_e;
  out->H.setZero();
  out->H.topLeftCorner<6, 6>() = e.H;
  out->g.setZero();
  out->g.head<6>() = e.g;
}

// Per-lamp rows sqrt(w) de/dq and sqrt(w) e, so that Hq = B^T B is one small GEMM
// (3x faster than 200 rank-1 updates); a moving lamp's (tau r, tau^2 r), so that its
// gradient moments sum tau^k w e de/dq = B^T (tau^k r) are one more. Sized once per
// refine_pose call.
struct Workspace {
  Eigen::Matrix<double, Eigen::Dynamic, 6> B;
  Eigen::VectorXd r;
  // A moving lamp's rows (sqrt(w) de/dq, r, tau r, tau^2 r): Hq and its three gradient
  // moments are then products of A's columns (add_moving_lamp).
  Eigen::Matrix<double, Eigen::Dynamic, 9> A;
  RimScratch rim;  // one lamp's point residuals in passes (rim_residuals)
  void reserve(const std::vector<LampData>& lamps) {
    std::size_t n = 0, n_moving = 0;
    for (const LampData& l : lamps) {
      n = std::max(n, l.points.size());
      if (l.moving) n_moving = std::max(n_moving, l.points.size());
    }
    B.resize(static_cast<Eigen::Index>(n), 6);
    r.resize(static_cast<Eigen::Index>(n));
    A.resize(static_cast<Eigen::Index>(n_moving), 9);
    rim.resize(n);
  }
};

// One lamp's point residuals (rim_residuals) with the robust loss: `use(i, e, w, de_dq)`
// gets each point's whitened distance, IRLS weight and derivative. The sums in the order
// of one loop over point_residual; false when a point's conic gradient vanishes.
template <bool Normal, typename ConicAt, typename Use>
bool point_loop(const LampData& lamp, ConicAt conic_at, double inv_sigma, double huber_k, double* rho_sum_io,
                double* sum_sq_px_io, double* max_abs_e_io, Workspace* ws, Use use) {
  double rho_sum = *rho_sum_io, sum_sq_px = *sum_sq_px_io, max_abs_e = *max_abs_e_io;
  const bool ok = rim_residuals<Normal>(lamp.points, conic_at, inv_sigma, &ws->rim,
                                        [&](std::size_t i, double e, double d, const Row6& de_dq) {
                                          double w = 1.0;
                                          rho_sum += huber_rho(e, huber_k, &w);
                                          sum_sq_px += d * d;
                                          max_abs_e = std::max(max_abs_e, std::abs(e));
                                          if constexpr (Normal) use(static_cast<Eigen::Index>(i), e, w, de_dq);
                                        });
  if (!ok) return false;
  *rho_sum_io = rho_sum;
  *sum_sq_px_io = sum_sq_px;
  *max_abs_e_io = max_abs_e;
  return true;
}

// A fitted velocity's share of one lamp's normal equations. Point i's conic is
// q + tau_i q1 + tau_i^2 q2 with q1 = (dq/dt) v, so de_i/dv = de_i/dq (tau_i dq/dt +
// tau_i^2 dq2/dv) exactly: the gradient uses that (sum tau_i w b_i e_i and sum tau_i^2
// w b_i e_i, gt and gtt: add_moving_lamp), the normal matrix takes the mean tau of
// the point's time group (LampData::split_tau_s; Hq, Jm: the group's) for every point of
// the group (add_velocity_normal; the neglected spread only slows the steps, the optimum
// is the gradient's).
void add_velocity_normal(const Mat6& Jq, const Eigen::Matrix<double, 6, 3>& J2, double tau, const Mat6& Jm,
                         const Mat6& Hq, EvaluationN<9>* ev) {
  const Eigen::Matrix<double, 6, 3> Jv = tau * Jq.leftCols<3>() + (tau * tau) * J2;
  const Eigen::Matrix<double, 6, 3> HJv = Hq * Jv;
  const Eigen::Matrix<double, 6, 3> C = Jm.transpose() * HJv;
  ev->H.block<6, 3>(0, 6) += C;
  ev->H.block<3, 6>(6, 0) += C.transpose();
  ev->H.block<3, 3>(6, 6).noalias() += Jv.transpose() * HJv;
}

// A moving lamp's share of the objective (evaluate): each point's conic at its own time,
// q + tau (q1 + tau q2); with Normal, its normal equations. The running sums as in
// add_still_lamp. False when a point's conic gradient vanishes.
template <int N, bool Normal>
bool add_moving_lamp(const LampData& lamp, const VelocityPrior& vel, double inv_sigma, double huber_k,
                     const Eigen::Vector3d& t, const Eigen::Matrix3d& R, const Eigen::Vector3d& v, double* rho_sum_io,
                     EvaluationN<N>* ev, Workspace* ws) {
  Vec6 q;
  Mat6 Jq;
  MotionTerms m;
  conic_and_jacobian(lamp, t, R, &q, Normal ? &Jq : nullptr);
  motion_terms(lamp, t, R, v, Normal, &m);
  const Eigen::Index n = static_cast<Eigen::Index>(lamp.points.size());
  const auto conic_at = [&](const LinePoint& pt) -> Vec6 { return q + pt.tau_s * (m.q1 + pt.tau_s * m.q2); };
  // A's rows by time group: the first group's from the top, the second's from the bottom.
  Eigen::Index first = 0, second = n;
  const auto use = [&](Eigen::Index i, double e, double w, const Row6& de_dq) {
    const double tau = lamp.points[static_cast<std::size_t>(i)].tau_s;
    const double sw = w == 1.0 ? 1.0 : std::sqrt(w), r = sw * e;
    const Eigen::Index row = tau < lamp.split_tau_s ? first++ : --second;
    ws->A.row(row).head<6>() = sw * de_dq;
    ws->A(row, 6) = r;
    ws->A(row, 7) = tau * r;
    ws->A(row, 8) = (tau * tau) * r;
  };
  if (!point_loop<Normal>(lamp, conic_at, inv_sigma, huber_k, rho_sum_io, &ev->sum_sq_px, &ev->max_abs_e, ws, use))
    return false;
  if (!Normal) return true;
  // The gradient moments and each group's Hq (upper triangle) as dot products of A's
  // columns, several at once (src/column_dots.hpp: Eigen's sums, ~2x faster than one at a time).
  const double* col[9];
  for (int j = 0; j < 9; ++j) col[j] = ws->A.data() + j * ws->A.outerStride();
  Eigen::Matrix<double, 6, 3> G;
  detail::cross_dots6x3(col, col + 6, n, &G);
  const Vec6 gq = G.col(0), gt = G.col(1), gtt = G.col(2);
  ev->g.template head<6>().noalias() += Jq.transpose() * gq + m.J1.transpose() * gt + m.J2.transpose() * gtt;
  Eigen::Matrix<double, 6, 3> J2v = Eigen::Matrix<double, 6, 3>::Zero();
  if constexpr (N == 9) {
    if (vel.fit) {
      J2v = conic_motion_velocity_jacobian(R, v);
      ev->g.template tail<3>().noalias() += Jq.leftCols<3>().transpose() * gt + J2v.transpose() * gtt;
    }
  }
  // The normal matrix per time group: its rows' Hq, the motion Jacobian at its mean time.
  for (int grp = 0; grp < 2; ++grp) {
    const Eigen::Index begin = grp == 0 ? 0 : first, rows = grp == 0 ? first : n - first;
    Mat6 Hq;
    detail::gram6(col, begin, rows, &Hq);
    const double tau = lamp.group_tau_s[grp];
    const Mat6 Jm = Jq + tau * m.J1 + (tau * tau) * m.J2;
    ev->H.template topLeftCorner<6, 6>().noalias() += Jm.transpose() * Hq * Jm;
    if constexpr (N == 9) {
      if (vel.fit) add_velocity_normal(Jq, J2v, tau, Jm, Hq, ev);
    }
  }
  return true;
}

// A still lamp's share of the objective (evaluate): its conic at (t, R) for every point;
// with Normal, its normal equations. The running sums are kept in locals across the
// loop (in the order evaluate adds them) and written back once; false when a point's
// conic gradient vanishes.
template <int N, bool Normal>
bool add_still_lamp(const LampData& lamp, double inv_sigma, double huber_k, const Eigen::Vector3d& t,
                    const Eigen::Matrix3d& R, double* rho_sum_io, EvaluationN<N>* ev, Workspace* ws) {
  Vec6 q;
  Mat6 Jq;
  conic_and_jacobian(lamp, t, R, &q, Normal ? &Jq : nullptr);
  const Eigen::Index n = static_cast<Eigen::Index>(lamp.points.size());
  const auto conic_at = [&](const LinePoint&) -> const Vec6& { return q; };
  const auto use = [&](Eigen::Index i, double e, double w, const Row6& de_dq) {
    const double sw = w == 1.0 ? 1.0 : std::sqrt(w);
    ws->B.row(i) = sw * de_dq;
    ws->r[i] = sw * e;
  };
  if (!point_loop<Normal>(lamp, conic_at, inv_sigma, huber_k, rho_sum_io, &ev->sum_sq_px, &ev->max_abs_e, ws, use))
    return false;
  if constexpr (Normal) {
    const Mat6 Hq = ws->B.topRows(n).transpose() * ws->B.topRows(n);
    const Vec6 gq = ws->B.topRows(n).transpose() * ws->r.head(n);
    ev->H.template topLeftCorner<6, 6>().noalias() += Jq.transpose() * Hq * Jq;
    ev->g.template head<6>().noalias() += Jq.transpose() * gq;
  }
  return true;
}

// huber_k: threshold on the whitened distance (infinity: plain least squares).
// With normal == false only the cost terms are computed (ws still holds the points'
// scratch, rim_residuals).
// v: the velocity (used when vel.fit; otherwise each lamp's own). N = 6 only when the
// velocity is not fitted.
template <int N>
bool evaluate(const std::vector<LampData>& lamps, const Priors& priors, const VelocityPrior& vel, double inv_sigma,
              double huber_k, const Eigen::Vector3d& t, const Eigen::Matrix3d& R, const Eigen::Vector3d& v, bool normal,
              EvaluationN<N>* out, Workspace* ws) {
  EvaluationN<N>& ev = *out;
  ev.cost = ev.sum_sq_px = ev.max_abs_e = 0.0;
  ev.H.setZero();
  ev.g.setZero();
  double rho_sum = 0.0;
  for (const LampData& lamp : lamps) {
    const Eigen::Vector3d& lv = vel.fit ? v : lamp.velocity;
    if (lamp.centre) {
      Eigen::Vector2d r;
      Eigen::Matrix<double, 2, 6> J;
      double d = 0.0;
      if (!centre_residual(lamp, t, R, lv, &r, normal ? &J : nullptr, &d)) return false;
      rho_sum += r.squaredNorm();
      ev.sum_sq_px += d * d;
      if (normal) {
        Eigen::Matrix<double, 2, N> JN = Eigen::Matrix<double, 2, N>::Zero();
        JN.template leftCols<6>() = J;
        if constexpr (N == 9) {
          if (vel.fit) JN.template rightCols<3>() = lamp.centre->tau_s * J.leftCols<3>();  // d px/d v = tau d px/d t
        }
        ev.H.noalias() += JN.transpose() * JN;
        ev.g.noalias() += JN.transpose() * r;
      }
      continue;
    }
    if (lamp.moving) {
      const bool ok = normal ? add_moving_lamp<N, true>(lamp, vel, inv_sigma, huber_k, t, R, lv, &rho_sum, &ev, ws)
                             : add_moving_lamp<N, false>(lamp, vel, inv_sigma, huber_k, t, R, lv, &rho_sum, &ev, ws);
      if (!ok) return false;
      continue;
    }
    const bool ok = normal ? add_still_lamp<N, true>(lamp, inv_sigma, huber_k, t, R, &rho_sum, &ev, ws)
                           : add_still_lamp<N, false>(lamp, inv_sigma, huber_k, t, R, &rho_sum, &ev, ws);
    if (!ok) return false;
  }
  double prior_sq = 0.0;
  if (priors.gravity) {
    Eigen::Vector2d r;
    Eigen::Matrix<double, 2, 6> J;
    gravity_residual(priors, R, &r, normal ? &J : nullptr);
    prior_sq += r.squaredNorm();
    if (normal)
      ev.H.template topLeftCorner<6, 6>().noalias() += J.transpose() * J,
          ev.g.template head<6>().noalias() += J.transpose() * r;
  }
  if (priors.yaw) {
    double r = 0.0;
    Row6 J;
    yaw_residual(priors, R, &r, normal ? &J : nullptr);
    prior_sq += r * r;
    if (normal)
      ev.H.template topLeftCorner<6, 6>().noalias() += J.transpose() * J,
          ev.g.template head<6>().noalias() += J.transpose() * r;
  }
  if constexpr (N == 9) {
    if (vel.fit) {  // 0.5 dv^T Sigma^-1 dv, dv = v - prior
      const Eigen::Vector3d dv = v - vel.prior_mps;
      const Eigen::Vector3d Idv = vel.information * dv;
      prior_sq += dv.dot(Idv);
      if (normal) ev.H.template bottomRightCorner<3, 3>() += vel.information, ev.g.template tail<3>() += Idv;
    }
  }
  ev.cost = 0.5 * (rho_sum + prior_sq);
  return std::isfinite(ev.cost) && (!normal || (is_finite(ev.H) && is_finite(ev.g)));
}

// The state the dense solver moves: the pose and the velocity (when fitted).
struct State {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

struct LmSettings {
  double huber_k = std::numeric_limits<double>::infinity();
  std::array<bool, 9> free{{true, true, true, true, true, true, false, false, false}};
  int max_iterations = 20;
  double function_tolerance = 1e-6, parameter_tolerance = 1e-7;
};

// The damped step (H + lambda diag(H)) dx = -g, held parameters zero, and the
// decrease of the cost it predicts, -(g.dx + 0.5 dx^T H dx). False if not finite.
template <int N>
bool lm_step(const EvaluationN<N>& ev, const std::array<bool, 9>& free, double lambda, Eigen::Matrix<double, N, 1>* dx,
             double* predicted) {
  Eigen::Matrix<double, N, N> A = ev.H;
  Eigen::Matrix<double, N, 1> g = ev.g;
  for (int i = 0; i < N; ++i) {
    if (free[i]) {
      A(i, i) += lambda * std::clamp(ev.H(i, i), 1e-6, 1e32);
    } else {
      A.row(i).setZero();
      A.col(i).setZero();
      A(i, i) = 1.0;
      g[i] = 0.0;
    }
  }
  const Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(A);
  *dx = -ldlt.solve(g);
  *predicted = -(g.dot(*dx) + 0.5 * dx->dot(ev.H * *dx));
  return ldlt.info() == Eigen::Success && is_finite(*dx);
}

// Levenberg-Marquardt with Ceres' defaults (initial lambda 1e-4 on the diagonal of
// J^T J clamped to [1e-6, 1e32], Nielsen's update, min relative decrease 1e-3),
// re-linearised about every accepted pose. Held parameters get a zero step.
// Stops when an accepted step, or the Gauss-Newton step predicted at the new pose
// (an N x N solve, no evaluation), lowers the cost by less than function_tolerance
// of it: the cheap prediction saves the evaluation of a last, useless candidate.
// On return *x and *ev hold the best state and its evaluation (with H, g).
template <int N>
bool lm_solve(const std::vector<LampData>& lamps, const Priors& priors, const VelocityPrior& vel, double inv_sigma,
              const LmSettings& s, State* x, EvaluationN<N>* ev, int* iterations, Workspace* ws) {
  using VecN = Eigen::Matrix<double, N, 1>;
  if (!evaluate<N>(lamps, priors, vel, inv_sigma, s.huber_k, x->t, x->R, x->v, true, ev, ws)) return false;
  double lambda = 1e-4, nu = 2.0;
  EvaluationN<N> cand;
  for (int it = 0; it < s.max_iterations; ++it) {
    if (ev->g.template lpNorm<Eigen::Infinity>() <= 1e-10) break;  // stationary
    VecN dx;
    double predicted = 0.0;
    if (!lm_step<N>(*ev, s.free, lambda, &dx, &predicted)) return false;
    if (dx.norm() <= s.parameter_tolerance * (x->t.norm() + s.parameter_tolerance)) break;
    ++*iterations;
    State next{x->t + dx.template head<3>(), exp_so3(dx.template segment<3>(3)) * x->R, x->v};
    if constexpr (N == 9) next.v += dx.template tail<3>();
    const bool ok = evaluate<N>(lamps, priors, vel, inv_sigma, s.huber_k, next.t, next.R, next.v, true, &cand, ws);
    const double actual = ok ? ev->cost - cand.cost : -1.0;
    const double rho = predicted > 0.0 ? actual / predicted : -1.0;
    if (ok && actual > 0.0 && rho > 1e-3) {
      bool converged = actual <= s.function_tolerance * ev->cost;
      *x = next;
      std::swap(*ev, cand);
      lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      lambda = std::max(lambda, 1e-16);
      nu = 2.0;
      VecN step;
      double next_predicted = 0.0;
      if (!converged && lm_step<N>(*ev, s.free, 0.0, &step, &next_predicted))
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

// The solve in the velocity's dimension: 9 parameters when it is fitted, else the pose's 6.
bool levenberg_marquardt(const std::vector<LampData>& lamps, const Priors& priors, const VelocityPrior& vel,
                         double inv_sigma, const LmSettings& s, State* x, Evaluation* ev, int* iterations,
                         Workspace* ws) {
  if (vel.fit) return lm_solve<9>(lamps, priors, vel, inv_sigma, s, x, ev, iterations, ws);
  EvaluationN<6> e;
  const bool ok = lm_solve<6>(lamps, priors, vel, inv_sigma, s, x, &e, iterations, ws);
  widen(e, ev);
  return ok;
}

// evaluate() in the velocity's dimension, into the 9-parameter form.
bool evaluate_any(const std::vector<LampData>& lamps, const Priors& priors, const VelocityPrior& vel, double inv_sigma,
                  double huber_k, const State& x, bool normal, Evaluation* out, Workspace* ws) {
  if (vel.fit) return evaluate<9>(lamps, priors, vel, inv_sigma, huber_k, x.t, x.R, x.v, normal, out, ws);
  EvaluationN<6> e;
  const bool ok = evaluate<6>(lamps, priors, vel, inv_sigma, huber_k, x.t, x.R, x.v, normal, &e, ws);
  widen(e, out);
  return ok;
}

// The covariance: the inverse Gauss-Newton matrix of the whitened residuals at the
// solution (IRLS weights of the robust loss; all 1 without stray points), rotation
// perturbation on the left of the refined rotation. A fitted velocity: the pose's
// marginal and the velocity's block of the 9x9 inverse. A given one (r->velocity_covariance):
// an error dv makes the points look as seen from t + dv tau_i, which the fit absorbs as
// dt ~ dv * mean(tau) (first order), added to the position.
void set_covariance(const Mat9& H, bool velocity_fitted, double mean_tau_s, RefinementResult* r) {
  const int n = velocity_fitted ? 9 : 6;
  const Eigen::MatrixXd A = H.topLeftCorner(n, n);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
  if (es.info() != Eigen::Success) return;
  const auto& l = es.eigenvalues();
  if (!(l.minCoeff() > 1e-12 * l.maxCoeff() && l.minCoeff() > 0.0)) return;
  Eigen::MatrixXd cov = es.eigenvectors() * l.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  cov = 0.5 * (cov + cov.transpose());
  if (!is_finite(cov)) return;
  r->covariance = cov.topLeftCorner<6, 6>();
  if (velocity_fitted)
    r->velocity_covariance = cov.bottomRightCorner<3, 3>();
  else
    r->covariance.topLeftCorner<3, 3>() += square(mean_tau_s) * r->velocity_covariance;
  r->has_covariance = true;
}

RefinementResult fail(Reason reason, std::string why, const Pose& start) {
  RefinementResult r;
  r.reason = reason;
  r.why = std::move(why);
  r.map_from_cam = start;
  return r;
}

// One refine_pose call: the prepared data, the objective's settings, and the
// working state of a solve, tried from up to two starts.
struct RefineRun {
  RefineRun(const Prepared& p, const AttitudeMeasurement* a, const RefinementOptions& o, RefinementResult& r)
      : prep(p), attitude(a), options(o), result(r) {}
  const Prepared& prep;
  const AttitudeMeasurement* attitude;
  const RefinementOptions& options;
  RefinementResult& result;
  double inv_sigma = 0.0, huber_k = 0.0;
  Eigen::Vector3d v0 = Eigen::Vector3d::Zero();  // the velocity's start (its prior when fitted)
  Evaluation start_eval;
  Workspace ws;
  Evaluation ev;
  Pose refined;
  Eigen::Vector3d refined_v = Eigen::Vector3d::Zero();
  double refined_rms = 0.0;

  double rms_of(const Evaluation& e) const {
    return std::sqrt(e.sum_sq_px / std::max(1, prep.points_used + prep.centres_used));
  }
  bool solver_failed(const std::string& message) {
    result.reason = Reason::kNotConverged;
    result.why = "solver failed: " + message;
    return false;
  }
  bool reject(std::string w) {
    result.reason = Reason::kRejected;
    result.why = std::move(w);
    return false;
  }
  bool evaluate_at(const State& x, bool normal_equations) {
    return evaluate_any(prep.lamps, prep.priors, prep.velocity, inv_sigma, huber_k, x, normal_equations, &ev, &ws);
  }

  // Stage 1 (with a sensor): the tilt held at the sensor's, position and yaw free.
  // One circle's pose is two-fold ambiguous and nearly so for two distant lamps; a
  // 6-DoF fit started a few pixels off falls into the mirrored basin in ~10% of
  // cases, trading a few gravity sigmas for image fit on the way. With gravity
  // held the fit is well posed; stage 2 then only moves the tilt by ~sigma.
  // Only to reach the right basin, so on every k-th point: ~kCoarsePoints per lamp.
  bool align_tilt_held(const Pose& from, const LmSettings& lm, State* x) {
    constexpr std::size_t kCoarsePoints = 40;
    std::vector<LampData> coarse;
    coarse.reserve(prep.lamps.size());
    for (const LampData& lamp : prep.lamps) {
      LampData c = lamp;  // a centre-only lamp keeps its centre
      c.points.clear();
      const std::size_t stride = std::max<std::size_t>(1, lamp.points.size() / kCoarsePoints);
      c.points.reserve(lamp.points.size() / stride + 1);
      for (std::size_t i = 0; i < lamp.points.size(); i += stride) c.points.push_back(lamp.points[i]);
      coarse.push_back(std::move(c));
    }
    x->R = rot_z(yaw_difference_rad(from.R, attitude->R_map_cam)) * attitude->R_map_cam;
    LmSettings held = lm;
    held.free = {{true, true, true, false, false, true, false, false, false}};  // velocity held too
    held.max_iterations = 10;
    if (!levenberg_marquardt(coarse, prep.priors, prep.velocity, inv_sigma, held, x, &ev, &result.iterations, &ws))
      return solver_failed("tilt-held alignment failed");
    return true;
  }

  // Stage 2, plain least squares over all six: a start a few pixels off (the closed
  // forms are ~1 cm off, 5-10 px) would put every point in Huber's linear regime,
  // where Gauss-Newton crawls. Stage 3 switches the robust loss on only if some point
  // is still beyond the threshold at the least-squares optimum.
  bool solve(LmSettings lm, State* x) {
    lm.max_iterations = options.max_iterations;
    for (int i = 6; i < 9; ++i) lm.free[static_cast<std::size_t>(i)] = prep.velocity.fit;
    std::string message;
    const auto stage = [&](double k) {
#ifdef VLCLOC_HAVE_CERES
      if (options.backend == RefinementBackend::kCeres)
        return ceres_solve(prep.lamps, prep.priors, inv_sigma, k, options, &x->t, &x->R, &result.iterations, &message);
#endif
      lm.huber_k = k;
      message = "numerical failure";
      return levenberg_marquardt(prep.lamps, prep.priors, prep.velocity, inv_sigma, lm, x, &ev, &result.iterations,
                                 &ws);
    };
    if (!stage(std::numeric_limits<double>::infinity())) return solver_failed(message);
    // The objective (Huber) with its normal equations at the stage-2 pose; the dense
    // backend's last evaluation is that already when no point is beyond k.
    if (options.backend == RefinementBackend::kCeres || ev.max_abs_e > huber_k) {
      if (!evaluate_at(*x, true)) return solver_failed("conic gradient vanishes");
    }
    if (ev.max_abs_e > huber_k) {
      if (!stage(huber_k)) return solver_failed(message);
      if (options.backend == RefinementBackend::kCeres && !evaluate_at(*x, true))
        return solver_failed("conic gradient vanishes");
    }
    return true;
  }

  // Acceptance: lower cost, geometry valid, inside the priors, a good fit.
  bool accept() {
    if (!valid_rotation(refined.R) || !is_finite(refined.t) || !is_finite(refined_v))
      return solver_failed("pose not finite");
    if (!(ev.cost <= start_eval.cost)) return reject("cost did not decrease");
    for (const LampData& lamp : prep.lamps) {
      if (!(refined.to_camera(lamp.center).z() > 0.0)) return reject("refined pose puts a lamp behind the camera");
      if (!(lamp.center.z() - refined.t.z() > 0.0)) return reject("refined pose is not below the lamps");
    }
    if (attitude) {
      const bool yaw_prior = prep.priors.yaw;
      const double tilt = tilt_difference_rad(refined.R, attitude->R_map_cam);
      const double yaw = yaw_prior ? std::abs(yaw_difference_rad(refined.R, attitude->R_map_cam)) : 0.0;
      const double m2 =
          square(tilt / attitude->gravity_sigma_rad) + (yaw_prior ? square(yaw / attitude->yaw_sigma_rad) : 0.0);
      const double bound2 = chi_square_quantile_upper(yaw_prior ? 3 : 2, options.prior_bound_probability);
      if (!(m2 <= bound2)) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "refined attitude is %.2f sigma from the sensor (tilt %.3f deg, yaw %.2f deg); bound %.2f sigma",
                      std::sqrt(m2), rad_to_deg(tilt), rad_to_deg(yaw), std::sqrt(bound2));
        return reject(buf);
      }
    }
    refined_rms = rms_of(ev);
    if (!(refined_rms <= options.max_rms_px))
      return reject("refined rms " + std::to_string(refined_rms) + " px exceeds max_rms_px");
    return true;
  }

  // The staged solve from `from` and the acceptance test; false (result.reason/why
  // set) when it fails or the refined pose is not acceptable.
  bool attempt(const Pose& from, double from_rms_px) {
    LmSettings lm;
    lm.function_tolerance = options.function_tolerance;
    lm.parameter_tolerance = options.parameter_tolerance;
    State x{from.t, from.R, v0};
    // Stage 1 is skipped when the start already fits the rims to twice the stated
    // noise (e.g. the previous frame's refined pose): it is in its basin, and holding
    // the tilt at a sensor that is a few sigma off would move it out (~height * tilt
    // of position).
    const bool start_fits = from_rms_px <= 2.0 * options.rim_sigma_px;
    if (attitude && !start_fits && !align_tilt_held(from, lm, &x)) return false;
    if (!solve(lm, &x)) return false;
    refined.R = x.R;
    refined.t = x.t;
    refined_v = x.v;
    return accept();
  }
};

}  // namespace

RefinementResult refine_pose(const Camera& camera, const std::vector<LampObservation>& lamps, const Pose& start,
                             const AttitudeMeasurement* attitude, const RefinementOptions& options) {
  return refine_pose(camera, lamps, start, attitude, nullptr, options);
}

RefinementResult refine_pose(const Camera& camera, const std::vector<LampObservation>& lamps, const Pose& start,
                             const AttitudeMeasurement* attitude, const ReadoutMotion* motion,
                             const RefinementOptions& options) {
  // ---- Validate (no NaN in, no NaN out) ----------------------------------------
  const Pose safe_start = is_finite(start.R) && is_finite(start.t) ? start : Pose{};
  if (!refinement_backend_available(options.backend))
    return fail(Reason::kUnavailable,
                "the Ceres backend is not built in (vlcloc was built without Ceres: VLCLOC_WITH_CERES=OFF or Ceres "
                "not found); RefinementBackend::kDense needs no Ceres",
                safe_start);
  Prepared prep;
  std::string why;
  if (const Reason r = prepare(camera, lamps, start, attitude, motion, options, &prep, &why); r != Reason::kOk)
    return fail(r, why, safe_start);

  RefinementResult result;
  result.map_from_cam = start;
  result.rim_points_used = prep.points_used;
  result.centres_used = prep.centres_used;
  RefineRun run(prep, attitude, options, result);
  run.inv_sigma = 1.0 / options.rim_sigma_px;
  run.huber_k = options.huber_px / options.rim_sigma_px;
  const VelocityPrior& vel = prep.velocity;
  run.v0 = vel.fit ? vel.prior_mps : Eigen::Vector3d::Zero();
  run.refined_v = run.v0;
  run.ws.reserve(prep.lamps);
  // The objective is the Huber cost plus the priors. Its value at the start is
  // what the result must not exceed.
  if (!evaluate_any(prep.lamps, prep.priors, vel, run.inv_sigma, run.huber_k, State{start.t, start.R, run.v0}, false,
                    &run.start_eval, &run.ws)) {
    result.reason = Reason::kRejected;
    result.why = "cost undefined at the start";
    return result;
  }
  result.initial_cost = run.start_eval.cost;
  result.final_cost = run.start_eval.cost;
  result.rms_px = run.rms_of(run.start_eval);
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
  if (const auto closed =
          options.closed_form_start ? closed_form_start(camera, prep.lamps, attitude, start) : std::nullopt) {
    Evaluation closed_eval;
    if (evaluate_any(prep.lamps, prep.priors, vel, run.inv_sigma, run.huber_k, State{closed->t, closed->R, run.v0},
                     false, &closed_eval, &run.ws)) {
      have_second = true;
      second = *closed;
      second_rms = run.rms_of(closed_eval);
      if (closed_eval.cost < run.start_eval.cost) {
        std::swap(first, second);
        std::swap(first_rms, second_rms);
      }
    }
  }
  const bool first_is_start = first.t == start.t && first.R == start.R;
  bool accepted = run.attempt(first, first_rms);
  if (accepted && !first_is_start) result.why = "started from the closed form of the rims (it fits them better)";
  if (!accepted && have_second) {
    const std::string first_why = result.why;
    const char* first_name = first_is_start ? "the given start" : "the closed form of the rims";
    const char* second_name = first_is_start ? "the closed form of the rims" : "the given start";
    accepted = run.attempt(second, second_rms);
    if (accepted)
      result.why = std::string("from ") + second_name + " (from " + first_name + ": " + first_why + ")";
    else
      result.why = std::string("from ") + first_name + ": " + first_why + "; from " + second_name + ": " + result.why;
  }
  if (!accepted) return result;

  result.reason = Reason::kOk;
  result.map_from_cam = run.refined;
  result.final_cost = run.ev.cost;
  result.rms_px = run.refined_rms;
  result.velocity_fitted = vel.fit;
  result.velocity_mps =
      vel.fit ? run.refined_v : (motion && !motion->still() ? motion->velocity_mps : Eigen::Vector3d::Zero());
  if (motion && !motion->still() && !vel.fit) result.velocity_covariance = motion->velocity_covariance;
  if (options.estimate_covariance) set_covariance(run.ev.H, vel.fit, prep.mean_tau_s, &result);
  return result;
}

}  // namespace vlcloc
