// Tests of the refinement (refinement.hpp: dense and Ceres backends) and the
// Cramer-Rao bound (crlb.hpp).
// Rim points come from projecting 3-D rim points through the camera model
// (support/rim_points.hpp), never from the refinement's conic formulas.
#include <vlcloc/crlb.hpp>
#include <vlcloc/refinement.hpp>
#include <vlcloc/version.hpp>

#include <support/rim_points.hpp>
#include <support/scenes.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <random>

using namespace vlcloc;

namespace {

std::vector<LampObservation> observations(const testing::Scene& s, int points, double sigma_px, std::mt19937& rng) {
  std::vector<LampObservation> obs;
  for (const auto& L : s.lamp_positions) {
    LampObservation o;
    o.lamp_position_m = L;
    o.lamp_radius_m = s.lamp_radius;
    o.rim_points_px = testing::noisy_rim_pixels(s.camera, s.map_from_cam, L, s.lamp_radius, points, sigma_px, rng);
    obs.push_back(o);
  }
  return obs;
}

bool finite_pose(const Pose& p) { return is_finite(p.R) && is_finite(p.t); }

}  // namespace

TEST_CASE("refinement: the dense backend is always there, Ceres' as the build says", "[refinement]") {
  CHECK(refinement_backend_available(RefinementBackend::kDense));
  CHECK(refinement_backend_available(RefinementBackend::kCeres) == built_with_ceres());
  std::mt19937 rng(1);
  const auto s = testing::random_scene(rng);
  const auto obs = observations(s, 50, 0.0, rng);
  const Pose start = testing::perturbed(s.map_from_cam, deg_to_rad(0.3), 0.01, rng);
  RefinementOptions o;
  o.backend = RefinementBackend::kCeres;
  const auto r = refine_pose(s.camera, obs, start, nullptr, o);
  if (built_with_ceres()) {
    CHECK(r.reason == Reason::kOk);
  } else {
    CHECK(r.reason == Reason::kUnavailable);
    CHECK(r.why.find("without Ceres") != std::string::npos);
    CHECK(r.map_from_cam.t == start.t);
    CHECK(r.map_from_cam.R == start.R);
  }
}

TEST_CASE("refinement: recovers the truth from a perturbed start on exact points", "[refinement][property]") {
  std::mt19937 rng(401);
  for (const bool distort : {false, true}) {
    int ok = 0, n = 0;
    double worst_t = 0.0, worst_r = 0.0;
    for (int i = 0; i < 200; ++i) {
      auto s = testing::random_scene(rng);
      if (distort) s.camera = testing::distorted_camera();
      const auto obs = observations(s, 100, 0.0, rng);
      // Sensor exact (its prior is then centred on the truth); start 0.5 deg / 2 cm off
      // (the closed forms are ~0.3 deg / 1 cm off).
      AttitudeMeasurement att;
      att.R_map_cam = s.map_from_cam.R;
      const Pose start = testing::perturbed(s.map_from_cam, deg_to_rad(0.5), 0.02, rng);
      const auto r = refine_pose(s.camera, obs, start, &att);
      ++n;
      if (r.reason != Reason::kOk) {
        WARN(to_string(r.reason) << ": " << r.why << " iters " << r.iterations << " cost " << r.initial_cost);
        continue;
      }
      ++ok;
      worst_t = std::max(worst_t, (r.map_from_cam.t - s.map_from_cam.t).norm());
      worst_r = std::max(worst_r, testing::rotation_error_rad(r.map_from_cam.R, s.map_from_cam.R));
    }
    INFO("distortion " << distort << ": ok " << ok << "/" << n << ", worst " << worst_t << " m, " << worst_r << " rad");
    CHECK(ok == n);
    CHECK(worst_t < 1e-6);
    CHECK(worst_r < 1e-7);
  }
}

