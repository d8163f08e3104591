// Pose as a rigid transform a_from_b: composition and inverse against Eigen's own
// Isometry3d (an independent construction), over random transforms.
#include <vlcloc/pose.hpp>

#include <catch2/catch.hpp>

#include <random>

using namespace vlcloc;

namespace {

Pose random_pose(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return Pose::from_quaternion(q, Eigen::Vector3d(n(rng), n(rng), n(rng)) * 3.0);
}

Eigen::Isometry3d iso(const Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = p.R;
  T.translation() = p.t;
  return T;
}

}  // namespace

TEST_CASE("Pose composes and inverts as a rigid transform a_from_b", "[pose]") {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 2000; ++trial) {
    const Pose a_from_b = random_pose(rng), b_from_c = random_pose(rng);
    std::normal_distribution<double> n(0.0, 2.0);
    const Eigen::Vector3d X_c(n(rng), n(rng), n(rng));
    const Pose a_from_c = a_from_b * b_from_c;
    const Eigen::Isometry3d T = iso(a_from_b) * iso(b_from_c);
    CHECK((a_from_c.R - T.linear()).norm() < 1e-12);
    CHECK((a_from_c.t - T.translation()).norm() < 1e-12);
    CHECK((a_from_c * X_c - T * X_c).norm() < 1e-11);
    CHECK((a_from_b * (b_from_c * X_c) - a_from_c * X_c).norm() < 1e-11);
    const Pose b_from_a = a_from_b.inverse();
    CHECK((b_from_a.R - iso(a_from_b).inverse().linear()).norm() < 1e-12);
    CHECK((b_from_a.t - iso(a_from_b).inverse().translation()).norm() < 1e-12);
    const Pose identity = a_from_b * b_from_a;
    CHECK((identity.R - Eigen::Matrix3d::Identity()).norm() < 1e-12);
    CHECK(identity.t.norm() < 1e-12);
    // The camera-pose helpers are the transform and its inverse.
    CHECK((a_from_b.to_map(X_c) - a_from_b * X_c).norm() < 1e-12);
    CHECK((a_from_b.to_camera(X_c) - b_from_a * X_c).norm() < 1e-11);
  }
}
