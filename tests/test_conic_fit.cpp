#include <vlcloc/conic_fit.hpp>

#include <support/scenes.hpp>

#include <catch2/catch.hpp>

#include <limits>
#include <random>

using namespace vlcloc;

TEST_CASE("fit_conic_direct: exact rim points give the exact disk conic", "[conic_fit]") {
  std::mt19937 rng(31);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(45.0);
  for (int i = 0; i < 500; ++i) {
    const auto s = testing::random_scene(rng, o);
    const auto pts = testing::sampled_rim_pixels(s.camera, s.map_from_cam, s.lamp_positions[0], s.lamp_radius, 24);
    const auto fit = fit_conic_direct(pts);
    REQUIRE(fit);
    // Both normalised: equal up to rounding.
    CHECK((fit->C - s.conics[0].C).norm() < 1e-7);
  }
}

TEST_CASE("fit_conic_direct: noisy points stay close", "[conic_fit]") {
  std::mt19937 rng(32);
  std::normal_distribution<double> N(0.0, 0.3);
  std::vector<double> centre_err;
  for (int i = 0; i < 300; ++i) {
    const auto s = testing::random_scene(rng);
    auto pts = testing::sampled_rim_pixels(s.camera, s.map_from_cam, s.lamp_positions[0], s.lamp_radius, 64);
    for (auto& p : pts) p += Eigen::Vector2d(N(rng), N(rng));
    const auto fit = fit_conic_direct(pts);
    REQUIRE(fit);
    const auto e = ellipse_from_conic(*fit);
    REQUIRE(e);
    centre_err.push_back((e->center_px - s.ellipses[0].center_px).norm());
  }
  CHECK(testing::percentile(centre_err, 0.5) < 0.2);
}

TEST_CASE("fit_conic_direct: bad input", "[conic_fit]") {
  std::vector<Eigen::Vector2d> few{{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  CHECK_FALSE(fit_conic_direct(few));
  std::vector<Eigen::Vector2d> line;
  for (int k = 0; k < 10; ++k) line.emplace_back(k, 2.0 * k);
  CHECK_FALSE(fit_conic_direct(line));
  std::vector<Eigen::Vector2d> nan_pts(10, Eigen::Vector2d(1.0, std::numeric_limits<double>::quiet_NaN()));
  CHECK_FALSE(fit_conic_direct(nan_pts));
  std::vector<Eigen::Vector2d> same(10, Eigen::Vector2d(3.0, 4.0));
  CHECK_FALSE(fit_conic_direct(same));
  CHECK_FALSE(fit_conic_direct(nullptr, 10));
}
