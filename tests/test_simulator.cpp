// The renderer's physics against independent measurements: image moments of the
// rendered blobs, stripe periods from level crossings of the line profile,
// cv::projectPoints for the distorted geometry, and a brute-force time integral of
// the PWM wave for the rolling-shutter exposure.
#include <vlcloc/dataset.hpp>
#include <vlcloc/simulator.hpp>

#include <support/scenes.hpp>

#include <catch2/catch.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <thread>

using namespace vlcloc;
using vlcloc::testing::random_scene;
using vlcloc::testing::SceneOptions;
using vlcloc::testing::test_camera;

namespace {

// Intensity of pixel (x, y) as a fraction of full scale (first channel).
double pixel(const Image& im, int x, int y) {
  if (im.depth == PixelDepth::k8U) return im.bytes[(static_cast<std::size_t>(y) * im.width + x) * im.channels] / 255.0;
  std::uint16_t v;
  std::memcpy(&v, &im.bytes[(static_cast<std::size_t>(y) * im.width + x) * im.channels * 2], 2);
  return v / 65535.0;
}

cv::Mat to_float(const Image& im) {
  cv::Mat m(im.height, im.width, CV_32F);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) m.at<float>(y, x) = static_cast<float>(pixel(im, x, y));
  return m;
}

RenderOptions clean_options() {
  RenderOptions o;
  o.ambient = 0.0;
  o.lamp_brightness = 1.0;
  o.bit_depth = 16;
  o.isp_blur_sigma_px = 0.0;
  return o;
}

// Brute-force: fraction of [t0, t0 + E] a PWM (on for the first `duty` of each
// cycle, cycle count f t + phase) is on, by midpoint sampling.
double brute_on_fraction(double phase, double f, double t0, double E, double duty, int steps) {
  int on = 0;
  for (int i = 0; i < steps; ++i) {
    const double t = t0 + (i + 0.5) * E / steps;
    const double c = phase + f * t;
    if (c - std::floor(c) < duty) ++on;
  }
  return static_cast<double>(on) / steps;
}

// A lamp so large and close that it covers the whole frame.
LedMap covering_lamp(double f, double duty) {
  LedMap m;
  m.lamps.push_back(Lamp{"BIG", Eigen::Vector3d(0, 0, 0.5), 5.0, f, duty});
  return m;
}

Pose upward_pose() {
  Pose p;
  p.R = vlcloc::testing::upward_camera_rotation(0.0, 0.0, 0.0);
  return p;
}

}  // namespace

TEST_CASE("pwm_on_fraction equals a brute-force time integral", "[simulator]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int k = 0; k < 500; ++k) {
    const double c0 = -50.0 + 100.0 * U(rng), width = 3.0 * U(rng) + 1e-3, duty = U(rng);
    const double exact = pwm_on_fraction(c0, width, duty);
    // Brute force in cycles (f = 1, t0 = 0, phase = c0).
    const double brute = brute_on_fraction(c0, 1.0, 0.0, width, duty, 200000);
    REQUIRE(exact == Approx(brute).margin(2e-5));
  }
  CHECK(pwm_on_fraction(0.25, 0.0, 0.5) == 1.0);
  CHECK(pwm_on_fraction(0.75, 0.0, 0.5) == 0.0);
  CHECK(pwm_on_fraction(0.3, 1.0, 0.37) == Approx(0.37));  // a whole period: the duty
}

TEST_CASE("duty-1 blobs have the moments of the exact ellipse", "[simulator]") {
  std::mt19937_64 rng(11);
  SceneOptions so;
  so.lamps = 2;
  so.min_spacing = 1.0;
  int checked = 0;
  double worst_centre = 0.0, worst_axis = 0.0;
  for (int trial = 0; trial < 40; ++trial) {
    const auto scene = random_scene(rng, so);
    LedMap map;
    for (std::size_t i = 0; i < scene.lamp_positions.size(); ++i)
      map.lamps.push_back(Lamp{"L" + std::to_string(i), scene.lamp_positions[i], scene.lamp_radius, 1000.0, 1.0});
    const RenderedFrame fr = render_frame(scene.camera, map, scene.map_from_cam, 0.0, clean_options(), 1);
    const cv::Mat img = to_float(fr.image);
    for (std::size_t i = 0; i < scene.ellipses.size(); ++i) {
      const Ellipse& e = scene.ellipses[i];  // ellipse_from_conic(disk_image_conic) from the test scene
      if (e.semi_minor_px < 15.0) continue;
      const int m = static_cast<int>(e.semi_major_px) + 4;
      cv::Rect roi(static_cast<int>(e.center_px.x()) - m, static_cast<int>(e.center_px.y()) - m, 2 * m + 1, 2 * m + 1);
      roi &= cv::Rect(0, 0, img.cols, img.rows);
      bool overlaps = false;
      for (std::size_t j = 0; j < scene.ellipses.size(); ++j) {
        if (j == i) continue;
        const auto& o = scene.ellipses[j];
        const int mo = static_cast<int>(o.semi_major_px) + 4;
        const cv::Rect r2(static_cast<int>(o.center_px.x()) - mo, static_cast<int>(o.center_px.y()) - mo, 2 * mo + 1,
                          2 * mo + 1);
        if ((roi & r2).area() > 0) overlaps = true;
      }
      if (overlaps) continue;
      const cv::Moments mo = cv::moments(img(roi));
      const Eigen::Vector2d c(roi.x + mo.m10 / mo.m00, roi.y + mo.m01 / mo.m00);
      Eigen::Matrix2d S;
      S << mo.mu20 / mo.m00, mo.mu11 / mo.m00, mo.mu11 / mo.m00, mo.mu02 / mo.m00;
      // A uniform filled ellipse has covariance R diag(a^2, b^2) R^T / 4.
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S);
      const double b = 2.0 * std::sqrt(es.eigenvalues()(0)), a = 2.0 * std::sqrt(es.eigenvalues()(1));
      const double dc = (c - e.center_px).norm();
      const double da = std::max(std::abs(a / e.semi_major_px - 1.0), std::abs(b / e.semi_minor_px - 1.0));
      worst_centre = std::max(worst_centre, dc);
      worst_axis = std::max(worst_axis, da);
      CHECK(dc < 0.3);
      CHECK(da < 0.005);
      // The area is pi a b as well.
      CHECK(mo.m00 == Approx(kPi * e.semi_major_px * e.semi_minor_px).epsilon(0.005));
      ++checked;
    }
  }
  INFO("worst centre " << worst_centre << " px, worst axis " << worst_axis);
  CHECK(checked > 30);
  CHECK(worst_centre < 0.05);  // what the renderer achieves (0.3 px is the contract)
}

