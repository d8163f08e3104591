// The Localizer's track across frames: the compass's yaw offset carried from a frame
// whose lamps fix the yaw to the next frames (LocalizerOptions::carry_yaw_offset), and
// its innovation gate, and the replay's blocks (ReplayOptions::block_frames, warm_up_frames).
#include <vlcloc/localizer.hpp>
#include <vlcloc/replay.hpp>
#include <vlcloc/simulator.hpp>

#include <support/scenes.hpp>

#include <catch2/catch.hpp>

#include <filesystem>
#include <random>

using namespace vlcloc;
namespace fs = std::filesystem;

namespace {

// Lamps A and B 1.2 m apart and C 4 m from A, 3 m up; map north 30 deg.
LedMap track_test_map() {
  LedMap map;
  map.map_north_rad = deg_to_rad(30.0);
  map.lamps = {{"A", {0.0, 0.0, 3.0}, 0.1, 1000.0, 0.5},
               {"B", {1.2, 0.0, 3.0}, 0.1, 1600.0, 0.3},
               {"C", {4.0, 0.0, 3.0}, 0.1, 2200.0, 0.4}};
  return map;
}

struct TrackFrame {
  Pose truth;
  Image image;
};

TrackFrame render_track_frame(const Camera& camera, const LedMap& map, const Pose& truth, std::uint64_t seed) {
  return {truth, render_frame(camera, map, truth, 0.0, RenderOptions{}, seed).image};
}

// The track tests' scene: a frame that sees two lamps, then one that sees one.
TrackFrame two_lamp_frame(const Camera& camera, const LedMap& map) {
  return render_track_frame(camera, map,
                            {testing::upward_camera_rotation(0.3, deg_to_rad(8.0), 1.0), {0.55, -0.1, 1.0}}, 1);
}
TrackFrame one_lamp_frame(const Camera& camera, const LedMap& map) {
  return render_track_frame(camera, map, {testing::upward_camera_rotation(0.5, deg_to_rad(6.0), 2.0), {3.5, 0.3, 1.0}},
                            2);
}

// The angle sensor's reading: the true attitude with its compass off by bias_rad.
Eigen::Quaterniond biased_attitude(const LedMap& map, const Pose& truth, double bias_rad) {
  return Eigen::Quaterniond(rot_z(bias_rad) * enu_from_map(map.map_north_rad) * truth.R);
}

// A gyro-grade rotation over the readout (interpolated rows) of a camera held still.
ReadoutMotion gyro_still_rotation(const Camera& camera) {
  ReadoutMotion m;
  m.rotation_tau_s = {0.0, readout_duration_s(camera)};
  m.rotation = {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()};
  m.source = "test: gyro rows, no rotation";
  return m;
}

}  // namespace

TEST_CASE("localizer track: a one-lamp frame after a two-lamp frame takes the carried yaw", "[localizer][track]") {
  const Camera camera = testing::test_camera();
  const LedMap map = track_test_map();
  const TrackFrame two = two_lamp_frame(camera, map);
  const TrackFrame one = one_lamp_frame(camera, map);
  const double bias = deg_to_rad(4.0);  // the compass's error, the same in both frames
  const std::int64_t t0 = 1'000'000'000, t1 = t0 + 33'333'333;
  const ReadoutMotion gyro = gyro_still_rotation(camera);
  LocalizerOptions o;
  o.use_tracking = false;
  const Localizer loc(camera, map, o);
  const auto run = [&](const Localizer& l, LocalizerTrack* track, const std::optional<ReadoutMotion>& sensor,
                       std::int64_t t_one) {
    const auto a = l.localize(two.image.view(), t0, biased_attitude(map, two.truth, bias), sensor, track);
    INFO(a.why);
    REQUIRE(a.ok());
    REQUIRE(a.lamp_ids.size() == 2);
    return l.localize(one.image.view(), t_one, biased_attitude(map, one.truth, bias), sensor, track);
  };
  LocalizerTrack track;
  const auto b = run(loc, &track, gyro, t1);
  INFO(b.why);
  REQUIRE(b.ok());
  REQUIRE(b.method == LocalizationMethod::kOneLampCompass);
  const double yaw_error = std::abs(yaw_difference_rad(b.map_from_cam.R, one.truth.R));
  CHECK(b.why.find("compass yaw offset") != std::string::npos);
  CHECK(yaw_error < deg_to_rad(0.3));
  // The offset the track holds: the bias, measured by the two lamps' yaw.
  REQUIRE(track.yaw_offset);
  CHECK(std::abs(track.yaw_offset->offset_rad + bias) < deg_to_rad(0.3));
  // The covariance says the offset's precision, not the compass's.
  CHECK(std::sqrt(b.covariance(5, 5)) < 0.5 * o.yaw_sigma_rad);

  // Without the carry, without a track, without a gyro-grade rotation or long after
  // (the offset's uncertainty grown past the compass's): the compass's yaw, 4 deg off.
  LocalizerOptions no_carry = o;
  no_carry.carry_yaw_offset = false;
  const Localizer loc_no_carry(camera, map, no_carry);
  LocalizerTrack t2, t3, t4;
  const double long_after_s = 1.1 * std::pow(o.yaw_sigma_rad / o.yaw_offset_drift_rad_per_sqrt_s, 2.0);
  for (const auto& c : {run(loc_no_carry, &t2, gyro, t1), run(loc, nullptr, gyro, t1), run(loc, &t3, std::nullopt, t1),
                        run(loc, &t4, gyro, t0 + static_cast<std::int64_t>(long_after_s * 1e9))}) {
    INFO(c.why);
    REQUIRE(c.ok());
    CHECK(c.why.find("compass yaw offset") == std::string::npos);
    CHECK(std::abs(std::abs(yaw_difference_rad(c.map_from_cam.R, one.truth.R)) - bias) < deg_to_rad(0.3));
  }
  CHECK_FALSE(t3.yaw_offset);  // no gyro-grade rotation: nothing carried
}

