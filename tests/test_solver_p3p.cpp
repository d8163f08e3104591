// PnP on lamp centres (solvers/p3p.hpp) and the centre model (solvers/centres.hpp),
// against independent constructions: centres projected with cv::projectPoints,
// ellipse centres as the area centroid of densely sampled projected rims.
#include <vlcloc/solvers/p3p.hpp>

#include <support/scenes.hpp>

#include <catch2/catch.hpp>
#include <opencv2/calib3d.hpp>

#include <limits>
#include <random>
#include <vector>

using namespace vlcloc;

namespace {

// Pixels of map points by OpenCV (rvec/tvec of the map-to-camera transform).
std::vector<Eigen::Vector2d> cv_project(const Camera& cam, const Pose& map_from_cam,
                                        const std::vector<Eigen::Vector3d>& X) {
  const Eigen::Matrix3d R_cm = map_from_cam.R.transpose();
  const Eigen::Vector3d t_cm = -R_cm * map_from_cam.t;
  cv::Matx33d Rm;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Rm(r, c) = R_cm(r, c);
  cv::Vec3d rvec;
  cv::Rodrigues(Rm, rvec);
  const cv::Vec3d tvec(t_cm.x(), t_cm.y(), t_cm.z());
  std::vector<cv::Point3d> pts;
  for (const auto& p : X) pts.emplace_back(p.x(), p.y(), p.z());
  cv::Matx33d K;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K(r, c) = cam.K(r, c);
  std::vector<cv::Point2d> px;
  cv::projectPoints(pts, rvec, tvec, K, cv::noArray(), px);
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : px) out.emplace_back(p.x, p.y);
  return out;
}

// A camera looking up from below lamps at random heights (not coplanar) or on one
// ceiling; every lamp inside the image.
struct CentreScene {
  Camera camera = testing::test_camera();
  Pose map_from_cam;
  std::vector<Eigen::Vector3d> lamps;
};

template <typename Rng>
CentreScene random_centre_scene(Rng& rng, int n, bool coplanar, double max_tilt_deg = 40.0) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const auto lerp = [&](double a, double b) { return a + (b - a) * U(rng); };
  for (;;) {
    CentreScene s;
    s.map_from_cam.R = testing::upward_camera_rotation(lerp(-kPi, kPi), lerp(0.0, deg_to_rad(max_tilt_deg)),
                                                       lerp(-kPi, kPi));
    s.map_from_cam.t = Eigen::Vector3d(lerp(-2.0, 2.0), lerp(-2.0, 2.0), lerp(0.0, 1.5));
    bool ok = true;
    for (int k = 0; k < n && ok; ++k) {
      const Eigen::Vector2d px(lerp(0.05, 0.95) * s.camera.width, lerp(0.05, 0.95) * s.camera.height);
      const Eigen::Vector3d ray = s.map_from_cam.R * (s.camera.K.inverse() * px.homogeneous());
      if (!(ray.z() > 0.15)) ok = false;
      const double z = coplanar ? 3.0 : lerp(2.2, 4.0);
      s.lamps.push_back(s.map_from_cam.t + ray * ((z - s.map_from_cam.t.z()) / ray.z()));
    }
    if (ok) return s;
  }
}

std::vector<LampCentreObservation> point_observations(const CentreScene& s) {
  const auto px = cv_project(s.camera, s.map_from_cam, s.lamps);
  std::vector<LampCentreObservation> obs;
  for (std::size_t i = 0; i < s.lamps.size(); ++i) obs.push_back({px[i], s.lamps[i], 0.0});
  return obs;
}

// Area centroid of the polygon of n projected rim points (the ellipse's centre).
Eigen::Vector2d rim_centroid(const Camera& cam, const Pose& pose, const Eigen::Vector3d& c, double r, int n) {
  const auto p = testing::sampled_rim_pixels(cam, pose, c, r, n);
  double A = 0.0;
  Eigen::Vector2d C = Eigen::Vector2d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d& a = p[k];
    const Eigen::Vector2d& b = p[(k + 1) % n];
    const double cr = a.x() * b.y() - b.x() * a.y();
    A += cr;
    C += (a + b) * cr;
  }
  return C / (3.0 * A);
}

}  // namespace

