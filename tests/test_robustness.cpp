// Degenerate geometry and bad numbers across the public API (issue 9): every
// per-frame function answers with a Reason (or an exception with a clear message
// for configuration), and nothing non-finite comes out. Observations come from the
// exact disk -> conic projection (tests/support/scenes.hpp) and the simulator.
#include <support/scenes.hpp>
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/crlb.hpp>
#include <vlcloc/dataset.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/localizer.hpp>
#include <vlcloc/refinement.hpp>
#include <vlcloc/simulator.hpp>
#include <vlcloc/solvers/exact.hpp>
#include <vlcloc/solvers/patent.hpp>
#include <vlcloc/solvers/pnp.hpp>

#include <catch2/catch.hpp>

#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace vlcloc;
using namespace vlcloc::testing;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
const double kBad[] = {kNaN, kInf, -kInf};

std::vector<LampObservation> observations_of(const Scene& s, int rim_points = 24) {
  std::vector<LampObservation> obs;
  for (std::size_t i = 0; i < s.lamp_positions.size(); ++i) {
    LampObservation o;
    o.conic = s.conics[i];
    o.lamp_position_m = s.lamp_positions[i];
    o.lamp_radius_m = s.lamp_radius;
    o.rim_points_px = sampled_rim_pixels(s.camera, s.map_from_cam, s.lamp_positions[i], s.lamp_radius, rim_points);
    obs.push_back(o);
  }
  return obs;
}

AttitudeMeasurement attitude_of(const Scene& s) {
  AttitudeMeasurement a;
  a.R_map_cam = s.map_from_cam.R;
  return a;
}

bool finite_pose(const Pose& p) { return is_finite(p.R) && is_finite(p.t); }

// What every solver must give: a reason, and finite numbers whatever the reason.
void check_exact(const ExactSolution& s) {
  INFO("reason: " << to_string(s.reason) << " (" << s.why << ")");
  CHECK(finite_pose(s.map_from_cam));
  CHECK(is_finite(s.yaw_rad));
  CHECK(is_finite(s.compass_disagreement_rad));
  // residual_px is +Inf when no rim point of the lamps used projects (documented
  // in conic_reprojection_residual_px); never NaN.
  CHECK_FALSE(std::isnan(s.residual_px));
  if (!s.ok()) CHECK_FALSE(s.why.empty());  // a failure says why
}

void check_patent(const PatentSolution& s) {
  INFO("reason: " << to_string(s.reason) << " (" << s.why << ")");
  CHECK(is_finite(s.position_m));
  CHECK(is_finite(s.Z_m));
  if (!s.ok()) CHECK_FALSE(s.why.empty());
}

void check_refined(const RefinementResult& r) {
  INFO("reason: " << to_string(r.reason) << " (" << r.why << ")");
  CHECK(finite_pose(r.map_from_cam));
  CHECK(is_finite(r.covariance));
  CHECK(is_finite(r.rms_px));
  CHECK(is_finite(r.initial_cost));
  CHECK(is_finite(r.final_cost));
}

void check_localization(const LocalizationResult& r) {
  INFO("reason: " << to_string(r.reason) << " (" << r.why << ")");
  CHECK(finite_pose(r.map_from_cam));
  CHECK(is_finite(r.covariance));
  CHECK(is_finite(r.residual_px));
  CHECK(is_finite(r.position_sigma_m));
  CHECK_FALSE(r.why.empty());
}

void check_decode(const DecodeResult& r) {
  for (const DetectedLamp& l : r.lamps) {
    CHECK(is_finite(l.ellipse.center_px));
    CHECK(is_finite(l.ellipse.semi_major_px));
    CHECK(is_finite(l.ellipse.semi_minor_px));
    for (const auto& p : l.rim_points_px) CHECK(is_finite(p));
    if (l.conic_undistorted) CHECK(is_finite(l.conic_undistorted->C));
    for (double v : {l.confidence, l.rim_rms_px, l.frequency_hz, l.duty_cycle, l.period_lines, l.phase,
                     l.periods_in_view, l.area_px, l.modulation, l.blur_sigma_px, l.frequency_sigma_hz,
                     l.duty_sigma, l.frequency_duty_correlation, l.on_level, l.stripe_blur_lines, l.exposure_lines})
      CHECK(is_finite(v));
  }
}

// Every exact-family solver on one set of observations.
void check_all_solvers(const Eigen::Matrix3d& K, const std::vector<LampObservation>& obs,
                       const AttitudeMeasurement& att) {
  if (!obs.empty()) {
    INFO("solve_one_lamp_compass");
    check_exact(solve_one_lamp_compass(K, {obs[0]}, att));
  }
  if (obs.size() >= 2) {
    INFO("solve_two_lamp_exact");
    check_exact(solve_two_lamp_exact(K, {obs[0], obs[1]}, att));
  }
  {
    INFO("solve_multi_lamp_gravity");
    check_exact(solve_multi_lamp_gravity(K, obs, att));
  }
  INFO("solve_pnp_lamps");
  check_exact(solve_pnp_lamps(K, obs));
}

// Sets one scalar of a scene's inputs to v; index enumerates them.
struct Poison {
  std::string what;
  std::function<void(Eigen::Matrix3d&, std::vector<LampObservation>&, AttitudeMeasurement&, double)> apply;
};