TEST_CASE("stripe period equals 1 / (f * line_time), rows and columns", "[simulator]") {
  for (const Readout readout : {Readout::kRows, Readout::kColumns}) {
    for (const double f : {1000.0, 2300.0, 4100.0}) {
      Camera cam = test_camera();
      cam.readout = readout;
      RenderOptions o = clean_options();
      o.exposure_s = 40e-6;
      const LedMap map = covering_lamp(f, 0.4);
      const RenderedFrame fr = render_frame(cam, map, upward_pose(), 0.123, o, 3);
      REQUIRE(fr.lamps[0].visible);
      const int lines = cam.line_count();
      std::vector<double> profile(lines, 0.0);
      for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x)
          profile[readout == Readout::kRows ? y : x] +=
              pixel(fr.image, x, y) / (readout == Readout::kRows ? cam.width : cam.height);
      // Upward crossings of the mid level, interpolated; period = mean spacing.
      const auto [lo, hi] = std::minmax_element(profile.begin(), profile.end());
      const double mid = 0.5 * (*lo + *hi);
      std::vector<double> ups;
      for (int k = 0; k + 1 < lines; ++k)
        if (profile[k] < mid && profile[k + 1] >= mid)
          ups.push_back(k + (mid - profile[k]) / (profile[k + 1] - profile[k]));
      REQUIRE(ups.size() >= 5);
      const double measured = (ups.back() - ups.front()) / (ups.size() - 1);
      const double expected = 1.0 / (f * cam.line_time_s);
      INFO("f " << f << " measured " << measured << " expected " << expected);
      CHECK(std::abs(measured / expected - 1.0) < 0.01);
      CHECK(fr.lamps[0].stripe_period_lines == Approx(expected).epsilon(1e-12));
    }
  }
}

TEST_CASE("mean line intensity is the exposure-integrated duty", "[simulator]") {
  const Camera cam = test_camera();
  for (const double exposure : {20e-6, 90e-6, 400e-6}) {
    RenderOptions o = clean_options();
    o.lamp_brightness = 0.8;
    o.exposure_s = exposure;
    const double f = 2750.0, duty = 0.3, t0 = 12.3456;
    const RenderedFrame fr = render_frame(cam, covering_lamp(f, duty), upward_pose(), t0, o, 5);
    const double phase = fr.lamps[0].phase;  // cycle position at t0, line 0
    double worst = 0.0;
    for (int y = 0; y < cam.height; y += 7) {
      double mean = 0.0;
      for (int x = 0; x < cam.width; ++x) mean += pixel(fr.image, x, y);
      mean /= cam.width;
      const double expected =
          brute_on_fraction(phase, f, y * cam.line_time_s, exposure, duty, 20000);
      worst = std::max(worst, std::abs(mean / 0.8 - expected));
    }
    INFO("exposure " << exposure << " worst |mean - integral| " << worst);
    CHECK(worst < 2e-4);
  }
}

TEST_CASE("optics blur softens the outline, not the stripes; the ISP blur smooths the stripes", "[simulator]") {
  // pixel = (blur * disk) * m(line): inside the lamp, further than 4 sigma from the
  // rim, the blurred disk is 1 and each line shows exactly its exposure integral m.
  const Camera cam = test_camera();
  LedMap map;
  const double f = 4000.0, duty = 0.4;  // period 1 / (f line_time) lines
  map.lamps.push_back(Lamp{"A", Eigen::Vector3d(0.0, 0.0, 2.0), 0.15, f, duty});
  const auto column = [&](double optics, double isp) {
    RenderOptions o = clean_options();
    o.exposure_s = 20e-6;
    o.blur_sigma_px = optics;
    o.isp_blur_sigma_px = isp;
    const auto fr = render_frame(cam, map, upward_pose(), 0.0, o, 1);
    std::vector<double> v;
    const int u = static_cast<int>(cam.cx());
    for (int y = static_cast<int>(cam.cy()) - 60; y <= static_cast<int>(cam.cy()) + 60; ++y) v.push_back(pixel(fr.image, u, y));
    return std::make_pair(v, fr.lamps[0].phase);
  };
  const auto [sharp, phase] = column(0.0, 0.0);
  const auto [blurred, phase_b] = column(2.0, 0.0);
  const auto [isp, phase_i] = column(2.0, 1.5);
  REQUIRE(phase == phase_b);
  const double period = 1.0 / (f * cam.line_time_s);
  REQUIRE(period > 6.0);
  REQUIRE(period < 20.0);
  const int y0 = static_cast<int>(cam.cy()) - 60;
  double worst_exact = 0.0, worst_optics = 0.0;
  for (std::size_t k = 0; k < sharp.size(); ++k) {
    const double expected = brute_on_fraction(phase, f, (y0 + static_cast<double>(k)) * cam.line_time_s, 20e-6, duty, 20000);
    worst_exact = std::max(worst_exact, std::abs(sharp[k] - expected));
    worst_optics = std::max(worst_optics, std::abs(blurred[k] - sharp[k]));
  }
  INFO("worst |sharp - exposure integral| " << worst_exact << ", worst |optics-blurred - sharp| " << worst_optics);
  CHECK(worst_exact < 2e-4);
  CHECK(worst_optics < 1e-4);
  // The ISP blur (after the readout) lowers the stripe contrast: a 1.5 px Gaussian
  // passes the fundamental of a period-P wave by exp(-2 pi^2 sigma^2 / P^2).
  const auto swing = [](const std::vector<double>& v) {
    return *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end());
  };
  INFO("swing sharp " << swing(sharp) << ", optics blur " << swing(blurred) << ", + ISP blur " << swing(isp));
  CHECK(swing(blurred) == Approx(swing(sharp)).margin(1e-4));
  CHECK(swing(isp) < 0.85 * swing(sharp));
}

TEST_CASE("PWM phase advances with frame time", "[simulator]") {
  const Camera cam = test_camera();
  const LedMap map = covering_lamp(1234.0, 0.5);
  RenderOptions o = clean_options();
  const auto a = render_frame(cam, map, upward_pose(), 1.0, o, 1);
  const auto b = render_frame(cam, map, upward_pose(), 1.0 + 0.1e-3, o, 1);
  double d = b.lamps[0].phase - a.lamps[0].phase;
  d -= std::floor(d);
  CHECK(d == Approx(0.1234).margin(1e-9));
  // A whole number of periods later the frame is the same.
  const auto c = render_frame(cam, map, upward_pose(), 1.0 + 10.0 / 1234.0, o, 1);
  CHECK(c.image.bytes == a.image.bytes);
  // Another phase_seed gives another free-running offset.
  o.phase_seed = 99;
  const auto e = render_frame(cam, map, upward_pose(), 1.0, o, 1);
  CHECK(std::abs(e.lamps[0].phase - a.lamps[0].phase) > 1e-6);
}

