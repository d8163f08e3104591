// The map survey (vlcloc/survey.hpp) on simulated walks, checked against the
// simulator's true map (not against the survey's own formulas), the leds.yaml
// `surveyed` key, and the code-plan check against renders decoded here.
#include <catch2/catch.hpp>

#include <vlcloc/dataset.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/simulator.hpp>
#include <vlcloc/survey.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

using namespace vlcloc;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
  const fs::path p = fs::temp_directory_path() / ("vlcloc_test_survey_" + name + "_" + std::to_string(stamp));
  fs::create_directories(p);
  return p;
}

// A small walk under six lamps: 800 x 600 camera, lamps 1.1-1.6 m above it
// (image radius ~26-38 px), 40 frames.
SimulationScene small_walk() {
  SimulationScene s;
  s.name = "survey-test";
  Camera& c = s.camera;
  c.width = 800;
  c.height = 600;
  c.K << 700.0, 0.0, 399.5, 0.0, 700.0, 299.5, 0.0, 0.0, 1.0;
  c.distortion << 0.05, -0.1, 0.0, 0.0, 0.03, 0, 0, 0;
  c.line_time_s = 1.0 / (30.0 * 625.0);
  c.exposure_s = 60e-6;
  s.leds.map_north_rad = deg_to_rad(20.0);
  const double f[] = {1500, 1700, 1950, 2250, 2600, 3000};
  const double d[] = {0.35, 0.6, 0.45, 0.3, 0.55, 0.4};
  for (int k = 0; k < 6; ++k) {
    Lamp l;
    l.id = "L" + std::to_string(k + 1);
    l.position_m = Eigen::Vector3d(-0.8 + 0.8 * (k % 3), -0.4 + 0.8 * (k / 3), 2.6);
    l.radius_m = 0.06;
    l.frequency_hz = f[k];
    l.duty_cycle = d[k];
    s.leds.lamps.push_back(l);
  }
  s.render.ambient = 0.05;
  s.render.lamp_brightness = 0.85;
  s.render.blur_sigma_px = 0.7;
  s.render.read_noise = 0.003;
  s.render.full_well_electrons = 8000.0;
  s.trajectory.kind = Trajectory::Kind::kWalk;
  s.trajectory.waypoints = {{-0.8, -0.4, 1.1}, {0.8, -0.4, 1.3}, {0.8, 0.4, 1.0}, {-0.8, 0.4, 1.2}};
  s.trajectory.speed_mps = 0.6;
  s.trajectory.max_tilt_rad = deg_to_rad(15.0);
  s.frame_rate_hz = 5.0;
  s.frames = 40;
  return s;
}

// Every lamp moved by up to 10 cm (uniform direction, uniform length), radius off
// by up to 15%.
LedMap perturbed(const LedMap& truth, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g;
  LedMap m = truth;
  for (Lamp& l : m.lamps) {
    const Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    l.position_m += dir * 0.1 * (0.5 + 0.5 * u(rng));
    l.radius_m *= 1.0 + 0.15 * u(rng);
  }
  return m;
}

struct Fixture {
  fs::path dir;
  Dataset ds;
  LedMap truth;
  Fixture() {
    dir = scratch("walk");
    simulate_dataset(small_walk(), dir.string(), 11);
    ds = read_dataset(dir.string());
    truth = ds.leds;
  }
  ~Fixture() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

}  // namespace

TEST_CASE("leds.yaml: the optional surveyed key", "[survey][dataset]") {
  const fs::path dir = scratch("leds");
  const std::string p = (dir / "leds.yaml").string();
  const auto write = [&](const std::string& extra) {
    std::ofstream(p) << "%YAML:1.0\n---\nleds:\n"
                        "  - { id: \"A\", position: [0, 0, 3], radius: 0.05, frequency_hz: 1000, duty_cycle: 0.5 }\n"
                        "  - { id: \"B\", position: [1, 0, 3], radius: 0.05, frequency_hz: 1500, duty_cycle: 0.5"
                     << extra << " }\n";
  };
  write("");
  CHECK(load_led_map(p).lamps[1].surveyed);  // default true
  write(", surveyed: false");
  LedMap m = load_led_map(p);
  CHECK(m.lamps[0].surveyed);
  CHECK_FALSE(m.lamps[1].surveyed);
  save_led_map(m, p);  // round trip
  CHECK_FALSE(load_led_map(p).lamps[1].surveyed);
  CHECK(load_led_map(p).lamps[0].surveyed);
  write(", surveyed: maybe");
  try {
    load_led_map(p);
    FAIL("no error");
  } catch (const DatasetError& e) {
    CHECK(e.line == 5);
    CHECK(e.field == "leds[1].surveyed");
  }
  fs::remove_all(dir);
}

