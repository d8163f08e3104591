#include <vlcloc/camera.hpp>

#include <catch2/catch.hpp>
#include <opencv2/calib3d.hpp>

#include <random>

using namespace vlcloc;

namespace {
Camera distorted_camera(const DistortionCoeffs& d) {
  Camera c;
  c.width = 1920;
  c.height = 1080;
  c.K << 1450.0, 0.0, 955.0, 0.0, 1440.0, 541.0, 0.0, 0.0, 1.0;
  c.distortion = d;
  return c;
}
}  // namespace

TEST_CASE("project() agrees with cv::projectPoints under distortion", "[camera]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const std::vector<DistortionCoeffs> models = {
      DistortionCoeffs::Zero(),
      (DistortionCoeffs() << -0.28, 0.09, 0.001, -0.0005, -0.01, 0, 0, 0).finished(),
      (DistortionCoeffs() << 0.12, -0.3, -0.002, 0.001, 0.15, 0.05, -0.1, 0.08).finished(),
  };
  for (const auto& d : models) {
    const Camera cam = distorted_camera(d);
    std::vector<cv::Point3d> pts;
    for (int i = 0; i < 2000; ++i) pts.emplace_back(0.6 * U(rng), 0.4 * U(rng), 1.0 + 0.5 * (U(rng) + 1.0));
    cv::Mat K(3, 3, CV_64F), dist(1, 8, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) K.at<double>(r, c) = cam.K(r, c);
    for (int k = 0; k < 8; ++k) dist.at<double>(0, k) = d[k];
    std::vector<cv::Point2d> ref;
    cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, ref);
    double worst = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const auto p = project(cam, {pts[i].x, pts[i].y, pts[i].z});
      REQUIRE(p);
      worst = std::max(worst, (*p - Eigen::Vector2d(ref[i].x, ref[i].y)).norm());
    }
    CHECK(worst < 1e-9);
  }
}

TEST_CASE("undistort inverts distortion to 1e-9 px over the image", "[camera]") {
  const Camera cam = distorted_camera(
      (DistortionCoeffs() << -0.28, 0.09, 0.001, -0.0005, -0.01, 0, 0, 0).finished());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double worst = 0.0;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3d X(0.6 * U(rng), 0.35 * U(rng), 1.0);
    const auto px = project(cam, X);
    REQUIRE(px);
    const auto xn = undistort_to_normalized(cam, *px);
    REQUIRE(xn);
    worst = std::max(worst, (*xn - X.head<2>()).norm() * cam.fx());
  }
  CHECK(worst < 1e-9);
}

TEST_CASE("distortion Jacobian matches finite differences", "[camera]") {
  const DistortionCoeffs d = (DistortionCoeffs() << 0.12, -0.3, -0.002, 0.001, 0.15, 0.05, -0.1, 0.08).finished();
  const Eigen::Vector2d x(0.31, -0.22);
  const Eigen::Matrix2d J = distort_normalized_jacobian(d, x);
  const double h = 1e-7;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d e = Eigen::Vector2d::Zero();
    e[k] = h;
    const Eigen::Vector2d fd = (distort_normalized(d, x + e) - distort_normalized(d, x - e)) / (2 * h);
    CHECK((J.col(k) - fd).norm() < 1e-7);
  }
}

TEST_CASE("points behind the camera and NaN do not project", "[camera]") {
  const Camera cam = distorted_camera(DistortionCoeffs::Zero());
  CHECK_FALSE(project(cam, {0.0, 0.0, -1.0}));
  CHECK_FALSE(project(cam, {0.0, 0.0, 0.0}));
  CHECK_FALSE(project(cam, {std::nan(""), 0.0, 1.0}));
  CHECK_FALSE(undistort_to_normalized(cam, {std::nan(""), 1.0}));
}

TEST_CASE("validate() names what is wrong with a camera", "[camera]") {
  Camera cam = distorted_camera(DistortionCoeffs::Zero());
  CHECK_FALSE(validate(cam));
  cam.K(0, 0) = -1.0;
  CHECK(validate(cam));
  cam.K(0, 0) = std::nan("");
  CHECK(validate(cam));
}