TEST_CASE("refinement: analytic Jacobian matches central differences", "[refinement]") {
  // refinement_residuals' Jacobian (the dense backend's) against central differences of
  // the residuals themselves, perturbing t + h e_i and Exp(h e_j) R (map frame, left).
  // h = 1e-7: the differences' truncation error (~h^2, 7e-6 at h = 1e-6) and rounding
  // (~eps / h) are both ~1e-7 of a column's scale; a wrong term would be O(1).
  std::mt19937 rng(409);
  const double h = 1e-7;
  double worst = 0.0;
  for (int i = 0; i < 60; ++i) {
    testing::SceneOptions so;
    so.max_tilt_rad = deg_to_rad(35.0);
    auto s = testing::random_scene(rng, so);
    if (i % 2) s.camera = testing::distorted_camera();
    const auto obs = observations(s, 40, 0.3, rng);
    const auto att = testing::noisy_attitude(s.map_from_cam.R, deg_to_rad(0.3), deg_to_rad(3.0), rng);
    // Away from the optimum, so no residual is near zero by construction.
    const Pose at = testing::perturbed(s.map_from_cam, deg_to_rad(1.0), 0.03, rng);
    RefinementOptions o;
    Eigen::VectorXd r;
    Eigen::Matrix<double, Eigen::Dynamic, 6> J;
    REQUIRE(refinement_residuals(s.camera, obs, at, &att, o, &r, &J));
    REQUIRE(r.size() == J.rows());
    REQUIRE(r.size() > 3);
    Eigen::Matrix<double, Eigen::Dynamic, 6> Jn(J.rows(), 6);
    for (int k = 0; k < 6; ++k) {
      Pose p = at, m = at;
      if (k < 3) {
        p.t[k] += h;
        m.t[k] -= h;
      } else {
        p.R = testing::small_rotation(h * Eigen::Vector3d::Unit(k - 3)) * at.R;
        m.R = testing::small_rotation(-h * Eigen::Vector3d::Unit(k - 3)) * at.R;
      }
      Eigen::VectorXd rp, rm;
      REQUIRE(refinement_residuals(s.camera, obs, p, &att, o, &rp, nullptr));
      REQUIRE(refinement_residuals(s.camera, obs, m, &att, o, &rm, nullptr));
      REQUIRE(rp.size() == r.size());
      Jn.col(k) = (rp - rm) / (2.0 * h);
    }
    // Per column, relative to the column's scale (metres vs radians differ by ~1e3).
    for (int k = 0; k < 6; ++k) {
      const double scale = std::max(1e-9, Jn.col(k).lpNorm<Eigen::Infinity>());
      worst = std::max(worst, (J.col(k) - Jn.col(k)).lpNorm<Eigen::Infinity>() / scale);
    }
  }
  INFO("worst relative Jacobian error " << worst);
  CHECK(worst < 1e-6);
}

TEST_CASE("refinement: dense and Ceres backends reach the same optimum", "[refinement][property]") {
  if (!refinement_backend_available(RefinementBackend::kCeres)) {
    WARN("built without Ceres: only the dense backend");
    return;
  }
  // Same objective, two implementations: tight tolerances, so both stop at the
  // optimum up to rounding rather than at their own tolerance.
  std::mt19937 rng(410);
  std::normal_distribution<double> N(0.0, 1.0);
  RefinementOptions dense, ref;
  dense.function_tolerance = ref.function_tolerance = 1e-14;
  dense.parameter_tolerance = ref.parameter_tolerance = 1e-12;
  dense.max_iterations = ref.max_iterations = 50;
  ref.backend = RefinementBackend::kCeres;
  int n = 0, both_ok = 0, robust = 0;
  double worst_t = 0.0, worst_r = 0.0, worst_cov = 0.0;
  for (int i = 0; i < 300; ++i) {
    testing::SceneOptions so;
    so.max_tilt_rad = deg_to_rad(35.0);
    auto s = testing::random_scene(rng, so);
    if (i % 3 == 0) s.camera = testing::distorted_camera();
    auto obs = observations(s, 100, 0.3, rng);
    // Every 4th scene: a few stray rim points, so the robust stage runs too.
    if (i % 4 == 1) {
      for (int k = 0; k < 3; ++k) obs[0].rim_points_px[10 * k] += Eigen::Vector2d(4.0 + N(rng), 3.0 + N(rng));
      ++robust;
    }
    const auto att = testing::noisy_attitude(s.map_from_cam.R, deg_to_rad(0.3), deg_to_rad(3.0), rng);
    const Pose start = testing::perturbed(s.map_from_cam, deg_to_rad(0.5), 0.02, rng);
    const auto a = refine_pose(s.camera, obs, start, i % 5 == 4 ? nullptr : &att, dense);
    const auto b = refine_pose(s.camera, obs, start, i % 5 == 4 ? nullptr : &att, ref);
    ++n;
    INFO("scene " << i << ": dense " << to_string(a.reason) << " " << a.why << ", ceres " << to_string(b.reason)
                  << " " << b.why);
    REQUIRE(a.reason == b.reason);
    if (a.reason != Reason::kOk) continue;
    ++both_ok;
    worst_t = std::max(worst_t, (a.map_from_cam.t - b.map_from_cam.t).norm());
    worst_r = std::max(worst_r, testing::rotation_error_rad(a.map_from_cam.R, b.map_from_cam.R));
    REQUIRE((a.has_covariance && b.has_covariance));
    worst_cov = std::max(worst_cov, (a.covariance - b.covariance).norm() / b.covariance.norm());
    CHECK(std::abs(a.final_cost - b.final_cost) <= 1e-9 * (1.0 + b.final_cost));
  }
  INFO("both ok " << both_ok << "/" << n << " (" << robust << " with stray points); worst difference " << worst_t
                  << " m, " << worst_r << " rad, covariance " << worst_cov << " (relative)");
  CHECK(both_ok > n * 0.97);
  CHECK(worst_t < 1e-6);
  CHECK(worst_r < 1e-7);
  CHECK(worst_cov < 1e-4);
}