TEST_CASE("survey with ground-truth poses recovers the lamps", "[survey]") {
  if (!survey_available()) {
    WARN("built without Ceres: survey_dataset is unavailable");
    return;
  }
  Fixture& f = fixture();
  Dataset ds = f.ds;
  ds.leds = perturbed(f.truth, 5);
  SurveyOptions o;
  o.threads = 2;
  const SurveyResult r = survey_dataset(ds, o);
  REQUIRE(r.ok());
  CHECK(r.used_groundtruth);
  int surveyed = 0;
  std::vector<double> err;
  for (std::size_t j = 0; j < r.lamps.size(); ++j) {
    const LampSurvey& l = r.lamps[j];
    if (l.status != LampSurveyStatus::kSurveyed) continue;
    ++surveyed;
    const double e = (l.surveyed.position_m - f.truth.lamps[j].position_m).norm();
    err.push_back(e);
    INFO(l.id << " error " << e << " m, radius " << l.surveyed.radius_m);
    CHECK(e < 0.010);
    CHECK(std::abs(l.surveyed.radius_m / f.truth.lamps[j].radius_m - 1.0) < 0.02);
    REQUIRE(l.has_covariance);
    // The stated 1 sigma is of the order of the error (not 100x off either way).
    const double sigma = std::sqrt(l.position_covariance.trace());
    CHECK(sigma > 1e-5);
    CHECK(sigma < 0.01);
    CHECK(r.map.lamps[j].position_m == l.surveyed.position_m);
    CHECK(l.code.detections > 0);
    CHECK(std::abs(l.code.frequency_mean_hz / f.truth.lamps[j].frequency_hz - 1.0) < 0.02);
  }
  CHECK(surveyed >= 4);
  std::sort(err.begin(), err.end());
  CHECK(err[err.size() / 2] < 0.003);
  // The ids, codes and order of the prior map are kept.
  for (std::size_t j = 0; j < r.map.lamps.size(); ++j) {
    CHECK(r.map.lamps[j].id == ds.leds.lamps[j].id);
    CHECK(r.map.lamps[j].frequency_hz == ds.leds.lamps[j].frequency_hz);
  }
  // Report and plot are written; the map reads back.
  const fs::path out = scratch("gt_out");
  save_led_map(r.map, (out / "map.yaml").string());
  CHECK(load_led_map((out / "map.yaml").string()).lamps.size() == r.map.lamps.size());
  const std::string json = survey_report_json(r, ds);
  CHECK(json.find("\"position_sigma_m\"") != std::string::npos);
  write_survey_plot((out / "p.png").string(), r);
  CHECK(fs::file_size(out / "p.png") > 1000);
  fs::remove_all(out);
}

TEST_CASE("survey: a lamp never seen is left as it was, and said so", "[survey]") {
  if (!survey_available()) {
    WARN("built without Ceres: survey_dataset is unavailable");
    return;
  }
  Fixture& f = fixture();
  Dataset ds = f.ds;
  ds.leds = perturbed(f.truth, 6);
  Lamp far = ds.leds.lamps[0];
  far.id = "FAR";
  far.position_m = Eigen::Vector3d(30.0, 30.0, 2.6);
  far.frequency_hz = 4100.0;
  ds.leds.lamps.push_back(far);
  const SurveyResult r = survey_dataset(ds, {});
  REQUIRE(r.ok());
  const LampSurvey& l = r.lamps.back();
  CHECK(l.status == LampSurveyStatus::kUnseen);
  CHECK(l.frames.empty());
  CHECK(r.map.lamps.back().position_m == far.position_m);
  CHECK(r.map.lamps.back().radius_m == far.radius_m);
  CHECK(l.why.find("never") != std::string::npos);
}

TEST_CASE("survey: sightings of another lamp read as this one are left out", "[survey]") {
  if (!survey_available()) {
    WARN("built without Ceres: survey_dataset is unavailable");
    return;
  }
  // A code used twice (a lamp of another room, or a reflection carrying it): the walk
  // is rendered with a seventh lamp that blinks as L1, 1.6 m from it, which the map
  // does not have. The decoder reads it as L1 wherever it is seen.
  SimulationScene scene = small_walk();
  Lamp twin = scene.leds.lamps[0];
  twin.id = "TWIN";
  twin.position_m = Eigen::Vector3d(0.8, 0.4, 2.6) + Eigen::Vector3d(0.8, 0.0, 0.0);
  scene.leds.lamps.push_back(twin);
  const fs::path dir = scratch("twin");
  simulate_dataset(scene, dir.string(), 11);
  Dataset ds = read_dataset(dir.string());
  const LedMap truth = fixture().truth;  // the six lamps, without the twin
  ds.leds = perturbed(truth, 5);
  std::vector<std::string> said;
  SurveyOptions o;
  o.threads = 2;
  o.log = [&](const std::string& m) { said.push_back(m); };
  const SurveyResult r = survey_dataset(ds, o);
  fs::remove_all(dir);
  REQUIRE(r.ok());
  const LampSurvey& l1 = r.lamps[0];
  REQUIRE(l1.status == LampSurveyStatus::kSurveyed);
  // The twin was read as L1 in frames where L1 is out of view or beside it.
  CHECK(l1.frames.size() > static_cast<std::size_t>(l1.frames_used));
  const double e = (l1.surveyed.position_m - truth.lamps[0].position_m).norm();
  INFO("L1 error " << e << " m, " << l1.frames.size() << " frames seen, " << l1.frames_used << " used");
  CHECK(e < 0.010);
  CHECK(std::any_of(said.begin(), said.end(),
                    [](const std::string& m) { return m.find("left out") != std::string::npos; }));
}