TEST_CASE("distorted rendering agrees with cv::projectPoints", "[simulator]") {
  Camera cam = test_camera();
  cam.distortion << -0.28, 0.09, 0.0007, -0.0005, -0.012, 0, 0, 0;
  const cv::Matx33d K(cam.K(0, 0), cam.K(0, 1), cam.K(0, 2), cam.K(1, 0), cam.K(1, 1), cam.K(1, 2), 0, 0, 1);
  std::vector<double> dist(cam.distortion.data(), cam.distortion.data() + 8);
  std::mt19937_64 rng(21);
  SceneOptions so;
  so.lamps = 3;
  so.margin_px = 80.0;
  double worst_centre = 0.0, worst_level = 0.0, sum_level = 0.0, worst_fit = 0.0;
  int n_level = 0;
  for (int trial = 0; trial < 25; ++trial) {
    auto scene = random_scene(rng, so);
    scene.camera = cam;
    LedMap map;
    for (std::size_t i = 0; i < scene.lamp_positions.size(); ++i)
      map.lamps.push_back(Lamp{"L" + std::to_string(i), scene.lamp_positions[i], scene.lamp_radius, 1000.0, 1.0});
    const RenderedFrame fr = render_frame(cam, map, scene.map_from_cam, 0.0, clean_options(), 1);
    const cv::Mat img = to_float(fr.image);
    const Eigen::Matrix3d R_cw = scene.map_from_cam.R.transpose();
    const Eigen::Vector3d t_cw = -R_cw * scene.map_from_cam.t;
    cv::Mat R_cv(3, 3, CV_64F), rvec;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R_cv.at<double>(r, c) = R_cw(r, c);
    cv::Rodrigues(R_cv, rvec);
    const cv::Vec3d tvec(t_cw.x(), t_cw.y(), t_cw.z());
    for (std::size_t i = 0; i < map.lamps.size(); ++i) {
      const auto& truth = fr.lamps[i];
      if (!truth.visible || truth.on_border) continue;
      const Eigen::Vector3d& P = map.lamps[i].position_m;
      std::vector<cv::Point3d> obj{{P.x(), P.y(), P.z()}};
      for (int k = 0; k < 180; ++k) {
        const double th = 2 * kPi * k / 180;
        obj.emplace_back(P.x() + scene.lamp_radius * std::cos(th), P.y() + scene.lamp_radius * std::sin(th), P.z());
      }
      std::vector<cv::Point2d> img_pts;
      cv::projectPoints(obj, rvec, tvec, K, dist, img_pts);
      worst_centre = std::max(worst_centre, std::hypot(truth.center_px.x() - img_pts[0].x,
                                                       truth.center_px.y() - img_pts[0].y));
      bool overlaps = false;
      for (std::size_t j = 0; j < map.lamps.size(); ++j)
        if (j != i && (fr.lamps[j].center_px - truth.center_px).norm() <
                          truth.ellipse.semi_major_px + fr.lamps[j].ellipse.semi_major_px + 6.0)
          overlaps = true;
      if (overlaps) continue;
      // The rendered rim: where the anti-aliased image crosses half level along the
      // ray from the centre, against the projected rim point.
      const auto level_at = [&img](const Eigen::Vector2d& p) {
        cv::Mat patch;
        cv::getRectSubPix(img, cv::Size(1, 1), cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y())),
                          patch);
        return static_cast<double>(patch.at<float>(0, 0));
      };
      for (std::size_t k = 1; k < img_pts.size(); ++k) {
        const Eigen::Vector2d rim_px(img_pts[k].x, img_pts[k].y);
        const Eigen::Vector2d dir = (rim_px - truth.center_px).normalized();
        double crossing = 1e9;
        for (int s = -300; s < 300; ++s) {  // 0.005 px steps over +-1.5 px
          const double d0 = s * 0.005, d1 = d0 + 0.005;
          const double l0 = level_at(rim_px + d0 * dir), l1 = level_at(rim_px + d1 * dir);
          if (l0 >= 0.5 && l1 < 0.5) {
            crossing = d0 + 0.005 * (l0 - 0.5) / (l0 - l1);
            break;
          }
        }
        const double err = std::abs(crossing);
        worst_level = std::max(worst_level, err);
        sum_level += err;
        ++n_level;
      }
      // The truth ellipse against an OpenCV fit of the projected rim.
      std::vector<cv::Point2f> rim;
      for (std::size_t k = 1; k < img_pts.size(); ++k)
        rim.emplace_back(static_cast<float>(img_pts[k].x), static_cast<float>(img_pts[k].y));
      const cv::RotatedRect rr = cv::fitEllipseDirect(rim);
      worst_fit = std::max(
          worst_fit, std::hypot(truth.ellipse.center_px.x() - rr.center.x, truth.ellipse.center_px.y() - rr.center.y));
      CHECK(2.0 * truth.ellipse.semi_major_px == Approx(std::max(rr.size.width, rr.size.height)).epsilon(0.002));
      CHECK(2.0 * truth.ellipse.semi_minor_px == Approx(std::min(rr.size.width, rr.size.height)).epsilon(0.002));
    }
  }
  INFO("centre " << worst_centre << " px; rim edge error worst " << worst_level << " px, mean "
                   << sum_level / n_level << " px; ellipse fit centre " << worst_fit);
  CHECK(n_level > 1000);
  CHECK(worst_centre < 1e-6);
  // The half-level crossing of a bilinearly interpolated, box-filtered edge is itself
  // off by up to ~0.2 px (mean 0.05 px): the same measurement on an undistorted
  // camera gives mean 0.050 / worst 0.21 px, so these bounds test the distortion.
  CHECK(sum_level / n_level < 0.06);
  CHECK(worst_level < 0.25);
  CHECK(worst_fit < 0.05);
}

