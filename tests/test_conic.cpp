#include <vlcloc/conic.hpp>

#include <support/scenes.hpp>

#include <catch2/catch.hpp>

#include <random>

using namespace vlcloc;
using vlcloc::testing::random_scene;

TEST_CASE("ellipse -> conic -> ellipse round trip", "[conic]") {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    Ellipse e;
    e.center_px = {2000 * U(rng) - 500, 1500 * U(rng) - 300};
    e.semi_minor_px = 2.0 + 100.0 * U(rng);
    e.semi_major_px = e.semi_minor_px * (1.0 + 2.0 * U(rng)) + 1e-3;
    e.angle_rad = kPi * U(rng) * 0.999;
    const auto back = ellipse_from_conic(conic_from_ellipse(e));
    REQUIRE(back);
    CHECK((back->center_px - e.center_px).norm() < 1e-7);
    CHECK(back->semi_major_px == Approx(e.semi_major_px).epsilon(1e-9));
    CHECK(back->semi_minor_px == Approx(e.semi_minor_px).epsilon(1e-9));
    CHECK(std::abs(wrap_pi(2.0 * (back->angle_rad - e.angle_rad))) < 1e-7);
    // Points generated from the parameters lie on the conic.
    for (int k = 0; k < 8; ++k)
      CHECK(std::abs(sampson_distance(conic_from_ellipse(e), e.point_at(k * 0.8))) < 1e-7);
  }
}

TEST_CASE("the disk's image conic contains its projected rim points", "[conic][property]") {
  std::mt19937 rng(2);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(45.0);
  double worst = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const auto s = random_scene(rng, o);
    for (std::size_t l = 0; l < s.lamp_positions.size(); ++l) {
      for (const auto& p : testing::sampled_rim_pixels(s.camera, s.map_from_cam, s.lamp_positions[l], s.lamp_radius, 32))
        worst = std::max(worst, std::abs(sampson_distance(s.conics[l], p)));
    }
  }
  CHECK(worst < 1e-8);
}

TEST_CASE("the pole of the ceiling's vanishing line is the image of the disk centre", "[conic][property]") {
  std::mt19937 rng(3);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(45.0);
  double worst_pole = 0.0, median_centre_offset = 0.0;
  std::vector<double> offsets;
  for (int i = 0; i < 3000; ++i) {
    const auto s = random_scene(rng, o);
    const Eigen::Vector3d n_cam = s.map_from_cam.R.transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d l = vanishing_line(s.camera.K, n_cam);
    for (std::size_t k = 0; k < s.lamp_positions.size(); ++k) {
      const Eigen::Vector3d Xc = s.map_from_cam.to_camera(s.lamp_positions[k]);
      const Eigen::Vector2d truth = (s.camera.K * (Xc / Xc.z())).head<2>();
      const auto p = pole(s.conics[k], l);
      REQUIRE(p);
      worst_pole = std::max(worst_pole, (*p - truth).norm());
      offsets.push_back((s.ellipses[k].center_px - truth).norm());
    }
  }
  median_centre_offset = testing::percentile(offsets, 0.5);
  CHECK(worst_pole < 1e-6);
  // The ellipse centre is not the image of the lamp centre under tilt: it is off
  // by a measurable amount, which is why the exact solver uses the pole.
  CHECK(median_centre_offset > 1e-3);
}

TEST_CASE("polar and pole are inverse", "[conic]") {
  Ellipse e{{400, 300}, 80, 50, 0.4};
  const ImageConic C = conic_from_ellipse(e);
  const Eigen::Vector2d p(120.0, -45.0);
  const auto back = pole(C, polar(C, p));
  REQUIRE(back);
  CHECK((*back - p).norm() < 1e-8);
}

TEST_CASE("non-ellipses and bad input are rejected", "[conic]") {
  ImageConic hyperbola;
  hyperbola.C = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  CHECK_FALSE(ellipse_from_conic(hyperbola));
  ImageConic imaginary;
  imaginary.C = Eigen::Vector3d(1.0, 1.0, 1.0).asDiagonal();
  CHECK_FALSE(ellipse_from_conic(imaginary));
  ImageConic nan;
  nan.C.setConstant(std::nan(""));
  CHECK_FALSE(ellipse_from_conic(nan));
  CHECK_FALSE(normalize_conic(Eigen::Matrix3d::Zero()));
  // A camera in the lamp's plane sees no conic.
  Pose in_plane;
  in_plane.t = {0.0, -1.0, 3.0};
  CHECK_FALSE(disk_image_conic(Eigen::Matrix3d::Identity(), in_plane, {0.0, 0.0, 3.0}, 0.1));
  CHECK_FALSE(disk_image_conic(Eigen::Matrix3d::Identity(), Pose{}, {0.0, 0.0, 3.0}, -0.1));
}