TEST_CASE("survey without ground truth: two anchors and the angle sensor", "[survey]") {
  if (!survey_available()) {
    WARN("built without Ceres: survey_dataset is unavailable");
    return;
  }
  Fixture& f = fixture();
  Dataset ds = f.ds;
  ds.groundtruth.clear();
  ds.leds = perturbed(f.truth, 7);
  for (Lamp& l : ds.leds.lamps) l.surveyed = false;
  // Anchors: two lamps at their true place.
  for (const std::size_t a : {std::size_t{1}, std::size_t{4}}) {
    ds.leds.lamps[a].position_m = f.truth.lamps[a].position_m;
    ds.leds.lamps[a].radius_m = f.truth.lamps[a].radius_m;
    ds.leds.lamps[a].surveyed = true;
  }
  const SurveyResult r = survey_dataset(ds, {});
  REQUIRE(r.ok());
  CHECK_FALSE(r.used_groundtruth);
  std::vector<double> err, prior_err;
  for (std::size_t j = 0; j < r.lamps.size(); ++j) {
    if (r.lamps[j].status != LampSurveyStatus::kSurveyed) continue;
    err.push_back((r.lamps[j].surveyed.position_m - f.truth.lamps[j].position_m).norm());
    prior_err.push_back((ds.leds.lamps[j].position_m - f.truth.lamps[j].position_m).norm());
  }
  REQUIRE(err.size() >= 3);
  std::sort(err.begin(), err.end());
  std::sort(prior_err.begin(), prior_err.end());
  INFO("median error " << err[err.size() / 2] << " m, prior " << prior_err[prior_err.size() / 2] << " m");
  INFO(survey_summary_text(r));
  CHECK(err[err.size() / 2] < 0.010);
  CHECK(r.lamps[1].status == LampSurveyStatus::kAnchor);
  CHECK(r.map.lamps[1].position_m == ds.leds.lamps[1].position_m);
  // The fitted poses are close to the truth (frames that see only weakly determined
  // lamps move with them, hence the median).
  std::vector<double> pose_err;
  for (std::size_t i = 0; i < r.poses.size(); ++i)
    if (r.poses[i]) pose_err.push_back((r.poses[i]->t - f.ds.groundtruth[i].map_from_cam.t).norm());
  REQUIRE(pose_err.size() >= 10);
  std::sort(pose_err.begin(), pose_err.end());
  INFO("median pose error " << pose_err[pose_err.size() / 2] << " m");
  CHECK(pose_err[pose_err.size() / 2] < 0.02);

  // Other priors, each lamp 5-10 cm off: the start (centres, then rims) must bring
  // every one within the rim fit's basin, whatever the draw.
  for (const std::uint64_t seed : {21u, 22u, 23u, 24u}) {
    Dataset d = ds;
    d.leds = perturbed(f.truth, seed);
    for (std::size_t j = 0; j < d.leds.lamps.size(); ++j) {
      const bool is_anchor = j == 1 || j == 4;
      if (is_anchor) d.leds.lamps[j] = f.truth.lamps[j];
      d.leds.lamps[j].surveyed = is_anchor;
    }
    const SurveyResult rs = survey_dataset(d, {});
    REQUIRE(rs.ok());
    std::vector<double> e;
    for (std::size_t j = 0; j < rs.lamps.size(); ++j)
      if (rs.lamps[j].status == LampSurveyStatus::kSurveyed)
        e.push_back((rs.lamps[j].surveyed.position_m - f.truth.lamps[j].position_m).norm());
    INFO("prior seed " << seed << ": " << survey_summary_text(rs));
    REQUIRE(e.size() >= 3);
    std::sort(e.begin(), e.end());
    CHECK(e[e.size() / 2] < 0.010);
  }

  // Fewer than two anchors: a clear error naming the key.
  ds.leds.lamps[4].surveyed = false;
  try {
    survey_dataset(ds, {});
    FAIL("no error");
  } catch (const DatasetError& e) {
    CHECK(e.field == "leds[].surveyed");
    CHECK(std::string(e.what()).find("at least 2 anchors") != std::string::npos);
  }
}

