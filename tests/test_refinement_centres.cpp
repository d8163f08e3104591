// The refinement with centre-only lamps (LampObservation::center_px): a 2-D point
// residual beside the rim points, in both backends. Measured centres come from an
// independent construction: the area centroid of the polygon of densely sampled rim
// points projected through the full camera model (what a blob centroid measures).
#include <vlcloc/refinement.hpp>

#include <support/rim_points.hpp>
#include <support/scenes.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <random>

using namespace vlcloc;

namespace {

Eigen::Vector2d raw_centroid(const Camera& cam, const Pose& pose, const Eigen::Vector3d& c, double r, int n = 4000) {
  std::vector<Eigen::Vector2d> p;
  for (int k = 0; k < n; ++k) {
    const double th = 2.0 * kPi * k / n;
    p.push_back(project(cam, pose.to_camera(c + r * Eigen::Vector3d(std::cos(th), std::sin(th), 0.0))).value());
  }
  double A = 0.0;
  Eigen::Vector2d C = Eigen::Vector2d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d& a = p[k];
    const Eigen::Vector2d& b = p[(k + 1) % n];
    const double cr = a.x() * b.y() - b.x() * a.y();
    A += cr;
    C += (a + b) * cr;
  }
  return C / (3.0 * A);
}

// Lamps [0, conics) with rim points, the rest centre-only (centroid + noise).
std::vector<LampObservation> mixed(const testing::Scene& s, int conics, double rim_sigma, double centre_sigma,
                                   std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<LampObservation> obs;
  for (std::size_t k = 0; k < s.lamp_positions.size(); ++k) {
    LampObservation o;
    o.lamp_position_m = s.lamp_positions[k];
    o.lamp_radius_m = s.lamp_radius;
    if (static_cast<int>(k) < conics) {
      o.rim_points_px =
          testing::noisy_rim_pixels(s.camera, s.map_from_cam, o.lamp_position_m, o.lamp_radius_m, 100, rim_sigma, rng);
    } else {
      o.center_px = raw_centroid(s.camera, s.map_from_cam, o.lamp_position_m, o.lamp_radius_m) +
                    centre_sigma * Eigen::Vector2d(N(rng), N(rng));
    }
    obs.push_back(o);
  }
  return obs;
}

testing::SceneOptions scene_options(int lamps) {
  testing::SceneOptions so;
  so.max_tilt_rad = deg_to_rad(35.0);
  so.lamps = lamps;
  so.min_spacing = 0.4;
  so.max_spacing = 1.2;
  return so;
}

}  // namespace

TEST_CASE("refinement, centres: the Jacobian matches central differences", "[refinement][centres]") {
  std::mt19937 rng(1701);
  const double h = 1e-7;
  double worst = 0.0;
  for (int i = 0; i < 60; ++i) {
    auto s = testing::random_scene(rng, scene_options(4));
    if (i % 2) s.camera = testing::distorted_camera();
    const auto obs = mixed(s, i % 3, 0.3, 1.0, rng);
    const auto att = testing::noisy_attitude(s.map_from_cam.R, deg_to_rad(0.3), deg_to_rad(3.0), rng);
    const Pose at = testing::perturbed(s.map_from_cam, deg_to_rad(1.0), 0.03, rng);
    RefinementOptions o;
    Eigen::VectorXd r;
    Eigen::Matrix<double, Eigen::Dynamic, 6> J;
    REQUIRE(refinement_residuals(s.camera, obs, at, &att, o, &r, &J));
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
      Jn.col(k) = (rp - rm) / (2.0 * h);
    }
    for (int k = 0; k < 6; ++k) {
      const double scale = std::max(1e-9, Jn.col(k).lpNorm<Eigen::Infinity>());
      worst = std::max(worst, (J.col(k) - Jn.col(k)).lpNorm<Eigen::Infinity>() / scale);
    }
  }
  // Measured 5.3e-6 (the rim-only test of test_refinement.cpp: < 1e-6); a wrong term
  // would be O(0.1-1).
  CHECK(worst < 1e-5);
}