TEST_CASE("rendering is deterministic by seed; noise has the requested sigma", "[simulator]") {
  std::mt19937_64 rng(5);
  const auto scene = random_scene(rng);
  LedMap map;
  for (std::size_t i = 0; i < scene.lamp_positions.size(); ++i)
    map.lamps.push_back(Lamp{"L" + std::to_string(i), scene.lamp_positions[i], scene.lamp_radius,
                             1500.0 + 400.0 * i, 0.3 + 0.2 * i});
  RenderOptions o;
  o.read_noise = 0.01;
  o.full_well_electrons = 5000;
  o.ambient = 0.1;
  o.bit_depth = 16;
  o.blur_sigma_px = 1.2;
  const auto a = render_frame(scene.camera, map, scene.map_from_cam, 0.5, o, 42);
  const auto b = render_frame(scene.camera, map, scene.map_from_cam, 0.5, o, 42);
  const auto c = render_frame(scene.camera, map, scene.map_from_cam, 0.5, o, 43);
  CHECK(a.image.bytes == b.image.bytes);
  CHECK(a.image.bytes != c.image.bytes);
  // Away from the lamps: ambient with sigma^2 = ambient / full_well + read^2.
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < scene.camera.width; ++x) {
      bool near = false;
      for (const auto& e : scene.ellipses)
        if ((Eigen::Vector2d(x, y) - e.center_px).norm() < e.semi_major_px + 10) near = true;
      if (near) continue;
      const double v = pixel(a.image, x, y);
      sum += v, sum2 += v * v, ++n;
    }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  CHECK(mean == Approx(0.1).epsilon(0.002));
  CHECK(sd == Approx(std::sqrt(0.1 / 5000 + 1e-4)).epsilon(0.03));
}

TEST_CASE("8-bit and 3-channel output, saturation and gain", "[simulator]") {
  const Camera cam = test_camera();
  RenderOptions o;
  o.bit_depth = 8;
  o.channels = 3;
  o.ambient = 0.2;
  o.gain = 2.0;
  o.lamp_brightness = 0.9;
  const auto fr = render_frame(cam, covering_lamp(1000.0, 1.0), upward_pose(), 0.0, o, 1);
  REQUIRE(fr.image.channels == 3);
  REQUIRE(fr.image.depth == PixelDepth::k8U);
  REQUIRE(fr.image.bytes.size() == static_cast<std::size_t>(cam.width) * cam.height * 3);
  CHECK(fr.image.bytes[0] == 255);  // 2 * (0.2 + 0.9) saturates
  o.lamp_brightness = 0.0;
  const auto amb = render_frame(cam, covering_lamp(1000.0, 1.0), upward_pose(), 0.0, o, 1);
  CHECK(amb.image.bytes[100] == 102);  // round(2 * 0.2 * 255)
}

TEST_CASE("distractors: window, unmodulated lamp and a reflection carrying a lamp's PWM", "[simulator]") {
  const Camera cam = test_camera();
  LedMap map;
  map.lamps.push_back(Lamp{"A", Eigen::Vector3d(0.0, 0.0, 2.0), 0.1, 2000.0, 0.5});
  Pose pose = upward_pose();
  RenderOptions o = clean_options();
  o.exposure_s = 30e-6;
  o.distractors.push_back({Distractor::Kind::kWindow, Eigen::Vector3d(-0.9, 0.0, 2.0), 0.05,
                           Eigen::Vector2d(0.3, 0.5), 0.0, 1.0, 0, 0.0});
  o.distractors.push_back({Distractor::Kind::kUnmodulatedLamp, Eigen::Vector3d(0.7, 0.0, 2.0), 0.06,
                           Eigen::Vector2d::Zero(), 0.0, 0.7, 0, 0.0});
  o.distractors.push_back({Distractor::Kind::kReflection, Eigen::Vector3d(0.0, 0.45, 2.0), 0.08,
                           Eigen::Vector2d::Zero(), 0.0, 0.3, 0, 1.5});
  const auto fr = render_frame(cam, map, pose, 0.0, o, 1);
  // R_map_cam = I: camera x = map x, camera y = map y, optical axis up; 700 px per metre at 2 m.
  const double cx = cam.cx(), cy = cam.cy(), s = cam.fx() / 2.0;
  CHECK(pixel(fr.image, static_cast<int>(cx - 0.9 * s), static_cast<int>(cy)) == Approx(1.0));
  CHECK(pixel(fr.image, static_cast<int>(cx + 0.7 * s), static_cast<int>(cy)) == Approx(0.7).margin(1e-4));
  // The window's area is 0.3 x 0.5 m at 2 m: (0.15 * 1400) x (0.25 * 1400) px.
  double area = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < static_cast<int>(cx - 0.5 * s); ++x) area += pixel(fr.image, x, y);
  CHECK(area == Approx(0.15 * 1400 * 0.25 * 1400).epsilon(0.002));
  // The reflection's column profile alternates like its lamp (period 1/(f line_time)).
  const int u = static_cast<int>(cx);
  const int v0 = static_cast<int>(cy + 0.45 * s);
  double lo = 1, hi = 0;
  for (int v = v0 - 15; v <= v0 + 15; ++v) {
    lo = std::min(lo, pixel(fr.image, u, v));
    hi = std::max(hi, pixel(fr.image, u, v));
  }
  CHECK(hi > 0.2);
  CHECK(lo < 0.1);
}

TEST_CASE("truth flags: behind the camera, out of view, cut by the border", "[simulator]") {
  const Camera cam = test_camera();
  LedMap map;
  map.lamps.push_back(Lamp{"behind", Eigen::Vector3d(0, 0, -2), 0.1, 1000, 0.5});
  map.lamps.push_back(Lamp{"far", Eigen::Vector3d(10, 0, 2), 0.1, 1100, 0.5});
  // Half out of the right border: u = cx + 700 x / 2 = 1919.5.
  map.lamps.push_back(Lamp{"border", Eigen::Vector3d(960.0 / 700.0, 0, 2), 0.1, 1200, 0.5});
  map.lamps.push_back(Lamp{"inside", Eigen::Vector3d(0, 0, 2), 0.1, 1300, 0.5});
  const auto fr = render_frame(cam, map, upward_pose(), 0.0, RenderOptions{}, 1);
  CHECK_FALSE(fr.lamps[0].in_front);
  CHECK_FALSE(fr.lamps[0].visible);
  CHECK(fr.lamps[1].in_front);
  CHECK_FALSE(fr.lamps[1].visible);
  CHECK(fr.lamps[2].visible);
  CHECK(fr.lamps[2].on_border);
  CHECK(fr.lamps[3].visible);
  CHECK_FALSE(fr.lamps[3].on_border);
  CHECK(fr.lamps[3].ellipse.semi_major_px == Approx(70.0));
  CHECK(fr.lamps[3].center_px.x() == Approx(cam.cx()));
}

