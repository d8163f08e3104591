// The readout motion (motion.hpp): the angle sensor's rotation over a frame's readout
// from imu.csv rows, and a conic turned to the frame's time, against independent
// constructions (a known rotation's exact quaternions; the disk's exact conic from
// the turned pose).
#include <vlcloc/conic.hpp>
#include <vlcloc/motion.hpp>

#include <support/rim_points.hpp>
#include <support/scenes.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace vlcloc;

namespace {

// imu rows of R_enu_cam(t) = R0 * Exp(w t) every period_ns from t0_ns, k0..k1.
std::vector<AttitudeSample> turning_rows(const Eigen::Matrix3d& R0, const Eigen::Vector3d& w, std::int64_t t0_ns,
                                         std::int64_t period_ns, int k0, int k1) {
  std::vector<AttitudeSample> rows;
  for (int k = k0; k <= k1; ++k) {
    const double t = static_cast<double>(k * period_ns) * 1e-9;
    rows.push_back({t0_ns + k * period_ns, Eigen::Quaterniond(R0 * testing::small_rotation(w * t))});
  }
  return rows;
}

double angle_between(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) { return Eigen::AngleAxisd(A.transpose() * B).angle(); }

}  // namespace

TEST_CASE("motion: the sensor's rotation over the readout, interpolated, never extrapolated", "[motion]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const Camera cam = testing::test_camera();
  const double readout = readout_duration_s(cam);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d R0 = testing::small_rotation(Eigen::Vector3d(U(rng), U(rng), U(rng)));
    const Eigen::Vector3d w = deg_to_rad(150.0) * Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
    const std::int64_t t0 = 1'000'000'000;
    const auto rows = turning_rows(R0, w, t0, 5'000'000, -3, 12);  // 200 Hz, bracketing 32 ms
    // The frame between rows: its timestamp 2 ms after a row.
    const std::int64_t frame_ns = t0 + 2'000'000;
    const auto m = readout_rotation_from_imu(rows, frame_ns, readout);
    REQUIRE(m);
    REQUIRE(m->valid());
    // A constant rate: the slerped rows are the exact relative rotation Exp(w tau).
    double worst = 0.0;
    for (double tau = 0.0; tau <= readout; tau += readout / 17.0)
      worst = std::max(worst, angle_between(m->rotation_at(tau), testing::small_rotation(w * tau)));
    CHECK(worst < 1e-9);
    // Rows that end before the last line: no rotation (never extrapolated).
    const auto short_rows = turning_rows(R0, w, t0, 5'000'000, -3, 5);
    CHECK_FALSE(readout_rotation_from_imu(short_rows, frame_ns, readout));
    const auto late_rows = turning_rows(R0, w, t0, 5'000'000, 1, 12);
    CHECK_FALSE(readout_rotation_from_imu(late_rows, frame_ns, readout));
  }
}

TEST_CASE("motion: jittery rows give a constant rate when it is significant, else none", "[motion]") {
  std::mt19937 rng(6);
  std::normal_distribution<double> N(0.0, 1.0);
  const Camera cam = testing::test_camera();
  const Eigen::Vector3d w(0.0, 0.0, deg_to_rad(90.0));
  for (const double rate_scale : {1.0, 0.0}) {
    auto rows = turning_rows(Eigen::Matrix3d::Identity(), rate_scale * w, 1'000'000'000, 5'000'000, -3, 12);
    // 0.2 deg of white noise per row: above max_jitter_rad (0.05 deg).
    for (auto& r : rows)
      r.q_enu_cam = Eigen::Quaterniond(r.q_enu_cam.toRotationMatrix() *
                                       testing::small_rotation(deg_to_rad(0.2) * Eigen::Vector3d(N(rng), N(rng), N(rng))));
    const auto m = readout_rotation_from_imu(rows, 1'000'000'000, readout_duration_s(cam));
    REQUIRE(m);
    INFO(m->source);
    CHECK(m->rotation.empty());
    if (rate_scale > 0.0) CHECK((m->angular_velocity_rad_s - w).norm() < 0.2 * w.norm());
    else CHECK(m->angular_velocity_rad_s.isZero(0.0));
  }
}

TEST_CASE("motion: a conic turned to the frame time is the disk's conic from the turned pose", "[motion]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const auto s = testing::random_scene(rng, testing::SceneOptions{});
    const Eigen::Matrix3d R_rel = testing::small_rotation(deg_to_rad(3.0) * Eigen::Vector3d(U(rng), U(rng), U(rng)));
    const Pose at_tau{s.map_from_cam.R * R_rel, s.map_from_cam.t};  // the camera at the lamp's time
    const auto C_tau = disk_image_conic(s.camera.K, at_tau, s.lamp_positions[0], s.lamp_radius);
    const auto C_0 = disk_image_conic(s.camera.K, s.map_from_cam, s.lamp_positions[0], s.lamp_radius);
    if (!C_tau || !C_0) continue;
    const auto turned = normalize_conic(conic_at_frame_time(s.camera.K, C_tau->C, R_rel));
    REQUIRE(turned);
    // Conics are defined up to scale (both unit Frobenius norm, negative inside).
    worst = std::max(worst, (turned->C - C_0->C).norm());
  }
  CHECK(worst < 1e-9);
}