TEST_CASE("refinement: bit-for-bit deterministic", "[refinement]") {
  std::mt19937 rng(411);
  const auto s = testing::random_scene(rng);
  const auto obs = observations(s, 200, 0.3, rng);
  const auto att = testing::noisy_attitude(s.map_from_cam.R, deg_to_rad(0.3), deg_to_rad(3.0), rng);
  const Pose start = testing::perturbed(s.map_from_cam, deg_to_rad(0.3), 0.01, rng);
  const auto a = refine_pose(s.camera, obs, start, &att);
  for (int i = 0; i < 3; ++i) {
    const auto b = refine_pose(s.camera, obs, start, &att);
    CHECK(a.map_from_cam.t == b.map_from_cam.t);
    CHECK(a.map_from_cam.R == b.map_from_cam.R);
    CHECK(a.covariance == b.covariance);
    CHECK(a.iterations == b.iterations);
  }
}

TEST_CASE("refinement: never ends worse than the start", "[refinement][property]") {
  std::mt19937 rng(402);
  std::normal_distribution<double> N(0.0, 1.0);
  int accepted = 0, rejected = 0;
  for (int i = 0; i < 300; ++i) {
    const auto s = testing::random_scene(rng);
    const auto obs = observations(s, 60, 0.3, rng);
    const auto att = testing::noisy_attitude(s.map_from_cam.R, deg_to_rad(0.3), deg_to_rad(3.0), rng);
    // Starts from good to poor, including the truth itself.
    const double scale = (i % 4) * 0.5;
    const Pose start = i % 4 == 0 ? s.map_from_cam : testing::perturbed(s.map_from_cam, deg_to_rad(2.0 * scale), 0.1 * scale, rng);
    RefinementOptions o;
    // Both backends (where built), every kind of start.
    if ((i / 4) % 2 && refinement_backend_available(RefinementBackend::kCeres)) o.backend = RefinementBackend::kCeres;
    const auto r = refine_pose(s.camera, obs, start, &att, o);
    INFO(r.why);
    REQUIRE((r.reason == Reason::kOk || r.reason == Reason::kRejected));
    CHECK(r.final_cost <= r.initial_cost);
    CHECK(finite_pose(r.map_from_cam));
    if (r.reason == Reason::kOk) {
      ++accepted;
    } else {
      ++rejected;
      CHECK(r.map_from_cam.t == start.t);
      CHECK(r.map_from_cam.R == start.R);
      CHECK(r.final_cost == r.initial_cost);
    }
  }
  INFO("accepted " << accepted << ", rejected " << rejected);
  CHECK(accepted > 0);
}

