// The patent's solver (CN111812585B) on exact synthetic observations: ellipses
// come from the exact disk -> conic projection, never from the solver's formulas.
// The bounds asserted here follow from the method's own geometry
// (docs/patent-solver.md):
//  * a level camera sees each horizontal lamp as a circle of radius f r / Z
//    centred on the image of the lamp centre, so the patent's similar triangles
//    are exact and one of its two circle intersections is the camera;
//  * ROLL = 0 (a level camera, or a pitch-only tilt) leaves S3.5 without a
//    decision, reported as Reason::kAmbiguous;
//  * with a roll-only lean towards the lamps and the lamp pair along the device's
//    heading axis, S3.5 (ROLL read as the legacy orientation sensor's) always picks
//    the correct side.
#include <vlcloc/solvers/patent.hpp>

#include <support/scenes.hpp>

#include <catch2/catch.hpp>

#include <random>

using namespace vlcloc;

namespace {
constexpr double kNorth = 0.3;  // map_north_deg ~ 17 degrees


// Which of the two intersections is nearer the true camera.
int oracle_side(const PatentSolution& sol, const Eigen::Vector3d& truth) {
  return (sol.intersections[0] - truth.head<2>()).norm() < (sol.intersections[1] - truth.head<2>()).norm() ? 0 : 1;
}
}  // namespace

TEST_CASE("patent solver: exact for a level camera (one intersection is the camera)", "[patent][property]") {
  std::mt19937 rng(21);
  testing::SceneOptions o;
  o.max_tilt_rad = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const auto s = testing::random_scene(rng, o);
    PatentProblem p = testing::patent_problem_of(s, kNorth);
    const auto level = solve_two_led_patent(p);
    REQUIRE(level.reason == Reason::kAmbiguous);  // ROLL = 0: S3.5 cannot decide
    p.angles.roll_rad = 1e-12;                    // let S3.5 pick, to expose the intersections
    const auto sol = solve_two_led_patent(p);
    REQUIRE(sol.ok());
    const Eigen::Vector2d best = sol.intersections[oracle_side(sol, s.map_from_cam.t)];
    // Exact up to rounding: the ellipse is recovered from a conic whose entries span
    // six orders of magnitude (pixel coordinates ~1e3), good to ~1e-8 relative; the
    // horizontal distance sqrt(range^2 - Z^2) then amplifies a height error by Z / rho
    // (rho: the horizontal distance of the lamp), and the circles meeting at a shallow
    // angle amplify it again: the method's own conditioning, not an approximation.
    CHECK(std::abs(sol.position_m.z() - s.map_from_cam.t.z()) < 1e-7);
    double amplification = 1.0;
    for (int k = 0; k < 2; ++k)
      amplification = std::max(amplification, sol.Z_m / std::max(sol.circle_radius_m[k], 1e-3));
    CHECK((best - s.map_from_cam.t.head<2>()).norm() < 1e-6 * amplification);
  }
}

TEST_CASE("patent solver: pitch-only tilt leaves the side undecided", "[patent]") {
  std::mt19937 rng(22);
  testing::SceneOptions o;
  o.min_tilt_rad = deg_to_rad(5.0);
  o.tilt_kind = testing::SceneOptions::TiltKind::kPitchOnly;
  int ambiguous = 0, n = 500;
  for (int i = 0; i < n; ++i) {
    const auto s = testing::random_scene(rng, o);
    auto p = testing::patent_problem_of(s, kNorth);
    p.angles.roll_rad = 0.0;  // pitch-only: Android roll is zero up to rounding
    const auto sol = solve_two_led_patent(p);
    if (sol.reason == Reason::kAmbiguous) ++ambiguous;
    CHECK((sol.reason == Reason::kAmbiguous || sol.reason == Reason::kNoIntersection));
    CHECK(is_finite(sol.position_m));
  }
  CHECK(ambiguous > n / 2);
}