TEST_CASE("lamp_image_center_px: the ellipse's centre is the rim polygon's area centroid", "[centres]") {
  std::mt19937 rng(1501);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(40.0);
  double worst = 0.0, max_bias = 0.0;
  for (int i = 0; i < 300; ++i) {
    const auto s = testing::random_scene(rng, o);
    const auto c = lamp_image_center_px(s.camera.K, s.map_from_cam, s.lamp_positions[0], s.lamp_radius);
    REQUIRE(c);
    worst = std::max(worst, (*c - rim_centroid(s.camera, s.map_from_cam, s.lamp_positions[0], s.lamp_radius, 20000)).norm());
    const auto p = cv_project(s.camera, s.map_from_cam, {s.lamp_positions[0]});
    max_bias = std::max(max_bias, (*c - p[0]).norm());
    // radius 0: the centre's own image.
    const auto c0 = lamp_image_center_px(s.camera.K, s.map_from_cam, s.lamp_positions[0], 0.0);
    REQUIRE(c0);
    CHECK((*c0 - p[0]).norm() < 1e-9);
  }
  CHECK(worst < 1e-4);     // polygon of 20000 vertices vs the exact ellipse
  CHECK(max_bias > 0.05);  // the offset is real at these sizes (the reason for the model)
}

TEST_CASE("p3p_minimal: exact on random non-coplanar triples (cv::projectPoints)", "[p3p][property]") {
  std::mt19937 rng(1502);
  double worst_t = 0.0, worst_R = 0.0;
  int found = 0;
  for (int i = 0; i < 5000; ++i) {
    const auto s = random_centre_scene(rng, 3, false);
    const auto obs = point_observations(s);
    const Eigen::Matrix3d Ki = s.camera.K.inverse();
    std::array<Eigen::Vector3d, 3> y, X;
    for (int k = 0; k < 3; ++k) {
      y[k] = (Ki * obs[k].center_px.homogeneous()).normalized();
      X[k] = obs[k].lamp_position_m;
    }
    std::array<Pose, 4> poses;
    const int n = detail::p3p_minimal(y.data(), X.data(), poses);
    double best = std::numeric_limits<double>::infinity(), best_R = 0.0;
    for (int p = 0; p < n; ++p) {
      const double e = (poses[p].t - s.map_from_cam.t).norm() / (1.0 + s.map_from_cam.t.norm());
      if (e < best) best = e, best_R = testing::rotation_error_rad(poses[p].R, s.map_from_cam.R);
      // Every solution reprojects the three points.
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d Xc = poses[p].to_camera(X[k]);
        CHECK(Xc.z() > 0.0);
        CHECK((Xc.normalized() - y[k]).norm() < 1e-8);
      }
    }
    found += n > 0;
    worst_t = std::max(worst_t, best);
    worst_R = std::max(worst_R, best_R);
  }
  CHECK(found == 5000);
  CHECK(worst_t < 1e-9);
  CHECK(worst_R < 1e-9);
}

