// The localizer on frames with lamps that have no usable conic
// (DetectedLamp::conic_usable false): the path it picks and the answer, on decode
// results built by hand from the exact disk images and on a rendered, decoded frame.
#include <vlcloc/localizer.hpp>
#include <vlcloc/simulator.hpp>

#include <support/scenes.hpp>

#include <catch2/catch.hpp>

#include <random>

using namespace vlcloc;

namespace {

// Five lamps on one ceiling, a camera 2 m below, tilted by 10 degrees.
struct Frame {
  Camera camera = testing::test_camera();
  LedMap map;
  Pose truth;
  Eigen::Quaterniond q_enu_cam;
};

Frame five_lamp_frame() {
  Frame f;
  f.map.map_north_rad = deg_to_rad(20.0);
  f.map.lamps = {{"A", {0.0, 0.0, 3.0}, 0.08, 1000.0, 0.5},  {"B", {0.6, 0.35, 3.0}, 0.08, 1300.0, 0.3},
                 {"C", {-0.6, 0.35, 3.0}, 0.08, 1650.0, 0.6}, {"D", {0.6, -0.35, 3.0}, 0.08, 2100.0, 0.4},
                 {"E", {-0.6, -0.35, 3.0}, 0.08, 2600.0, 0.55}};
  f.truth.R = testing::upward_camera_rotation(0.4, deg_to_rad(10.0), 1.2);
  f.truth.t = {0.05, -0.03, 1.0};
  f.q_enu_cam = Eigen::Quaterniond(enu_from_map(f.map.map_north_rad) * f.truth.R);
  return f;
}

// A decoded lamp as the decoder reports it (an undistorted camera: raw = ideal
// pixels): exact ellipse and rim points; centre-only lamps with conic_usable false
// and the ellipse's centre (plus noise) as their centre.
DecodeResult decoded(const Frame& f, const std::vector<bool>& usable, double centre_noise_px = 0.0,
                     std::uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  DecodeResult d;
  for (std::size_t i = 0; i < f.map.lamps.size(); ++i) {
    const Lamp& L = f.map.lamps[i];
    DetectedLamp l;
    l.map_index = i;
    l.id = L.id;
    l.reason = Reason::kOk;
    l.confidence = 1.0;
    const auto C = disk_image_conic(f.camera.K, f.truth, L.position_m, L.radius_m);
    REQUIRE(C);
    l.ellipse = ellipse_from_conic(*C).value();
    l.conic_usable = usable[i];
    if (usable[i]) {
      l.conic_undistorted = *C;
      l.rim_points_px = testing::sampled_rim_pixels(f.camera, f.truth, L.position_m, L.radius_m, 120);
    } else {
      l.ellipse.center_px += centre_noise_px * Eigen::Vector2d(N(rng), N(rng));
      l.rim_rms_px = 2.5;  // a glare halo: no crisp rim
    }
    d.lamps.push_back(l);
  }
  return d;
}

double position_error(const LocalizationResult& r, const Frame& f) { return (r.map_from_cam.t - f.truth.t).norm(); }

}  // namespace

TEST_CASE("localizer, centres: five centre-only lamps, no angle sensor: PnP on the centres", "[localizer][centres]") {
  const Frame f = five_lamp_frame();
  // Exact centres: the closed form is exact (the refinement then has nothing to lower).
  for (const SolverChoice solver : {SolverChoice::kExact, SolverChoice::kRefined}) {
    LocalizerOptions o;
    o.solver = solver;
    const auto r = localize_lamps(f.camera, f.map, decoded(f, {false, false, false, false, false}), std::nullopt, o);
    INFO(to_string(solver) << ": " << r.why);
    REQUIRE(r.ok());
    CHECK(r.method == LocalizationMethod::kPnpCentres);
    CHECK(r.lamp_ids.size() == 5);
    CHECK(r.centre_lamps_used == 5);
    CHECK(position_error(r, f) < 1e-6);
    CHECK(r.position_sigma_m > 0.0);
  }
  // 0.5 px of noise on each centre: millimetres.
  LocalizerOptions o;
  const auto r = localize_lamps(f.camera, f.map, decoded(f, {false, false, false, false, false}, 0.5, 7), std::nullopt, o);
  INFO(r.why);
  REQUIRE(r.ok());
  CHECK(position_error(r, f) < 0.01);
  CHECK(to_string(r.method) == "pnp-centres");
  CHECK(r.refined);
}

