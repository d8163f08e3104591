#include <vlcloc/attitude.hpp>

#include <catch2/catch.hpp>

#include <random>

using namespace vlcloc;

namespace {
Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  return Eigen::Quaterniond(N(rng), N(rng), N(rng), N(rng)).normalized().toRotationMatrix();
}
}  // namespace

TEST_CASE("map north: the map's +Y points at bearing map_north", "[attitude]") {
  for (double north_deg : {0.0, 30.0, 90.0, 200.0, 359.0}) {
    const Eigen::Vector3d y_enu = enu_from_map(deg_to_rad(north_deg)) * Eigen::Vector3d::UnitY();
    CHECK(rad_to_deg(bearing_enu(y_enu)) == Approx(north_deg).margin(1e-9));
    CHECK((map_from_enu(deg_to_rad(north_deg)) * y_enu - Eigen::Vector3d::UnitY()).norm() < 1e-12);
  }
}

TEST_CASE("Android getOrientation: known attitudes", "[attitude]") {
  // Flat, screen up, top to the north: all angles zero.
  auto o = android_orientation(Eigen::Matrix3d::Identity());
  CHECK(o.azimuth_rad == Approx(0.0).margin(1e-12));
  CHECK(o.pitch_rad == Approx(0.0).margin(1e-12));
  CHECK(o.roll_rad == Approx(0.0).margin(1e-12));
  // Flat, top to the east: azimuth 90 degrees.
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);  // device x (right) points south
  R.col(1) = Eigen::Vector3d(1, 0, 0);   // device y (top) points east
  R.col(2) = Eigen::Vector3d(0, 0, 1);
  o = android_orientation(R);
  CHECK(rad_to_deg(o.azimuth_rad) == Approx(90.0));
}

TEST_CASE("Android orientation round trips over random attitudes", "[attitude][property]") {
  std::mt19937 rng(5);
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Matrix3d R = random_rotation(rng);
    const auto o = android_orientation(R);
    if (std::abs(std::cos(o.pitch_rad)) < 1e-3) continue;  // gimbal lock
    CHECK((enu_from_android(o) - R).norm() < 1e-9);
  }
}

TEST_CASE("patent angles <-> camera attitude round trip", "[attitude][property]") {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (const auto& mount : {DeviceMounting::screen_camera(), DeviceMounting::back_camera()}) {
    for (int i = 0; i < 5000; ++i) {
      PatentAngles a;
      a.azimuth_rad = wrap_2pi(kPi * U(rng));
      a.pitch_rad = deg_to_rad(40.0) * U(rng);
      a.roll_rad = deg_to_rad(40.0) * U(rng);
      const Eigen::Matrix3d R_enu_cam = attitude_from_patent_angles(a, mount);
      const PatentAngles b = patent_angles_from_attitude(R_enu_cam, mount);
      CHECK(std::abs(wrap_pi(b.azimuth_rad - a.azimuth_rad)) < 1e-9);
      CHECK(b.pitch_rad == Approx(a.pitch_rad).margin(1e-9));
      CHECK(b.roll_rad == Approx(a.roll_rad).margin(1e-9));
      // Tilt is the angle between the optical axis and the vertical.
      const double tilt = std::acos(std::abs((R_enu_cam * Eigen::Vector3d::UnitZ()).z()));
      CHECK(b.tilt_rad == Approx(tilt).margin(1e-9));
    }
  }
}

TEST_CASE("screen camera: a flat phone's camera looks straight up", "[attitude]") {
  const PatentAngles a{};
  const Eigen::Matrix3d R = attitude_from_patent_angles(a);
  CHECK(((R * Eigen::Vector3d::UnitZ()) - Eigen::Vector3d::UnitZ()).norm() < 1e-12);
  const Eigen::Matrix3d Rb = attitude_from_patent_angles(a, DeviceMounting::back_camera());
  CHECK(((Rb * Eigen::Vector3d::UnitZ()) + Eigen::Vector3d::UnitZ()).norm() < 1e-12);
}
