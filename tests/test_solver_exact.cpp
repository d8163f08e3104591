#include <vlcloc/conic_fit.hpp>
#include <vlcloc/solvers/exact.hpp>
#include <vlcloc/solvers/patent.hpp>

#include <support/scenes.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <limits>
#include <random>
#include <vector>

using namespace vlcloc;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_finite(const ExactSolution& s) {
  CHECK(is_finite(s.map_from_cam.R));
  CHECK(is_finite(s.map_from_cam.t));
  CHECK(!std::isnan(s.residual_px));
  CHECK(is_finite(s.yaw_rad));
  CHECK(is_finite(s.compass_disagreement_rad));
}
}  // namespace

TEST_CASE("locate_lamp_gravity: lamp centre and relative position are exact", "[exact]") {
  std::mt19937 rng(301);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(45.0);
  for (int i = 0; i < 1000; ++i) {
    const auto s = testing::random_scene(rng, o);
    const Eigen::Matrix3d& K = s.camera.K;
    const auto rel = locate_lamp_gravity(K, s.conics[0], s.map_from_cam.R, s.lamp_radius);
    REQUIRE(rel.ok());
    // Independent: the lamp centre projected by the pose, and its offset in the map.
    const Eigen::Vector3d Xc = s.map_from_cam.to_camera(s.lamp_positions[0]);
    const Eigen::Vector2d centre_px = (K * (Xc / Xc.z())).head<2>();
    CHECK((rel.center_px - centre_px).norm() < 1e-6);
    CHECK((rel.p_grav_m - (s.lamp_positions[0] - s.map_from_cam.t)).norm() < 1e-9);
    // The up-only overload: same range and height, any yaw.
    const auto rel_up = locate_lamp_gravity(K, s.conics[0], up_in_camera(s.map_from_cam.R), s.lamp_radius);
    REQUIRE(rel_up.ok());
    CHECK(std::abs(rel_up.range_m - rel.range_m) < 1e-9);
    CHECK(std::abs(rel_up.p_grav_m.z() - rel.p_grav_m.z()) < 1e-9);
  }
}

TEST_CASE("solve_two_lamp_exact: exact on 10,000 noise-free poses (any, pitch-only, roll-only, level)",
          "[exact][property]") {
  std::mt19937 rng(302);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  struct Case {
    testing::SceneOptions::TiltKind kind;
    double max_tilt_deg;
    int count;
  };
  const Case cases[] = {{testing::SceneOptions::TiltKind::kAny, 45.0, 4000},
                        {testing::SceneOptions::TiltKind::kPitchOnly, 45.0, 2500},
                        {testing::SceneOptions::TiltKind::kRollOnly, 45.0, 2500},
                        {testing::SceneOptions::TiltKind::kAny, 0.0, 1000}};
  double max_pos = 0.0, max_rot = 0.0, max_yaw = 0.0, max_res = 0.0;
  int patent_failed = 0, total = 0;
  std::vector<double> patent_err;
  for (const auto& c : cases) {
    testing::SceneOptions o;
    o.max_tilt_rad = deg_to_rad(c.max_tilt_deg);
    o.tilt_kind = c.kind;
    for (int i = 0; i < c.count; ++i) {
      const auto s = testing::random_scene(rng, o);
      const auto obs = testing::exact_observations(s);
      AttitudeMeasurement att;
      // The compass is off by up to 30 degrees: the solver must not need it.
      att.R_map_cam = rot_z(deg_to_rad(30.0) * U(rng)) * s.map_from_cam.R;
      const auto sol = solve_two_lamp_exact(s.camera.K, {obs[0], obs[1]}, att);
      INFO(sol.why);
      REQUIRE(sol.ok());
      max_pos = std::max(max_pos, (sol.map_from_cam.t - s.map_from_cam.t).norm());
      max_rot = std::max(max_rot, testing::rotation_error_rad(sol.map_from_cam.R, s.map_from_cam.R));
      max_yaw = std::max(max_yaw, std::abs(wrap_pi(sol.yaw_rad - yaw_of(s.map_from_cam.R))));
      max_res = std::max(max_res, sol.residual_px);
      CHECK(sol.inlier_mask == 3u);
      // The patent on the same scene (ROLL = 0 and pitch-only are its gaps).
      PatentProblem p;
      p.focal_px = s.camera.fx();
      p.principal_point_px = s.camera.principal_point();
      p.lamp_radius_m = s.lamp_radius;
      p.angles = patent_angles_from_attitude(enu_from_map(0.0) * s.map_from_cam.R);
      for (int k = 0; k < 2; ++k)
        p.lamps[k] = {s.ellipses[k].center_px, s.ellipses[k].semi_major_px, s.lamp_positions[k]};
      const auto ps = solve_two_led_patent(p);
      if (!ps.ok()) ++patent_failed;
      else
        patent_err.push_back((ps.position_m - s.map_from_cam.t).norm());
      ++total;
    }
  }
  WARN("exact: max position error " << max_pos << " m, rotation " << max_rot << " rad, yaw " << max_yaw
                                    << " rad, residual " << max_res << " px; patent: failed in " << patent_failed << " of "
                                    << total << ", median error " << testing::percentile(patent_err, 0.5)
                                    << " m, p90 " << testing::percentile(patent_err, 0.9) << " m");
  CHECK(total == 10000);
  CHECK(max_pos < 1e-8);
  CHECK(max_rot < 1e-8);
  CHECK(max_yaw < 1e-8);
  CHECK(max_res < 1e-6);
}