TEST_CASE("invalid input throws with the field named", "[simulator]") {
  const Camera cam = test_camera();
  LedMap map = covering_lamp(1000, 0.5);
  RenderOptions o;
  o.bit_depth = 12;
  CHECK_THROWS_WITH(render_frame(cam, map, upward_pose(), 0.0, o, 1), Catch::Contains("bit_depth"));
  o = RenderOptions{};
  map.lamps[0].duty_cycle = 1.5;
  CHECK_THROWS_WITH(render_frame(cam, map, upward_pose(), 0.0, o, 1), Catch::Contains("duty_cycle"));
  map.lamps[0].duty_cycle = 0.5;
  Camera bad = cam;
  bad.K(0, 0) = std::nan("");
  CHECK_THROWS_AS(render_frame(bad, map, upward_pose(), 0.0, o, 1), std::invalid_argument);
  o.distractors.push_back({Distractor::Kind::kReflection, Eigen::Vector3d(0, 0, 2), 0.1,
                           Eigen::Vector2d::Zero(), 0.0, 0.3, 5, 0.0});
  CHECK_THROWS_WITH(render_frame(cam, map, upward_pose(), 0.0, o, 1), Catch::Contains("source_lamp"));
}

// ---- Scenes, presets and the dataset writer ------------------------------------------
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() /
           ("vlcloc_test_simulator_" + tag + "_" + std::to_string(std::random_device{}()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string str() const { return path.string(); }
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Rotation vector of R (small angles: the three error angles).
Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace

TEST_CASE("simulated datasets read back identically", "[simulator][dataset]") {
  TempDir dir("roundtrip");
  const SimulationScene scene = simulation_preset("grid-walk");
  const auto summary = simulate_dataset(scene, dir.str(), 3, 4);
  REQUIRE(summary.frames == 4);
  const Dataset ds = read_dataset(dir.str());
  // Camera and map exactly.
  CHECK(ds.camera.width == scene.camera.width);
  CHECK(ds.camera.height == scene.camera.height);
  CHECK(ds.camera.K == scene.camera.K);
  CHECK(ds.camera.distortion == scene.camera.distortion);
  CHECK(ds.camera.line_time_s == scene.camera.line_time_s);
  CHECK(ds.camera.exposure_s == scene.camera.exposure_s);
  CHECK(ds.camera.readout == scene.camera.readout);
  REQUIRE(ds.leds.lamps.size() == scene.leds.lamps.size());
  CHECK(ds.leds.map_north_rad == Approx(scene.leds.map_north_rad).margin(1e-15));
  for (std::size_t i = 0; i < ds.leds.lamps.size(); ++i) {
    CHECK(ds.leds.lamps[i].id == scene.leds.lamps[i].id);
    CHECK(ds.leds.lamps[i].position_m == scene.leds.lamps[i].position_m);
    CHECK(ds.leds.lamps[i].radius_m == scene.leds.lamps[i].radius_m);
    CHECK(ds.leds.lamps[i].frequency_hz == scene.leds.lamps[i].frequency_hz);
    CHECK(ds.leds.lamps[i].duty_cycle == scene.leds.lamps[i].duty_cycle);
  }
  // Frames at 30 Hz from start_time_s, ground truth on the trajectory.
  REQUIRE(ds.frames.size() == 4);
  REQUIRE(ds.groundtruth.size() == 4);
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK(ds.frames[i].timestamp_ns == 1000000000000LL + std::llround(i * 1e9 / 30.0));
    CHECK(ds.groundtruth[i].timestamp_ns == ds.frames[i].timestamp_ns);
    const Pose truth = trajectory_pose(scene.trajectory, scene.frame_rate_hz,
                                       (ds.frames[i].timestamp_ns - ds.frames[0].timestamp_ns) * 1e-9);
    CHECK((ds.groundtruth[i].map_from_cam.t - truth.t).norm() < 1e-12);
    CHECK((ds.groundtruth[i].map_from_cam.R - truth.R).norm() < 1e-12);
    const Image im = read_image(ds.frame_path(i));
    CHECK(im.width == 1920);
    CHECK(im.height == 1080);
    CHECK(im.depth == PixelDepth::k8U);
  }
  // IMU at 100 Hz, covering every frame's timestamp so replay can interpolate.
  REQUIRE(ds.has_imu());
  CHECK(ds.imu.size() == static_cast<std::size_t>(summary.imu_samples));
  CHECK(ds.imu.front().timestamp_ns <= ds.frames.front().timestamp_ns - 100000000);
  CHECK(ds.imu.back().timestamp_ns >= ds.frames.back().timestamp_ns + 100000000);
  CHECK(ds.imu[1].timestamp_ns - ds.imu[0].timestamp_ns == 10000000);
  for (const auto& f : ds.frames) CHECK(interpolate_attitude(ds.imu, f.timestamp_ns).has_value());
  // truth.csv: a header and one row per visible lamp and frame.
  std::ifstream truth(dir.path / "truth.csv");
  std::string header, line;
  std::getline(truth, header);
  CHECK(header.rfind("timestamp_ns,frame,lamp_id,map_index,on_border,center_u,center_v", 0) == 0);
  int rows = 0;
  while (std::getline(truth, line)) ++rows;
  CHECK(rows == std::lround(summary.mean_lamps_visible * 4));

  // no-imu writes no imu.csv and reads back without attitude.
  TempDir dir2("noimu");
  simulate_dataset(simulation_preset("no-imu"), dir2.str(), 3, 2);
  CHECK_FALSE(fs::exists(dir2.path / "imu.csv"));
  CHECK_FALSE(read_dataset(dir2.str()).has_imu());
}

TEST_CASE("simulate_dataset is deterministic by seed", "[simulator][dataset]") {
  TempDir a("det_a"), b("det_b"), c("det_c");
  SimulationScene scene = simulation_preset("hard");
  scene.camera.width = 640;  // a small sensor keeps the test fast
  scene.camera.height = 360;
  scene.camera.K << 467, 0, 319.5, 0, 467, 179.5, 0, 0, 1;
  simulate_dataset(scene, a.str(), 11, 3);
  simulate_dataset(scene, b.str(), 11, 3);
  simulate_dataset(scene, c.str(), 12, 3);
  for (const char* f : {"camera.yaml", "leds.yaml", "frames.csv", "imu.csv", "groundtruth.csv", "truth.csv",
                        "frames/000000.png", "frames/000002.png"})
    CHECK(slurp(a.path / f) == slurp(b.path / f));
  CHECK(slurp(a.path / "frames/000001.png") != slurp(c.path / "frames/000001.png"));
  CHECK(slurp(a.path / "imu.csv") != slurp(c.path / "imu.csv"));
  CHECK(slurp(a.path / "groundtruth.csv") == slurp(c.path / "groundtruth.csv"));  // the path is the scene's
}

TEST_CASE("imu.csv errors: the requested sigmas, wandering like a bias", "[simulator][dataset]") {
  // One held pose for 600 s at a tiny sensor: the attitude errors alone.
  SimulationScene scene = simulation_preset("one-lamp");
  scene.camera.width = 64;
  scene.camera.height = 48;
  scene.camera.K << 60, 0, 31.5, 0, 60, 23.5, 0, 0, 1;
  scene.trajectory.poses.resize(1);
  scene.frame_rate_hz = 0.1;
  scene.frames = 61;
  scene.trajectory.frames_per_pose = 61;
  TempDir dir("imu");
  simulate_dataset(scene, dir.str(), 5);
  const Dataset ds = read_dataset(dir.str());
  const Eigen::Matrix3d R_true = enu_from_map(scene.leds.map_north_rad) * scene.trajectory.poses[0].R;
  std::vector<Eigen::Vector3d> e;
  for (const auto& s : ds.imu) e.push_back(rotation_vector(s.q_enu_cam.toRotationMatrix() * R_true.transpose()));
  REQUIRE(e.size() > 50000);
  Eigen::Vector3d var = Eigen::Vector3d::Zero(), lag = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < e.size(); ++i) {
    var += e[i].cwiseProduct(e[i]);
    if (i >= 100) lag += e[i].cwiseProduct(e[i - 100]);  // 1 s apart
  }
  var /= static_cast<double>(e.size());
  lag /= static_cast<double>(e.size() - 100);
  const Eigen::Vector3d sd = var.cwiseSqrt();
  INFO("sd (deg) " << rad_to_deg(sd.x()) << " " << rad_to_deg(sd.y()) << " " << rad_to_deg(sd.z()));
  // 600 s holds ~60 correlation times: the sample sigma is within ~20%.
  CHECK(rad_to_deg(sd.x()) == Approx(0.3).epsilon(0.25));
  CHECK(rad_to_deg(sd.y()) == Approx(0.3).epsilon(0.25));
  CHECK(rad_to_deg(sd.z()) == Approx(3.0).epsilon(0.25));
  // Bias-like: errors 1 s apart correlate (0.8 * exp(-1/5) = 0.65 expected), white noise would not.
  for (int k = 0; k < 3; ++k) CHECK(lag[k] / var[k] > 0.45);
}