TEST_CASE("localizer, centres: the path follows what is in view", "[localizer][centres]") {
  const Frame f = five_lamp_frame();
  LocalizerOptions o;
  SECTION("2 usable conics + 3 centres + gravity: the conics' closed form, refined with both") {
    // Centres with 0.5 px of noise (exact ones leave the refinement nothing to lower).
    const auto r = localize_lamps(f.camera, f.map, decoded(f, {true, true, false, false, false}, 0.5, 5), f.q_enu_cam, o);
    INFO(r.why);
    REQUIRE(r.ok());
    CHECK(r.method == LocalizationMethod::kMixedConicsCentres);
    CHECK(r.refined);
    CHECK(r.lamp_ids.size() == 5);
    CHECK(r.centre_lamps_used == 3);
    CHECK(position_error(r, f) < 0.005);
  }
  SECTION("1 conic + 4 centres, no sensor: all five as bearings (PnP)") {
    const auto r = localize_lamps(f.camera, f.map, decoded(f, {true, false, false, false, false}), std::nullopt, o);
    INFO(r.why);
    REQUIRE(r.ok());
    CHECK(r.method == LocalizationMethod::kPnpCentres);
    CHECK(r.lamp_ids.size() == 5);
    CHECK(r.centre_lamps_used == 4);
    CHECK(position_error(r, f) < 1e-5);
  }
  SECTION("2 conics + 3 centres, no sensor: the conics' PnP, refined with the centres") {
    const auto r = localize_lamps(f.camera, f.map, decoded(f, {true, false, false, false, true}, 0.5, 6), std::nullopt, o);
    INFO(r.why);
    REQUIRE(r.ok());
    CHECK(r.method == LocalizationMethod::kMixedConicsCentres);
    CHECK(r.lamp_ids.size() == 5);
    CHECK(position_error(r, f) < 0.005);
  }
  SECTION("2 centres + gravity: the upright two-point solve") {
    Frame g = f;
    g.map.lamps.resize(2);
    const auto r = localize_lamps(g.camera, g.map, decoded(g, {false, false}), g.q_enu_cam, o);
    INFO(r.why);
    REQUIRE(r.ok());
    CHECK(r.method == LocalizationMethod::kUp2pCentres);
    CHECK(position_error(r, g) < 1e-5);
  }
  SECTION("3 centres + gravity: PnP, the sensor picks among the poses") {
    Frame g = f;
    g.map.lamps.resize(3);
    const auto r = localize_lamps(g.camera, g.map, decoded(g, {false, false, false}), g.q_enu_cam, o);
    INFO(r.why);
    REQUIRE(r.ok());
    CHECK(r.method == LocalizationMethod::kPnpCentres);
    CHECK(position_error(r, g) < 1e-5);
  }
  SECTION("too few: one centre + gravity, two centres without a sensor") {
    Frame g = f;
    g.map.lamps.resize(2);
    const auto one = localize_lamps(g.camera, g.map, decoded(g, {false, true}), g.q_enu_cam, o);
    // One usable conic + the compass would do today; with a centre beside it both are bearings.
    CHECK(one.ok());
    g.map.lamps.resize(1);
    const auto r1 = localize_lamps(g.camera, g.map, decoded(g, {false}), g.q_enu_cam, o);
    CHECK(r1.reason == Reason::kNotEnoughLamps);
    CHECK(r1.method == LocalizationMethod::kNone);
    Frame h = f;
    h.map.lamps.resize(2);
    const auto r2 = localize_lamps(h.camera, h.map, decoded(h, {false, false}), std::nullopt, o);
    CHECK(r2.reason == Reason::kNoAttitude);
    CHECK(!r2.why.empty());
  }
  SECTION("all conics usable: today's path and answer") {
    const auto r = localize_lamps(f.camera, f.map, decoded(f, {true, true, true, true, true}), f.q_enu_cam, o);
    REQUIRE(r.ok());
    CHECK(r.method == LocalizationMethod::kMultiLampGravity);
    CHECK(r.centre_lamps_used == 0);
  }
}

TEST_CASE("localizer, centres: a rendered frame decoded, every conic marked unusable", "[localizer][centres]") {
  Frame f = five_lamp_frame();
  f.camera.exposure_s = 0.25 * f.camera.line_time_s * 40;
  RenderOptions ro;
  const Image img = render_frame(f.camera, f.map, f.truth, 0.0, ro, 3).image;
  const StripeDecoder dec(f.camera, f.map);
  DecodeResult d = dec.decode(img.view());
  int identified = 0;
  for (auto& l : d.lamps) {
    identified += l.reason == Reason::kOk;
    l.conic_usable = false;
  }
  REQUIRE(identified >= 4);  // the decoder's coverage is not under test here
  const auto r = localize_lamps(f.camera, f.map, d, std::nullopt);
  INFO(r.why);
  REQUIRE(r.ok());
  CHECK(r.method == LocalizationMethod::kPnpCentres);
  CHECK(r.centre_lamps_used == identified);
  CHECK(position_error(r, f) < 0.01);
}