TEST_CASE("solve_p3p_centres: exact for n = 3..8 point sources, all poses physical", "[p3p][property]") {
  std::mt19937 rng(1503);
  double worst_t = 0.0, worst_R = 0.0, worst_res = 0.0;
  int ambiguous3 = 0, runs3 = 0;
  for (int i = 0; i < 3000; ++i) {
    const int n = 3 + i % 6;
    const bool coplanar = i % 2 == 0;
    const auto s = random_centre_scene(rng, n, coplanar);
    const auto obs = point_observations(s);
    const auto sol = solve_p3p_centres(s.camera.K, obs);
    INFO("n " << n << " coplanar " << coplanar << " " << sol.why);
    REQUIRE((sol.ok() || (n == 3 && sol.reason == Reason::kAmbiguous)));
    REQUIRE(sol.count >= 1);
    if (n == 3) {
      ++runs3;
      ambiguous3 += sol.reason == Reason::kAmbiguous;
    }
    // The truth is among the poses (first, for n >= 4), every pose has the camera below the lamps.
    double best = std::numeric_limits<double>::infinity(), best_R = 0.0;
    for (int p = 0; p < sol.count; ++p) {
      const Pose& P = sol.poses[p].map_from_cam;
      for (const auto& L : s.lamps) CHECK(P.t.z() < L.z());
      const double e = (P.t - s.map_from_cam.t).norm() / (1.0 + s.map_from_cam.t.norm());
      if (e < best) best = e, best_R = testing::rotation_error_rad(P.R, s.map_from_cam.R);
      if (p > 0) CHECK(sol.poses[p].residual_px >= sol.poses[p - 1].residual_px);
    }
    if (n >= 4) {
      CHECK(sol.lamps_used == n);
      best = (sol.best().map_from_cam.t - s.map_from_cam.t).norm() / (1.0 + s.map_from_cam.t.norm());
      best_R = testing::rotation_error_rad(sol.best().map_from_cam.R, s.map_from_cam.R);
    }
    worst_t = std::max(worst_t, best);
    worst_R = std::max(worst_R, best_R);
    worst_res = std::max(worst_res, sol.best().residual_px);
  }
  CHECK(worst_t < 1e-9);
  CHECK(worst_R < 1e-9);
  CHECK(worst_res < 1e-6);
  // Three centres are often ambiguous, not always (the filter removes the mirror pose).
  CHECK(ambiguous3 < runs3);
}

TEST_CASE("solve_p3p_centres: disk lamps measured at their ellipse centres (bias corrected)", "[p3p][property]") {
  std::mt19937 rng(1504);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(40.0);
  o.min_spacing = 0.4;
  o.max_spacing = 1.2;
  o.lamp_radius = 0.1;
  double worst_t = 0.0, worst_R = 0.0, worst_uncorrected = 0.0;
  for (int i = 0; i < 1000; ++i) {
    o.lamps = 4 + i % 4;
    const auto s = testing::random_scene(rng, o);
    std::vector<LampCentreObservation> obs, as_points;
    for (std::size_t k = 0; k < s.lamp_positions.size(); ++k) {
      // The ellipse's centre, as an ellipse fit or a blob centroid measures it.
      const Eigen::Vector2d c = rim_centroid(s.camera, s.map_from_cam, s.lamp_positions[k], s.lamp_radius, 4000);
      obs.push_back({s.ellipses[k].center_px, s.lamp_positions[k], s.lamp_radius});
      as_points.push_back({c, s.lamp_positions[k], 0.0});
    }
    const auto sol = solve_p3p_centres(s.camera.K, obs);
    INFO(sol.why);
    REQUIRE(sol.ok());
    worst_t = std::max(worst_t, (sol.best().map_from_cam.t - s.map_from_cam.t).norm());
    worst_R = std::max(worst_R, testing::rotation_error_rad(sol.best().map_from_cam.R, s.map_from_cam.R));
    // Treating the ellipse centres as the centres' images errs by the bias.
    const auto naive = solve_p3p_centres(s.camera.K, as_points);
    REQUIRE(naive.ok());
    worst_uncorrected = std::max(worst_uncorrected, (naive.best().map_from_cam.t - s.map_from_cam.t).norm());
  }
  CHECK(worst_t < 1e-9);
  CHECK(worst_R < 1e-9);
  CHECK(worst_uncorrected > 1e-4);
}

TEST_CASE("solve_p3p_centres: noise gives errors of the noise's size, a wrong ID is left out", "[p3p][noise]") {
  std::mt19937 rng(1505);
  std::normal_distribution<double> N(0.0, 0.5);
  std::vector<double> err, res;
  int outliers_dropped = 0;
  for (int i = 0; i < 500; ++i) {
    const int n = 5 + i % 3;
    const auto s = random_centre_scene(rng, n, true, 30.0);
    auto obs = point_observations(s);
    for (auto& o : obs) o.center_px += Eigen::Vector2d(N(rng), N(rng));
    // A wrong ID: the last lamp claims to be 1.2 m away.
    auto bad = obs;
    bad.back().lamp_position_m += Eigen::Vector3d(1.2, 0.0, 0.0);
    const auto sol = solve_p3p_centres(s.camera.K, obs);
    REQUIRE(sol.ok());
    CHECK(std::isfinite(sol.best().residual_px));
    err.push_back((sol.best().map_from_cam.t - s.map_from_cam.t).norm());
    res.push_back(sol.best().residual_px);
    const auto sb = solve_p3p_centres(s.camera.K, bad);
    REQUIRE(sb.ok());
    outliers_dropped += !((sb.inlier_mask >> (n - 1)) & 1u) && sb.lamps_used == n - 1;
  }
  // 0.5 px at f = 1400 and ~2 m: a few mm of position.
  CHECK(testing::percentile(err, 0.5) < 0.01);
  CHECK(testing::percentile(res, 0.5) < 1.0);
  CHECK(outliers_dropped >= 490);
}