TEST_CASE("refinement: an absurd start is recovered from the closed form of the rims", "[refinement]") {
  std::mt19937 rng(403);
  for (int i = 0; i < 20; ++i) {
    const auto s = testing::random_scene(rng);
    const auto obs = observations(s, 100, 0.3, rng);
    const auto att = testing::noisy_attitude(s.map_from_cam.R, deg_to_rad(0.3), deg_to_rad(3.0), rng);
    // Above the lamp plane, looking down: the lamps' images would be mirrored.
    Pose start = s.map_from_cam;
    start.t.z() = s.lamp_positions[0].z() + 1.5;
    start.R = rot_x(kPi) * s.map_from_cam.R;
    const auto r = refine_pose(s.camera, obs, start, &att);
    INFO(r.why);
    CHECK(r.reason == Reason::kOk);
    CHECK(r.why.find("closed form") != std::string::npos);
    // The same optimum as the refinement started at the truth, to a tenth of its
    // uncertainty (both stop on the same relative cost tolerance on a flat valley).
    const auto from_truth = refine_pose(s.camera, obs, s.map_from_cam, &att);
    REQUIRE(from_truth.reason == Reason::kOk);
    REQUIRE(r.has_covariance);
    const double sigma_m = std::sqrt(r.covariance.topLeftCorner<3, 3>().trace());
    CHECK((r.map_from_cam.t - from_truth.map_from_cam.t).norm() < 0.1 * sigma_m);
    CHECK(r.final_cost < r.initial_cost);
    // Without the closed-form start the absurd start is all there is: rejected, returned.
    RefinementOptions given_only;
    given_only.closed_form_start = false;
    const auto g = refine_pose(s.camera, obs, start, &att, given_only);
    CHECK(g.reason == Reason::kRejected);
    CHECK(g.map_from_cam.t == start.t);
  }
}

TEST_CASE("refinement: a fix that fails the acceptance test is rejected and the start returned", "[refinement]") {
  std::mt19937 rng(405);
  for (int i = 0; i < 20; ++i) {
    const auto s = testing::random_scene(rng);
    const auto obs = observations(s, 100, 0.3, rng);
    // A sensor 30 deg off: from the absurd start and from the closed form (which
    // trusts the sensor's tilt) the rims pull the tilt far outside its prior.
    AttitudeMeasurement att;
    att.R_map_cam = rot_x(deg_to_rad(30.0)) * s.map_from_cam.R;
    att.gravity_sigma_rad = deg_to_rad(0.3);
    att.yaw_sigma_rad = deg_to_rad(3.0);
    att.has_yaw = true;
    Pose start = s.map_from_cam;
    start.t.z() = s.lamp_positions[0].z() + 1.5;
    start.R = rot_x(kPi) * s.map_from_cam.R;
    const auto r = refine_pose(s.camera, obs, start, &att);
    INFO(r.why);
    CHECK(r.reason == Reason::kRejected);
    CHECK_FALSE(r.why.empty());
    CHECK(r.map_from_cam.t == start.t);
    CHECK(r.map_from_cam.R == start.R);
    CHECK(r.final_cost == r.initial_cost);
    CHECK_FALSE(r.has_covariance);
  }
}

TEST_CASE("refinement: invalid input gives a reason and no NaN", "[refinement]") {
  std::mt19937 rng(404);
  const auto s = testing::random_scene(rng);
  const auto obs = observations(s, 50, 0.3, rng);
  AttitudeMeasurement att;
  att.R_map_cam = s.map_from_cam.R;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto expect_invalid = [](const RefinementResult& r) {
    INFO(r.why);
    CHECK(r.reason == Reason::kInvalidInput);
    CHECK_FALSE(r.why.empty());
    CHECK(finite_pose(r.map_from_cam));
    CHECK(is_finite(r.covariance));
    CHECK_FALSE(r.has_covariance);
  };
  {
    auto bad = obs;
    bad[1].rim_points_px[3].x() = nan;
    expect_invalid(refine_pose(s.camera, bad, s.map_from_cam, &att));
  }
  {
    Pose start = s.map_from_cam;
    start.t.y() = nan;
    expect_invalid(refine_pose(s.camera, obs, start, &att));
  }
  {
    Pose start = s.map_from_cam;
    start.R(0, 0) = std::numeric_limits<double>::infinity();
    expect_invalid(refine_pose(s.camera, obs, start, &att));
  }
  {
    auto a = att;
    a.R_map_cam(1, 2) = nan;
    expect_invalid(refine_pose(s.camera, obs, s.map_from_cam, &a));
    a = att;
    a.gravity_sigma_rad = 0.0;
    expect_invalid(refine_pose(s.camera, obs, s.map_from_cam, &a));
  }
  {
    auto bad = obs;
    bad[0].lamp_radius_m = nan;
    expect_invalid(refine_pose(s.camera, bad, s.map_from_cam, &att));
    bad = obs;
    bad[0].lamp_position_m.z() = nan;
    expect_invalid(refine_pose(s.camera, bad, s.map_from_cam, &att));
  }
  {
    Camera c = s.camera;
    c.K(0, 0) = nan;
    expect_invalid(refine_pose(c, obs, s.map_from_cam, &att));
  }
  {
    RefinementOptions o;
    o.rim_sigma_px = nan;
    expect_invalid(refine_pose(s.camera, obs, s.map_from_cam, &att, o));
  }
  {
    // One lamp without a compass leaves the rotation about its axis free.
    std::vector<LampObservation> one{obs[0]};
    auto a = att;
    a.has_yaw = false;
    const auto r = refine_pose(s.camera, one, s.map_from_cam, &a);
    CHECK(r.reason == Reason::kNotEnoughLamps);
    CHECK(refine_pose(s.camera, {}, s.map_from_cam, &att).reason == Reason::kNotEnoughLamps);
  }
}

