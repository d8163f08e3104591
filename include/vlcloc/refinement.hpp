// Maximum-likelihood pose refinement over the lamps' rim points (target
// vlcloc::refine), with the angle sensor as a prior and the 6x6 pose covariance.
// docs/refinement.md states the model.
//
// Model: each rim point is the image of a point on the lamp's circular rim plus
// isotropic Gaussian pixel noise of rim_sigma_px per axis (raw, distorted pixels).
// The residual of a point is its Sampson distance to the projected disk conic,
// measured in raw pixels (the conic is evaluated in ideal pixels and the gradient
// carried through the local distortion Jacobian), so distortion is handled
// consistently with the noise. Gravity enters as a prior on the two tilt angles
// (gravity_sigma_rad each), the compass as a weak prior on yaw (yaw_sigma_rad).
//
// Two interchangeable backends minimise the same objective: kDense, a hand-written
// Levenberg-Marquardt on the 6x6 normal equations with analytic Jacobians (the
// default, ~2.4x faster: docs/accuracy.md; always built, needs no Ceres), and kCeres, the same problem
// posed to Ceres (the reference; compiled in only when vlcloc was built with Ceres,
// otherwise refine_pose with it returns Reason::kUnavailable:
// refinement_backend_available says which).
#pragma once

#include <vlcloc/attitude.hpp>
#include <vlcloc/camera.hpp>
#include <vlcloc/common.hpp>
#include <vlcloc/motion.hpp>
#include <vlcloc/observation.hpp>
#include <vlcloc/pose.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace vlcloc {

enum class RefinementBackend {
  kDense,  // hand-written Levenberg-Marquardt, analytic Jacobians, no allocation per iteration; always built
  kCeres,  // ceres::Solve on the same residuals (reference implementation); only when built with Ceres
};

struct RefinementOptions {
  RefinementBackend backend = RefinementBackend::kDense;
  double rim_sigma_px = 0.3;       // 1 sigma of a rim point, per image axis, raw pixels
  double huber_px = 1.5;           // Huber threshold on a point's distance (stray rim points); 5 sigma
  int max_iterations = 20;         // Levenberg-Marquardt iterations (per stage)
  // Stop when an accepted step lowers the cost by less than this fraction of it
  // (1e-6 of ~200: a move of ~0.02 sigma), or when the step is shorter than
  // parameter_tolerance * (|t| + parameter_tolerance). Same meaning in both backends.
  double function_tolerance = 1e-6;
  double parameter_tolerance = 1e-7;
  bool estimate_covariance = true;
  // Acceptance: the refined attitude must be consistent with the sensor. The test
  // is on m^2 = (tilt / gravity_sigma)^2 [+ (yaw / yaw_sigma)^2 with the yaw prior],
  // chi-square with 2 [3] degrees of freedom when the sensor's error is as stated;
  // the bound is its (1 - prior_bound_probability) quantile, so this is the rate at
  // which correct refinements are rejected (1e-5: m <= 4.80 [5.09]).
  double prior_bound_probability = 1e-5;
  bool use_yaw_prior = true;       // only when the measurement has_yaw
  // Also consider the closed form of the rim points as a start (docs/refinement.md,
  // Solve, step 0: the better fitting of the two is used, the other on failure).
  // Turn off when `start` already is that closed form (the Localizer does): ~7 us.
  bool closed_form_start = true;
  // Acceptance: the refined fit's rms distance must not exceed this (raw pixels);
  // a wrong local minimum leaves rim points pixels away from the conic.
  double max_rms_px = 3.0;
  int min_rim_points_per_lamp = 6; // lamps with fewer usable points are skipped
  // 1 sigma of a centre-only lamp's measured centre (LampObservation::center_px), per
  // image axis, raw pixels: the decoder's centre of a glare halo is good to ~1 px.
  double center_sigma_px = 1.0;
  // Moving camera (refine_pose with a ReadoutMotion with fit_velocity and a positive
  // definite velocity_covariance): the velocity within the frame is estimated with the
  // pose, three more parameters with the motion's velocity as a Gaussian prior
  // (velocity_mps, velocity_covariance). false, or the kCeres backend: the velocity is
  // held at the motion's.
  bool fit_velocity = true;
};