namespace {

// Renders lamp `a` alone (straight above, at `radius_px`) in the given camera and
// decodes it against the map {a, b}: how often it is read as a, as b, ambiguous.
struct Reads {
  int right = 0, wrong = 0, ambiguous = 0;
};
Reads render_decode(const Camera& cam, const Lamp& a, const Lamp& b, double radius_px, int n) {
  Reads out;
  for (int k = 0; k < n; ++k) {
    Lamp l = a;
    l.position_m = Eigen::Vector3d(0.05 * k / n, -0.03 * k / n, cam.fx() * a.radius_m / radius_px);
    LedMap rm;
    rm.lamps = {l};
    RenderOptions ro = code_check_render_defaults();
    ro.phase_seed = 1000 + static_cast<std::uint64_t>(k);
    const RenderedFrame fr = render_frame(cam, rm, Pose{}, 0.0371 * k, ro, 77 + static_cast<std::uint64_t>(k));
    LedMap dm;
    Lamp other = b;
    other.position_m = Eigen::Vector3d(1.0, 0.0, l.position_m.z());
    dm.lamps = {l, other};
    const DecodeResult d = StripeDecoder(cam, dm).decode(fr.image.view());
    for (const DetectedLamp& x : d.lamps) {
      if (x.reason == Reason::kAmbiguous)
        ++out.ambiguous;
      else if (x.reason == Reason::kOk && x.map_index == std::optional<std::size_t>(0))
        ++out.right;
      else if (x.reason == Reason::kOk)
        ++out.wrong;
    }
  }
  return out;
}

}  // namespace

TEST_CASE("check_codes flags a pair the decoder confuses and clears one it separates", "[survey][codes]") {
  Camera cam;
  cam.width = 640;
  cam.height = 480;
  cam.K << 900.0, 0.0, 319.5, 0.0, 900.0, 239.5, 0.0, 0.0, 1.0;
  cam.line_time_s = 1.0 / (30.0 * 500.0);
  cam.exposure_s = 60e-6;
  const double radius_px = 24.0;
  LedMap map;
  // A and B: 2% apart in frequency, same duty (within the decoder's 4% tolerance).
  // C and D: 10% apart in frequency, duties 0.3 / 0.45 (3 tolerance units).
  map.lamps = {Lamp{"A", {0, 0, 3}, 0.06, 1800.0, 0.5}, Lamp{"B", {1, 0, 3}, 0.06, 1836.0, 0.5},
               Lamp{"C", {2, 0, 3}, 0.06, 2600.0, 0.3}, Lamp{"D", {3, 0, 3}, 0.06, 2860.0, 0.45}};
  CodeCheckOptions o;
  o.min_radius_px = radius_px;
  o.renders_per_lamp = 4;
  const CodeCheckResult r = check_codes(cam, map, o);
  const auto pair = [&](std::size_t a, std::size_t b) -> const CodePairCheck& {
    for (const CodePairCheck& p : r.pairs)
      if (p.a == a && p.b == b) return p;
    FAIL("pair not found");
    return r.pairs.front();
  };
  const CodePairCheck& ab = pair(0, 1);
  const CodePairCheck& cd = pair(2, 3);
  CHECK(ab.rendered);
  CHECK(ab.confused);
  CHECK(ab.suggested_frequency_hz > 0.0);
  CHECK(cd.distance < o.screen_distance);  // close enough to be rendered, not cleared by the codes alone
  CHECK(cd.rendered);
  CHECK_FALSE(cd.confused);
  CHECK(r.confused_pairs() == 1);
  // Independently: full-size renders at other positions, phases and noise, decoded here.
  const Reads a_as = render_decode(cam, map.lamps[0], map.lamps[1], radius_px, 6);
  const Reads b_as = render_decode(cam, map.lamps[1], map.lamps[0], radius_px, 6);
  CHECK(a_as.wrong + a_as.ambiguous + b_as.wrong + b_as.ambiguous > 0);
  const Reads c_as = render_decode(cam, map.lamps[2], map.lamps[3], radius_px, 6);
  const Reads d_as = render_decode(cam, map.lamps[3], map.lamps[2], radius_px, 6);
  CHECK(c_as.wrong + c_as.ambiguous + d_as.wrong + d_as.ambiguous == 0);
  CHECK(c_as.right + d_as.right >= 10);
  // The text names the confused pair.
  CHECK(code_check_text(r, map).find("CONFUSED") != std::string::npos);
}