TEST_CASE("presets: distinct separable lamps, lamps in view, tilt within bounds", "[simulator]") {
  const auto names = simulation_preset_names();
  CHECK(names == std::vector<std::string>{"two-lamps-static", "grid-walk", "hard", "one-lamp", "no-imu",
                                          "real-optics-wide-bands", "real-optics-bare-led", "real-optics-reflector",
                                          "real-optics-phone", "real-optics-module", "walk-turn", "hand-shake",
                                          "robot-vibration"});
  CHECK_THROWS_AS(simulation_preset("nope"), std::invalid_argument);
  for (const auto& name : names) {
    if (name.rfind("real-optics-", 0) == 0) continue;  // other cameras and depths: test_lamp_optics
    INFO(name);
    const SimulationScene s = simulation_preset(name);
    CHECK_FALSE(validate(s.camera).has_value());
    CHECK_FALSE(validate(s.leds).has_value());
    // Frequencies >= 8% apart and duty cycles all different.
    std::vector<double> f;
    std::set<double> duties;
    for (const auto& l : s.leds.lamps) f.push_back(l.frequency_hz), duties.insert(l.duty_cycle);
    std::sort(f.begin(), f.end());
    for (std::size_t i = 1; i < f.size(); ++i) CHECK(f[i] / f[i - 1] > 1.079);
    CHECK(duties.size() == s.leds.lamps.size());
    // Every frame sees a lamp; tilt <= 30 deg; camera 1-2.7 m below the lamps.
    const int n = scene_frame_count(s);
    int border = 0;
    double min_r = 1e9, max_r = 0.0;
    for (int i = 0; i < n; i += (n > 40 ? 3 : 1)) {
      const Pose p = trajectory_pose(s.trajectory, s.frame_rate_hz, i / s.frame_rate_hz);
      CHECK(std::acos(std::clamp(p.R(2, 2), -1.0, 1.0)) <= deg_to_rad(30.0) + 1e-9);
      const double below = s.leds.lamps[0].position_m.z() - p.t.z();
      CHECK(below >= 0.95);
      CHECK(below <= 2.75);
      RenderOptions o = s.render;
      o.read_noise = 0.0;
      o.full_well_electrons = 0.0;
      o.blur_sigma_px = 0.0;
      o.distractors.clear();
      const auto fr = render_frame(s.camera, s.leds, p, 0.0, o, 1);
      int visible = 0, whole = 0;
      for (const auto& l : fr.lamps) {
        visible += l.visible;
        whole += l.visible && !l.on_border;
        border += l.on_border;
        if (l.visible && !l.on_border)
          min_r = std::min(min_r, l.ellipse.semi_minor_px), max_r = std::max(max_r, l.ellipse.semi_major_px);
      }
      INFO("frame " << i << " at " << p.t.transpose());
      CHECK(visible >= 1);
      if (name == "two-lamps-static") CHECK(whole == 2);
      if (name == "one-lamp") CHECK(whole == 1);
    }
    INFO("lamp radius " << min_r << " - " << max_r << " px");
    CHECK(min_r > 12.0);
    if (name == "hard") CHECK(border > 0);
  }
}