TEST_CASE("refinement: covariance is symmetric positive definite", "[refinement]") {
  std::mt19937 rng(405);
  int rejected = 0;
  for (int i = 0; i < 100; ++i) {
    const auto s = testing::random_scene(rng);
    const auto obs = observations(s, 80, 0.3, rng);
    const auto att = testing::noisy_attitude(s.map_from_cam.R, deg_to_rad(0.3), deg_to_rad(3.0), rng);
    const auto r = refine_pose(s.camera, obs, s.map_from_cam, i % 2 ? &att : nullptr);
    INFO(r.why);
    // The staged solve (gravity held first) may end in a basin no better than the
    // start, which the acceptance test then rejects (seen once in 100 under clang -O1
    // with ASan): a legitimate outcome, but it must stay rare.
    if (r.reason == Reason::kRejected) {
      ++rejected;
      continue;
    }
    REQUIRE(r.reason == Reason::kOk);
    REQUIRE(r.has_covariance);
    CHECK((r.covariance - r.covariance.transpose()).norm() <= 1e-12 * r.covariance.norm());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(r.covariance);
    CHECK(es.eigenvalues().minCoeff() > 0.0);
  }
  CHECK(rejected <= 2);
}

TEST_CASE("refinement: reported sigma is calibrated", "[refinement][property]") {
  // 68% of the errors must fall within 1 reported sigma, per axis (x, y, z, and
  // the three rotation axes). 1500 samples: the fraction's own sd is 1.2%.
  std::mt19937 rng(406);
  const int n = 1500;
  std::array<int, 6> inside{};
  int used = 0;
  for (int i = 0; i < n; ++i) {
    testing::SceneOptions so;
    so.max_tilt_rad = deg_to_rad(35.0);
    const auto s = testing::random_scene(rng, so);
    const auto obs = observations(s, 100, 0.3, rng);
    const auto att = testing::noisy_attitude(s.map_from_cam.R, deg_to_rad(0.3), deg_to_rad(3.0), rng);
    const auto r = refine_pose(s.camera, obs, testing::perturbed(s.map_from_cam, deg_to_rad(0.5), 0.02, rng), &att);
    if (r.reason != Reason::kOk || !r.has_covariance) continue;
    ++used;
    Eigen::Matrix<double, 6, 1> err;
    err.head<3>() = r.map_from_cam.t - s.map_from_cam.t;
    const Eigen::AngleAxisd aa(s.map_from_cam.R * r.map_from_cam.R.transpose());  // truth = Exp(err) * estimate
    err.tail<3>() = aa.angle() * aa.axis();
    for (int k = 0; k < 6; ++k)
      if (std::abs(err[k]) <= std::sqrt(r.covariance(k, k))) ++inside[k];
  }
  REQUIRE(used > n * 0.95);
  for (int k = 0; k < 6; ++k) {
    const double f = static_cast<double>(inside[k]) / used;
    INFO("axis " << k << ": " << f << " within 1 sigma (" << used << " samples)");
    CHECK(f > 0.63);
    CHECK(f < 0.73);
  }
}

