// The Localizer and replay end to end on rendered frames (simulator.hpp): real
// stripe decoding, real solvers, real files on disk.
#include <vlcloc/localizer.hpp>
#include <vlcloc/replay.hpp>
#include <vlcloc/simulator.hpp>

#include <support/rim_points.hpp>
#include <support/scenes.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

using namespace vlcloc;
namespace fs = std::filesystem;

namespace {

struct Shot {
  Camera camera;
  LedMap map;
  Pose truth;
  Image image;
  Eigen::Quaterniond q_enu_cam;
};

// Two lamps 1.2 m apart, 2 m above a camera tilted by 8 degrees; noise-free render.
Shot two_lamp_shot(double tilt_deg = 8.0, std::uint64_t seed = 1) {
  Shot s;
  s.camera = testing::test_camera();
  s.camera.exposure_s = 0.25 * s.camera.line_time_s * 40;
  s.map.map_north_rad = deg_to_rad(30.0);
  s.map.lamps = {{"A", {0.0, 0.0, 3.0}, 0.1, 1000.0, 0.5}, {"B", {1.2, 0.0, 3.0}, 0.1, 1600.0, 0.3}};
  s.truth.R = testing::upward_camera_rotation(0.3, deg_to_rad(tilt_deg), 1.0);
  s.truth.t = {0.55, -0.1, 1.0};
  RenderOptions ro;
  s.image = render_frame(s.camera, s.map, s.truth, 0.0, ro, seed).image;
  s.q_enu_cam = Eigen::Quaterniond(enu_from_map(s.map.map_north_rad) * s.truth.R);
  return s;
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vlcloc_test_localizer_" + name);
  fs::remove_all(p);
  return p;
}

}  // namespace

TEST_CASE("localizer: two lamps + gravity on a rendered frame", "[localizer]") {
  const Shot s = two_lamp_shot();
  for (const SolverChoice solver : {SolverChoice::kExact, SolverChoice::kRefined, SolverChoice::kPatent}) {
    LocalizerOptions o;
    o.solver = solver;
    const Localizer loc(s.camera, s.map, o);
    const auto r = loc.localize(s.image.view(), 42, s.q_enu_cam);
    INFO(to_string(solver) << ": " << r.why);
    REQUIRE(r.ok());
    CHECK(r.timestamp_ns == 42);
    CHECK(r.lamps_matched == 2);
    CHECK(r.lamp_ids.size() == 2);
    CHECK(r.covariance.allFinite());
    CHECK(r.position_sigma_m > 0.0);
    const double err = (r.map_from_cam.t - s.truth.t).norm();
    if (solver == SolverChoice::kPatent) {
      CHECK(r.method == LocalizationMethod::kPatent);
      CHECK(err < 1.0);  // decimetres on exact data too (docs/patent-solver.md)
    } else {
      CHECK(r.method == LocalizationMethod::kTwoLampGravity);
      // Exact attitude, noise-free render: what is left is the decoder's
      // sub-pixel rim error (<= 0.1 px centre), millimetres at 2 m.
      CHECK(err < 0.005);
      CHECK(Eigen::AngleAxisd(r.map_from_cam.R * s.truth.R.transpose()).angle() < deg_to_rad(0.2));
    }
    if (solver == SolverChoice::kRefined) CHECK(r.refined);
  }
}