TEST_CASE("solve_one_lamp_compass: exact with an exact compass", "[exact][property]") {
  std::mt19937 rng(303);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(45.0);
  o.lamps = 1;
  double max_pos = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const auto s = testing::random_scene(rng, o);
    const auto obs = testing::exact_observations(s);
    AttitudeMeasurement att{s.map_from_cam.R};
    const auto sol = solve_one_lamp_compass(s.camera.K, {obs[0]}, att);
    REQUIRE(sol.ok());
    max_pos = std::max(max_pos, (sol.map_from_cam.t - s.map_from_cam.t).norm());
    CHECK(testing::rotation_error_rad(sol.map_from_cam.R, s.map_from_cam.R) < 1e-12);
    // Via the N-lamp entry point as well.
    const auto sol_n = solve_multi_lamp_gravity(s.camera.K, {obs.data(), 1}, att);
    REQUIRE(sol_n.ok());
    CHECK((sol_n.map_from_cam.t - sol.map_from_cam.t).norm() < 1e-12);
  }
  CHECK(max_pos < 1e-8);
  // Without a compass a single lamp cannot give yaw.
  std::mt19937 rng2(1);
  const auto s = testing::random_scene(rng2, o);
  AttitudeMeasurement no_yaw{s.map_from_cam.R};
  no_yaw.has_yaw = false;
  CHECK(solve_one_lamp_compass(s.camera.K, {testing::exact_observations(s)[0]}, no_yaw).reason == Reason::kNoAttitude);
}

TEST_CASE("solve_multi_lamp_gravity: exact for N lamps", "[exact][property]") {
  std::mt19937 rng(304);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(45.0);
  o.min_depth = 1.5;
  o.min_spacing = 0.3;
  o.max_spacing = 1.0;
  double max_pos = 0.0, max_rot = 0.0;
  for (int i = 0; i < 1000; ++i) {
    o.lamps = 2 + i % 5;
    const auto s = testing::random_scene(rng, o);
    const auto obs = testing::exact_observations(s);
    AttitudeMeasurement att{rot_z(deg_to_rad(20.0) * U(rng)) * s.map_from_cam.R};
    const auto sol = solve_multi_lamp_gravity(s.camera.K, obs, att);
    INFO(sol.why);
    REQUIRE(sol.ok());
    CHECK(sol.lamps_used == o.lamps);
    max_pos = std::max(max_pos, (sol.map_from_cam.t - s.map_from_cam.t).norm());
    max_rot = std::max(max_rot, testing::rotation_error_rad(sol.map_from_cam.R, s.map_from_cam.R));
  }
  CHECK(max_pos < 1e-8);
  CHECK(max_rot < 1e-8);
}

