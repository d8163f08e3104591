// Ceres refinement of a camera pose over the lamps' rim points (docs/refinement.md).
//
// Parameters: x = (t, dtheta), t the optical centre in the map, dtheta a rotation
// vector applied on the left of the start's rotation: R_map_cam = Exp(dtheta) R_ref.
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
// Jacobians: the six distinct entries q of Q depend on the pose only; their 6x6
// Jacobian comes from ceres::Jet once per lamp and evaluation, and each point
// chains its analytic d(residual)/dq through it. One residual block per lamp.
#include <vlcloc/refinement.hpp>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace vlcloc {

bool refinement_available() noexcept { return true; }

namespace {

struct RimPoint {
  Eigen::Vector2d b;   // undistorted normalised coordinates
  Eigen::Matrix2d Mt;  // (d b / d raw pixel)^T: raw-pixel gradient = Mt * gradient in b
};

struct LampData {
  Eigen::Vector3d center;
  double radius = 0.0;
  std::vector<RimPoint> points;
};

// R = Exp(dtheta) * R_ref for any scalar type (Jet or double).
template <typename T>
Eigen::Matrix<T, 3, 3> rotation_from(const T* dtheta, const Eigen::Matrix3d& R_ref) {
  T Rd[9];
  ceres::AngleAxisToRotationMatrix(dtheta, ceres::RowMajorAdapter3x3(Rd));
  const Eigen::Map<const Eigen::Matrix<T, 3, 3, Eigen::RowMajor>> E(Rd);
  return E * R_ref.cast<T>();
}

// The six distinct entries (Q00, Q01, Q02, Q11, Q12, Q22) of the lamp's conic in
// normalised camera coordinates.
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

// Whitened Sampson distance of one point and its derivative with respect to q.
// Returns false when the conic's gradient vanishes at the point.
inline bool point_residual(const RimPoint& p, const Eigen::Matrix<double, 6, 1>& q, double inv_sigma,
                           double* e, double* distance_px, Eigen::Matrix<double, 1, 6>* de_dq) {
  const double bx = p.b.x(), by = p.b.y();
  const double Qb0 = q[0] * bx + q[1] * by + q[2];
  const double Qb1 = q[1] * bx + q[3] * by + q[4];
  const double Qb2 = q[2] * bx + q[4] * by + q[5];
  const double F = bx * Qb0 + by * Qb1 + Qb2;
  const Eigen::Vector2d gb(2.0 * Qb0, 2.0 * Qb1);
  const Eigen::Vector2d g = p.Mt * gb;
  const double ng = g.norm();
  if (!(ng > 0.0) || !std::isfinite(ng) || !std::isfinite(F)) return false;
  const double d = F / ng;
  *distance_px = d;
  *e = d * inv_sigma;
  if (de_dq) {
    const Eigen::Vector2d w = p.Mt.transpose() * (g / ng);  // d|g| = w . d(gb)
    Eigen::Matrix<double, 1, 6> dF, dng;
    dF << bx * bx, 2.0 * bx * by, 2.0 * bx, by * by, 2.0 * by, 1.0;
    // gb0 = 2 (q0 bx + q1 by + q2), gb1 = 2 (q1 bx + q3 by + q4).
    dng << 2.0 * w[0] * bx, 2.0 * (w[0] * by + w[1] * bx), 2.0 * w[0], 2.0 * w[1] * by, 2.0 * w[1], 0.0;
    *de_dq = (dF / ng - (F / (ng * ng)) * dng) * inv_sigma;
  }
  return true;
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
    Eigen::Matrix<double, 6, 1> q;
    Eigen::Matrix<double, 6, 6> Jq;  // d q / d x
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
    const int n = num_residuals();
    for (int i = 0; i < n; ++i) {
      double e = 0.0, dist = 0.0;
      Eigen::Matrix<double, 1, 6> de_dq;
      if (!point_residual(lamp_->points[i], q, inv_sigma_, &e, &dist, want_j ? &de_dq : nullptr)) return false;
      double dr_de = 1.0;
      residuals[i] = huber_residual(e, huber_k_, &dr_de);
      if (want_j) Eigen::Map<Eigen::Matrix<double, 1, 6>>(jacobians[0] + 6 * i) = (dr_de * de_dq) * Jq;
    }
    return true;
  }

