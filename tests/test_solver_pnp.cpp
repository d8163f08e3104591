#include <vlcloc/conic_fit.hpp>
#include <vlcloc/solvers/pnp.hpp>

#include <support/scenes.hpp>

#include <catch2/catch.hpp>

#include <limits>
#include <random>
#include <vector>

using namespace vlcloc;

namespace {
testing::SceneOptions many_lamps() {
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(45.0);
  o.min_depth = 1.5;
  o.min_spacing = 0.3;
  o.max_spacing = 1.0;
  return o;
}
}  // namespace

TEST_CASE("disk_plane_normals: one of the two candidates is the ceiling normal", "[pnp]") {
  std::mt19937 rng(401);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(45.0);
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const auto s = testing::random_scene(rng, o);
    const auto dn = disk_plane_normals(s.camera.K, s.conics[0]);
    REQUIRE(dn.ok());
    const Eigen::Vector3d up = up_in_camera(s.map_from_cam.R);
    worst = std::max(worst, std::min((dn.n[0] - up).norm(), (dn.n[1] - up).norm()));
  }
  CHECK(worst < 1e-7);
}

TEST_CASE("solve_pnp_lamps: exact without attitude", "[pnp][property]") {
  std::mt19937 rng(402);
  auto o = many_lamps();
  double max_pos = 0.0, max_rot = 0.0, max_res = 0.0;
  for (int i = 0; i < 1000; ++i) {
    o.lamps = 2 + (i / 5) % 5;  // two lamps: the common conic normal alone fixes the tilt
    if (i % 5 == 0) o.tilt_kind = testing::SceneOptions::TiltKind::kPitchOnly;
    else if (i % 5 == 1) o.tilt_kind = testing::SceneOptions::TiltKind::kRollOnly;
    else o.tilt_kind = testing::SceneOptions::TiltKind::kAny;
    const auto s = testing::random_scene(rng, o);
    const auto obs = testing::exact_observations(s);
    const auto sol = solve_pnp_lamps(s.camera.K, obs);
    INFO(sol.why);
    REQUIRE(sol.ok());
    CHECK(sol.lamps_used == o.lamps);
    max_pos = std::max(max_pos, (sol.map_from_cam.t - s.map_from_cam.t).norm());
    max_rot = std::max(max_rot, testing::rotation_error_rad(sol.map_from_cam.R, s.map_from_cam.R));
    max_res = std::max(max_res, sol.residual_px);
  }
  CHECK(max_pos < 1e-8);
  CHECK(max_rot < 1e-8);
  CHECK(max_res < 1e-6);
}

TEST_CASE("solve_pnp_lamps: a wrong ID among N >= 3 lamps does not move the answer", "[pnp][outlier]") {
  std::mt19937 rng(403);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto o = many_lamps();
  double max_err = 0.0;
  for (int i = 0; i < 300; ++i) {
    o.lamps = 3 + i % 4;
    const auto s = testing::random_scene(rng, o);
    auto obs = testing::exact_observations(s);
    const std::size_t bad = static_cast<std::size_t>(U(rng) * obs.size()) % obs.size();
    const double ang = 2.0 * kPi * U(rng), d = 0.5 + 1.5 * U(rng);
    obs[bad].lamp_position_m += Eigen::Vector3d(d * std::cos(ang), d * std::sin(ang), 0.0);
    const auto sol = solve_pnp_lamps(s.camera.K, obs);
    INFO(sol.why);
    REQUIRE(sol.ok());
    CHECK(((sol.inlier_mask >> bad) & 1u) == 0u);
    max_err = std::max(max_err, (sol.map_from_cam.t - s.map_from_cam.t).norm());
  }
  CHECK(max_err < 1e-8);
}

TEST_CASE("solve_pnp_lamps: refinement on the centres beats the conic normal under noise", "[pnp][noise]") {
  std::mt19937 rng(404);
  std::normal_distribution<double> N(0.0, 0.3);
  auto o = many_lamps();
  o.lamps = 4;
  std::vector<double> rot_closed, rot_refined, pos_refined;
  for (int i = 0; i < 300; ++i) {
    const auto s = testing::random_scene(rng, o);
    auto obs = testing::exact_observations(s);
    for (std::size_t k = 0; k < obs.size(); ++k) {
      auto pts = testing::sampled_rim_pixels(s.camera, s.map_from_cam, s.lamp_positions[k], s.lamp_radius, 64);
      for (auto& p : pts) p += Eigen::Vector2d(N(rng), N(rng));
      obs[k].conic = *fit_conic_direct(pts);
    }
    PnpOptions closed;
    closed.refine = false;
    const auto a = solve_pnp_lamps(s.camera.K, obs, closed);
    const auto b = solve_pnp_lamps(s.camera.K, obs);
    if (!a.ok() || !b.ok()) continue;
    rot_closed.push_back(testing::rotation_error_rad(a.map_from_cam.R, s.map_from_cam.R));
    rot_refined.push_back(testing::rotation_error_rad(b.map_from_cam.R, s.map_from_cam.R));
    pos_refined.push_back((b.map_from_cam.t - s.map_from_cam.t).norm());
  }
  WARN("PnP, 4 lamps, 0.3 px rim noise: rotation error median closed form "
       << rad_to_deg(testing::percentile(rot_closed, 0.5)) << " deg, refined "
       << rad_to_deg(testing::percentile(rot_refined, 0.5)) << " deg; position median "
       << testing::percentile(pos_refined, 0.5) << " m, p90 " << testing::percentile(pos_refined, 0.9) << " m ("
       << rot_refined.size() << " solved of 300)");
  CHECK(rot_refined.size() > 290);
  CHECK(testing::percentile(rot_refined, 0.5) < testing::percentile(rot_closed, 0.5));
}

TEST_CASE("solve_pnp_lamps: bad input gives a Reason, never NaN", "[pnp][bad_input]") {
  std::mt19937 rng(405);
  auto o = many_lamps();
  o.lamps = 3;
  const auto s = testing::random_scene(rng, o);
  auto obs = testing::exact_observations(s);
  const Eigen::Matrix3d K = s.camera.K;
  const auto check = [&](const std::vector<LampObservation>& v, std::size_t n) {
    const auto sol = solve_pnp_lamps(K, {v.data(), n});
    CHECK(is_finite(sol.map_from_cam.R));
    CHECK(is_finite(sol.map_from_cam.t));
    CHECK(!std::isnan(sol.residual_px));
    return sol.reason;
  };
  CHECK(check(obs, 1) == Reason::kNotEnoughLamps);
  CHECK(solve_pnp_lamps(K, {nullptr, 3}).reason == Reason::kNotEnoughLamps);
  auto v = obs;
  v[0].conic.C(0, 0) = std::numeric_limits<double>::quiet_NaN();
  v[1].conic.C = Eigen::Vector3d(1.0, -1.0, -100.0).asDiagonal();
  CHECK(check(v, 3) != Reason::kOk);
  v = obs;
  v[2].lamp_position_m = v[1].lamp_position_m;
  v[0].lamp_position_m = v[1].lamp_position_m;
  CHECK(check(v, 3) != Reason::kOk);
  v = obs;
  for (auto& x : v) x.lamp_radius_m = 0.0;
  CHECK(check(v, 3) == Reason::kInvalidInput);
  Eigen::Matrix3d Kbad = K;
  Kbad(1, 1) = -1.0;
  CHECK(solve_pnp_lamps(Kbad, {obs.data(), 3}).reason == Reason::kInvalidInput);
}