std::vector<Poison> poisons() {
  std::vector<Poison> p;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      p.push_back({"K(" + std::to_string(r) + "," + std::to_string(c) + ")",
                   [r, c](Eigen::Matrix3d& K, auto&, auto&, double v) { K(r, c) = v; }});
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      p.push_back({"conic(" + std::to_string(r) + "," + std::to_string(c) + ")",
                   [r, c](auto&, std::vector<LampObservation>& o, auto&, double v) { o[0].conic.C(r, c) = v; }});
  for (int k = 0; k < 3; ++k)
    p.push_back(
        {"lamp_position[" + std::to_string(k) + "]",
         [k](auto&, std::vector<LampObservation>& o, auto&, double v) { o[1 % o.size()].lamp_position_m[k] = v; }});
  p.push_back({"lamp_radius", [](auto&, std::vector<LampObservation>& o, auto&, double v) { o[0].lamp_radius_m = v; }});
  p.push_back({"rim point", [](auto&, std::vector<LampObservation>& o, auto&, double v) { o[0].rim_points_px[3].x() = v; }});
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      p.push_back({"R_map_cam(" + std::to_string(r) + "," + std::to_string(c) + ")",
                   [r, c](auto&, auto&, AttitudeMeasurement& a, double v) { a.R_map_cam(r, c) = v; }});
  p.push_back({"gravity_sigma_rad", [](auto&, auto&, AttitudeMeasurement& a, double v) { a.gravity_sigma_rad = v; }});
  p.push_back({"yaw_sigma_rad", [](auto&, auto&, AttitudeMeasurement& a, double v) { a.yaw_sigma_rad = v; }});
  return p;
}

}  // namespace

// ---- bad numbers ------------------------------------------------------------------

TEST_CASE("camera: NaN/Inf/zero/negative intrinsics are rejected by validate, project/undistort return no NaN") {
  const Camera good = test_camera();
  REQUIRE_FALSE(validate(good).has_value());
  std::vector<std::pair<std::string, Camera>> bad;
  for (double v : {kNaN, kInf, -kInf, 0.0, -1400.0}) {
    for (int k : {0, 4}) {  // fx, fy
      Camera c = good;
      c.K(k / 3, k % 3) = v;
      bad.push_back({"focal " + std::to_string(v), c});
    }
  }
  for (double v : kBad) {
    for (int k = 0; k < 9; ++k) {
      Camera c = good;
      c.K(k / 3, k % 3) = v;
      bad.push_back({"K entry " + std::to_string(k), c});
    }
    for (int k = 0; k < 8; ++k) {
      Camera c = good;
      c.distortion[k] = v;
      bad.push_back({"distortion " + std::to_string(k), c});
    }
    Camera c = good;
    c.line_time_s = v;
    bad.push_back({"line_time_s", c});
    c = good;
    c.exposure_s = v;
    bad.push_back({"exposure_s", c});
  }
  for (int w : {0, -1}) {
    Camera c = good;
    c.width = w;
    bad.push_back({"width", c});
    c = good;
    c.height = w;
    bad.push_back({"height", c});
  }
  for (const auto& [what, cam] : bad) {
    INFO(what);
    CHECK(validate(cam).has_value());
    // The projection helpers do not validate, but never hand out NaN.
    for (const Eigen::Vector3d& X : {Eigen::Vector3d(0.1, -0.2, 2.0), Eigen::Vector3d(0.0, 0.0, 1e-300)}) {
      const auto px = project(cam, X);
      if (px) CHECK(is_finite(*px));
    }
    for (const Eigen::Vector2d& px : {Eigen::Vector2d(10.0, 20.0), Eigen::Vector2d(959.5, 539.5)}) {
      if (const auto xn = undistort_to_normalized(cam, px)) CHECK(is_finite(*xn));
      if (const auto u = undistort_pixel(cam, px)) CHECK(is_finite(*u));
    }
  }
  // Bad points with a good camera.
  for (double v : kBad) {
    CHECK_FALSE(project(good, Eigen::Vector3d(v, 0.0, 1.0)).has_value());
    CHECK_FALSE(project(good, Eigen::Vector3d(0.0, 0.0, v)).has_value());
    CHECK_FALSE(undistort_to_normalized(good, Eigen::Vector2d(v, 1.0)).has_value());
  }
  CHECK_FALSE(project(good, Eigen::Vector3d(1.0, 1.0, 0.0)).has_value());   // in the camera plane
  CHECK_FALSE(project(good, Eigen::Vector3d(1.0, 1.0, -1.0)).has_value());  // behind
  // Huge but finite: overflows to Inf inside the model.
  if (const auto px = project(good, Eigen::Vector3d(1e300, 1e300, 1e-300))) CHECK(is_finite(*px));
  Camera strong = good;
  strong.distortion << 0.5, 0.3, 0.0, 0.0, 0.2, 0.0, 0.0, 0.0;
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(1e200, 1e200), Eigen::Vector2d(-5e4, 3e4)})
    if (const auto xn = undistort_to_normalized(strong, px)) CHECK(is_finite(*xn));
}