TEST_CASE("localizer track: the measured offset is the lamps' yaw without the compass prior", "[localizer][track]") {
  // Over random poses under two lamps and random compass errors: the offset the track
  // takes from a refined two-lamp frame (its yaw prior taken out of the fit's normal
  // matrix) against an independent fit of the same frame without a yaw prior.
  const Camera camera = testing::test_camera();
  const LedMap map = track_test_map();
  const ReadoutMotion gyro = gyro_still_rotation(camera);
  LocalizerOptions o;
  o.use_tracking = false;
  LocalizerOptions no_prior = o;
  no_prior.refinement.use_yaw_prior = false;
  const Localizer loc(camera, map, o), loc_no_prior(camera, map, no_prior);
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int checked = 0;
  for (int k = 0; k < 12; ++k) {
    const Pose truth{testing::upward_camera_rotation(kPi * U(rng), deg_to_rad(6.0 + 4.0 * U(rng)), kPi * U(rng)),
                     {0.6 + 0.3 * U(rng), 0.2 * U(rng), 1.0 + 0.3 * U(rng)}};
    const TrackFrame f = render_track_frame(camera, map, truth, 100 + k);
    const double bias = deg_to_rad(5.0) * U(rng);
    const auto q = biased_attitude(map, truth, bias);
    LocalizerTrack track;
    const auto a = loc.localize(f.image.view(), 1'000'000'000, q, gyro, &track);
    const auto b = loc_no_prior.localize(f.image.view(), 1'000'000'000, q, gyro, nullptr);
    INFO("pose " << k << ": " << a.why << " | " << b.why);
    if (!a.ok() || !b.ok() || a.lamp_ids.size() != 2 || !a.refined || !b.refined) continue;
    REQUIRE(track.yaw_offset);
    // The first measurement's Kalman gain from the compass's N(0, sigma^2).
    const Eigen::Matrix3d R_sensor = map_from_enu(map.map_north_rad) * q.toRotationMatrix();
    const double v = b.covariance(5, 5);
    const double s2 = o.yaw_sigma_rad * o.yaw_sigma_rad;
    const double expected = s2 / (s2 + v) * yaw_difference_rad(b.map_from_cam.R, R_sensor);
    INFO("offset " << rad_to_deg(track.yaw_offset->offset_rad) << " deg, expected " << rad_to_deg(expected)
                   << " deg, true " << rad_to_deg(-bias) << " deg");
    // Exact for a Gaussian posterior; the fit is nonlinear (measured: < 1e-5 deg apart).
    CHECK(std::abs(track.yaw_offset->offset_rad - expected) < deg_to_rad(1e-3));
    CHECK(std::abs(track.yaw_offset->variance_rad2 - s2 * v / (s2 + v)) < 0.2 * v);
    CHECK(std::isfinite(track.yaw_offset->offset_rad));
    ++checked;
  }
  CHECK(checked >= 9);
}

TEST_CASE("localizer track: a two-lamp yaw far off the carried offset leaves it as predicted", "[localizer][track]") {
  // The innovation gate: the track holds an offset, and a two-lamp frame measures the
  // compass's true error; 8 deg from the held offset (an outlier at its 0.3 deg) the
  // offset stays, 0.2 deg from it the Kalman update takes it.
  const Camera camera = testing::test_camera();
  const LedMap map = track_test_map();
  const TrackFrame two = two_lamp_frame(camera, map);
  const double bias = deg_to_rad(4.0);  // the measured offset is -bias
  const std::int64_t t0 = 1'000'000'000, t1 = t0 + 33'333'333;
  LocalizerOptions o;
  o.use_tracking = false;
  const Localizer loc(camera, map, o);
  const auto q = biased_attitude(map, two.truth, bias);
  for (const double held_deg : {+4.0, -3.8}) {
    LocalizerTrack track;
    const double held = deg_to_rad(held_deg), variance = std::pow(deg_to_rad(0.3), 2.0);
    track.yaw_offset = LocalizerTrack::YawOffset{t0, held, variance};
    const auto r = loc.localize(two.image.view(), t1, q, gyro_still_rotation(camera), &track);
    INFO("held " << held_deg << " deg: " << r.why);
    REQUIRE(r.ok());
    REQUIRE(r.lamp_ids.size() == 2);
    REQUIRE(track.yaw_offset);
    if (held_deg > 0) {  // rejected: untouched
      CHECK(track.yaw_offset->offset_rad == held);
      CHECK(track.yaw_offset->timestamp_ns == t0);
    } else {  // taken: moved towards -bias, its variance below the prediction's
      CHECK(track.yaw_offset->timestamp_ns == t1);
      CHECK(track.yaw_offset->offset_rad < held);
      CHECK(track.yaw_offset->offset_rad > -bias - deg_to_rad(0.3));
      CHECK(track.yaw_offset->variance_rad2 < variance);
    }
  }
}

TEST_CASE("localizer track: a one-lamp frame after a two-lamp frame takes the carried tilt", "[localizer][track]") {
  // The angle sensor's gravity is off by 0.4 deg about the map's x axis (the same in both
  // frames): 2 m below its lamp that is 14 mm, of which the one-lamp frame's refinement
  // recovers part from its conic (measured: 5.3 mm left); the two-lamp frame's conics
  // measure the tilt (-0.31 deg), and the track carries it (measured: 2.2 mm).
  const Camera camera = testing::test_camera();
  const LedMap map = track_test_map();
  const TrackFrame two = two_lamp_frame(camera, map);
  const TrackFrame one = one_lamp_frame(camera, map);
  const Eigen::Vector3d tilt_map(deg_to_rad(0.4), 0.0, 0.0);
  const auto sensor = [&](const Pose& truth) {
    return Eigen::Quaterniond(enu_from_map(map.map_north_rad) *
                              Eigen::AngleAxisd(tilt_map.norm(), tilt_map.normalized()).toRotationMatrix() * truth.R);
  };
  const std::int64_t t0 = 1'000'000'000, t1 = t0 + 33'333'333;
  const ReadoutMotion gyro = gyro_still_rotation(camera);
  LocalizerOptions o;
  o.use_tracking = false;
  LocalizerOptions no_carry = o;
  no_carry.carry_tilt_offset = false;
  const Localizer loc(camera, map, o), loc_no_carry(camera, map, no_carry);
  const auto run = [&](const Localizer& l, LocalizerTrack& track) {
    const auto a = l.localize(two.image.view(), t0, sensor(two.truth), gyro, &track);
    INFO(a.why);
    REQUIRE(a.ok());
    REQUIRE(a.lamp_ids.size() == 2);
    REQUIRE(a.refined);
    return l.localize(one.image.view(), t1, sensor(one.truth), gyro, &track);
  };
  LocalizerTrack track, track_no_carry;
  const auto b = run(loc, track);
  const auto c = run(loc_no_carry, track_no_carry);
  INFO(b.why << " | " << c.why);
  REQUIRE(b.ok());
  REQUIRE(c.ok());
  REQUIRE(b.method == LocalizationMethod::kOneLampCompass);
  CHECK(b.why.find("tilt offset") != std::string::npos);
  CHECK(c.why.find("tilt offset") == std::string::npos);
  CHECK_FALSE(track_no_carry.tilt_offset);
  // The offset the track holds: the sensor's error undone (Exp(o) R_sensor = R_true).
  REQUIRE(track.tilt_offset);
  INFO("offset " << rad_to_deg(track.tilt_offset->offset_rad.x()) << ", "
                 << rad_to_deg(track.tilt_offset->offset_rad.y()) << " deg");
  CHECK((track.tilt_offset->offset_rad + tilt_map.head<2>()).norm() < deg_to_rad(0.15));
  CHECK(std::sqrt(track.tilt_offset->covariance_rad2.trace()) < o.gravity_sigma_rad);
  const double e_carry = (b.map_from_cam.t - one.truth.t).head<2>().norm();
  const double e_sensor = (c.map_from_cam.t - one.truth.t).head<2>().norm();
  INFO("horizontal error " << 1e3 * e_carry << " mm carried, " << 1e3 * e_sensor << " mm with the sensor's tilt");
  CHECK(e_sensor > 0.004);
  CHECK(e_carry < 0.5 * e_sensor);
}

TEST_CASE("replay: blocks warmed on the previous block's frames, the same with 1 and 2 threads", "[replay][track]") {
  const fs::path dir = fs::temp_directory_path() / "vlcloc_test_localizer_track_walk";
  fs::remove_all(dir);
  simulate_dataset(simulation_preset("walk-turn"), dir.string(), 5, 20);
  const Dataset ds = read_dataset(dir.string());
  ReplayOptions o;
  o.localizer.full_search_every = 5;
  o.block_frames = 10;
  o.warm_up_frames = 2;
  o.keep_decodes = true;  // to see which frames were full searches
  o.threads = 1;
  const ReplayResult r1 = replay_dataset(ds, o);
  o.threads = 2;
  const ReplayResult r2 = replay_dataset(ds, o);
  o.warm_up_frames = 0;
  const ReplayResult cold = replay_dataset(ds, o);
  REQUIRE(r1.frames.size() == 20);
  CHECK(r1.summary.threads == 1);
  CHECK(r2.summary.threads == 2);
  for (std::size_t i = 0; i < r1.frames.size(); ++i) {
    const auto &a = r1.frames[i].result, &b = r2.frames[i].result;
    CHECK(a.ok() == b.ok());
    if (a.ok() && b.ok()) {
      CHECK(a.map_from_cam.t == b.map_from_cam.t);
      CHECK(a.map_from_cam.R == b.map_from_cam.R);
    }
  }
  // Inside a block: a full search at its first frame and every full_search_every frames
  // (in between the decoder tracks, or searches the frame when it lost a lamp).
  for (std::size_t i = 0; i < r1.frames.size(); i += 5) {
    INFO("frame " << i);
    CHECK_FALSE(r1.frames[i].result.decode.used_tracking);
  }
  // The second block's first frame: with the warm-up its velocity comes from the track
  // (the lamps seen in the frame before); without, it is a new track's.
  const auto& warm = r1.frames[10].result;
  const auto& fresh = cold.frames[10].result;
  INFO(warm.why << " | " << fresh.why);
  REQUIRE(warm.ok());
  REQUIRE(fresh.ok());
  CHECK(warm.why.find("new track") == std::string::npos);
  CHECK(fresh.why.find("new track") != std::string::npos);
  CHECK_FALSE(warm.decode.used_tracking);  // a full search, as a stream's would be there
}

TEST_CASE("replay: block_frames 0 replays the dataset as one track", "[replay][track]") {
  const fs::path dir = fs::temp_directory_path() / "vlcloc_test_localizer_track_stream";
  fs::remove_all(dir);
  simulate_dataset(simulation_preset("walk-turn"), dir.string(), 6, 12);
  const Dataset ds = read_dataset(dir.string());
  ReplayOptions o;
  o.threads = 2;
  o.block_frames = 0;
  const ReplayResult whole = replay_dataset(ds, o);
  o.block_frames = 12;  // one block of all 12 frames
  const ReplayResult one_block = replay_dataset(ds, o);
  o.block_frames = 6;
  const ReplayResult two_blocks = replay_dataset(ds, o);
  REQUIRE(whole.frames.size() == 12);
  CHECK(whole.summary.threads == 1);  // one block: one worker
  CHECK(two_blocks.summary.threads == 2);
  std::size_t with_history = 0;
  for (std::size_t i = 0; i < whole.frames.size(); ++i) {
    const auto &a = whole.frames[i].result, &b = one_block.frames[i].result;
    CHECK(a.ok() == b.ok());
    if (a.ok() && b.ok()) CHECK(a.map_from_cam.t == b.map_from_cam.t);
    // Two localized frames before: the track's velocity, never a new track's.
    if (i >= 2 && whole.frames[i - 1].result.ok() && whole.frames[i - 2].result.ok()) {
      ++with_history;
      INFO("frame " << i << ": " << a.why);
      CHECK(a.why.find("new track") == std::string::npos);
    }
  }
  CHECK(with_history >= 6);
  CHECK(two_blocks.frames[6].result.timestamp_ns == ds.frames[6].timestamp_ns);
}