TEST_CASE("crlb: matches the refinement's Monte Carlo scatter on one scene", "[crlb][refinement]") {
  std::mt19937 rng(407);
  testing::SceneOptions so;
  so.min_tilt_rad = deg_to_rad(15.0);
  so.max_tilt_rad = deg_to_rad(25.0);
  const auto s = testing::random_scene(rng, so);
  AttitudeMeasurement prior;  // 0.3 deg gravity, 3 deg compass
  const int points = 120;
  const auto bound = pose_crlb(s.camera, s.lamp_positions, s.lamp_radius, s.map_from_cam, points, 0.3, &prior);
  REQUIRE(bound.ok());
  double se = 0.0;
  int m = 0;
  for (int i = 0; i < 400; ++i) {
    std::vector<LampObservation> obs;
    for (const auto& L : s.lamp_positions) {
      LampObservation o;
      o.lamp_position_m = L;
      o.lamp_radius_m = s.lamp_radius;
      o.rim_points_px = testing::noisy_rim_pixels(s.camera, s.map_from_cam, L, s.lamp_radius, points, 0.3, rng);
      obs.push_back(o);
    }
    const auto att = testing::noisy_attitude(s.map_from_cam.R, prior.gravity_sigma_rad, prior.yaw_sigma_rad, rng);
    const auto r = refine_pose(s.camera, obs, s.map_from_cam, &att);
    if (r.reason != Reason::kOk) continue;
    se += (r.map_from_cam.t - s.map_from_cam.t).squaredNorm();
    ++m;
  }
  REQUIRE(m > 390);
  const double rmse = std::sqrt(se / m);
  INFO("rmse " << rmse << " m, bound " << bound.position_rmse_bound_m << " m");
  // An efficient estimator: ratio 1 up to the Monte Carlo scatter (~4% here).
  CHECK(rmse / bound.position_rmse_bound_m > 0.88);
  CHECK(rmse / bound.position_rmse_bound_m < 1.12);
}

TEST_CASE("crlb: distortion-aware and monotone in the noise", "[crlb]") {
  std::mt19937 rng(408);
  const auto s = testing::random_scene(rng);
  AttitudeMeasurement prior;
  const auto a = pose_crlb(s.camera, s.lamp_positions, s.lamp_radius, s.map_from_cam, 100, 0.3, &prior);
  const auto b = pose_crlb(s.camera, s.lamp_positions, s.lamp_radius, s.map_from_cam, 100, 0.6, &prior);
  const auto c = pose_crlb(s.camera, s.lamp_positions, s.lamp_radius, s.map_from_cam, 400, 0.3, &prior);
  const auto d = pose_crlb(s.camera, s.lamp_positions, s.lamp_radius, s.map_from_cam, 100, 0.3, nullptr);
  REQUIRE((a.ok() && b.ok() && c.ok() && d.ok()));
  CHECK(b.position_rmse_bound_m > a.position_rmse_bound_m);
  CHECK(c.position_rmse_bound_m < a.position_rmse_bound_m);
  CHECK(d.position_rmse_bound_m > a.position_rmse_bound_m);  // the sensor only adds information
  CHECK((a.covariance_bound - a.covariance_bound.transpose()).norm() < 1e-12 * a.covariance_bound.norm());
  CHECK_FALSE(pose_crlb(s.camera, s.lamp_positions, -1.0, s.map_from_cam, 100, 0.3, &prior).ok());
}

TEST_CASE("refinement: the prior bound is a chi-square test of the sensor's stated error", "[refinement]") {
  // The sensor is k sigma off the true tilt, the rims are informative (1-1.5 m):
  // the refinement finds the true tilt, so the attitude test sees ~k sigma. With
  // the default rate 1e-5 (3 dof: 5.09 sigma) 4.5 sigma is accepted (a 4-sigma
  // rule rejected 1 in 3000 correct fixes: the 2-D tilt error is Rayleigh), 7 is not.
  std::mt19937 rng(404);
  testing::SceneOptions so;
  so.min_depth = 1.0;
  so.max_depth = 1.5;
  const double sigma = deg_to_rad(0.3);
  for (int i = 0; i < 10; ++i) {
    const auto s = testing::random_scene(rng, so);
    const auto obs = observations(s, 200, 0.3, rng);
    for (const double k : {4.5, 7.0}) {
      AttitudeMeasurement att;
      att.R_map_cam = Eigen::AngleAxisd(k * sigma, Eigen::Vector3d::UnitX()).toRotationMatrix() * s.map_from_cam.R;
      att.gravity_sigma_rad = sigma;
      att.yaw_sigma_rad = deg_to_rad(3.0);
      att.has_yaw = true;
      const auto r = refine_pose(s.camera, obs, s.map_from_cam, &att);
      INFO("k = " << k << ": " << r.why);
      if (k < 5.0) {
        CHECK(r.reason == Reason::kOk);
        CHECK((r.map_from_cam.t - s.map_from_cam.t).norm() < 0.01);
      } else {
        CHECK(r.reason == Reason::kRejected);
        CHECK(r.why.find("sigma from the sensor") != std::string::npos);
      }
    }
  }
  RefinementOptions o;
  for (const double p : {0.0, 1.0, -1e-3}) {
    o.prior_bound_probability = p;
    const auto s = testing::random_scene(rng, so);
    const auto att = testing::noisy_attitude(s.map_from_cam.R, sigma, deg_to_rad(3.0), rng);
    CHECK(refine_pose(s.camera, observations(s, 50, 0.3, rng), s.map_from_cam, &att, o).reason == Reason::kInvalidInput);
  }
}