TEST_CASE("conics: zero, negative, NaN ellipses and matrices give nullopt or finite values") {
  for (double v : {0.0, -3.0, kNaN, kInf}) {
    Ellipse e;
    e.center_px = {100.0, 50.0};
    e.semi_major_px = 20.0;
    e.semi_minor_px = v;
    const ImageConic c = conic_from_ellipse(e);
    CHECK(is_finite(c.C));
    if (const auto back = ellipse_from_conic(c)) CHECK((is_finite(back->center_px) && is_finite(back->semi_major_px)));
  }
  for (double v : kBad) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
    M(0, 2) = v;
    CHECK_FALSE(normalize_conic(M).has_value());
    CHECK_FALSE(ellipse_from_conic(ImageConic{M}).has_value());
    CHECK_FALSE(pole(ImageConic{M}, Eigen::Vector3d(0, 0, 1)).has_value());
    const Scene s = [] {
      std::mt19937_64 rng(1);
      return random_scene(rng);
    }();
    Pose p = s.map_from_cam;
    p.t.x() = v;
    CHECK_FALSE(disk_image_conic(s.camera.K, p, s.lamp_positions[0], s.lamp_radius).has_value());
    Eigen::Matrix3d K = s.camera.K;
    K(0, 0) = v;
    CHECK_FALSE(disk_image_conic(K, s.map_from_cam, s.lamp_positions[0], s.lamp_radius).has_value());
    CHECK_FALSE(disk_image_conic(s.camera.K, s.map_from_cam, s.lamp_positions[0], v).has_value());
  }
  CHECK_FALSE(normalize_conic(Eigen::Matrix3d::Zero()).has_value());
  // Degenerate conics: a line pair, a point, an imaginary ellipse, a hyperbola.
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(1, -1, 0), Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(1, 1, 1),
                                  Eigen::Vector3d(1, -1, -1)})
    CHECK_FALSE(ellipse_from_conic(ImageConic{Eigen::Matrix3d(d.asDiagonal())}).has_value());
  // The camera in the lamp's plane.
  Pose level;
  level.t = Eigen::Vector3d(0, 0, 3.0);
  level.R = rot_x(kPi / 2);
  CHECK_FALSE(disk_image_conic(test_camera().K, level, Eigen::Vector3d(1, 0, 3.0), 0.1).has_value());
  // Sampson distance at the centre of a circle (zero gradient) is finite.
  const ImageConic circle = conic_from_ellipse(Ellipse{{10.0, 10.0}, 5.0, 5.0, 0.0});
  CHECK(is_finite(sampson_distance(circle, {10.0, 10.0})));
}

TEST_CASE("conic fit: too few, NaN, collinear, duplicate, huge points give nullopt or a finite conic") {
  std::vector<Eigen::Vector2d> circle;
  for (int k = 0; k < 20; ++k) circle.emplace_back(100 + 30 * std::cos(0.3 * k), 80 + 20 * std::sin(0.3 * k));
  REQUIRE(fit_conic_direct(circle).has_value());
  CHECK_FALSE(fit_conic_direct(nullptr, 10).has_value());
  CHECK_FALSE(fit_conic_direct(std::vector<Eigen::Vector2d>(circle.begin(), circle.begin() + 4)).has_value());
  for (double v : kBad) {
    auto pts = circle;
    pts[7].y() = v;
    CHECK_FALSE(fit_conic_direct(pts).has_value());
  }
  std::vector<Eigen::Vector2d> line, same, huge, tiny;
  for (int k = 0; k < 20; ++k) {
    line.emplace_back(k, 2.0 * k + 1.0);
    same.emplace_back(5.0, 5.0);
    huge.push_back(circle[k] * 1e150);
    tiny.push_back(circle[k] * 1e-150);
  }
  CHECK_FALSE(fit_conic_direct(line).has_value());
  CHECK_FALSE(fit_conic_direct(same).has_value());
  for (const auto* pts : {&huge, &tiny})
    if (const auto c = fit_conic_direct(*pts)) CHECK(is_finite(c->C));
}

TEST_CASE("solvers: NaN/Inf/zero/negative in every input give a reason and finite numbers") {
  std::mt19937_64 rng(9);
  const auto list = poisons();
  int solved = 0, rejected = 0;
  for (int trial = 0; trial < 20; ++trial) {
    SceneOptions so;
    so.lamps = 3;
    const Scene s = random_scene(rng, so);
    for (const Poison& p : list) {
      for (double v : {kNaN, kInf, -kInf, 0.0, -1.0, 1e300}) {
        INFO(p.what << " = " << v);
        Eigen::Matrix3d K = s.camera.K;
        std::vector<LampObservation> obs = observations_of(s);
        AttitudeMeasurement att = attitude_of(s);
        p.apply(K, obs, att, v);
        check_all_solvers(K, obs, att);
        const ExactSolution m = solve_multi_lamp_gravity(K, obs, att);
        (m.ok() ? solved : rejected) += 1;
        if (!is_finite(v)) {
          // A non-finite K, attitude or conic of lamp 0 must not give a pose
          // that used it (lamp 0 may be left out as unlocatable).
          if (p.what[0] == 'K' || p.what[0] == 'R') CHECK_FALSE(m.ok());
        }
        PatentProblem pp = patent_problem_of(s, 0.0);
        if (p.what == "lamp_radius") pp.lamp_radius_m = v;
        if (p.what == "K(0,0)") pp.focal_px = v;
        if (p.what == "K(0,2)") pp.principal_point_px.x() = v;
        if (p.what == "lamp_position[2]") pp.lamps[1].lamp_position_m.z() = v;
        if (p.what == "conic(0,0)") pp.lamps[0].semi_major_px = v;
        if (p.what == "conic(0,2)") pp.lamps[0].ellipse_center_px.x() = v;
        if (p.what == "R_map_cam(0,0)") pp.angles.tilt_rad = v;
        if (p.what == "R_map_cam(0,1)") pp.angles.azimuth_rad = v;
        if (p.what == "R_map_cam(0,2)") pp.angles.roll_rad = v;
        if (p.what == "yaw_sigma_rad") pp.map_north_rad = v;
        check_patent(solve_two_led_patent(pp));
      }
    }
  }
  CHECK(solved > 0);
  CHECK(rejected > 0);
}