TEST_CASE("solve_multi_lamp_gravity: one wrong ID among N >= 3 does not move the answer", "[exact][outlier]") {
  std::mt19937 rng(305);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 0.3);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(45.0);
  o.min_depth = 1.5;
  o.min_spacing = 0.3;
  o.max_spacing = 1.0;
  double max_shift_exact = 0.0, max_shift_noisy = 0.0;
  for (int i = 0; i < 600; ++i) {
    o.lamps = 3 + i % 4;
    const auto s = testing::random_scene(rng, o);
    auto obs = testing::exact_observations(s);
    const bool noisy = i % 2 == 1;
    if (noisy) {
      // Conics fitted to rim points with 0.3 px noise.
      for (std::size_t k = 0; k < obs.size(); ++k) {
        auto pts = testing::sampled_rim_pixels(s.camera, s.map_from_cam, s.lamp_positions[k], s.lamp_radius, 64);
        for (auto& p : pts) p += Eigen::Vector2d(N(rng), N(rng));
        const auto fit = fit_conic_direct(pts);
        REQUIRE(fit);
        obs[k].conic = *fit;
      }
    }
    AttitudeMeasurement att{s.map_from_cam.R};
    // The answer without the lamp that will get the wrong ID.
    const std::size_t bad = static_cast<std::size_t>(U(rng) * obs.size()) % obs.size();
    std::vector<LampObservation> without;
    for (std::size_t k = 0; k < obs.size(); ++k)
      if (k != bad) without.push_back(obs[k]);
    const auto ref = solve_multi_lamp_gravity(s.camera.K, without, att);
    REQUIRE(ref.ok());
    // Wrong ID: the lamp is matched to a map lamp 0.5-2 m away from the true one.
    const double ang = 2.0 * kPi * U(rng), d = 0.5 + 1.5 * U(rng);
    obs[bad].lamp_position_m += Eigen::Vector3d(d * std::cos(ang), d * std::sin(ang), 0.0);
    const auto sol = solve_multi_lamp_gravity(s.camera.K, obs, att);
    INFO(sol.why);
    REQUIRE(sol.ok());
    CHECK(((sol.inlier_mask >> bad) & 1u) == 0u);
    CHECK(sol.lamps_used == o.lamps - 1);
    const double shift = (sol.map_from_cam.t - ref.map_from_cam.t).norm();
    (noisy ? max_shift_noisy : max_shift_exact) = std::max(noisy ? max_shift_noisy : max_shift_exact, shift);
    if (!noisy) CHECK((sol.map_from_cam.t - s.map_from_cam.t).norm() < 1e-8);
  }
  // Dropping the wrong lamp is exactly the answer without it.
  CHECK(max_shift_exact < 1e-12);
  CHECK(max_shift_noisy < 1e-12);
}

TEST_CASE("solve_two_lamp_exact: swapped IDs are flagged", "[exact][outlier]") {
  std::mt19937 rng(306);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(45.0);
  int flagged = 0, total = 0;
  for (int i = 0; i < 500; ++i) {
    const auto s = testing::random_scene(rng, o);
    auto obs = testing::exact_observations(s);
    obs[1].lamp_position_m += Eigen::Vector3d(0.8, 0.3, 0.0);  // lamp 1 matched to the wrong map lamp
    const auto sol = solve_two_lamp_exact(s.camera.K, {obs[0], obs[1]}, AttitudeMeasurement{s.map_from_cam.R});
    check_finite(sol);
    flagged += sol.reason == Reason::kOutlier;
    ++total;
  }
  // Only when the wrong lamp happens to sit at the same distance can it pass.
  CHECK(flagged > 0.95 * total);
}