struct RefinementResult {
  // kOk: refined. kRejected: the start is returned unchanged, `why` says why.
  // kUnavailable (the kCeres backend in a build without Ceres), kInvalidInput, kNotEnoughLamps,
  // kNotConverged (numerical failure; the start is returned).
  Reason reason = Reason::kInvalidInput;
  std::string why;
  Pose map_from_cam;
  // Covariance of (x, y, z, rot x, rot y, rot z) in the map frame (REP-103
  // order, metres and radians). The rotation part is a small rotation vector
  // dtheta applied on the left in the map frame: R_map_cam = Exp(dtheta) * R_hat.
  // Inverse Gauss-Newton normal matrix at the solution (rim noise and priors as
  // stated in the options/measurement; not rescaled by the residual).
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  bool has_covariance = false;
  double initial_cost = 0.0;  // 0.5 * sum of squared whitened residuals at the start
  double final_cost = 0.0;    // same at the returned pose
  int iterations = 0;
  // rms at the returned pose, raw pixels, over the rim points' distances to their
  // conics and the centre-only lamps' centre misses
  double rms_px = 0.0;
  int rim_points_used = 0;
  int centres_used = 0;       // centre-only lamps (a 2-D point residual each)
  // The velocity within the frame (map frame, m/s): fitted (velocity_fitted, with its
  // covariance from the same normal matrix, of which `covariance` is then the pose's
  // marginal) or the motion's as given (zero without a motion).
  bool velocity_fitted = false;
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Matrix3d velocity_covariance = Eigen::Matrix3d::Zero();

  bool ok() const noexcept { return reason == Reason::kOk; }
};

// Whether refine_pose can use `backend`: kDense always, kCeres when vlcloc was built
// with Ceres (then also built_with_ceres(), <vlcloc/version.hpp>).
bool refinement_backend_available(RefinementBackend backend) noexcept;

// Refines `start` (e.g. the exact closed-form solution) using every lamp's
// rim_points_px, lamp_position_m and lamp_radius_m (the conic field is not used); a
// lamp with center_px set contributes its centre instead: the residual is the
// reprojected centre of the disk's image ellipse (solvers/centres.hpp) minus the
// measured centre, over center_sigma_px, in raw pixels.
// `attitude` may be null (no prior: a pure 6-DoF fit, needs enough lamps).
// Never returns a pose with a higher cost than the start's.
// Thread-safe on distinct data.
RefinementResult refine_pose(const Camera& camera, const std::vector<LampObservation>& lamps,
                             const Pose& start, const AttitudeMeasurement* attitude,
                             const RefinementOptions& options = {});

// The same for a camera that moves during the readout (docs/refinement.md, "Moving
// camera"): each rim point is fitted with the pose at its own line's time tau
// (readout_time_s), R(tau) = R * motion.rotation_at(tau) and t(tau) = t +
// motion.velocity_mps * tau; `start`, the result and the attitude prior are the pose
// at the frame's timestamp. A centre-only lamp (center_px) is seen from the pose at
// its centre's line (exact to first order: tests/test_refinement_centres.cpp). With
// motion.fit_velocity (and a positive definite velocity_covariance) the velocity is
// fitted too, with the motion's as its prior (RefinementOptions::fit_velocity): the result's velocity and the
// pose covariance marginal over it; with a known velocity the covariance adds
// mean(tau)^2 * velocity_covariance to the position. A null or still() motion is
// refine_pose above.
RefinementResult refine_pose(const Camera& camera, const std::vector<LampObservation>& lamps,
                             const Pose& start, const AttitudeMeasurement* attitude, const ReadoutMotion* motion,
                             const RefinementOptions& options = {});

// The refinement's whitened least-squares residuals at `pose` (no robust loss) and
// their analytic Jacobian with respect to the pose update (dt, dtheta):
// t + dt, R_map_cam = Exp(dtheta) R (map frame, left; REP-103 column order). Rows:
// every usable rim point of every usable lamp (Sampson distance / rim_sigma_px) or,
// for a centre-only lamp, its two centre residuals (x, y) in the lamps' order, then
// the two gravity residuals and the yaw residual when those priors are used.
// For tests and diagnostics (e.g. checking the Jacobian numerically). Returns
// false on invalid input, too few lamps or an undefined residual. `jacobian` may be null.
bool refinement_residuals(const Camera& camera, const std::vector<LampObservation>& lamps, const Pose& pose,
                          const AttitudeMeasurement* attitude, const RefinementOptions& options,
                          Eigen::VectorXd* residuals, Eigen::Matrix<double, Eigen::Dynamic, 6>* jacobian);
// With a moving camera's readout motion (the residuals of the refine_pose overload at
// the motion's velocity, without the velocity prior's rows; the Jacobian is the one it
// uses for the pose: the pose derivative at the frame-time lamp positions).
bool refinement_residuals(const Camera& camera, const std::vector<LampObservation>& lamps, const Pose& pose,
                          const AttitudeMeasurement* attitude, const ReadoutMotion* motion,
                          const RefinementOptions& options, Eigen::VectorXd* residuals,
                          Eigen::Matrix<double, Eigen::Dynamic, 6>* jacobian);

}  // namespace vlcloc