TEST_CASE("scene YAML: the documented example loads; broken files name file, line and field", "[simulator]") {
  const std::string example = std::string(VLCLOC_SOURCE_DIR) + "/docs/examples/scene_office.yaml";
  const SimulationScene s = load_simulation_scene(example);
  CHECK(s.name == "office-walk");
  CHECK(s.camera.distortion[0] == 0.06);
  CHECK(s.camera.exposure_s == 6e-5);
  REQUIRE(s.leds.lamps.size() == 6);
  CHECK(s.leds.lamps[4].id == "B2");
  CHECK(s.leds.map_north_rad == Approx(deg_to_rad(30.0)));
  CHECK(s.trajectory.kind == Trajectory::Kind::kWalk);
  CHECK(s.trajectory.waypoints.size() == 4);
  CHECK(scene_frame_count(s) == 60);
  CHECK(s.render.distractors.size() == 3);
  CHECK(s.render.distractors[2].kind == Distractor::Kind::kReflection);
  CHECK(s.render.distractors[2].source_lamp == 1);
  CHECK(s.attitude_noise.yaw_sigma_rad == Approx(deg_to_rad(3.0)));

  TempDir dir("yaml");
  const auto write = [&](const std::string& text) {
    const std::string p = (dir.path / "scene.yaml").string();
    std::ofstream(p) << text;
    return p;
  };
  const auto expect_error = [&](const std::string& text, int line, const std::string& field) {
    try {
      load_simulation_scene(write(text));
      FAIL("no error for: " << text);
    } catch (const DatasetError& e) {
      INFO(e.what());
      CHECK(e.line == line);
      CHECK(e.field == field);
      CHECK(e.file == (dir.path / "scene.yaml").string());
    }
  };
  expect_error("preset: hard\nrender:\n  bit_depth: 12\n", 3, "render.bit_depth");
  expect_error("leds:\n  - { id: A, position: [0, 0], radius: 0.1, frequency_hz: 1000, duty_cycle: 0.5 }\n", 2,
               "leds[0].position");
  expect_error("trajectory:\n  type: jump\n", 2, "trajectory.type");
  expect_error("distractors:\n  - { kind: reflection, position: [0, 0, 3], source_lamp: X }\n", 2,
               "distractors[0].source_lamp");
  expect_error("camera:\n  readout: diagonal\n", 2, "camera.readout");
  expect_error("preset: nope\n", 1, "preset");
  // A static scene with a quaternion pose.
  const SimulationScene st = load_simulation_scene(write(
      "preset: one-lamp\ntrajectory:\n  type: static\n  frames_per_pose: 2\n  poses:\n"
      "    - { position: [0, 0, 1], q_wxyz: [1, 0, 0, 0] }\n    - { position: [0.1, 0, 1], yaw_deg: 90 }\n"));
  CHECK(scene_frame_count(st) == 4);
  CHECK(trajectory_pose(st.trajectory, st.frame_rate_hz, 0.0).R.isIdentity());
  CHECK(trajectory_pose(st.trajectory, st.frame_rate_hz, 2.0 / st.frame_rate_hz).t.x() == 0.1);
}

TEST_CASE("16-bit and colour frames survive write_png / read_image; threads render alike", "[simulator][dataset]") {
  std::mt19937_64 rng(9);
  const auto scene = random_scene(rng);
  LedMap map;
  for (std::size_t i = 0; i < scene.lamp_positions.size(); ++i)
    map.lamps.push_back(Lamp{"L" + std::to_string(i), scene.lamp_positions[i], scene.lamp_radius, 2100.0 + 300.0 * i, 0.4});
  RenderOptions o;
  o.read_noise = 0.005;
  TempDir dir("png");
  for (const int depth : {8, 16})
    for (const int channels : {1, 3}) {
      o.bit_depth = depth;
      o.channels = channels;
      const auto fr = render_frame(scene.camera, map, scene.map_from_cam, 0.25, o, 4);
      const std::string path = (dir.path / ("f" + std::to_string(depth) + "_" + std::to_string(channels) + ".png")).string();
      write_png(path, fr.image);
      const Image back = read_image(path);
      CHECK(back.depth == fr.image.depth);
      CHECK(back.channels == channels);
      CHECK(back.bytes == fr.image.bytes);
    }
  // Two threads rendering different frames get what one thread gets.
  o.bit_depth = 8;
  o.channels = 1;
  std::vector<RenderedFrame> par(2), ser(2);
  std::thread t0([&] { par[0] = render_frame(scene.camera, map, scene.map_from_cam, 0.1, o, 1); });
  std::thread t1([&] { par[1] = render_frame(scene.camera, map, scene.map_from_cam, 0.2, o, 2); });
  t0.join();
  t1.join();
  ser[0] = render_frame(scene.camera, map, scene.map_from_cam, 0.1, o, 1);
  ser[1] = render_frame(scene.camera, map, scene.map_from_cam, 0.2, o, 2);
  CHECK(par[0].image.bytes == ser[0].image.bytes);
  CHECK(par[1].image.bytes == ser[1].image.bytes);
}

namespace {

// A camera turning at rate_rad_s about an axis (camera frame) and moving at v_mps
// (map frame) from `start`: the pose at tau seconds after line 0.
PoseAtReadoutTime turning_camera(const Pose& start, const Eigen::Vector3d& w_cam, const Eigen::Vector3d& v_map) {
  return [=](double tau) {
    Pose p;
    const Eigen::Vector3d r = w_cam * tau;
    p.R = start.R * (r.norm() > 0.0 ? Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix()
                                    : Eigen::Matrix3d::Identity());
    p.t = start.t + v_map * tau;
    return p;
  };
}

// Where the rim of a horizontal disk crosses image line y (rows readout) when seen
// from `pose`: the x of the crossings of the projected rim polygon (4000 points),
// left and right. The independent construction: each line's pose projects the rim.
std::optional<std::pair<double, double>> rim_chord(const Camera& cam, const Pose& pose, const Eigen::Vector3d& c,
                                                   double r, double y) {
  constexpr int kN = 4000;
  std::vector<double> xs;
  Eigen::Vector2d prev;
  for (int k = 0; k <= kN; ++k) {
    const double th = 2.0 * kPi * k / kN;
    const auto px = project(cam, pose.to_camera(c + r * Eigen::Vector3d(std::cos(th), std::sin(th), 0.0)));
    if (!px) return std::nullopt;
    if (k > 0 && (prev.y() - y) * (px->y() - y) < 0.0)
      xs.push_back(prev.x() + (y - prev.y()) / (px->y() - prev.y()) * (px->x() - prev.x()));
    prev = *px;
  }
  if (xs.size() != 2) return std::nullopt;
  return std::make_pair(std::min(xs[0], xs[1]), std::max(xs[0], xs[1]));
}

}  // namespace