TEST_CASE("refinement, centres: exact data recovered from a perturbed start, both backends", "[refinement][centres]") {
  std::mt19937 rng(1702);
  double worst_t = 0.0, worst_R = 0.0;
  int runs = 0;
  for (int i = 0; i < 240; ++i) {
    // (conics, lamps, gravity): mixed, centres alone, two centres + gravity, one conic + one centre.
    static const std::array<std::array<int, 3>, 4> kinds{{{2, 4, 1}, {0, 4, 0}, {0, 2, 1}, {1, 2, 0}}};
    const auto& kd = kinds[i % 4];
    const auto s = testing::random_scene(rng, scene_options(kd[1]));
    const auto obs = mixed(s, kd[0], 0.0, 0.0, rng);
    AttitudeMeasurement att;
    att.R_map_cam = s.map_from_cam.R;  // exact sensor
    att.has_yaw = false;
    RefinementOptions o;
    o.function_tolerance = 1e-15;
    o.parameter_tolerance = 1e-14;
    o.max_iterations = 50;
    o.closed_form_start = false;
    const bool ceres = i % 8 >= 4 && refinement_backend_available(RefinementBackend::kCeres);
    o.backend = ceres ? RefinementBackend::kCeres : RefinementBackend::kDense;
    const Pose start = testing::perturbed(s.map_from_cam, deg_to_rad(0.5), 0.01, rng);
    const auto r = refine_pose(s.camera, obs, start, kd[2] ? &att : nullptr, o);
    INFO("kind " << i % 4 << ": " << r.why);
    REQUIRE(r.reason == Reason::kOk);
    CHECK(r.centres_used == kd[1] - kd[0]);
    ++runs;
    worst_t = std::max(worst_t, (r.map_from_cam.t - s.map_from_cam.t).norm());
    worst_R = std::max(worst_R, testing::rotation_error_rad(r.map_from_cam.R, s.map_from_cam.R));
  }
  // The centroid of 4000 rim points is the ellipse's centre to ~1e-6 px.
  CHECK(worst_t < 1e-6);
  CHECK(worst_R < 1e-6);
}

TEST_CASE("refinement, centres: a distorted lens, the centre to first order", "[refinement][centres]") {
  std::mt19937 rng(1703);
  double worst_t = 0.0;
  for (int i = 0; i < 100; ++i) {
    auto s = testing::random_scene(rng, scene_options(4));
    s.camera = testing::distorted_camera();
    const auto obs = mixed(s, 0, 0.0, 0.0, rng);
    RefinementOptions o;
    o.closed_form_start = false;
    const auto r = refine_pose(s.camera, obs, testing::perturbed(s.map_from_cam, deg_to_rad(0.5), 0.01, rng), nullptr, o);
    REQUIRE(r.reason == Reason::kOk);
    worst_t = std::max(worst_t, (r.map_from_cam.t - s.map_from_cam.t).norm());
  }
  // The distorted image's centroid vs the distorted ellipse centre: a second-order
  // term the model leaves out; measured 2.1 mm on this barrel lens (k1 = -0.12) at 1-3 m.
  CHECK(worst_t < 3e-3);
}

TEST_CASE("refinement, centres: dense and Ceres reach the same optimum", "[refinement][centres]") {
  if (!refinement_backend_available(RefinementBackend::kCeres)) {
    WARN("built without Ceres: only the dense backend");
    return;
  }
  std::mt19937 rng(1704);
  RefinementOptions dense, ref;
  dense.function_tolerance = ref.function_tolerance = 1e-14;
  dense.parameter_tolerance = ref.parameter_tolerance = 1e-12;
  dense.max_iterations = ref.max_iterations = 50;
  ref.backend = RefinementBackend::kCeres;
  double worst_t = 0.0, worst_cov = 0.0;
  int both = 0;
  for (int i = 0; i < 100; ++i) {
    auto s = testing::random_scene(rng, scene_options(4));
    if (i % 2) s.camera = testing::distorted_camera();
    const auto obs = mixed(s, i % 3, 0.3, 1.0, rng);
    const auto att = testing::noisy_attitude(s.map_from_cam.R, deg_to_rad(0.3), deg_to_rad(3.0), rng);
    const Pose start = testing::perturbed(s.map_from_cam, deg_to_rad(0.5), 0.02, rng);
    const auto a = refine_pose(s.camera, obs, start, &att, dense);
    const auto b = refine_pose(s.camera, obs, start, &att, ref);
    INFO(a.why << " | " << b.why);
    REQUIRE(a.reason == b.reason);
    if (a.reason != Reason::kOk) continue;
    ++both;
    worst_t = std::max(worst_t, (a.map_from_cam.t - b.map_from_cam.t).norm());
    worst_cov = std::max(worst_cov, (a.covariance - b.covariance).norm() / b.covariance.norm());
  }
  CHECK(both > 95);
  CHECK(worst_t < 1e-6);
  CHECK(worst_cov < 1e-4);
}