  void set_huber(double k) { huber_k_ = k; }

  // Largest whitened point distance at x (before the robust loss); false if undefined.
  bool max_abs_residual(const double* x, double* max_e) const {
    const Eigen::Matrix<double, 6, 1> q = conic_entries(x, *R_ref_, *lamp_);
    *max_e = 0.0;
    for (const RimPoint& p : lamp_->points) {
      double e = 0.0, d = 0.0;
      if (!point_residual(p, q, inv_sigma_, &e, &d, nullptr)) return false;
      *max_e = std::max(*max_e, std::abs(e));
    }
    return true;
  }

  // Sum of squared point-to-conic distances (raw pixels) at x, before the robust loss.
  bool sum_squared_distance_px(const double* x, double* sum) const {
    const Eigen::Matrix<double, 6, 1> q = conic_entries(x, *R_ref_, *lamp_);
    *sum = 0.0;
    for (const RimPoint& p : lamp_->points) {
      double e = 0.0, d = 0.0;
      if (!point_residual(p, q, inv_sigma_, &e, &d, nullptr)) return false;
      *sum += d * d;
    }
    return true;
  }

 private:
  const LampData* lamp_;
  const Eigen::Matrix3d* R_ref_;
  double inv_sigma_;
  double huber_k_;
};

// Gravity prior: the sensor's "up" (map +z seen in the camera frame), mapped into
// the map by the estimate, must be vertical. Its horizontal components are, to
// first order, the two tilt errors (rotations about map x and y); invariant to yaw.
struct GravityPrior {
  const Eigen::Matrix3d* R_ref;
  Eigen::Vector3d up_cam_sensor;  // R_sensor^T e_z
  double inv_sigma;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    const Eigen::Matrix<T, 3, 3> R = rotation_from(x + 3, *R_ref);
    const Eigen::Matrix<T, 3, 1> v = R * up_cam_sensor.cast<T>();
    r[0] = v.x() * T(inv_sigma);
    r[1] = v.y() * T(inv_sigma);
    return true;
  }
};