TEST_CASE("patent solver: the side rule is right when the camera leans towards the lamps", "[patent][property]") {
  std::mt19937 rng(23);
  testing::SceneOptions o;
  o.min_tilt_rad = deg_to_rad(5.0);
  o.tilt_kind = testing::SceneOptions::TiltKind::kRollOnly;
  int covered = 0, right = 0, mirrored_right = 0;
  for (int i = 0; i < 20000 && covered < 1000; ++i) {
    const auto s = testing::random_scene(rng, o);
    const Eigen::Vector2d v1 = (s.lamp_positions[0] - s.lamp_positions[1]).head<2>().normalized();
    const Eigen::Vector2d device_y = (s.map_from_cam.R.col(1)).head<2>().normalized();  // heading axis
    const Eigen::Vector2d lean = (s.map_from_cam.R.col(2)).head<2>().normalized();     // optical axis, horizontal
    const Eigen::Vector2d to_line = [&] {
      const Eigen::Vector2d c = s.map_from_cam.t.head<2>(), a = s.lamp_positions[1].head<2>();
      const Eigen::Vector2d foot = a + v1 * v1.dot(c - a);
      return Eigen::Vector2d(foot - c);
    }();
    const bool along_heading = std::abs(v1.dot(device_y)) > std::cos(deg_to_rad(45.0));
    const bool leans_towards_lamps = lean.dot(to_line) > 0.0 && to_line.norm() > 0.05;
    if (!along_heading || !leans_towards_lamps) continue;
    const auto p = testing::patent_problem_of(s, kNorth);
    const auto sol = solve_two_led_patent(p);
    if (!sol.ok()) continue;  // circles that miss are measured in docs/patent-solver.md
    ++covered;
    if (sol.picked == oracle_side(sol, s.map_from_cam.t)) ++right;
    PatentOptions literal;
    literal.roll_convention = PatentRollConvention::kGetOrientation;
    const auto other = solve_two_led_patent(p, literal);
    if (other.ok() && other.picked == oracle_side(other, s.map_from_cam.t)) ++mirrored_right;
  }
  REQUIRE(covered > 200);
  CHECK(right == covered);
  CHECK(mirrored_right == 0);  // getOrientation's sign picks the mirror point
}

TEST_CASE("patent solver: Z pairing readings agree for a level camera", "[patent]") {
  std::mt19937 rng(24);
  testing::SceneOptions o;
  o.max_tilt_rad = 0.0;
  for (int i = 0; i < 200; ++i) {
    const auto s = testing::random_scene(rng, o);
    auto p = testing::patent_problem_of(s, kNorth);
    p.angles.roll_rad = 1e-12;
    PatentOptions cross;
    cross.z_pairing = PatentZPairing::kCrossLamps;
    const auto a = solve_two_led_patent(p, cross), b = solve_two_led_patent(p);
    REQUIRE(a.ok());
    REQUIRE(b.ok());
    CHECK(a.Z_m == Approx(b.Z_m).epsilon(1e-8));  // at t = 0 all four Z candidates coincide (up to rounding)
  }
}

TEST_CASE("patent solver: bad input is a reason, never a NaN", "[patent]") {
  std::mt19937 rng(25);
  const auto s = testing::random_scene(rng);
  const auto good = testing::patent_problem_of(s, kNorth);
  const double nan = std::nan(""), inf = INFINITY;
  std::vector<PatentProblem> bad(9, good);
  bad[0].focal_px = 0.0;
  bad[1].lamp_radius_m = -0.1;
  bad[2].lamps[0].semi_major_px = nan;
  bad[3].lamps[1].ellipse_center_px.x() = inf;
  bad[4].angles.tilt_rad = nan;
  bad[5].lamps[1].lamp_position_m = bad[5].lamps[0].lamp_position_m;  // lamps coincide
  bad[6].angles.tilt_rad = deg_to_rad(95.0);
  bad[7].lamps[0].semi_major_px = 1e-6;  // an absurdly small ellipse: ranges shorter than Z
  bad[8].map_north_rad = nan;
  for (const auto& p : bad) {
    const auto sol = solve_two_led_patent(p);
    CHECK_FALSE(sol.ok());
    CHECK(is_finite(sol.position_m));
    CHECK(std::string(sol.why).size() > 0);
  }
  PatentOptions snap;
  snap.snap_when_circles_miss = true;
  const auto sol = solve_two_led_patent(bad[7], snap);
  CHECK(is_finite(sol.position_m));
}