TEST_CASE("refinement, centres: the covariance is calibrated (Monte Carlo)", "[refinement][centres][property]") {
  // 68% of the errors within 1 reported sigma per axis, on mixed frames (two lamps
  // with rim points, two centre-only lamps with 1 px centres) and on centres alone.
  std::mt19937 rng(1705);
  for (const int conics : {2, 0}) {
    const int n = 800;
    std::array<int, 6> inside{};
    int used = 0;
    for (int i = 0; i < n; ++i) {
      const auto s = testing::random_scene(rng, scene_options(4));
      const auto obs = mixed(s, conics, 0.3, 1.0, rng);
      const auto att = testing::noisy_attitude(s.map_from_cam.R, deg_to_rad(0.3), deg_to_rad(3.0), rng);
      RefinementOptions o;
      const auto r = refine_pose(s.camera, obs, testing::perturbed(s.map_from_cam, deg_to_rad(0.3), 0.01, rng), &att, o);
      if (r.reason != Reason::kOk || !r.has_covariance) continue;
      ++used;
      Eigen::Matrix<double, 6, 1> err;
      err.head<3>() = r.map_from_cam.t - s.map_from_cam.t;
      const Eigen::AngleAxisd aa(s.map_from_cam.R * r.map_from_cam.R.transpose());
      err.tail<3>() = aa.angle() * aa.axis();
      for (int k = 0; k < 6; ++k)
        if (std::abs(err[k]) <= std::sqrt(r.covariance(k, k))) ++inside[k];
    }
    REQUIRE(used > n * 0.95);
    for (int k = 0; k < 6; ++k) {
      const double f = static_cast<double>(inside[k]) / used;
      INFO("conics " << conics << ", axis " << k << ": " << f << " within 1 sigma (" << used << " samples)");
      CHECK(f > 0.62);
      CHECK(f < 0.74);
    }
  }
}

TEST_CASE("refinement, centres: too few constraints and bad centres give a reason", "[refinement][centres]") {
  std::mt19937 rng(1706);
  const auto s = testing::random_scene(rng, scene_options(3));
  auto obs = mixed(s, 0, 0.0, 0.0, rng);
  const Pose start = s.map_from_cam;
  AttitudeMeasurement att;
  att.R_map_cam = s.map_from_cam.R;
  att.has_yaw = false;
  std::vector<LampObservation> two(obs.begin(), obs.begin() + 2);
  CHECK(refine_pose(s.camera, two, start, nullptr).reason == Reason::kNotEnoughLamps);
  CHECK(refine_pose(s.camera, two, start, &att).reason == Reason::kOk);
  std::vector<LampObservation> one(obs.begin(), obs.begin() + 1);
  att.has_yaw = true;
  CHECK(refine_pose(s.camera, one, start, &att).reason == Reason::kNotEnoughLamps);
  obs[1].center_px->x() = std::numeric_limits<double>::quiet_NaN();
  const auto r = refine_pose(s.camera, obs, start, nullptr);
  CHECK(r.reason == Reason::kInvalidInput);
  CHECK(is_finite(r.map_from_cam.t));
  RefinementOptions bad;
  bad.center_sigma_px = 0.0;
  obs[1].center_px->x() = 500.0;
  CHECK(refine_pose(s.camera, obs, start, nullptr, bad).reason == Reason::kInvalidInput);
}

namespace {

// A camera turning at w (camera frame) and moving at v (map frame) from p0 at the
// frame's timestamp; a map point seen at its own line: the fixed point line =
// row(project(pose(line), X)), iterated here independently of the refinement.
struct Moving {
  Pose p0;
  Eigen::Vector3d w, v;
  Pose at(const Camera& cam, double line) const {
    const double tau = line * cam.line_time_s;
    return Pose{p0.R * testing::small_rotation(w * tau), p0.t + v * tau};
  }
  std::optional<Eigen::Vector2d> seen(const Camera& cam, const Eigen::Vector3d& X) const {
    double line = 0.5 * cam.height;
    std::optional<Eigen::Vector2d> px;
    for (int it = 0; it < 12; ++it) {
      px = project(cam, at(cam, line).to_camera(X));
      if (!px) return std::nullopt;
      line = px->y();
    }
    return px;
  }
};

// Lamps [0, conics) with rim points, the rest centre-only: the area centroid of the
// rim polygon, each rim point seen at its own line (what a blob centroid measures on
// a rolling shutter).
std::vector<LampObservation> moving_mixed(const testing::Scene& s, const Moving& mv, int conics) {
  std::vector<LampObservation> obs;
  for (std::size_t k = 0; k < s.lamp_positions.size(); ++k) {
    LampObservation o;
    o.lamp_position_m = s.lamp_positions[k];
    o.lamp_radius_m = s.lamp_radius;
    const int n = static_cast<int>(k) < conics ? 150 : 2000;
    std::vector<Eigen::Vector2d> rim;
    for (int i = 0; i < n; ++i) {
      const double th = 2.0 * kPi * i / n;
      if (const auto px =
              mv.seen(s.camera, o.lamp_position_m + o.lamp_radius_m * Eigen::Vector3d(std::cos(th), std::sin(th), 0.0)))
        rim.push_back(*px);
    }
    if (static_cast<int>(rim.size()) != n) return {};
    if (static_cast<int>(k) < conics) {
      o.rim_points_px = rim;
    } else {
      double A = 0.0;
      Eigen::Vector2d C = Eigen::Vector2d::Zero();
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector2d& a = rim[static_cast<std::size_t>(i)];
        const Eigen::Vector2d& b = rim[static_cast<std::size_t>((i + 1) % n)];
        const double cr = a.x() * b.y() - b.x() * a.y();
        A += cr;
        C += (a + b) * cr;
      }
      o.center_px = C / (3.0 * A);
    }
    obs.push_back(o);
  }
  return obs;
}

}  // namespace

