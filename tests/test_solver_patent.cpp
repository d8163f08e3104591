#include <vlcloc/solvers/patent.hpp>

#include <support/scenes.hpp>

#include <catch2/catch.hpp>

#include <random>

using namespace vlcloc;

namespace {
PatentProblem patent_problem(const testing::Scene& s, double map_north) {
  PatentProblem p;
  p.focal_px = s.camera.fx();
  p.principal_point = s.camera.principal_point();
  p.lamp_radius = s.lamp_radius;
  p.map_north_rad = map_north;
  p.angles = patent_angles_from_attitude(enu_from_map(map_north) * s.map_from_cam.R);
  for (int k = 0; k < 2; ++k) p.lamps[k] = {s.ellipses[k].center, s.ellipses[k].semi_major, s.lamp_positions[k]};
  return p;
}
}  // namespace

TEST_CASE("patent solver: untilted camera, exact data", "[patent]") {
  std::mt19937 rng(21);
  testing::SceneOptions o;
  o.max_tilt_rad = 0.0;
  int ok = 0;
  for (int i = 0; i < 200; ++i) {
    const auto s = testing::random_scene(rng, o);
    const auto sol = solve_two_led_patent(patent_problem(s, 0.3));
    if (sol.ok()) ++ok;
    INFO(sol.why);
    CHECK((sol.ok() || sol.reason == Reason::kAmbiguous));
  }
  CHECK(ok == 0);  // level camera: ROLL = 0 exactly, which the text does not cover
}

TEST_CASE("patent solver: measured error on exact data", "[patent][property]") {
  std::mt19937 rng(22);
  std::vector<double> err;
  int failed = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto s = testing::random_scene(rng);
    const auto sol = solve_two_led_patent(patent_problem(s, 0.3));
    if (!sol.ok()) {
      ++failed;
      continue;
    }
    err.push_back((sol.position - s.map_from_cam.t).norm());
  }
  WARN("failed " << failed << " median " << testing::percentile(err, 0.5) << " p90 "
                 << testing::percentile(err, 0.9) << " max " << testing::percentile(err, 1.0));
  CHECK(!err.empty());
}