TEST_CASE("refinement: NaN/Inf in observations, start, attitude and options give a reason, finite pose") {
  std::mt19937_64 rng(91);
  const auto list = poisons();
  for (int trial = 0; trial < 3; ++trial) {
    SceneOptions so;
    so.lamps = 2;
    const Scene s = random_scene(rng, so);
    for (const Poison& p : list) {
      for (double v : {kNaN, kInf, 0.0, -1.0}) {
        INFO(p.what << " = " << v);
        Eigen::Matrix3d K = s.camera.K;
        std::vector<LampObservation> obs = observations_of(s);
        AttitudeMeasurement att = attitude_of(s);
        p.apply(K, obs, att, v);
        Camera cam = s.camera;
        cam.K = K;
        const RefinementResult r = refine_pose(cam, obs, s.map_from_cam, &att);
        check_refined(r);
        if (!is_finite(v) && p.what[0] == 'K') CHECK(r.reason != Reason::kOk);
      }
    }
    // A bad start pose, no attitude, and bad options.
    for (double v : kBad) {
      Pose start = s.map_from_cam;
      start.t.z() = v;
      check_refined(refine_pose(s.camera, observations_of(s), start, nullptr));
      start = s.map_from_cam;
      start.R(1, 1) = v;
      check_refined(refine_pose(s.camera, observations_of(s), start, nullptr));
      const AttitudeMeasurement att = attitude_of(s);
      for (int k = 0; k < 7; ++k) {
        RefinementOptions o;
        double* fields[] = {&o.rim_sigma_px, &o.huber_px, &o.function_tolerance, &o.parameter_tolerance,
                            &o.prior_bound_probability, &o.max_rms_px, &o.rim_sigma_px};
        *fields[k] = v;
        INFO("option " << k << " = " << v);
        check_refined(refine_pose(s.camera, observations_of(s), s.map_from_cam, &att, o));
      }
    }
    RefinementOptions o;
    o.max_iterations = -5;
    check_refined(refine_pose(s.camera, observations_of(s), s.map_from_cam, nullptr, o));
    check_refined(refine_pose(s.camera, {}, s.map_from_cam, nullptr));
  }
}

TEST_CASE("crlb: bad camera, pose or sigmas give a reason and no NaN") {
  std::mt19937_64 rng(5);
  const Scene s = random_scene(rng);
  const AttitudeMeasurement att = attitude_of(s);
  const CrlbResult good = pose_crlb(s.camera, s.lamp_positions, s.lamp_radius, s.map_from_cam, 16, 0.3, &att);
  REQUIRE(good.ok());
  for (double v : {kNaN, kInf, 0.0, -1.0}) {
    INFO("value " << v);
    Camera cam = s.camera;
    cam.K(0, 0) = v;
    Pose p = s.map_from_cam;
    p.t.y() = v;
    AttitudeMeasurement a = att;
    a.gravity_sigma_rad = v;
    std::vector<Eigen::Vector3d> lamps = s.lamp_positions;
    lamps[0].x() = v;
    for (const CrlbResult& r : {pose_crlb(cam, s.lamp_positions, s.lamp_radius, s.map_from_cam, 16, 0.3, &att),
                                pose_crlb(s.camera, s.lamp_positions, s.lamp_radius, p, 16, 0.3, &att),
                                pose_crlb(s.camera, s.lamp_positions, s.lamp_radius, s.map_from_cam, 16, v, &att),
                                pose_crlb(s.camera, s.lamp_positions, v, s.map_from_cam, 16, 0.3, &att),
                                pose_crlb(s.camera, s.lamp_positions, s.lamp_radius, s.map_from_cam, 16, 0.3, &a),
                                pose_crlb(s.camera, lamps, s.lamp_radius, s.map_from_cam, 16, 0.3, &att)}) {
      CHECK(is_finite(r.covariance_bound));
      CHECK(is_finite(r.position_rmse_bound_m));
      CHECK(is_finite(r.rotation_rmse_bound_rad));
      CHECK(is_finite(r.position_sigma_bound_m));
      if (!r.ok()) CHECK_FALSE(r.why.empty());
    }
  }
}