TEST_CASE("refinement, centres: a moving camera's centre is seen from its line's pose",
          "[refinement][centres][motion]") {
  // 150 deg/s and 1.5 m/s. A rolling shutter shears and stretches the disk's image
  // along the readout. To first order (image motion uniform over the disk) that map
  // is affine about the centre's line and keeps the centroid; what is left is second
  // order, the motion's change across the disk (a roll's displacement grows with the
  // distance from the principal point): rate x the disk's readout time x its radius,
  // 2.6 rad/s x 3 ms x 50 px ~ 0.2 px (measured 0.16 px worst), while the frame as
  // one pose misses by the whole motion since the timestamp (pixels).
  std::mt19937 rng(1711);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double worst_moving = 0.0, least_one_pose = 1e300, worst_t = 0.0, least_one_pose_t = 1e300;
  int runs = 0;
  for (int trial = 0; trial < 40 && runs < 20; ++trial) {
    const auto s = testing::random_scene(rng, scene_options(4));
    const Moving mv{s.map_from_cam, deg_to_rad(150.0) * Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized(),
                    1.5 * Eigen::Vector3d(U(rng), U(rng), 0.3 * U(rng)).normalized()};
    const auto obs = moving_mixed(s, mv, trial % 2 ? 2 : 0);  // mixed, and centres alone
    if (obs.empty()) continue;
    ReadoutMotion m;
    m.angular_velocity_rad_s = mv.w;
    m.velocity_mps = mv.v;
    m.velocity_covariance = 0.01 * Eigen::Matrix3d::Identity();
    RefinementOptions o;
    Eigen::VectorXd r_moving, r_still;
    REQUIRE(refinement_residuals(s.camera, obs, s.map_from_cam, nullptr, &m, o, &r_moving, nullptr));
    REQUIRE(refinement_residuals(s.camera, obs, s.map_from_cam, nullptr, o, &r_still, nullptr));
    // The centres' rows are the last 2 per centre lamp (whitened by center_sigma_px).
    const int centres = static_cast<int>(obs.size()) - (trial % 2 ? 2 : 0);
    const Eigen::Index tail = 2 * centres;
    worst_moving = std::max(worst_moving, r_moving.tail(tail).lpNorm<Eigen::Infinity>() * o.center_sigma_px);
    least_one_pose = std::min(least_one_pose, r_still.tail(tail).lpNorm<Eigen::Infinity>() * o.center_sigma_px);
    // Exact data from a perturbed start: the pose at the frame's timestamp.
    o.closed_form_start = false;
    o.function_tolerance = 1e-15;
    o.parameter_tolerance = 1e-14;
    o.max_iterations = 50;
    const bool ceres = runs % 2 && refinement_backend_available(RefinementBackend::kCeres);
    o.backend = ceres ? RefinementBackend::kCeres : RefinementBackend::kDense;
    const Pose start = testing::perturbed(s.map_from_cam, deg_to_rad(0.5), 0.01, rng);
    const auto r = refine_pose(s.camera, obs, start, nullptr, &m, o);
    const auto one = refine_pose(s.camera, obs, start, nullptr, o);
    INFO(r.why);
    REQUIRE(r.reason == Reason::kOk);
    worst_t = std::max(worst_t, (r.map_from_cam.t - s.map_from_cam.t).norm());
    if (one.reason == Reason::kOk) least_one_pose_t = std::min(least_one_pose_t, (one.map_from_cam.t - s.map_from_cam.t).norm());
    ++runs;
  }
  REQUIRE(runs >= 10);
  INFO("centre miss at the truth: per-line " << worst_moving << " px, one pose at least " << least_one_pose
                                               << " px; position error: per-line " << worst_t << " m, one pose at least "
                                               << least_one_pose_t << " m");
  CHECK(worst_moving < 0.3);  // second order, below the default center_sigma_px
  CHECK(least_one_pose > 30.0 * worst_moving);
  CHECK(worst_t < 0.1 * least_one_pose_t);
}