TEST_CASE("localizer: per-frame outcomes are reasons", "[localizer]") {
  const Shot s = two_lamp_shot();
  const Localizer loc(s.camera, s.map);
  SECTION("no attitude, two lamps: 6-DoF from the conics") {
    const auto r = loc.localize(s.image.view(), 0, std::nullopt);
    INFO(r.why);
    REQUIRE(r.ok());
    CHECK(r.method == LocalizationMethod::kPnpNoAttitude);
    CHECK(r.lamp_ids.size() == 2);
    // The tilt comes from the two conics' shapes alone (refined on the rim points
    // when built with Ceres); on a noise-free render that is still millimetres.
    CHECK((r.map_from_cam.t - s.truth.t).norm() < 0.005);
  }
  SECTION("no attitude and one lamp") {
    LedMap one = s.map;
    one.lamps.resize(1);
    const Localizer loc1(s.camera, one);
    const auto r = loc1.localize(s.image.view(), 0, std::nullopt);
    CHECK(r.reason == Reason::kNoAttitude);
    CHECK_FALSE(r.why.empty());
  }
  SECTION("a black frame has no lamp") {
    Image black(s.camera.width, s.camera.height, 1, PixelDepth::k8U);
    const auto r = loc.localize(black.view(), 0, s.q_enu_cam);
    CHECK(r.reason == Reason::kNoLamp);
  }
  SECTION("lamps that the map does not know") {
    LedMap other = s.map;
    for (auto& l : other.lamps) l.frequency_hz *= 2.2;
    const Localizer stranger(s.camera, other);
    const auto r = stranger.localize(s.image.view(), 0, s.q_enu_cam);
    CHECK(r.reason == Reason::kUnknownLamp);
  }
  SECTION("an empty image") {
    const auto r = loc.localize(ImageView{}, 0, s.q_enu_cam);
    CHECK_FALSE(r.ok());
    CHECK(r.map_from_cam.t.allFinite());
  }
  SECTION("a NaN attitude") {
    const Eigen::Quaterniond q(std::nan(""), 0, 0, 0);
    const auto r = loc.localize(s.image.view(), 0, q);
    CHECK(r.reason == Reason::kInvalidInput);
  }
}

TEST_CASE("localizer: tracking gives the full search's answer, threads agree", "[localizer]") {
  const Shot s = two_lamp_shot(12.0, 3);
  LocalizerOptions o;
  o.solver = SolverChoice::kExact;
  const Localizer loc(s.camera, s.map, o);
  const auto full = loc.localize(s.image.view(), 0, s.q_enu_cam);
  REQUIRE(full.ok());
  LocalizerTrack track;
  for (int k = 0; k < 3; ++k) {
    const auto r = loc.localize(s.image.view(), k, s.q_enu_cam, &track);
    REQUIRE(r.ok());
    CHECK((r.map_from_cam.t - full.map_from_cam.t).norm() < 1e-3);
    if (k > 0) CHECK(r.decode.used_tracking);
  }
  // Distinct tracks on two threads, one Localizer.
  std::vector<Eigen::Vector3d> out(2);
  std::vector<std::thread> pool;
  for (int t = 0; t < 2; ++t)
    pool.emplace_back([&, t] {
      LocalizerTrack own;
      for (int k = 0; k < 5; ++k) out[t] = loc.localize(s.image.view(), k, s.q_enu_cam, &own).map_from_cam.t;
    });
  for (auto& th : pool) th.join();
  CHECK((out[0] - out[1]).norm() < 1e-12);
}

TEST_CASE("replay: a simulated dataset, files written, outputs in frame order", "[replay]") {
  const fs::path dir = scratch("walk");
  SimulationScene scene = simulation_preset("grid-walk");
  simulate_dataset(scene, dir.string(), 7, 12);
  const Dataset ds = read_dataset(dir.string());
  ReplayOptions o;
  o.threads = 2;
  o.localizer.solver = SolverChoice::kExact;
  std::size_t calls = 0;
  o.progress = [&calls](std::size_t, std::size_t) { ++calls; };
  const ReplayResult r = replay_dataset(ds, o);
  CHECK(calls == 12);
  REQUIRE(r.frames.size() == 12);
  for (std::size_t i = 0; i < r.frames.size(); ++i) CHECK(r.frames[i].index == i);
  CHECK(r.summary.localized >= 11);
  CHECK(r.summary.position_error_m.count == r.summary.localized);
  CHECK(r.summary.position_error_m.median < 0.05);
  // Same answers with one thread.
  o.threads = 1;
  const ReplayResult r1 = replay_dataset(ds, o);
  for (std::size_t i = 0; i < r.frames.size(); ++i) {
    CHECK(r1.frames[i].result.ok() == r.frames[i].result.ok());
    if (r.frames[i].result.ok())
      CHECK((r1.frames[i].result.map_from_cam.t - r.frames[i].result.map_from_cam.t).norm() < 1e-3);
  }
  write_tum_trajectory((dir / "t.tum").string(), r);
  write_frame_table_csv((dir / "f.csv").string(), r);
  write_report_json((dir / "r.json").string(), r, ds);
  write_error_plot((dir / "e.png").string(), r, ds);
  std::ifstream tum(dir / "t.tum");
  std::string line;
  std::size_t lines = 0;
  while (std::getline(tum, line)) {
    ++lines;
    std::istringstream is(line);
    double v[8];
    for (double& x : v) REQUIRE(static_cast<bool>(is >> x));
    CHECK(std::abs(Eigen::Vector4d(v[4], v[5], v[6], v[7]).norm() - 1.0) < 1e-6);  // qx qy qz qw
  }
  CHECK(lines == r.summary.localized);
  CHECK(fs::file_size(dir / "e.png") > 1000);
  CHECK(fs::file_size(dir / "r.json") > 100);
}