TEST_CASE("solve_two_lamp_exact: compass sanity check", "[exact]") {
  std::mt19937 rng(307);
  const auto s = testing::random_scene(rng);
  const auto obs = testing::exact_observations(s);
  ExactOptions opt;
  opt.max_compass_disagreement_rad = deg_to_rad(20.0);
  AttitudeMeasurement good{rot_z(deg_to_rad(10.0)) * s.map_from_cam.R};
  AttitudeMeasurement bad{rot_z(deg_to_rad(40.0)) * s.map_from_cam.R};
  const auto a = solve_two_lamp_exact(s.camera.K, {obs[0], obs[1]}, good, opt);
  const auto b = solve_two_lamp_exact(s.camera.K, {obs[0], obs[1]}, bad, opt);
  CHECK(a.ok());
  CHECK(std::abs(a.compass_disagreement_rad + deg_to_rad(10.0)) < 1e-9);
  CHECK(b.reason == Reason::kOutlier);
  CHECK((b.map_from_cam.t - s.map_from_cam.t).norm() < 1e-8);  // the estimate is kept for diagnostics
}

TEST_CASE("conic_reprojection_residual_px: zero at the truth, grows with the error", "[exact]") {
  std::mt19937 rng(308);
  const auto s = testing::random_scene(rng);
  const auto obs = testing::exact_observations(s);
  CHECK(conic_reprojection_residual_px(s.camera.K, s.map_from_cam, obs) < 1e-7);
  Pose moved = s.map_from_cam;
  moved.t.x() += 0.01;
  const double r = conic_reprojection_residual_px(s.camera.K, moved, obs);
  // 1 cm sideways at 1-3 m and f = 1400 px moves the rim by 4.7-14 px.
  CHECK(r > 3.0);
  CHECK(r < 20.0);
  Pose behind = s.map_from_cam;
  behind.t.z() = 10.0;  // above the lamps: they are behind the camera
  CHECK(std::isinf(conic_reprojection_residual_px(s.camera.K, behind, obs[0])));
}

TEST_CASE("solvers take any contiguous lamps: vector, array, pointer and count, braced list", "[exact][span]") {
  std::mt19937 rng(77);
  for (int trial = 0; trial < 50; ++trial) {
    const auto s = testing::random_scene(rng);
    const auto obs = testing::exact_observations(s);
    REQUIRE(obs.size() >= 2);
    const AttitudeMeasurement att{s.map_from_cam.R};
    const std::array<LampObservation, 2> two{obs[0], obs[1]};
    const LampObservation raw[2] = {obs[0], obs[1]};
    const ExactSolution from_list = solve_two_lamp_exact(s.camera.K, {obs[0], obs[1]}, att);
    REQUIRE(from_list.ok());
    for (const ExactSolution& other :
         {solve_two_lamp_exact(s.camera.K, two, att), solve_two_lamp_exact(s.camera.K, raw, att),
          solve_two_lamp_exact(s.camera.K, {obs.data(), 2}, att),
          solve_two_lamp_exact(s.camera.K, std::vector<LampObservation>(obs.begin(), obs.begin() + 2), att)}) {
      CHECK(other.reason == from_list.reason);
      CHECK(other.map_from_cam.t == from_list.map_from_cam.t);
      CHECK(other.map_from_cam.R == from_list.map_from_cam.R);
    }
    // The wrong number of lamps is a reason, not a read past the end.
    CHECK(solve_two_lamp_exact(s.camera.K, {obs.data(), 1}, att).reason == Reason::kInvalidInput);
    CHECK(solve_one_lamp_compass(s.camera.K, two, att).reason == Reason::kInvalidInput);
    CHECK_FALSE(solve_one_lamp_compass(s.camera.K, two, att).why.empty());
  }
}

