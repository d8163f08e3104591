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
//
// Parts: the model (src/refinement_model.hpp), the input and the closed-form start
// (src/refinement_prepare.cpp), the Ceres backend (src/refinement_ceres.cpp); here the
// dense backend and refine_pose.
#include <vlcloc/refinement.hpp>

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

bool refinement_available() noexcept { return true; }

// The model, the input and the Ceres backend: src/refinement_model.hpp.
using namespace refinement_detail;

namespace {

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
    if (lamp.centre) {
      Eigen::Vector2d r;
      Eigen::Matrix<double, 2, 6> J;
      double d = 0.0;
      if (!centre_residual(lamp, t, R, &r, normal ? &J : nullptr, &d)) return false;
      rho_sum += r.squaredNorm();
      ev.sum_sq_px += d * d;
      if (normal) ev.H.noalias() += J.transpose() * J, ev.g.noalias() += J.transpose() * r;
      continue;
    }
    Vec6 q, q1, q2;
    Mat6 Jq;
    conic_and_jacobian(lamp, t, R, &q, normal ? &Jq : nullptr);
    if (lamp.moving) conic_motion_terms(lamp, t, R, &q1, &q2);
    const Eigen::Index n = static_cast<Eigen::Index>(lamp.points.size());
    Row6 de_dq;
    for (Eigen::Index i = 0; i < n; ++i) {
      double e = 0.0, d = 0.0, w = 1.0;
      const LinePoint& pt = lamp.points[static_cast<std::size_t>(i)];
      if (!point_residual(pt, conic_at_point(lamp, pt, q, q1, q2), inv_sigma, &e, &d, normal ? &de_dq : nullptr))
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
  result.centres_used = prep.centres_used;
  const auto rms_of = [&](const Evaluation& ev) {
    return std::sqrt(ev.sum_sq_px / std::max(1, prep.points_used + prep.centres_used));
  };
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
        LampData c = lamp;  // a centre-only lamp keeps its centre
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
      if (motion && !motion->still()) cov.topLeftCorner<3, 3>() += square(prep.mean_tau_s) * motion->velocity_covariance;
      if (is_finite(cov)) {
        result.covariance = cov;
        result.has_covariance = true;
      }
    }
  }
  return result;
}

}  // namespace vlcloc