TEST_CASE("attitude data: NaN/non-unit quaternions in interpolate_attitude, write_tum refuses NaN poses") {
  std::vector<AttitudeSample> s(3);
  for (int i = 0; i < 3; ++i) s[i].timestamp_ns = 1000 + 10 * i;
  s[1].q_enu_cam = Eigen::Quaterniond(kNaN, 0, 0, 0);
  for (std::int64_t t : {std::numeric_limits<std::int64_t>::min(), std::int64_t{995}, std::int64_t{1005},
                         std::int64_t{1015}, std::int64_t{1020}, std::numeric_limits<std::int64_t>::max()})
    if (const auto q = interpolate_attitude(s, t)) CHECK(is_finite(q->coeffs()));
  s[1].q_enu_cam = Eigen::Quaterniond(0, 0, 0, 0);
  for (std::int64_t t : {std::int64_t{1005}, std::int64_t{1010}, std::int64_t{1015}})
    if (const auto q = interpolate_attitude(s, t)) CHECK(is_finite(q->coeffs()));
  std::ostringstream os;
  Pose p;
  p.t.x() = kNaN;
  CHECK_THROWS_AS(write_tum(os, 0, p), std::invalid_argument);
  CHECK(os.str().empty());
}

// ---- degenerate geometry --------------------------------------------------------

TEST_CASE("camera directly under a lamp, and lamps in line with the camera") {
  const Camera cam = test_camera();
  for (const double yaw : {0.0, 0.7, -2.1}) {
    Pose pose;
    pose.R = rot_z(yaw);  // looking straight up
    pose.t = Eigen::Vector3d(0.3, -0.2, 1.0);
    // Lamp 0 straight above the camera (its image centre is the principal point);
    // lamp 1 on the line through it along the camera's x axis, lamp 2 beyond it:
    // the camera's foot lies on the line through the lamps.
    const Eigen::Vector3d up = pose.t + Eigen::Vector3d(0, 0, 2.0);
    const Eigen::Vector3d dir(std::cos(yaw), std::sin(yaw), 0.0);
    Scene s;
    s.camera = cam;
    s.map_from_cam = pose;
    s.lamp_radius = 0.075;
    s.lamp_positions = {up, up + 0.8 * dir, up + 1.6 * dir};
    for (const auto& L : s.lamp_positions) {
      const auto C = disk_image_conic(cam.K, pose, L, s.lamp_radius);
      REQUIRE(C);
      s.conics.push_back(*C);
      s.ellipses.push_back(*ellipse_from_conic(*C));
    }
    const auto obs = observations_of(s);
    const AttitudeMeasurement att = attitude_of(s);
    for (std::size_t n : {1, 2, 3}) {
      INFO(n << " lamps, yaw " << yaw);
      const ExactSolution r = solve_multi_lamp_gravity(cam.K, {obs.data(), n}, att);
      check_exact(r);
      REQUIRE(r.ok());  // exact data: the exact solvers have no problem here
      CHECK((r.map_from_cam.t - pose.t).norm() < 1e-6);
    }
    check_exact(solve_pnp_lamps(cam.K, obs));  // collinear lamps: PnP is degenerate
    // The patent: the two circles touch (camera on the line of centres).
    PatentProblem pp = patent_problem_of(s, 0.0);
    pp.angles = patent_angles_from_attitude(pose.R);
    const PatentSolution ps = solve_two_led_patent(pp);
    check_patent(ps);
    CHECK(ps.reason != Reason::kInvalidInput);
  }
}

TEST_CASE("tilt near and beyond 90 degrees: a reason or a finite pose") {
  const Camera cam = test_camera();
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int ok = 0, total = 0;
  for (const double tilt_deg : {80.0, 85.0, 88.0, 89.5, 89.99, 90.0, 90.01, 95.0, 120.0, 180.0}) {
    for (int trial = 0; trial < 20; ++trial) {
      const double yaw = 2 * kPi * U(rng), axis = 2 * kPi * U(rng);
      Scene s;
      s.camera = cam;
      s.lamp_radius = 0.075;
      s.map_from_cam.R = upward_camera_rotation(yaw, deg_to_rad(tilt_deg), axis);
      s.map_from_cam.t = Eigen::Vector3d(0, 0, 1.0);
      // Lamps on the ceiling at z = 3 along rays through the upper image rows
      // when those point up at all; otherwise straight above (not in view).
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d ray =
            s.map_from_cam.R * cam.K.inverse() * Eigen::Vector3d(cam.width * (0.2 + 0.3 * k), cam.height * 0.05, 1.0);
        const Eigen::Vector3d L = ray.z() > 1e-3 ? Eigen::Vector3d(s.map_from_cam.t + ray * (2.0 / ray.z()))
                                                 : Eigen::Vector3d(s.map_from_cam.t + Eigen::Vector3d(k, 0, 2.0));
        const auto C = disk_image_conic(cam.K, s.map_from_cam, L, s.lamp_radius);
        s.lamp_positions.push_back(L);
        s.conics.push_back(C ? *C : ImageConic{});
        const auto e = C ? ellipse_from_conic(*C) : std::nullopt;
        s.ellipses.push_back(e ? *e : Ellipse{});
      }
      const auto obs = observations_of(s);
      const AttitudeMeasurement att = attitude_of(s);
      INFO("tilt " << tilt_deg);
      check_all_solvers(cam.K, obs, att);
      const ExactSolution r = solve_multi_lamp_gravity(cam.K, obs, att);
      ++total;
      if (r.ok()) ++ok;
      const PatentAngles a = patent_angles_from_attitude(s.map_from_cam.R);
      CHECK((is_finite(a.tilt_rad) && is_finite(a.azimuth_rad) && is_finite(a.roll_rad) && is_finite(a.pitch_rad)));
      CHECK(is_finite(attitude_from_patent_angles(a)));
      PatentProblem pp = patent_problem_of(s, 0.0);
      pp.angles = a;
      check_patent(solve_two_led_patent(pp));
      if (finite_pose(s.map_from_cam)) check_refined(refine_pose(cam, obs, s.map_from_cam, &att));
    }
  }
  INFO(ok << " of " << total << " solved");
  CHECK(ok > 0);
}