TEST_CASE("exact solvers: bad input gives a Reason, never NaN", "[exact][bad_input]") {
  std::mt19937 rng(309);
  const auto s = testing::random_scene(rng);
  const Eigen::Matrix3d K = s.camera.K;
  const auto obs = testing::exact_observations(s);
  const AttitudeMeasurement att{s.map_from_cam.R};
  const auto two = [&](LampObservation a, LampObservation b, AttitudeMeasurement at = {}) {
    const auto sol = solve_two_lamp_exact(K, {a, b}, at);
    check_finite(sol);
    const std::vector<LampObservation> v{a, b, obs[1]};
    const auto multi = solve_multi_lamp_gravity(K, {v.data(), 2}, at);
    check_finite(multi);  // may be ok: the good lamp + compass
    return sol.reason;
  };
  SECTION("NaN in the conic") {
    auto a = obs[0];
    a.conic.C(0, 1) = kNaN;
    CHECK(two(a, obs[1], att) == Reason::kInvalidInput);
  }
  SECTION("NaN lamp position") {
    auto a = obs[0];
    a.lamp_position_m.x() = kNaN;
    CHECK(two(a, obs[1], att) == Reason::kInvalidInput);
  }
  SECTION("zero and negative radius") {
    auto a = obs[0];
    a.lamp_radius_m = 0.0;
    CHECK(two(a, obs[1], att) == Reason::kInvalidInput);
    a.lamp_radius_m = -0.1;
    CHECK(two(a, obs[1], att) == Reason::kInvalidInput);
  }
  SECTION("conic is not an ellipse") {
    auto a = obs[0];
    a.conic.C = Eigen::Vector3d(1.0, -1.0, -100.0).asDiagonal();  // hyperbola
    CHECK(two(a, obs[1], att) == Reason::kDegenerateGeometry);
    a.conic.C = Eigen::Vector3d(1.0, 1.0, 100.0).asDiagonal();  // imaginary ellipse
    CHECK(two(a, obs[1], att) == Reason::kDegenerateGeometry);
    a.conic.C.setZero();
    CHECK(two(a, obs[1], att) == Reason::kDegenerateGeometry);
  }
  SECTION("lamps coincident") {
    CHECK(two(obs[0], obs[0], att) == Reason::kDegenerateGeometry);
    auto b = obs[1];
    b.lamp_position_m = obs[0].lamp_position_m;
    CHECK(two(obs[0], b, att) == Reason::kDegenerateGeometry);
  }
  SECTION("camera in the lamp plane") {
    // The rim of a disk in a plane through the optical centre images as a line (pair).
    const Eigen::Vector3d line(0.0, 1.0, -500.0);
    auto a = obs[0];
    a.conic.C = line * line.transpose();
    CHECK(two(a, obs[1], att) == Reason::kDegenerateGeometry);
    // The attitude says the lamp plane is the optical axis' plane.
    AttitudeMeasurement side{s.map_from_cam.R * rot_x(kPi / 2.0)};
    CHECK(two(obs[0], obs[1], side) != Reason::kOk);
  }
  SECTION("lamp below the camera (upside-down gravity)") {
    AttitudeMeasurement flipped{rot_x(kPi) * s.map_from_cam.R};
    CHECK(two(obs[0], obs[1], flipped) == Reason::kDegenerateGeometry);
  }
  SECTION("bad attitude and camera matrix") {
    AttitudeMeasurement nan_att;
    nan_att.R_map_cam(0, 0) = kNaN;
    CHECK(two(obs[0], obs[1], nan_att) == Reason::kInvalidInput);
    AttitudeMeasurement scaled{2.0 * s.map_from_cam.R};
    CHECK(two(obs[0], obs[1], scaled) == Reason::kInvalidInput);
    Eigen::Matrix3d Kbad = K;
    Kbad(0, 0) = 0.0;
    const auto sol = solve_two_lamp_exact(Kbad, {obs[0], obs[1]}, att);
    check_finite(sol);
    CHECK(sol.reason == Reason::kInvalidInput);
    CHECK(solve_one_lamp_compass(Kbad, {obs[0]}, att).reason == Reason::kInvalidInput);
  }
  SECTION("no lamps") {
    CHECK(solve_multi_lamp_gravity(K, {obs.data(), 0}, att).reason == Reason::kNotEnoughLamps);
    CHECK(solve_multi_lamp_gravity(K, {nullptr, 3}, att).reason == Reason::kNotEnoughLamps);
  }
  SECTION("a located lamp among bad ones still gives a pose with the compass") {
    auto a = obs[0];
    a.lamp_radius_m = kNaN;
    const std::vector<LampObservation> v{a, obs[1]};
    const auto sol = solve_multi_lamp_gravity(K, v, att);
    CHECK(sol.ok());
    CHECK(sol.inlier_mask == 2u);
    CHECK((sol.map_from_cam.t - s.map_from_cam.t).norm() < 1e-8);
  }
}
