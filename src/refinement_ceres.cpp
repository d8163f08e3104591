// The refinement's Ceres backend (kCeres, the reference): the same residuals as the
// dense backend (src/refinement.cpp) as ceres::CostFunctions, one residual block per
// lamp, the conic's Jacobian from ceres::Jet.
#include "pose_priors_ceres.hpp"
#include "refinement_model.hpp"

#include <ceres/ceres.h>

#include <algorithm>

namespace vlcloc::refinement_detail {
namespace {

using detail::GravityPriorCost;
using detail::YawPriorCost;

// ---- Ceres backend: the same residuals as ceres::CostFunctions ---------------------

// The six distinct entries (Q00, Q01, Q02, Q11, Q12, Q22) of the lamp's conic in
// normalised camera coordinates, at x = (t, dtheta).
template <typename T>
Eigen::Matrix<T, 6, 1> conic_entries(const T* x, const Eigen::Matrix3d& R_ref, const LampData& lamp) {
  return detail::rim_conic_entries<T>(rotation_from(x + 3, R_ref), Eigen::Matrix<T, 3, 1>(x[0], x[1], x[2]),
                                      lamp.center.cast<T>(), T(lamp.radius));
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
      conic_motion_terms(*lamp_, Eigen::Vector3d(x[0], x[1], x[2]), rotation_from(x + 3, *R_ref_), lamp_->velocity, &q1,
                         &q2);
    const int n = num_residuals();
    for (int i = 0; i < n; ++i) {
      double e = 0.0, dist = 0.0;
      Row6 de_dq;
      const LinePoint& pt = lamp_->points[static_cast<std::size_t>(i)];
      if (!point_residual(pt, conic_at_point(*lamp_, pt, q, q1, q2), inv_sigma_, &e, &dist, want_j ? &de_dq : nullptr))
        return false;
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

struct LampCentreCost {
  const LampData* lamp;
  const Eigen::Matrix3d* R_ref;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    T px[2];
    if (!centre_pixel(x, *R_ref, *lamp, lamp->velocity, px)) return false;
    const CentrePoint& c = *lamp->centre;
    r[0] = (px[0] - T(c.measured_px.x())) * T(c.inv_sigma);
    r[1] = (px[1] - T(c.measured_px.y())) * T(c.inv_sigma);
    return true;
  }
};

}  // namespace

bool ceres_solve(const std::vector<LampData>& lamps, const Priors& priors, double inv_sigma, double huber_k,
                 const RefinementOptions& options, Eigen::Vector3d* t, Eigen::Matrix3d* R, int* iterations,
                 std::string* message) {
  const Eigen::Matrix3d R_ref = *R;
  double x[6] = {t->x(), t->y(), t->z(), 0.0, 0.0, 0.0};
  ceres::Problem::Options po;
  po.enable_fast_removal = false;
  po.disable_all_safety_checks = true;  // the blocks below are well formed by construction
  ceres::Problem problem(po);           // owns the cost functions
  for (const LampData& lamp : lamps) {
    if (lamp.centre)
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<LampCentreCost, 2, 6>(new LampCentreCost{&lamp, &R_ref}), nullptr, x);
    else
      problem.AddResidualBlock(new LampRimCost(&lamp, &R_ref, inv_sigma, huber_k), nullptr, x);
  }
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

}  // namespace vlcloc::refinement_detail