TEST_CASE("replay: an unreadable frame is skipped with a warning", "[replay]") {
  const fs::path dir = scratch("broken_frame");
  simulate_dataset(simulation_preset("two-lamps-static"), dir.string(), 3, 4);
  Dataset ds = read_dataset(dir.string());
  {
    std::ofstream trunc(ds.frame_path(1), std::ios::binary | std::ios::trunc);
    trunc << "\x89PNG\r\n";  // a truncated PNG
  }
  fs::remove(ds.frame_path(2));
  ReplayOptions o;
  o.localizer.solver = SolverChoice::kExact;
  const ReplayResult r = replay_dataset(ds, o);
  CHECK_FALSE(r.frames[1].image_read);
  CHECK_FALSE(r.frames[2].image_read);
  CHECK_FALSE(r.frames[1].warning.empty());
  CHECK(r.summary.unreadable_images == 2);
  CHECK(r.frames[0].result.ok());
  CHECK(r.frames[3].result.ok());
}

TEST_CASE("localizer: the closed form on a camera turning fast during the readout", "[localizer][motion]") {
  // Pure rotation at 100-200 deg/s about random axes, every line rendered from its own
  // pose, the sensor's rotation the true rate and its attitude exact: the closed form's
  // only errors are then the decoder's rims and how it takes the motion out of each lamp.
  // Each lamp spans ~100 lines; turning by ~0.3 deg while they are read, its outline is
  // stretched or sheared by several pixels. The lamps are 1.2 m apart, 2 m above.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), rate(100.0, 200.0);
  int solved = 0;
  std::vector<double> errors;
  for (int trial = 0; trial < 12; ++trial) {
    Shot s = two_lamp_shot(8.0, 10 + trial);
    const Eigen::Vector3d w = deg_to_rad(rate(rng)) * Eigen::Vector3d(u(rng), u(rng), 0.3 * u(rng)).normalized();
    const auto pose_at = [&](double tau) { return Pose{s.truth.R * testing::small_rotation(w * tau), s.truth.t}; };
    RenderOptions ro;
    const Image moving = render_frame_moving(s.camera, s.map, pose_at, 0.0, ro, 10 + trial).image;
    ReadoutMotion sensor;
    sensor.angular_velocity_rad_s = w;
    sensor.source = "test: the true rate";
    LocalizerOptions o;
    o.solver = SolverChoice::kExact;
    o.use_tracking = false;
    const Localizer loc(s.camera, s.map, o);
    const auto r = loc.localize(moving.view(), 1'000'000'000, s.q_enu_cam, sensor, nullptr);
    INFO("trial " << trial << ", rate " << rad_to_deg(w.norm()) << " deg/s: " << r.why);
    CHECK(r.ok());
    if (!r.ok()) continue;
    ++solved;
    errors.push_back((r.map_from_cam.t - s.truth.t).norm());
  }
  REQUIRE(solved == 12);
  std::sort(errors.begin(), errors.end());
  INFO("position errors, m: median " << errors[errors.size() / 2] << ", max " << errors.back());
  // As on a still frame (the test "two lamps + gravity on a rendered frame": < 5 mm).
  CHECK(errors.back() < 0.005);
}

TEST_CASE("localizer: the time model on a moving camera, one pose on a frame held still", "[localizer][motion]") {
  // Two lamps; the camera turns at 100 deg/s and moves at 1 m/s during the readout.
  // The track holds its two previous poses (at their lamps' mean time) 1/30 s apart,
  // the sensor's rotation over the readout is the true rate.
  Shot s = two_lamp_shot();
  const Eigen::Vector3d w = deg_to_rad(100.0) * Eigen::Vector3d(0.3, 0.2, 1.0).normalized();  // camera frame
  const Eigen::Vector3d v(0.8, 0.6, 0.0);                                                   // map frame, m/s
  const auto pose_at = [&](double tau) { return Pose{s.truth.R * testing::small_rotation(w * tau), s.truth.t + v * tau}; };
  RenderOptions ro;
  const Image moving = render_frame_moving(s.camera, s.map, pose_at, 0.0, ro, 1).image;
  ReadoutMotion sensor;
  sensor.angular_velocity_rad_s = w;
  sensor.source = "test: the true rate";
  const std::int64_t t_ns = 1'000'000'000;
  const auto seeded_track = [&] {
    LocalizerTrack track;
    for (int k = 2; k >= 1; --k) {
      LocalizerTrack::Localized l;
      l.timestamp_ns = t_ns - k * 33'333'333;
      l.map_from_cam = Pose{s.truth.R, s.truth.t - v * (k * 0.033333333)};
      l.covariance = 1e-6 * Eigen::Matrix<double, 6, 6>::Identity();
      track.poses.push_back(l);
    }
    return track;
  };
  LocalizerOptions on;
  on.per_line_motion = true;
  on.use_tracking = false;
  LocalizerOptions off = on;
  off.per_line_motion = false;
  const Localizer loc_on(s.camera, s.map, on), loc_off(s.camera, s.map, off);
  LocalizerTrack t1 = seeded_track(), t2 = seeded_track();
  const auto a = loc_on.localize(moving.view(), t_ns, s.q_enu_cam, sensor, &t1);
  const auto b = loc_off.localize(moving.view(), t_ns, s.q_enu_cam, sensor, &t2);
  INFO(a.why << " | " << b.why);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  const double err_on = (a.map_from_cam.t - s.truth.t).norm(), err_off = (b.map_from_cam.t - s.truth.t).norm();
  INFO("position error: time model " << err_on << " m, one pose " << err_off << " m");
  CHECK(!a.readout_motion.still());
  CHECK((a.readout_motion.velocity_mps - v).norm() < 1e-6);
  CHECK(err_on < 0.005);  // as the still frame above: the decoder's rim error
  CHECK(err_off > 3.0 * err_on);
  {
    // The frame held at one pose with the same (now wrong) motion: the fit prefers one
    // pose and gives the per_line_motion = false answer, to the solver's tolerance (its
    // start is the motion-compensated closed form: measured 0.2 um apart).
    LocalizerTrack t3 = seeded_track(), t4 = seeded_track();
    const auto c = loc_on.localize(s.image.view(), t_ns, s.q_enu_cam, sensor, &t3);
    const auto d = loc_off.localize(s.image.view(), t_ns, s.q_enu_cam, sensor, &t4);
    INFO(c.why);
    REQUIRE(c.ok());
    CHECK(c.why.find("one pose fits better") != std::string::npos);
    CHECK(c.readout_motion.still());
    CHECK((c.map_from_cam.t - d.map_from_cam.t).norm() < 1e-5);
  }
  // A still motion (no sensor rotation, no track) is the one-pose answer bit for bit.
  const auto e = loc_on.localize(s.image.view(), t_ns, s.q_enu_cam, std::nullopt, nullptr);
  const auto f = loc_off.localize(s.image.view(), t_ns, s.q_enu_cam, std::nullopt, nullptr);
  REQUIRE(e.ok());
  CHECK(e.map_from_cam.t == f.map_from_cam.t);
  CHECK(e.map_from_cam.R == f.map_from_cam.R);
}