TEST_CASE("two lamps at one position, and one lamp observed twice") {
  std::mt19937_64 rng(23);
  for (int trial = 0; trial < 50; ++trial) {
    SceneOptions so;
    so.lamps = 3;
    const Scene s = random_scene(rng, so);
    auto obs = observations_of(s);
    const AttitudeMeasurement att = attitude_of(s);
    SECTION("same map position, different conics") {
      obs[1].lamp_position_m = obs[0].lamp_position_m;
      check_all_solvers(s.camera.K, obs, att);
      CHECK(solve_two_lamp_exact(s.camera.K, {obs[0], obs[1]}, att).reason != Reason::kOk);
    }
    SECTION("the same observation twice") {
      obs[1] = obs[0];
      check_all_solvers(s.camera.K, obs, att);
      CHECK(solve_two_lamp_exact(s.camera.K, {obs[0], obs[1]}, att).reason == Reason::kDegenerateGeometry);
      check_refined(refine_pose(s.camera, {obs[0], obs[0]}, s.map_from_cam, nullptr));
    }
    PatentProblem pp = patent_problem_of(s, 0.0);
    pp.lamps[1] = pp.lamps[0];
    const PatentSolution ps = solve_two_led_patent(pp);
    check_patent(ps);
    CHECK_FALSE(ps.ok());
  }
}

TEST_CASE("LED maps: duplicate ids, zero/negative radius, NaN fields are refused with a message") {
  const Camera cam = test_camera();
  LedMap good;
  good.lamps = {{"A", {0, 0, 3}, 0.075, 1000.0, 0.5}, {"B", {1, 0, 3}, 0.075, 1500.0, 0.3}};
  REQUIRE_NOTHROW(StripeDecoder(cam, good));
  const auto refused = [&](const LedMap& m, const std::string& words) {
    INFO(words);
    REQUIRE(validate(m).has_value());
    CHECK_THAT(*validate(m), Catch::Contains(words));
    CHECK_THROWS_WITH(StripeDecoder(cam, m), Catch::Contains(words));
    CHECK_THROWS_WITH(Localizer(cam, m), Catch::Contains(words));
  };
  LedMap m = good;
  m.lamps[1].id = "A";
  refused(m, "duplicate id A");
  for (double v : {0.0, -0.1, kNaN, kInf}) {
    m = good;
    m.lamps[0].radius_m = v;
    refused(m, "radius");
    m = good;
    m.lamps[1].frequency_hz = v;
    refused(m, "frequency_hz");
    m = good;
    m.lamps[1].duty_cycle = v;
    refused(m, "duty_cycle");
  }
  for (double v : kBad) {
    m = good;
    m.lamps[0].position_m.y() = v;
    refused(m, "position");
    m = good;
    m.map_north_rad = v;
    refused(m, "map_north");
  }
  m = good;
  m.lamps[0].id.clear();
  refused(m, "id");
  Camera bad = cam;
  bad.K(1, 1) = -1.0;
  CHECK_THROWS_WITH(StripeDecoder(bad, good), Catch::Contains("focal length"));
  CHECK_THROWS_WITH(Localizer(bad, good), Catch::Contains("focal length"));
}

// ---- decoder and localizer on bad frames, options and attitudes --------------------

namespace {

struct SmallScene {
  Camera camera;
  LedMap map;
  Pose pose;
};

SmallScene small_scene(Readout readout = Readout::kRows) {
  SmallScene s;
  s.camera.width = 320;
  s.camera.height = 240;
  s.camera.K << 300.0, 0.0, 159.5, 0.0, 300.0, 119.5, 0.0, 0.0, 1.0;
  s.camera.line_time_s = 3e-5;
  s.camera.exposure_s = 1e-4;
  s.camera.readout = readout;
  // 15 px lamp radius, stripe periods of 13, 10 and 8 lines: 2.3-3.8 periods across a lamp.
  s.map.lamps = {{"A", {-0.35, 0.1, 3.0}, 0.1, 2500.0, 0.5}, {"B", {0.35, -0.1, 3.0}, 0.1, 3300.0, 0.3},
                 {"C", {0.0, 0.45, 3.0}, 0.1, 4200.0, 0.7}};
  s.pose.t = Eigen::Vector3d(0.05, 0.0, 1.0);
  return s;
}

}  // namespace