namespace {

// A camera turning at w (camera frame, constant) and moving at v (map frame) from
// the pose `p0` at the frame's timestamp, and each rim point projected from the pose
// at its own line's time: the fixed point line = row(project(pose(line), X)),
// iterated here independently of the refinement (which never projects).
struct MovingCase {
  Pose p0;
  Eigen::Vector3d w, v;
  Pose at(const Camera& cam, double line) const {
    const double tau = line * cam.line_time_s;
    return Pose{p0.R * testing::small_rotation(w * tau), p0.t + v * tau};
  }
  ReadoutMotion motion() const {
    ReadoutMotion m;
    m.angular_velocity_rad_s = w;
    m.velocity_mps = v;
    m.velocity_covariance = 0.01 * Eigen::Matrix3d::Identity();
    return m;
  }
};

std::vector<LampObservation> moving_observations(const testing::Scene& s, const MovingCase& mc, int points,
                                                 double sigma_px, std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<LampObservation> obs;
  for (const auto& L : s.lamp_positions) {
    LampObservation o;
    o.lamp_position_m = L;
    o.lamp_radius_m = s.lamp_radius;
    for (int k = 0; k < points; ++k) {
      const double th = 2.0 * kPi * k / points;
      const Eigen::Vector3d X = L + s.lamp_radius * Eigen::Vector3d(std::cos(th), std::sin(th), 0.0);
      double line = 540.0;
      std::optional<Eigen::Vector2d> px;
      for (int it = 0; it < 8; ++it) {
        px = project(s.camera, mc.at(s.camera, line).to_camera(X));
        if (!px) break;
        line = px->y();
      }
      if (px) o.rim_points_px.push_back(*px + sigma_px * Eigen::Vector2d(N(rng), N(rng)));
    }
    obs.push_back(o);
  }
  return obs;
}

}  // namespace

TEST_CASE("refinement: a moving camera's residuals vanish at the frame-time pose", "[refinement][motion]") {
  // Exact per-line points: the per-line model's residuals are ~0 at the truth, the
  // frame-as-one-pose model's are pixels; with distortion too.
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    testing::SceneOptions so;
    so.lamps = 3;
    auto s = testing::random_scene(rng, so);
    if (trial % 2) s.camera.distortion << -0.12, 0.05, 0.0008, -0.0005, 0.0, 0.0, 0.0, 0.0;
    MovingCase mc{s.map_from_cam, deg_to_rad(150.0) * Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized(),
                  1.5 * Eigen::Vector3d(U(rng), U(rng), 0.3 * U(rng)).normalized()};
    const auto obs = moving_observations(s, mc, 120, 0.0, rng);
    const ReadoutMotion m = mc.motion();
    Eigen::VectorXd r_moving, r_still;
    RefinementOptions o;
    REQUIRE(refinement_residuals(s.camera, obs, s.map_from_cam, nullptr, &m, o, &r_moving, nullptr));
    REQUIRE(refinement_residuals(s.camera, obs, s.map_from_cam, nullptr, o, &r_still, nullptr));
    // Whitened by 0.3 px: 0.05 is 0.015 px, what the rotation to first order across each
    // lamp's lines leaves at 150 deg/s (src/motion_local.hpp; measured: <= 0.004 px).
    CHECK(r_moving.lpNorm<Eigen::Infinity>() < 0.05);
    CHECK(r_still.lpNorm<Eigen::Infinity>() > 3.0);
  }
}

