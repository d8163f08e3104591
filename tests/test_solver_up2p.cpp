// The upright two-point solver on lamp centres (solvers/up2p.hpp), against
// centres projected with the Camera model and ellipse centres of the exact disk
// image (scenes.hpp), over random poses.
#include <vlcloc/solvers/up2p.hpp>

#include <support/scenes.hpp>

#include <catch2/catch.hpp>

#include <limits>
#include <random>
#include <vector>

using namespace vlcloc;

namespace {
// The truth's attitude with its yaw turned by `yaw_error` (a compass that is off).
AttitudeMeasurement attitude_of(const Pose& truth, double yaw_error, bool has_yaw = true) {
  AttitudeMeasurement a;
  a.R_map_cam = rot_z(yaw_error) * truth.R;
  a.has_yaw = has_yaw;
  return a;
}
}  // namespace

TEST_CASE("solve_up2p_centres: exact for point sources, any compass error", "[up2p][property]") {
  std::mt19937 rng(1601);
  std::uniform_real_distribution<double> U(-kPi, kPi);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(40.0);
  double worst_t = 0.0, worst_R = 0.0, worst_yaw = 0.0;
  for (int i = 0; i < 5000; ++i) {
    const auto s = testing::random_scene(rng, o);
    std::array<LampCentreObservation, 2> obs;
    for (int k = 0; k < 2; ++k) {
      const auto px = project(s.camera, s.map_from_cam.to_camera(s.lamp_positions[k]));
      REQUIRE(px);
      obs[k] = {*px, s.lamp_positions[k], 0.0};
    }
    const double yaw_error = U(rng);
    const auto sol = solve_up2p_centres(s.camera.K, {obs[0], obs[1]}, attitude_of(s.map_from_cam, yaw_error));
    INFO(sol.why);
    REQUIRE(sol.ok());
    CHECK(sol.count == 1);  // one ceiling: the mirror solution is above it
    worst_t = std::max(worst_t, (sol.best().map_from_cam.t - s.map_from_cam.t).norm());
    worst_R = std::max(worst_R, testing::rotation_error_rad(sol.best().map_from_cam.R, s.map_from_cam.R));
    worst_yaw = std::max(worst_yaw, std::abs(wrap_pi(sol.best().compass_disagreement_rad + yaw_error)));
    CHECK(sol.best().residual_px < 1e-6);
  }
  CHECK(worst_t < 1e-9);
  CHECK(worst_R < 1e-9);
  CHECK(worst_yaw < 1e-9);
}

TEST_CASE("solve_up2p_centres: disk lamps at their ellipse centres, bias corrected", "[up2p][property]") {
  std::mt19937 rng(1602);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(40.0);
  o.lamp_radius = 0.1;
  double worst_t = 0.0, worst_naive = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const auto s = testing::random_scene(rng, o);
    const LampCentreObservation a{s.ellipses[0].center_px, s.lamp_positions[0], s.lamp_radius};
    const LampCentreObservation b{s.ellipses[1].center_px, s.lamp_positions[1], s.lamp_radius};
    const auto att = attitude_of(s.map_from_cam, 0.1);
    const auto sol = solve_up2p_centres(s.camera.K, {a, b}, att);
    REQUIRE(sol.ok());
    worst_t = std::max(worst_t, (sol.best().map_from_cam.t - s.map_from_cam.t).norm());
    LampCentreObservation a0 = a, b0 = b;
    a0.lamp_radius_m = b0.lamp_radius_m = 0.0;
    const auto naive = solve_up2p_centres(s.camera.K, {a0, b0}, att);
    REQUIRE(naive.ok());
    worst_naive = std::max(worst_naive, (naive.best().map_from_cam.t - s.map_from_cam.t).norm());
  }
  CHECK(worst_t < 1e-9);
  CHECK(worst_naive > 1e-4);  // the offset matters at these sizes
}

TEST_CASE("solve_up2p_centres: lamps at two heights, both solutions, the compass decides", "[up2p][ambiguous]") {
  std::mt19937 rng(1603);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int two = 0, truth_first = 0, truth_found = 0, runs = 0;
  for (int i = 0; i < 3000; ++i) {
    Camera cam = testing::test_camera();
    Pose truth;
    truth.R = testing::upward_camera_rotation(2.0 * kPi * U(rng), deg_to_rad(30.0) * U(rng), 2.0 * kPi * U(rng));
    truth.t = Eigen::Vector3d(U(rng), U(rng), 0.5 * U(rng));
    std::array<LampCentreObservation, 2> obs;
    bool ok = true;
    for (int k = 0; k < 2 && ok; ++k) {
      const Eigen::Vector2d px(cam.width * (0.1 + 0.8 * U(rng)), cam.height * (0.1 + 0.8 * U(rng)));
      const Eigen::Vector3d ray = truth.R * (cam.K.inverse() * px.homogeneous());
      if (!(ray.z() > 0.2)) ok = false;
      const double z = 2.0 + 3.0 * U(rng);
      obs[k] = {px, truth.t + ray * ((z - truth.t.z()) / ray.z()), 0.0};
    }
    if (!ok) continue;
    ++runs;
    const double compass_error = deg_to_rad(5.0) * (2.0 * U(rng) - 1.0);
    const auto sol = solve_up2p_centres(cam.K, {obs[0], obs[1]}, attitude_of(truth, compass_error));
    REQUIRE(sol.ok());
    two += sol.count == 2;
    bool found = false;
    for (int p = 0; p < sol.count; ++p) found = found || (sol.poses[p].map_from_cam.t - truth.t).norm() < 1e-8;
    truth_found += found;
    truth_first += (sol.best().map_from_cam.t - truth.t).norm() < 1e-8;
    // Without a compass, two solutions are kAmbiguous with both poses filled.
    const auto blind = solve_up2p_centres(cam.K, {obs[0], obs[1]}, attitude_of(truth, compass_error, false));
    CHECK(blind.count == sol.count);
    CHECK((blind.count == 2 ? blind.reason == Reason::kAmbiguous : blind.ok()));
  }
  CHECK(truth_found == runs);
  CHECK(two > 0);  // the second-solution branch is exercised (146 of 3000 scenes with seed 1603)
  CHECK(truth_first >= runs * 99 / 100);
}