TEST_CASE("solve_p3p_centres: degenerate input gives a reason, never a NaN", "[p3p][degenerate]") {
  const Camera cam = testing::test_camera();
  const Eigen::Matrix3d& K = cam.K;
  Pose truth;
  truth.R = testing::upward_camera_rotation(0.3, 0.2, 1.0);
  truth.t = Eigen::Vector3d(0.1, 0.2, 1.0);
  const auto proj = [&](const Eigen::Vector3d& X) {
    return lamp_image_center_px(K, truth, X, 0.0).value_or(Eigen::Vector2d::Zero());
  };
  SECTION("collinear lamps") {
    std::vector<LampCentreObservation> obs;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d X(0.3 * k, 0.1 * k, 3.0);
      obs.push_back({proj(X), X, 0.0});
    }
    const auto s = solve_p3p_centres(K, obs);
    CHECK(s.reason == Reason::kDegenerateGeometry);
    CHECK(std::string(s.why).size() > 0);
  }
  SECTION("coincident centres") {
    const Eigen::Vector3d X(0.3, 0.1, 3.0);
    std::vector<LampCentreObservation> obs{{proj(X), X, 0.0}, {proj(X), X, 0.0}, {proj(X), X, 0.0}};
    CHECK(solve_p3p_centres(K, obs).reason == Reason::kDegenerateGeometry);
  }
  SECTION("a camera above the lamps (they face down): no physical pose") {
    Pose above;
    above.R = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();  // looking down
    above.t = Eigen::Vector3d(0.0, 0.0, 5.0);
    std::vector<LampCentreObservation> obs;
    for (const auto& X : {Eigen::Vector3d(0.5, 0.2, 3.0), Eigen::Vector3d(-0.4, 0.3, 3.0), Eigen::Vector3d(0.1, -0.6, 3.0),
                          Eigen::Vector3d(0.6, -0.5, 3.0)})
      obs.push_back({lamp_image_center_px(K, above, X, 0.0).value(), X, 0.0});
    const auto s = solve_p3p_centres(K, obs);
    CHECK(s.reason == Reason::kDegenerateGeometry);
  }
  SECTION("NaN, too few, bad K") {
    const Eigen::Vector3d X(0.3, 0.1, 3.0);
    std::vector<LampCentreObservation> obs{{proj(X), X, 0.0}, {proj(X), X + Eigen::Vector3d(1, 0, 0), 0.0},
                                           {proj(X), X + Eigen::Vector3d(0, 1, 0), 0.0}};
    CHECK(solve_p3p_centres(K, {obs.data(), 2}).reason == Reason::kNotEnoughLamps);
    CHECK(solve_p3p_centres(K, {nullptr, 3}).reason == Reason::kNotEnoughLamps);
    obs[1].center_px.x() = std::numeric_limits<double>::quiet_NaN();
    CHECK(solve_p3p_centres(K, {obs.data(), 3}).reason == Reason::kInvalidInput);
    obs[1].center_px.x() = 10.0;
    obs[1].lamp_radius_m = -1.0;
    CHECK(solve_p3p_centres(K, {obs.data(), 3}).reason == Reason::kInvalidInput);
    obs[1].lamp_radius_m = 0.0;
    Eigen::Matrix3d Kb = K;
    Kb(0, 0) = 0.0;
    CHECK(solve_p3p_centres(Kb, {obs.data(), 3}).reason == Reason::kInvalidInput);
  }
}