// Compass prior: the angle about map z of R R_sensor^T (exact for a pure yaw
// difference, first order otherwise).
struct YawPrior {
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

double tilt_difference_rad(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_sensor) {
  const Eigen::Vector3d a = R.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d b = R_sensor.transpose() * Eigen::Vector3d::UnitZ();
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double yaw_difference_rad(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_sensor) {
  const Eigen::Matrix3d D = R * R_sensor.transpose();
  return std::atan2(D(1, 0) - D(0, 1), D(0, 0) + D(1, 1));
}

// Stage 1 of refine_pose: Levenberg-Marquardt over (t, yaw) with the tilt held at
// R_ref's, on a subset of the points (plain least squares). Cheap enough to do
// by hand (4 unknowns, ~80 residuals); the ML problem itself is Ceres'.
// R_sensor: the compass prior (null: none). Updates *R_ref and t = x[0..2].
bool align_with_tilt_held(const std::vector<LampData>& lamps, Eigen::Matrix3d* R_ref, double* x, double inv_sigma,
                          const Eigen::Matrix3d* R_sensor, double inv_yaw_sigma, int max_iterations,
                          int* iterations) {
  using Jet = ceres::Jet<double, 6>;
  using Vec4 = Eigen::Matrix<double, 4, 1>;
  // Cost at (t, R); with H and g: the Gauss-Newton normal equations in (t, yaw).
  const auto evaluate = [&](const double* t, const Eigen::Matrix3d& R, Eigen::Matrix4d* H, Vec4* g, double* cost) {
    *cost = 0.0;
    if (H) H->setZero(), g->setZero();
    const double x0[6] = {t[0], t[1], t[2], 0.0, 0.0, 0.0};
    for (const LampData& lamp : lamps) {
      Eigen::Matrix<double, 6, 1> q;
      Eigen::Matrix<double, 6, 4> Jq;
      if (H) {
        Jet xj[6];
        for (int i = 0; i < 6; ++i) xj[i] = Jet(x0[i], i);
        const Eigen::Matrix<Jet, 6, 1> qj = conic_entries(xj, R, lamp);
        for (int i = 0; i < 6; ++i) {
          q[i] = qj[i].a;
          Jq.row(i) << qj[i].v[0], qj[i].v[1], qj[i].v[2], qj[i].v[5];  // d/d(t, rotation about map z)
        }
      } else {
        q = conic_entries(x0, R, lamp);
      }
      for (const RimPoint& p : lamp.points) {
        double e = 0.0, d = 0.0;
        Eigen::Matrix<double, 1, 6> de_dq;
        if (!point_residual(p, q, inv_sigma, &e, &d, H ? &de_dq : nullptr)) return false;
        *cost += 0.5 * e * e;
        if (H) {
          const Eigen::Matrix<double, 1, 4> row = de_dq * Jq;
          H->noalias() += row.transpose() * row;
          g->noalias() += row.transpose() * e;
        }
      }
    }
    if (R_sensor) {
      const double r = yaw_difference_rad(R, *R_sensor) * inv_yaw_sigma;
      *cost += 0.5 * r * r;
      if (H) (*H)(3, 3) += inv_yaw_sigma * inv_yaw_sigma, (*g)[3] += inv_yaw_sigma * r;
    }
    return std::isfinite(*cost);
  };
  Eigen::Matrix4d H;
  Vec4 g;
  double cost = 0.0, lambda = 1e-4;
  if (!evaluate(x, *R_ref, &H, &g, &cost)) return false;
  for (int it = 0; it < max_iterations; ++it) {
    ++*iterations;
    Eigen::Matrix4d A = H;
    A.diagonal() *= 1.0 + lambda;
    const Vec4 dx = -A.ldlt().solve(g);
    if (!is_finite(dx)) return false;
    const double t_new[3] = {x[0] + dx[0], x[1] + dx[1], x[2] + dx[2]};
    const Eigen::Matrix3d R_new = rot_z(dx[3]) * *R_ref;
    double cost_new = 0.0;
    if (evaluate(t_new, R_new, nullptr, nullptr, &cost_new) && cost_new < cost) {
      const bool converged = cost - cost_new < 1e-6 * cost || dx.norm() < 1e-10;
      std::copy(t_new, t_new + 3, x);
      *R_ref = R_new;
      cost = cost_new;
      lambda = std::max(1e-8, lambda * 0.1);
      if (converged) break;
      if (!evaluate(x, *R_ref, &H, &g, &cost)) return false;
    } else {
      lambda *= 10.0;
      if (lambda > 1e8) break;  // no descent left: at a minimum up to rounding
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

bool valid_rotation(const Eigen::Matrix3d& R) {
  return is_finite(R) && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         R.determinant() > 0.0;
}

}  // namespace

RefinementResult refine_pose(const Camera& camera, const std::vector<LampObservation>& lamps,
                             const Pose& start, const AttitudeMeasurement* attitude,
                             const RefinementOptions& options) {
  // ---- Validate (no NaN in, no NaN out) ----------------------------------------
  Pose safe_start = start;
  if (!is_finite(start.R) || !is_finite(start.t)) safe_start = Pose{};
  if (const auto why = validate(camera)) return fail(Reason::kInvalidInput, std::string(*why), safe_start);
  if (!valid_rotation(start.R) || !is_finite(start.t))
    return fail(Reason::kInvalidInput, "start pose is not a finite rigid transform", safe_start);
  if (!(options.rim_sigma_px > 0.0) || !is_finite(options.rim_sigma_px) || !(options.huber_px > 0.0) ||
      !(options.prior_bound_sigmas > 0.0) || !(options.max_rms_px > 0.0) || options.max_iterations < 1)
    return fail(Reason::kInvalidInput, "refinement options out of range", start);
  if (attitude) {
    if (!valid_rotation(attitude->R_map_cam) || !(attitude->gravity_sigma_rad > 0.0) ||
        !is_finite(attitude->gravity_sigma_rad) ||
        (attitude->has_yaw && (!(attitude->yaw_sigma_rad > 0.0) || !is_finite(attitude->yaw_sigma_rad))))
      return fail(Reason::kInvalidInput, "attitude measurement is not finite or has sigma <= 0", start);
  }
  const bool use_yaw = attitude && attitude->has_yaw && options.use_yaw_prior;

  // ---- Undistort the rim points once; the per-point Jacobian carries the metric.
  const Eigen::Matrix2d K2 = camera.K.topLeftCorner<2, 2>();
  std::vector<LampData> data;
  data.reserve(lamps.size());
  int points_used = 0;
  for (const LampObservation& obs : lamps) {
    if (!is_finite(obs.lamp_position) || !(obs.lamp_radius > 0.0) || !is_finite(obs.lamp_radius))
      return fail(Reason::kInvalidInput, "lamp position/radius not finite or radius <= 0", start);
    LampData lamp;
    lamp.center = obs.lamp_position;
    lamp.radius = obs.lamp_radius;
    lamp.points.reserve(obs.rim_points_px.size());
    for (const Eigen::Vector2d& px : obs.rim_points_px) {
      if (!is_finite(px)) return fail(Reason::kInvalidInput, "rim point is NaN/Inf", start);
      const auto xn = undistort_to_normalized(camera, px);
      if (!xn) continue;  // outside the distortion model's invertible range
      const Eigen::Matrix2d draw_db =
          camera.has_distortion() ? Eigen::Matrix2d(K2 * distort_normalized_jacobian(camera.distortion, *xn)) : K2;
      const double det = draw_db.determinant();
      if (!(std::abs(det) > 1e-12)) continue;
      lamp.points.push_back({*xn, draw_db.inverse().transpose()});
    }
    if (static_cast<int>(lamp.points.size()) < options.min_rim_points_per_lamp) continue;
    points_used += static_cast<int>(lamp.points.size());
    data.push_back(std::move(lamp));
  }
  // One circle leaves the rotation about its vertical axis free: it needs the
  // gravity and yaw priors; otherwise two lamps.
  const bool one_lamp_ok = attitude && use_yaw;
  if (data.empty() || (data.size() < 2 && !one_lamp_ok))
    return fail(Reason::kNotEnoughLamps, "need two lamps with rim points (or one with gravity and yaw)", start);

  // ---- Problem ------------------------------------------------------------------
  Eigen::Matrix3d R_ref = start.R;
  double x[6] = {start.t.x(), start.t.y(), start.t.z(), 0.0, 0.0, 0.0};
  const double inv_sigma = 1.0 / options.rim_sigma_px;
  const double huber_k = options.huber_px / options.rim_sigma_px;

  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.enable_fast_removal = false;
  po.disable_all_safety_checks = true;  // the blocks below are well formed by construction
  ceres::Problem problem(po);
  std::vector<std::unique_ptr<LampRimCost>> rim_costs;
  rim_costs.reserve(data.size());
  for (const LampData& lamp : data) {
    rim_costs.push_back(std::make_unique<LampRimCost>(&lamp, &R_ref, inv_sigma, huber_k));
    problem.AddResidualBlock(rim_costs.back().get(), nullptr, x);
  }
  std::unique_ptr<ceres::CostFunction> gravity_cost, yaw_cost;
  if (attitude) {
    gravity_cost = std::make_unique<ceres::AutoDiffCostFunction<GravityPrior, 2, 6>>(
        new GravityPrior{&R_ref, attitude->R_map_cam.transpose() * Eigen::Vector3d::UnitZ(),
                         1.0 / attitude->gravity_sigma_rad});
    problem.AddResidualBlock(gravity_cost.get(), nullptr, x);
    if (use_yaw) {
      yaw_cost = std::make_unique<ceres::AutoDiffCostFunction<YawPrior, 1, 6>>(
          new YawPrior{&R_ref, attitude->R_map_cam, 1.0 / attitude->yaw_sigma_rad});
      problem.AddResidualBlock(yaw_cost.get(), nullptr, x);
    }
  }

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // 6 unknowns: J^T J is tiny
  so.max_num_iterations = options.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  // The cost is ~ half the number of points (~200) at the optimum, and moving the
  // estimate by one sigma changes it by 0.5: a relative change of 1e-6 (2e-4)
  // is a move of 0.02 sigma.
  so.function_tolerance = 1e-6;
  // Relative to |x| (~2 m): 0.2 um, far below the ~mm precision; stopping on the
  // step size saves the evaluation of a last, useless candidate.
  so.parameter_tolerance = 1e-7;
  so.gradient_tolerance = 1e-10;

  RefinementResult result;
  result.map_from_cam = start;
  result.rim_points_used = points_used;
  const auto solver_failed = [&](const std::string& message) {
    result.reason = Reason::kNotConverged;
    result.why = "solver failed: " + message;
    result.final_cost = result.initial_cost;
    return result;
  };
  const auto set_huber = [&](double k) {
    for (auto& c : rim_costs) c->set_huber(k);
  };
  // The objective is the Huber cost. Its value at the start is what the result
  // must not exceed.
  const auto cost_at_x = [&](double* cost) {
    const double* params[1] = {x};
    std::vector<double> res;
    *cost = 0.0;
    const auto add = [&](const ceres::CostFunction* c) {
      if (!c) return true;
      res.resize(c->num_residuals());
      if (!c->Evaluate(params, res.data(), nullptr)) return false;
      for (double r : res) *cost += 0.5 * r * r;
      return true;
    };
    for (const auto& c : rim_costs)
      if (!add(c.get())) return false;
    return add(gravity_cost.get()) && add(yaw_cost.get()) && std::isfinite(*cost);
  };
  set_huber(huber_k);
  double initial_cost = 0.0;
  if (!cost_at_x(&initial_cost)) {
    result.reason = Reason::kRejected;
    result.why = "cost undefined at the start";
    return result;
  }
  result.initial_cost = initial_cost;
  result.final_cost = initial_cost;

  ceres::Solver::Summary summary;
  result.iterations = 0;
  const auto solve = [&]() {
    ceres::Solve(so, &problem, &summary);
    result.iterations += static_cast<int>(summary.iterations.size()) - 1;
    return summary.IsSolutionUsable() && std::all_of(x, x + 6, [](double v) { return std::isfinite(v); });
  };
  set_huber(std::numeric_limits<double>::infinity());
  // Stage 1 (with a sensor): the tilt held at the sensor's, position and yaw free.
  // One circle's pose is two-fold ambiguous and nearly so for two distant lamps; a
  // 6-DoF fit started a few pixels off falls into the mirrored basin in ~10% of
  // cases, trading a few gravity sigmas for image fit on the way. With gravity
  // held the fit is well posed; stage 2 then only moves the tilt by ~sigma.
  if (attitude) {
    // Only to reach the right basin, so on every k-th point: ~kCoarsePoints per lamp.
    constexpr std::size_t kCoarsePoints = 40;
    std::vector<LampData> coarse;
    coarse.reserve(data.size());
    for (const LampData& lamp : data) {
      LampData c{lamp.center, lamp.radius, {}};
      const std::size_t stride = std::max<std::size_t>(1, lamp.points.size() / kCoarsePoints);
      for (std::size_t i = 0; i < lamp.points.size(); i += stride) c.points.push_back(lamp.points[i]);
      coarse.push_back(std::move(c));
    }
    R_ref = rot_z(yaw_difference_rad(start.R, attitude->R_map_cam)) * attitude->R_map_cam;
    if (!align_with_tilt_held(coarse, &R_ref, x, inv_sigma, use_yaw ? &attitude->R_map_cam : nullptr,
                              use_yaw ? 1.0 / attitude->yaw_sigma_rad : 0.0, 10, &result.iterations) ||
        !std::all_of(x, x + 6, [](double v) { return std::isfinite(v); }))
      return solver_failed("tilt-held alignment failed");
  }
  // Stage 2, plain least squares over all six: a start a few pixels off (the
  // closed forms are ~1 cm off, 5-10 px) would put every point in Huber's linear
  // regime, where Gauss-Newton crawls. Stage 3 switches the robust loss on only if
  // some point is still beyond the threshold at the least-squares optimum.
  if (!solve()) return solver_failed(summary.message);
  set_huber(huber_k);
  double max_e = 0.0;
  for (const auto& c : rim_costs) {
    double m = 0.0;
    if (!c->max_abs_residual(x, &m)) return solver_failed("conic gradient vanishes");
    max_e = std::max(max_e, m);
  }
  double final_cost = summary.final_cost;
  if (max_e > huber_k) {
    if (!solve()) return solver_failed(summary.message);
    final_cost = summary.final_cost;
  }
  if (!std::isfinite(final_cost)) return solver_failed("cost not finite");

  Pose refined;
  refined.R = rotation_from(x + 3, R_ref);
  refined.t = Eigen::Vector3d(x[0], x[1], x[2]);

  // Rms distance at a pose, evaluated about that pose (R_ref moved to it).
  const auto rms_at = [&](const Pose& p, double* rms) {
    const Eigen::Matrix3d saved = R_ref;
    R_ref = p.R;
    const double x0[6] = {p.t.x(), p.t.y(), p.t.z(), 0.0, 0.0, 0.0};
    double total = 0.0;
    bool ok = true;
    for (const auto& c : rim_costs) {
      double s = 0.0;
      ok = ok && c->sum_squared_distance_px(x0, &s);
      total += s;
    }
    R_ref = saved;
    *rms = std::sqrt(total / std::max(1, points_used));
    return ok;
  };
  // ---- Acceptance: lower cost, geometry valid, inside the priors, a good fit ----
  const auto reject = [&](std::string why) {
    result.reason = Reason::kRejected;
    result.why = std::move(why);
    double start_rms = 0.0;
    result.rms_px = rms_at(start, &start_rms) ? start_rms : 0.0;
    return result;
  };
  if (!(final_cost <= initial_cost)) return reject("cost did not decrease");
  for (const LampData& lamp : data) {
    if (!(refined.to_camera(lamp.center).z() > 0.0)) return reject("refined pose puts a lamp behind the camera");
    if (!(lamp.center.z() - refined.t.z() > 0.0)) return reject("refined pose is not below the lamps");
  }
  if (attitude) {
    const double tilt = tilt_difference_rad(refined.R, attitude->R_map_cam);
    if (!(tilt <= options.prior_bound_sigmas * attitude->gravity_sigma_rad))
      return reject("refined tilt is " + std::to_string(rad_to_deg(tilt)) + " deg from the gravity sensor");
    if (use_yaw) {
      const double yaw = std::abs(yaw_difference_rad(refined.R, attitude->R_map_cam));
      if (!(yaw <= options.prior_bound_sigmas * attitude->yaw_sigma_rad))
        return reject("refined yaw is " + std::to_string(rad_to_deg(yaw)) + " deg from the compass");
    }
  }
  double refined_rms = 0.0;
  if (!rms_at(refined, &refined_rms)) return reject("conic gradient vanishes at the refined pose");
  if (!(refined_rms <= options.max_rms_px))
    return reject("refined rms " + std::to_string(refined_rms) + " px exceeds max_rms_px");

  result.reason = Reason::kOk;
  result.map_from_cam = refined;
  result.final_cost = final_cost;
  result.rms_px = refined_rms;

  // ---- Covariance: (J^T J)^-1 of the whitened residuals at the solution, with the
  // rotation perturbation taken on the left of the refined rotation (dtheta = 0).
  if (options.estimate_covariance) {
    R_ref = refined.R;
    double x0[6] = {refined.t.x(), refined.t.y(), refined.t.z(), 0.0, 0.0, 0.0};
    const double* params[1] = {x0};
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    bool ok = true;
    std::vector<double> res;
    Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> J;
    const auto accumulate = [&](const ceres::CostFunction& c) {
      const int n = c.num_residuals();
      res.resize(n);
      J.resize(n, 6);
      double* jac[1] = {J.data()};
      ok = ok && c.Evaluate(params, res.data(), jac);
      if (ok) H.noalias() += J.transpose() * J;
    };
    for (const auto& c : rim_costs) accumulate(*c);
    if (gravity_cost) accumulate(*gravity_cost);
    if (yaw_cost) accumulate(*yaw_cost);
    if (ok && is_finite(H)) {
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(H);
      const auto& l = es.eigenvalues();
      if (es.info() == Eigen::Success && l.minCoeff() > 1e-12 * l.maxCoeff() && l.minCoeff() > 0.0) {
        Eigen::Matrix<double, 6, 6> cov = es.eigenvectors() * l.cwiseInverse().asDiagonal() *
                                          es.eigenvectors().transpose();
        cov = 0.5 * (cov + cov.transpose());
        if (is_finite(cov)) {
          result.covariance = cov;
          result.has_covariance = true;
        }
      }
    }
  }
  return result;
}

}  // namespace vlcloc