TEST_CASE("solve_up2p_centres: noisy centres and a noisy gravity", "[up2p][noise]") {
  std::mt19937 rng(1604);
  std::normal_distribution<double> N(0.0, 1.0);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(30.0);
  std::vector<double> err;
  for (int i = 0; i < 1000; ++i) {
    const auto s = testing::random_scene(rng, o);
    std::array<LampCentreObservation, 2> obs;
    for (int k = 0; k < 2; ++k)
      obs[k] = {s.ellipses[k].center_px + 0.5 * Eigen::Vector2d(N(rng), N(rng)), s.lamp_positions[k], s.lamp_radius};
    const Eigen::Vector3d tilt_error(deg_to_rad(0.3) * N(rng), deg_to_rad(0.3) * N(rng), 0.0);
    AttitudeMeasurement att = attitude_of(s.map_from_cam, deg_to_rad(3.0) * N(rng));
    att.R_map_cam = Eigen::AngleAxisd(tilt_error.norm(), tilt_error.normalized()).toRotationMatrix() * att.R_map_cam;
    const auto sol = solve_up2p_centres(s.camera.K, {obs[0], obs[1]}, att);
    REQUIRE(sol.ok());
    REQUIRE(std::isfinite(sol.best().map_from_cam.t.norm()));
    err.push_back((sol.best().map_from_cam.t - s.map_from_cam.t).norm());
  }
  // 0.3 deg of gravity at 1-3 m is ~1 cm; 0.5 px at f = 1400 a few mm.
  CHECK(testing::percentile(err, 0.5) < 0.02);
}

TEST_CASE("solve_up2p_centres: degenerate input gives a reason, never a NaN", "[up2p][degenerate]") {
  const Camera cam = testing::test_camera();
  Pose truth;
  truth.R = testing::upward_camera_rotation(0.3, 0.2, 1.0);
  truth.t = Eigen::Vector3d(0.1, 0.2, 1.0);
  const AttitudeMeasurement att = attitude_of(truth, 0.0);
  const auto at = [&](const Eigen::Vector3d& X) {
    return LampCentreObservation{lamp_image_center_px(cam.K, truth, X, 0.0).value(), X, 0.0};
  };
  const auto a = at({0.3, 0.1, 3.0}), b = at({-0.5, 0.4, 3.0});
  CHECK(solve_up2p_centres(cam.K, {a, b}, att).ok());
  // One lamp twice / two lamps on one vertical.
  CHECK(solve_up2p_centres(cam.K, {a, a}, att).reason == Reason::kDegenerateGeometry);
  LampCentreObservation c = b;
  c.lamp_position_m = a.lamp_position_m + Eigen::Vector3d(0, 0, 0.5);
  CHECK(solve_up2p_centres(cam.K, {a, c}, att).reason == Reason::kDegenerateGeometry);
  // Two distinct lamps whose centres coincide in the image.
  c = b;
  c.center_px = a.center_px;
  CHECK(solve_up2p_centres(cam.K, {a, c}, att).reason == Reason::kDegenerateGeometry);
  // Lamps below the camera (gravity says the rays point down).
  AttitudeMeasurement flipped = att;
  flipped.R_map_cam = rot_x(kPi) * att.R_map_cam;
  const auto f = solve_up2p_centres(cam.K, {a, b}, flipped);
  CHECK(f.reason == Reason::kDegenerateGeometry);
  // Bad attitude, NaN, bad K.
  AttitudeMeasurement bad = att;
  bad.R_map_cam(0, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK(solve_up2p_centres(cam.K, {a, b}, bad).reason == Reason::kInvalidInput);
  c = b;
  c.center_px.y() = std::numeric_limits<double>::infinity();
  CHECK(solve_up2p_centres(cam.K, {a, c}, att).reason == Reason::kInvalidInput);
  Eigen::Matrix3d Kb = cam.K;
  Kb(2, 2) = 0.0;
  CHECK(solve_up2p_centres(Kb, {a, b}, att).reason == Reason::kInvalidInput);
}