TEST_CASE("refinement: a moving camera's pose at the frame time is recovered", "[refinement][motion][property]") {
  // 0.3 px noise, 2 lamps, gravity + compass at the frame time, 130-200 deg/s and
  // 1 m/s: the per-line model is as accurate as the still model on a still camera
  // in the same scenes (same noise), the one-pose model is several times worse.
  std::mt19937 rng(32);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<double> err_moving, err_one_pose, err_still_camera;
  int n = 0;
  while (n < 60) {
    testing::SceneOptions so;
    so.lamps = 2;
    const auto s = testing::random_scene(rng, so);
    MovingCase mc{s.map_from_cam, deg_to_rad(130.0 + 70.0 * U(rng)) * Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized(),
                  Eigen::Vector3d(U(rng), U(rng), 0.2 * U(rng)).normalized()};
    const auto obs = moving_observations(s, mc, 200, 0.3, rng);
    const auto still_obs = observations(s, 200, 0.3, rng);
    bool ok = true;
    for (const auto& o : obs) ok = ok && o.rim_points_px.size() == 200;
    if (!ok) continue;
    const AttitudeMeasurement att = testing::noisy_attitude(s.map_from_cam.R, deg_to_rad(0.3), deg_to_rad(3.0), rng);
    const ReadoutMotion m = mc.motion();
    const Pose start = testing::perturbed(s.map_from_cam, deg_to_rad(0.5), 0.01, rng);
    const auto a = refine_pose(s.camera, obs, start, &att, &m);
    const auto b = refine_pose(s.camera, obs, start, &att);
    const auto c = refine_pose(s.camera, still_obs, start, &att);
    REQUIRE(a.reason == Reason::kOk);
    REQUIRE(c.reason == Reason::kOk);
    err_moving.push_back((a.map_from_cam.t - s.map_from_cam.t).norm());
    err_still_camera.push_back((c.map_from_cam.t - s.map_from_cam.t).norm());
    // The one-pose model on the moving camera's points (the start when it is rejected).
    err_one_pose.push_back((b.map_from_cam.t - s.map_from_cam.t).norm());
    // The velocity's uncertainty is in the covariance: + mean(tau)^2 * 0.01 (m/s)^2 per axis.
    double tau = 0.0, count = 0.0;
    for (const auto& o : obs)
      for (const auto& p : o.rim_points_px) tau += readout_time_s(s.camera, p), count += 1.0;
    tau /= count;
    CHECK(a.covariance.topLeftCorner<3, 3>().trace() >= 3.0 * 0.01 * tau * tau);
    ++n;
  }
  const auto quantile = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(q * (v.size() - 1))];
  };
  CHECK(quantile(err_moving, 0.5) < 1.25 * quantile(err_still_camera, 0.5) + 0.0003);
  CHECK(quantile(err_moving, 0.9) < 1.25 * quantile(err_still_camera, 0.9) + 0.0005);
  CHECK(quantile(err_one_pose, 0.5) > 2.0 * quantile(err_moving, 0.5));
}

TEST_CASE("refinement: a still readout motion gives the still answer bit for bit", "[refinement][motion]") {
  std::mt19937 rng(33);
  const auto s = testing::random_scene(rng, testing::SceneOptions{});
  const auto obs = observations(s, 150, 0.3, rng);
  const AttitudeMeasurement att = testing::noisy_attitude(s.map_from_cam.R, deg_to_rad(0.3), deg_to_rad(3.0), rng);
  const Pose start = testing::perturbed(s.map_from_cam, deg_to_rad(0.3), 0.005, rng);
  ReadoutMotion still;
  const auto a = refine_pose(s.camera, obs, start, &att, &still);
  const auto b = refine_pose(s.camera, obs, start, &att);
  REQUIRE(a.reason == Reason::kOk);
  CHECK(a.map_from_cam.t == b.map_from_cam.t);
  CHECK(a.map_from_cam.R == b.map_from_cam.R);
  CHECK(a.covariance == b.covariance);
  // A NaN in the motion is invalid input, not a NaN out.
  ReadoutMotion bad;
  bad.velocity_mps.x() = std::nan("");
  const auto c = refine_pose(s.camera, obs, start, &att, &bad);
  CHECK(c.reason == Reason::kInvalidInput);
  CHECK(finite_pose(c.map_from_cam));
}