TEST_CASE("decoder: weird images (empty, 1 px, lines, bad strides, saturated, checkerboard) decode cleanly") {
  const SmallScene sc = small_scene();
  const StripeDecoder dec(sc.camera, sc.map);
  std::vector<std::uint8_t> buf(4096 * 4 * 2, 0);
  const auto run = [&](const ImageView& v) {
    const DecodeResult r = dec.decode(v);
    check_decode(r);
    check_decode(dec.track(v, r));
    const LineTimeEstimate lt = estimate_line_time_s(v, 1000.0);
    CHECK((is_finite(lt.line_time_s) && is_finite(lt.period_lines)));
  };
  run(ImageView{});
  run(ImageView{nullptr, 100, 100, 1, PixelDepth::k8U, 100});  // no data
  for (int channels : {0, 1, 2, 3, 4, 5, -1}) {
    for (const PixelDepth d : {PixelDepth::k8U, PixelDepth::k16U}) {
      INFO("channels " << channels);
      for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {1, 240}, {320, 1}, {2, 2}, {-3, 5}}) {
        const std::ptrdiff_t stride = std::max(0, w) * std::max(channels, 0) * bytes_per_sample(d);
        run(ImageView{buf.data(), w, h, channels, d, stride});
      }
      // A stride shorter than a row and a negative one.
      run(ImageView{buf.data(), 30, 20, channels, d, 3});
      run(ImageView{buf.data(), 30, 20, channels, d, -30});
    }
  }
  // Saturated, checkerboard and stripes-everywhere frames of the camera's size.
  Image img(sc.camera.width, sc.camera.height, 1, PixelDepth::k8U);
  std::fill(img.bytes.begin(), img.bytes.end(), 255);
  run(img.view());
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) img.row(y)[x] = ((x / 4 + y / 4) % 2) ? 255 : 0;
  run(img.view());
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) img.row(y)[x] = (y / 16) % 2 ? 250 : 5;
  run(img.view());
  std::mt19937 rng(3);
  for (auto& b : img.bytes) b = static_cast<std::uint8_t>(rng());
  run(img.view());
  // track() on a previous result the decoder never made: NaN, huge, negative ellipses.
  for (const double v : {kNaN, kInf, 1e300, -1e12}) {
    DecodeResult prev;
    prev.lamps.resize(3);
    prev.lamps[0].ellipse.center_px = {v, 10.0};
    prev.lamps[0].ellipse.semi_major_px = prev.lamps[0].ellipse.semi_minor_px = 5.0;
    prev.lamps[1].ellipse.center_px = {50.0, 50.0};
    prev.lamps[1].ellipse.semi_major_px = v;
    prev.lamps[1].ellipse.semi_minor_px = 3.0;
    prev.lamps[2].ellipse.center_px = {100.0, 100.0};
    prev.lamps[2].ellipse.angle_rad = v;
    check_decode(dec.track(img.view(), prev));
  }
}

TEST_CASE("decoder: a lamp cut by the image border is flagged, never a NaN") {
  SmallScene sc = small_scene();
  const StripeDecoder dec(sc.camera, sc.map);
  // Move the camera so that lamp A's centre images on the left, right, top and bottom
  // border (pixel = c + f (L - t) / depth, depth 2 m, f = 300 px), and a corner.
  int flagged = 0;
  const Eigen::Vector2d A = sc.map.lamps[0].position_m.head<2>();
  const double reach_x = 160.0 * 2.0 / 300.0, reach_y = 120.0 * 2.0 / 300.0;
  for (const Eigen::Vector2d& t : {Eigen::Vector2d(A.x() + reach_x, A.y()), Eigen::Vector2d(A.x() - reach_x, A.y()),
                                  Eigen::Vector2d(A.x(), A.y() + reach_y), Eigen::Vector2d(A.x(), A.y() - reach_y),
                                  Eigen::Vector2d(A.x() + reach_x, A.y() + reach_y)}) {
    Pose p = sc.pose;
    p.t.head<2>() = t;
    RenderOptions o;
    o.read_noise = 0.004;
    const RenderedFrame f = render_frame(sc.camera, sc.map, p, 0.0, o, 1);
    const DecodeResult r = dec.decode(f.image.view());
    check_decode(r);
    for (const auto& l : r.lamps) flagged += l.on_border;
    // The localizer with border lamps allowed.
    LocalizerOptions lo;
    lo.use_border_lamps = true;
    const Localizer loc(sc.camera, sc.map, lo);
    const Eigen::Quaterniond q(enu_from_map(sc.map.map_north_rad) * p.R);
    check_localization(loc.localize(f.image.view(), 0, q));
  }
  CHECK(flagged > 0);
}