TEST_CASE("moving camera: each line's edges are the rim projected from that line's pose", "[simulator][motion]") {
  // Duty 1, no blur or noise, 16 x 16 supersampling: a pixel's value is its coverage,
  // so a row's sum is the lamp's area in the row's strip and its first moment that
  // area's centroid. Against the same from the chords of the rim projected from the
  // pose at the row's time (the strip integrated over 16 sub-rows); the still render
  // from the line-0 pose is pixels away.
  Camera cam = test_camera();
  RenderOptions o = clean_options();
  o.supersample = 16;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int rows_checked = 0;
  double worst_width = 0.0, worst_mid = 0.0, still_max = 0.0;
  for (int trial = 0; trial < 6; ++trial) {
    Pose start;
    start.R = vlcloc::testing::upward_camera_rotation(U(rng) * kPi, deg_to_rad(10.0) * std::abs(U(rng)), U(rng) * kPi);
    start.t = Eigen::Vector3d(0.1 * U(rng), 0.1 * U(rng), 1.0);
    // 100-200 deg/s about a random axis, 1.5 m/s.
    const Eigen::Vector3d w = deg_to_rad(150.0 + 50.0 * U(rng)) * Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
    const Eigen::Vector3d v = 1.5 * Eigen::Vector3d(U(rng), U(rng), 0.2 * U(rng)).normalized();
    const PoseAtReadoutTime motion = turning_camera(start, w, v);
    // A lamp seen near the middle of the frame at mid-readout.
    const Pose mid = motion(540 * cam.line_time_s);
    const Eigen::Vector3d ray = mid.R * (cam.K.inverse() * Eigen::Vector3d(960 + 300 * U(rng), 540 + 200 * U(rng), 1.0));
    const Eigen::Vector3d c = mid.t + ray * (2.0 / ray.z());
    LedMap map;
    map.lamps.push_back(Lamp{"A", c, 0.075, 1000.0, 1.0});
    const RenderedFrame fr = render_frame_moving(cam, map, motion, 0.0, o, 1);
    const RenderedFrame still = render_frame(cam, map, start, 0.0, o, 1);
    REQUIRE(fr.lamps[0].visible);
    CHECK(fr.motion_blur_px > 0.0);
    const Ellipse& e = fr.lamps[0].ellipse;
    for (int y = static_cast<int>(e.center_px.y() - 0.8 * e.semi_minor_px);
         y <= static_cast<int>(e.center_px.y() + 0.8 * e.semi_minor_px); ++y) {
      double area = 0.0, moment = 0.0, area_still = 0.0, moment_still = 0.0;
      bool ok = true;
      for (int k = 0; k < 16 && ok; ++k) {
        const double yy = y - 0.5 + (k + 0.5) / 16.0;
        const auto chord = rim_chord(cam, motion(y * cam.line_time_s), c, 0.075, yy);
        const auto chord_still = rim_chord(cam, start, c, 0.075, yy);
        if (!chord || !chord_still) ok = false;
        else {
          area += (chord->second - chord->first) / 16.0;
          moment += 0.5 * (chord->second * chord->second - chord->first * chord->first) / 16.0;
          area_still += (chord_still->second - chord_still->first) / 16.0;
          moment_still += 0.5 * (chord_still->second * chord_still->second - chord_still->first * chord_still->first) / 16.0;
        }
      }
      if (!ok) continue;
      double sum = 0.0, sum_x = 0.0;
      for (int x = 0; x < cam.width; ++x) {
        const double v_px = pixel(fr.image, x, y);
        sum += v_px;
        sum_x += v_px * x;
      }
      REQUIRE(sum > 0.0);
      worst_width = std::max(worst_width, std::abs(sum - area));
      worst_mid = std::max(worst_mid, std::abs(sum_x / sum - moment / area));
      still_max = std::max(still_max, std::abs(moment_still / area_still - moment / area));
      ++rows_checked;
    }
    // The per-line render differs from the still one.
    double diff = 0.0;
    for (int y = 0; y < cam.height; y += 2)
      for (int x = 0; x < cam.width; x += 2) diff += std::abs(pixel(fr.image, x, y) - pixel(still.image, x, y));
    CHECK(diff > 10.0);
  }
  CHECK(rows_checked > 200);
  // 16 x 16 samples per edge pixel: the area of each edge pixel is good to ~1/256.
  CHECK(worst_width < 0.05);
  CHECK(worst_mid < 0.05);
  CHECK(still_max > 3.0);  // the per-line geometry matters at these rates
}

TEST_CASE("moving camera: a constant pose renders as render_frame", "[simulator][motion]") {
  const auto scene = random_scene(*std::make_unique<std::mt19937>(9), SceneOptions{});
  LedMap map;
  for (std::size_t i = 0; i < scene.lamp_positions.size(); ++i)
    map.lamps.push_back(Lamp{"L" + std::to_string(i), scene.lamp_positions[i], scene.lamp_radius, 1500.0 + 300.0 * i, 0.4});
  RenderOptions o;
  o.read_noise = 0.01;
  o.distractors = {{Distractor::Kind::kWindow, scene.lamp_positions[0] + Eigen::Vector3d(0.3, 0.3, 0.0), 0.0,
                    {0.2, 0.3}, 0.0, 0.9, 0, 0.0}};
  const Pose pose = scene.map_from_cam;
  const auto a = render_frame(scene.camera, map, pose, 0.25, o, 4);
  const auto b = render_frame_moving(scene.camera, map, [&](double) { return pose; }, 0.25, o, 4);
  CHECK(a.image.bytes == b.image.bytes);
  CHECK(b.motion_blur_px == 0.0);
  for (std::size_t i = 0; i < a.lamps.size(); ++i) CHECK((a.lamps[i].conic_undistorted.C - b.lamps[i].conic_undistorted.C).norm() < 1e-9 * a.lamps[i].conic_undistorted.C.norm());
  CHECK_THROWS_WITH(render_frame_moving(scene.camera, map,
                                        [&](double tau) {
                                          Pose p = pose;
                                          if (tau > 0.0) p.t.x() = std::nan("");
                                          return p;
                                        },
                                        0.25, o, 4),
                    Catch::Contains("NaN"));
}

TEST_CASE("motion presets: moving during the readout, imu at 200-400 Hz, turn rates as stated", "[simulator][motion]") {
  for (const std::string name : {"walk-turn", "hand-shake", "robot-vibration"}) {
    const SimulationScene s = simulation_preset(name);
    CHECK(s.motion_during_readout);
    CHECK(s.imu_rate_hz >= 100.0);
    CHECK(s.imu_rate_hz <= 400.0);
  }
  // walk-turn: 1 m/s, the rotation rate's median 60-100 deg/s, p90 <= 200 deg/s (the
  // path's corners turn faster for a moment).
  const SimulationScene s = simulation_preset("walk-turn");
  std::vector<double> rates, speeds;
  const double dt = 1e-3;
  for (double t = 0.0; t < 5.0; t += 0.01) {
    const Pose a = trajectory_pose(s.trajectory, s.frame_rate_hz, t), b = trajectory_pose(s.trajectory, s.frame_rate_hz, t + dt);
    rates.push_back(rad_to_deg(Eigen::AngleAxisd(a.R.transpose() * b.R).angle() / dt));
    speeds.push_back((b.t - a.t).norm() / dt);
  }
  std::sort(rates.begin(), rates.end());
  std::sort(speeds.begin(), speeds.end());
  CHECK(speeds[speeds.size() / 2] == Approx(1.0).margin(0.1));
  CHECK(rates[rates.size() / 2] > 60.0);
  CHECK(rates[rates.size() / 2] < 100.0);
  CHECK(rates[rates.size() * 9 / 10] < 200.0);
}