TEST_CASE("decoder options: NaN/Inf/negative values are refused at construction or decode cleanly") {
  const SmallScene sc = small_scene();
  RenderOptions ro;
  ro.read_noise = 0.004;
  const RenderedFrame f = render_frame(sc.camera, sc.map, sc.pose, 0.0, ro, 2);
  const std::vector<std::pair<std::string, double DecoderOptions::*>> fields = {
      {"min_radius_px", &DecoderOptions::min_radius_px},
      {"frequency_tolerance", &DecoderOptions::frequency_tolerance},
      {"duty_tolerance", &DecoderOptions::duty_tolerance},
      {"ambiguity_margin", &DecoderOptions::ambiguity_margin},
      {"min_confidence", &DecoderOptions::min_confidence},
      {"min_periods", &DecoderOptions::min_periods},
      {"min_modulation", &DecoderOptions::min_modulation},
      {"min_fit_r2", &DecoderOptions::min_fit_r2},
      {"max_rim_rms_px", &DecoderOptions::max_rim_rms_px},
      {"max_rim_blur_px", &DecoderOptions::max_rim_blur_px},
      {"blur_ratio", &DecoderOptions::blur_ratio},
      {"max_search_pixels", &DecoderOptions::max_search_pixels},
      {"roi_growth", &DecoderOptions::roi_growth},
      {"roi_margin_px", &DecoderOptions::roi_margin_px},
      {"exposure_s", &DecoderOptions::exposure_s},
  };
  int refused = 0, decoded = 0;
  for (const auto& [name, field] : fields) {
    for (double v : {kNaN, kInf, -kInf, -1.0, 0.0, 1e300}) {
      INFO(name << " = " << v);
      DecoderOptions o;
      o.*field = v;
      try {
        const StripeDecoder dec(sc.camera, sc.map, o);
        const DecodeResult r = dec.decode(f.image.view());
        check_decode(r);
        check_decode(dec.track(f.image.view(), r));
        ++decoded;
      } catch (const std::invalid_argument& e) {
        CHECK_THAT(e.what(), Catch::Contains("DecoderOptions"));
        ++refused;
      }
    }
  }
  for (int v : {-1, 0, 1, 1000000}) {
    DecoderOptions o;
    o.close_lines = v;
    o.max_candidates = v;
    try {
      check_decode(StripeDecoder(sc.camera, sc.map, o).decode(f.image.view()));
    } catch (const std::invalid_argument&) {
      ++refused;
    }
  }
  CHECK(refused > 0);
  CHECK(decoded > 0);
}

TEST_CASE("localizer: NaN, zero and non-unit attitudes, bad frames and options give a reason") {
  const SmallScene sc = small_scene();
  RenderOptions ro;
  ro.read_noise = 0.004;
  const RenderedFrame f = render_frame(sc.camera, sc.map, sc.pose, 0.0, ro, 4);
  const Eigen::Quaterniond q_true(enu_from_map(sc.map.map_north_rad) * sc.pose.R);
  for (const SolverChoice solver : {SolverChoice::kPatent, SolverChoice::kExact, SolverChoice::kRefined}) {
    LocalizerOptions lo;
    lo.solver = solver;
    const Localizer loc(sc.camera, sc.map, lo);
    INFO("solver " << to_string(solver));
    const LocalizationResult good = loc.localize(f.image.view(), 7, q_true);
    check_localization(good);
    // The patent cannot pick a side with ROLL = 0 (camera level): kAmbiguous.
    CHECK((good.ok() || (solver == SolverChoice::kPatent && good.reason == Reason::kAmbiguous)));
    std::vector<std::optional<Eigen::Quaterniond>> attitudes = {std::nullopt, Eigen::Quaterniond(0, 0, 0, 0),
                                                                Eigen::Quaterniond(2, 0, 0, 0),
                                                                Eigen::Quaterniond(1e-300, 0, 0, 0)};
    for (double v : kBad) {
      Eigen::Quaterniond q = q_true;
      q.x() = v;
      attitudes.push_back(q);
    }
    for (const auto& q : attitudes) {
      const Eigen::Vector4d shown = q ? Eigen::Vector4d(q->coeffs()) : Eigen::Vector4d::Zero();
      INFO("attitude (x y z w) " << shown.transpose());
      const LocalizationResult r = loc.localize(f.image.view(), 7, q);
      check_localization(r);
      if (q && !is_finite(q->coeffs())) CHECK(r.reason == Reason::kInvalidInput);
      LocalizerTrack track;
      for (int k = 0; k < 3; ++k) check_localization(loc.localize(f.image.view(), k, q, &track));
      check_localization(loc.localize(ImageView{}, 8, q, &track));
    }
  }
  // Bad sigmas and solver options.
  for (double v : {kNaN, kInf, -1.0, 0.0}) {
    INFO("sigma " << v);
    LocalizerOptions lo;
    lo.gravity_sigma_rad = v;
    lo.yaw_sigma_rad = v;
    lo.exact.outlier_threshold_px = v;
    lo.refinement.rim_sigma_px = v;
    try {
      const Localizer loc(sc.camera, sc.map, lo);
      check_localization(loc.localize(f.image.view(), 0, q_true));
    } catch (const std::invalid_argument&) {
    }
  }
  LocalizerOptions lo;
  lo.full_search_every = -3;
  const Localizer loc(sc.camera, sc.map, lo);
  LocalizerTrack track;
  for (int k = 0; k < 4; ++k) check_localization(loc.localize(f.image.view(), k, q_true, &track));
  // localize_lamps on decodes the decoder never made (NaN conics, out-of-range indices).
  DecodeResult d = loc.localize(f.image.view(), 0, q_true).decode;
  REQUIRE(d.lamps.size() >= 2);
  d.lamps[0].conic_undistorted->C(0, 0) = kNaN;
  d.lamps[1].rim_points_px.assign(3, Eigen::Vector2d(kNaN, 1.0));
  check_localization(localize_lamps(sc.camera, sc.map, d, q_true));
  d.lamps[0].map_index = 1000;
  check_localization(localize_lamps(sc.camera, sc.map, d, q_true));
}
