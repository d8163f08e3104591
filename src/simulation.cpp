// Scenes, presets, the scene YAML reader and the dataset writer of the simulator
// (include/vlcloc/simulator.hpp, docs/simulator.md).
#include <vlcloc/attitude.hpp>
#include <vlcloc/dataset.hpp>
#include <vlcloc/simulator.hpp>

#include "splitmix64.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;

namespace vlcloc {
namespace {

using detail::splitmix64;

// Camera looking up (optical axis = map +z when untilted): image x along map
// (cos yaw, sin yaw), then tilted by |tilt| about the horizontal axis tilt / |tilt|.
Eigen::Matrix3d upward_rotation(double yaw, const Eigen::Vector2d& tilt) {
  const double a = tilt.norm();
  const Eigen::Matrix3d Rz = rot_z(yaw);
  if (!(a > 0.0)) return Rz;
  const Eigen::Vector3d axis(tilt.x() / a, tilt.y() / a, 0.0);
  return Eigen::AngleAxisd(a, axis).toRotationMatrix() * Rz;
}

Pose upward_pose(const Eigen::Vector3d& position, double yaw_deg, double tilt_deg, double tilt_axis_deg) {
  const double t = deg_to_rad(tilt_deg), ax = deg_to_rad(tilt_axis_deg);
  return Pose{upward_rotation(deg_to_rad(yaw_deg), t * Eigen::Vector2d(std::cos(ax), std::sin(ax))), position};
}

// A rows x cols grid of lamps centred on the origin. Lamp k (row-major) gets
// frequency f_min * ratio^perm(k) and a duty cycle from a second permutation, so
// that neighbours in the grid differ in both and every (f, duty) pair is distinct.
LedMap lamp_grid(int rows, int cols, double spacing, double z, double radius, double f_min, double ratio,
                 double north_rad) {
  LedMap m;
  m.map_north_rad = north_rad;
  const int n = rows * cols;
  auto coprime = [n](int c) {
    while (std::gcd(c, n) != 1) ++c;
    return c;
  };
  const int pf = coprime(5), pd = coprime(7);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int k = r * cols + c;
      Lamp l;
      char id[16];
      std::snprintf(id, sizeof id, "L%02d", k + 1);
      l.id = id;
      l.position = Eigen::Vector3d((c - 0.5 * (cols - 1)) * spacing, (r - 0.5 * (rows - 1)) * spacing, z);
      l.radius = radius;
      l.frequency_hz = f_min * std::pow(ratio, (k * pf) % n);
      l.duty_cycle = n > 1 ? 0.25 + 0.5 * ((k * pd) % n) / (n - 1.0) : 0.5;
      m.lamps.push_back(l);
    }
  return m;
}

Camera phone_camera() {
  Camera cam;
  cam.width = 1920;
  cam.height = 1080;
  cam.K << 1400.0, 0.0, 959.5, 0.0, 1400.0, 539.5, 0.0, 0.0, 1.0;
  cam.line_time_s = 1.0 / (30.0 * 1125.0);  // 1080 lines + blanking at 30 fps
  cam.exposure_s = 60e-6;
  cam.distortion << 0.06, -0.12, 0.0, 0.0, 0.04, 0, 0, 0;  // a mild phone lens
  return cam;
}

SimulationScene grid_walk() {
  SimulationScene s;
  s.name = "grid-walk";
  s.camera = phone_camera();
  s.leds = lamp_grid(3, 4, 1.2, 3.0, 0.05, 1500.0, 1.09, deg_to_rad(30.0));  // 10 cm downlights
  s.render.ambient = 0.05;
  s.render.lamp_brightness = 0.85;
  s.render.blur_sigma_px = 0.7;
  s.render.read_noise = 0.003;
  s.render.full_well_electrons = 8000.0;
  s.trajectory.kind = Trajectory::Kind::kWalk;
  // A loop under the grid; the camera 1.0-2.7 m below the lamps.
  // Between the lamp rows mostly, dipping to 1.0 m below lamp L04 and rising to
  // 2.7 m below at the far side.
  s.trajectory.waypoints = {{-1.8, -0.6, 1.0}, {0.6, -0.6, 1.2}, {1.8, -1.2, 2.0}, {1.2, 0.6, 0.3}, {-1.2, 0.6, 0.8}};
  s.trajectory.speed_mps = 0.8;
  s.trajectory.max_tilt_rad = deg_to_rad(25.0);
  s.frame_rate_hz = 30.0;
  s.frames = 150;
  return s;
}

// ---- The real-optics family (docs/simulator.md "Real optics") ----------------------
// A 33 MP phone main camera: 7712x4352, ~66 deg horizontal field of view, the full
// frame read out in ~30 ms (7 us per row), a 1/20000 s exposure.
Camera phone33_camera() {
  Camera cam;
  cam.width = 7712;
  cam.height = 4352;
  cam.K << 5900.0, 0.0, 3855.5, 0.0, 5900.0, 2175.5, 0.0, 0.0, 1.0;
  cam.line_time_s = 7.0e-6;
  cam.exposure_s = 50e-6;
  cam.distortion << 0.04, -0.08, 0.0, 0.0, 0.02, 0, 0, 0;
  return cam;
}

// An 8 MP camera module (IMX219 class): 3264x2448, ~64 deg field of view, 19 us per
// row (2448 rows + blanking at 20 fps), a 40 us exposure (about 2 lines).
Camera module8_camera() {
  Camera cam;
  cam.width = 3264;
  cam.height = 2448;
  cam.K << 2600.0, 0.0, 1631.5, 0.0, 2600.0, 1223.5, 0.0, 0.0, 1.0;
  cam.line_time_s = 19e-6;
  cam.exposure_s = 40e-6;
  cam.distortion << -0.08, 0.03, 0.0, 0.0, 0.0, 0, 0, 0;
  return cam;
}

// 2 x 3 lamps at `spacing` around the origin at height z, with the given codes.
LedMap lamp_rows(double spacing, double z, double radius, const std::vector<std::pair<double, double>>& codes) {
  LedMap m;
  m.map_north_rad = deg_to_rad(15.0);
  for (std::size_t k = 0; k < codes.size(); ++k) {
    Lamp l;
    l.id = std::string(k + 1 < 10 ? "R0" : "R") + std::to_string(k + 1);
    const double c = static_cast<double>(k % 3) - 1.0, r = static_cast<double>(k / 3) - 0.5;
    l.position = Eigen::Vector3d(c * spacing, r * spacing, z);
    l.radius = radius;
    l.frequency_hz = codes[k].first;
    l.duty_cycle = codes[k].second;
    m.lamps.push_back(l);
  }
  return m;
}

// Held poses looking up under the lamps: {x, y, depth below the lamps, yaw, tilt,
// tilt axis} with x, y in units of the lamp spacing.
void add_poses(SimulationScene& s, double spacing, double z, const std::vector<std::array<double, 6>>& P) {
  s.trajectory = Trajectory{};
  s.trajectory.kind = Trajectory::Kind::kStatic;
  for (const auto& p : P)
    s.trajectory.poses.push_back(upward_pose({p[0] * spacing, p[1] * spacing, z - p[2]}, p[3], p[4], p[5]));
  s.frame_rate_hz = 2.0;
  s.frames = 0;
  s.write_imu = true;
}

// Bare LEDs behind a small lens on a 33 MP phone: a 5 mm radius emitter, 20-27 px
// at 1.1-1.5 m, saturated (12x full scale when on), a glare halo reaching 2-4 core
// radii; 2.0-3.1 kHz (48-71 lines per period, more than the core's diameter).
SimulationScene bare_led_scene(const std::string& name) {
  SimulationScene s;
  s.name = name;
  s.camera = phone33_camera();
  const double z = 2.8, spacing = 0.45;
  s.leds = lamp_rows(spacing, z, 0.005, {{2000.0, 0.5}, {2180.0, 0.3}, {2380.0, 0.7}, {2600.0, 0.4}, {2830.0, 0.6}, {3090.0, 0.35}});
  s.render.ambient = 0.03;
  s.render.lamp_brightness = 12.0;
  s.render.blur_sigma_px = 1.5;
  s.render.isp_blur_sigma_px = 0.8;
  s.render.read_noise = 0.004;
  s.render.full_well_electrons = 6000.0;
  s.render.glare.halo_fraction = 0.3;
  s.render.glare.halo_width_px = 35.0;
  s.render.glare.halo_beta = 1.8;
  add_poses(s, spacing, z,
            {{{0.0, 0.0, 1.3, 0, 0, 0}}, {{0.2, 0.1, 1.1, 20, 6, 90}}, {{-0.2, -0.1, 1.5, -10, 8, 0}},
             {{0.1, 0.2, 1.2, 180, 5, 45}}, {{0.0, -0.2, 1.4, 90, 7, 200}}, {{-0.1, 0.1, 1.25, 10, 4, 300}}});
  return s;
}

// Reflector downlights on an 8 MP module: 7 cm radius, ~70 px at 2.6 m, a bright
// diffuser centre, a darker cone, a reflector ring, uneven by +-15%: ~4x brightness
// range inside a lamp; 1.5-4.4 kHz (35-12 lines per period).
SimulationScene reflector_scene(const std::string& name) {
  SimulationScene s;
  s.name = name;
  s.camera = module8_camera();
  const double z = 3.0, spacing = 1.1;
  s.leds = lamp_rows(spacing, z, 0.07, {{1500.0, 0.5}, {1850.0, 0.3}, {2300.0, 0.7}, {2850.0, 0.4}, {3550.0, 0.6}, {4400.0, 0.35}});
  s.render.ambient = 0.04;
  s.render.lamp_brightness = 0.45;
  s.render.blur_sigma_px = 1.0;
  s.render.isp_blur_sigma_px = 0.6;
  s.render.read_noise = 0.004;
  s.render.full_well_electrons = 8000.0;
  s.render.radiance.centre_gain = 1.2;
  s.render.radiance.centre_width = 0.3;
  s.render.radiance.ring_gain = 0.8;
  s.render.radiance.ring_radius = 0.85;
  s.render.radiance.ring_width = 0.05;
  s.render.radiance.edge_level = 0.7;
  s.render.radiance.unevenness = 0.15;
  add_poses(s, spacing, z,
            {{{0.0, 0.0, 2.6, 0, 0, 0}}, {{0.1, 0.1, 2.4, 15, 6, 90}}, {{-0.1, -0.05, 2.8, -20, 8, 0}},
             {{0.05, 0.1, 2.2, 170, 5, 45}}, {{0.0, -0.1, 2.5, 95, 7, 200}}, {{-0.1, 0.05, 2.7, 5, 4, 300}}});
  return s;
}

// What a phone or a module stores: 8-bit colour JPEG, strong compression, the sRGB-
// like tone curve, vignetting, a cool-white lamp and a warmer ceiling.
void camera_output(SimulationScene& s, int quality, double vignetting_loss) {
  s.render.bit_depth = 8;
  s.render.channels = 3;
  s.render.response.gamma = 2.2;
  s.render.response.vignetting_loss = vignetting_loss;
  s.render.response.lamp_colour_bgr = Eigen::Vector3d(1.0, 0.97, 0.9);
  s.render.response.ambient_colour_bgr = Eigen::Vector3d(0.85, 0.95, 1.0);
  s.image_format = SimulationScene::ImageFormat::kJpeg;
  s.jpeg_quality = quality;
}

SimulationScene real_optics_preset(const std::string& name) {
  if (name == "real-optics-wide-bands") {
    // Low frequencies at a module's long line time: periods 25-60 lines, dark runs
    // 13-26 lines (after the 2-line exposure), 2.4-7 periods across 71-92 px lamps.
    SimulationScene s;
    s.name = name;
    s.camera = module8_camera();
    const double z = 2.8, spacing = 1.0;
    s.leds = lamp_rows(spacing, z, 0.06, {{880.0, 0.55}, {1050.0, 0.45}, {1250.0, 0.6}, {1480.0, 0.4}, {1760.0, 0.5}, {2100.0, 0.35}});
    s.render.ambient = 0.04;
    s.render.lamp_brightness = 0.85;
    s.render.blur_sigma_px = 1.0;
    s.render.isp_blur_sigma_px = 0.6;
    s.render.read_noise = 0.004;
    s.render.full_well_electrons = 8000.0;
    add_poses(s, spacing, z,
              {{{0.0, 0.0, 2.0, 0, 0, 0}}, {{0.1, 0.1, 1.8, 15, 6, 90}}, {{-0.1, -0.05, 2.2, -20, 8, 0}},
               {{0.05, 0.1, 1.7, 170, 5, 45}}, {{0.0, -0.1, 1.9, 95, 7, 200}}, {{-0.1, 0.05, 2.1, 5, 4, 300}}});
    return s;
  }
  if (name == "real-optics-bare-led") return bare_led_scene(name);
  if (name == "real-optics-reflector") return reflector_scene(name);
  if (name == "real-optics-phone") {
    // The bare LEDs as a phone stores them, held lower and tilted so that lamps are
    // cut by the border in some frames.
    SimulationScene s = bare_led_scene(name);
    camera_output(s, 70, 0.5);
    s.render.ambient = 0.02;
    add_poses(s, 0.45, 2.8,
              {{{0.0, 0.0, 1.3, 0, 0, 0}}, {{0.9, 0.3, 1.1, 20, 12, 0}}, {{-0.6, -0.2, 1.2, -10, 14, 180}},
               {{0.1, 0.5, 1.2, 180, 10, 90}}, {{0.0, -0.3, 1.4, 90, 7, 200}}, {{-0.8, 0.1, 1.0, 10, 9, 300}}});
    return s;
  }
  if (name == "real-optics-module") {
    // The reflector downlights as an 8 MP module stores them.
    SimulationScene s = reflector_scene(name);
    camera_output(s, 65, 0.4);
    s.render.ambient = 0.02;
    add_poses(s, 1.1, 3.0,
              {{{0.0, 0.0, 2.6, 0, 0, 0}}, {{0.7, 0.2, 2.2, 15, 12, 0}}, {{-0.6, -0.1, 2.4, -20, 14, 180}},
               {{0.05, 0.4, 2.3, 170, 10, 90}}, {{0.0, -0.3, 2.5, 95, 7, 200}}, {{-0.7, 0.05, 2.0, 5, 9, 300}}});
    return s;
  }
  throw std::invalid_argument("unknown preset '" + name + "' (vlcloc_simulate --list-presets)");
}

// The motion a walk's turning, a hand's shake and a robot's vibration add
// (Trajectory): yaw and tilt offsets and a vertical offset, smooth in time.
Pose walk_motion(const Trajectory& tr, double t_s, double yaw, Eigen::Vector2d tilt, Eigen::Vector3d p) {
  if (tr.turn_rate_rad_s != 0.0) {
    // Two sinusoids, peak rates 0.7 and 0.3 x turn_rate: |rate| spreads from 0 to turn_rate.
    const double w1 = 2.0 * kPi / tr.turn_period_s, w2 = w1 / 0.37;
    yaw += 0.7 * tr.turn_rate_rad_s / w1 * std::sin(w1 * t_s) + 0.3 * tr.turn_rate_rad_s / w2 * std::sin(w2 * t_s + 1.0);
  }
  if (tr.shake_rad != 0.0) {
    const double w = 2.0 * kPi * tr.shake_frequency_hz;
    const double a = tr.shake_rad;
    tilt += Eigen::Vector2d(a * std::sin(w * t_s) + 0.5 * a * std::sin(1.7 * w * t_s + 0.4),
                            a * std::sin(w * t_s + 1.3) + 0.5 * a * std::sin(1.7 * w * t_s + 2.1));
    yaw += 0.5 * a * std::sin(1.3 * w * t_s + 0.7);
  }
  if (tr.vibration_rad != 0.0 || tr.vibration_m != 0.0) {
    const double w = 2.0 * kPi * tr.vibration_frequency_hz;
    tilt += tr.vibration_rad * Eigen::Vector2d(std::sin(w * t_s), std::sin(1.13 * w * t_s + 0.9));
    p.z() += tr.vibration_m * std::sin(0.87 * w * t_s + 0.3);
  }
  return Pose{upward_rotation(yaw, tilt), p};
}

// A walk under the grid-walk lamps with motion during the readout, an angle sensor
// at 200 Hz whose error changes smoothly (bias_step_s) with a gyro-grade relative
// rotation (white part ~0.01 deg in yaw).
SimulationScene moving_walk(const std::string& name) {
  SimulationScene s = grid_walk();
  s.name = name;
  s.motion_during_readout = true;
  s.imu_rate_hz = 200.0;
  s.attitude_noise.bias_step_s = 1.0;
  s.attitude_noise.white_fraction = 1e-5;
  s.frames = 150;
  return s;
}

}  // namespace

Pose trajectory_pose(const Trajectory& tr, double frame_rate_hz, double t_s) {
  if (tr.kind == Trajectory::Kind::kStatic) {
    if (tr.poses.empty()) throw std::invalid_argument("trajectory: no poses");
    const long frame = std::lround(std::max(0.0, t_s * frame_rate_hz));
    const long idx = frame / std::max(1, tr.frames_per_pose);
    return tr.poses[static_cast<std::size_t>(std::min<long>(idx, static_cast<long>(tr.poses.size()) - 1))];
  }
  const auto& w = tr.waypoints;
  if (w.size() < 2) throw std::invalid_argument("trajectory: a walk needs >= 2 waypoints");
  // Closed polyline, parameterised by arc length.
  std::vector<double> cum{0.0};
  for (std::size_t i = 0; i < w.size(); ++i) cum.push_back(cum.back() + (w[(i + 1) % w.size()] - w[i]).norm());
  const double L = cum.back();
  if (!(L > 0.0)) throw std::invalid_argument("trajectory: waypoints coincide");
  const auto at = [&](double s) {
    s = std::fmod(s, L);
    if (s < 0.0) s += L;
    std::size_t i = std::upper_bound(cum.begin(), cum.end(), s) - cum.begin() - 1;
    i = std::min(i, w.size() - 1);
    const double seg = cum[i + 1] - cum[i];
    const double f = seg > 0.0 ? (s - cum[i]) / seg : 0.0;
    return Eigen::Vector3d(w[i] + f * (w[(i + 1) % w.size()] - w[i]));
  };
  const double s = tr.speed_mps * t_s;
  Eigen::Vector3d p = at(s);
  // Heading from a chord of +-0.3 m: smooth through the corners.
  const Eigen::Vector3d d = at(s + 0.3) - at(s - 0.3);
  const double heading = std::atan2(d.y(), d.x());
  const double omega = 2.0 * kPi / tr.sway_period_s;
  p.z() += 0.02 * std::sin(2.0 * omega * t_s);
  const double m = tr.max_tilt_rad;
  // Each component <= 0.7 m, so |tilt| <= 0.99 m.
  const Eigen::Vector2d tilt(m * (0.45 * std::sin(omega * t_s + 0.3) + 0.25 * std::sin(0.17 * omega * t_s + 1.0)),
                             m * (0.45 * std::sin(0.5 * omega * t_s + 2.0) + 0.25 * std::sin(0.23 * omega * t_s)));
  // Image y (device top) points along the heading: yaw = heading - 90 deg, plus a wobble.
  const double yaw = heading - 0.5 * kPi + 0.08 * std::sin(0.5 * omega * t_s);
  if (tr.turn_rate_rad_s == 0.0 && tr.shake_rad == 0.0 && tr.vibration_rad == 0.0 && tr.vibration_m == 0.0)
    return Pose{upward_rotation(yaw, tilt), p};
  return walk_motion(tr, t_s, yaw, tilt, p);
}

int scene_frame_count(const SimulationScene& s) {
  if (s.frames > 0) return s.frames;
  if (s.trajectory.kind == Trajectory::Kind::kStatic)
    return static_cast<int>(s.trajectory.poses.size()) * std::max(1, s.trajectory.frames_per_pose);
  return 150;
}

std::vector<std::string> simulation_preset_names() {
  return {"two-lamps-static", "grid-walk", "hard", "one-lamp", "no-imu", "real-optics-wide-bands", "real-optics-bare-led",
          "real-optics-reflector", "real-optics-phone", "real-optics-module", "walk-turn", "hand-shake", "robot-vibration"};
}

std::string simulation_preset_description(const std::string& name) {
  if (name == "two-lamps-static") return "2 lamps, 12 held poses below them, 1920x1080";
  if (name == "grid-walk") return "the default: a 3x4 grid, a 5 s walk at 0.8 m/s, 150 frames, 1920x1080";
  if (name == "hard") return "grid-walk with a barrel lens, blur, noise, saturation and distractors, 120 frames";
  if (name == "one-lamp") return "1 lamp, 8 held poses";
  if (name == "no-imu") return "grid-walk without imu.csv, 90 frames";
  if (name == "real-optics-wide-bands")
    return "8 MP module (19 us/line), 0.9-2.1 kHz: 25-60-line periods, 13-26-line dark bands; 6 poses";
  if (name == "real-optics-bare-led")
    return "33 MP phone (7 us/line), bare LEDs: 20-27 px saturated core, striped glare halo to 2-4x; 6 poses";
  if (name == "real-optics-reflector")
    return "8 MP module, 70 px reflector downlights: bright centre, ring, ~4x uneven; 1.5-4.4 kHz; 6 poses";
  if (name == "real-optics-phone")
    return "real-optics-bare-led as a phone stores it: colour JPEG q70, tone curve, vignetting, border cuts";
  if (name == "real-optics-module")
    return "real-optics-reflector as a module stores it: colour JPEG q65, tone curve, vignetting, border cuts";
  if (name == "walk-turn") return "grid-walk at 1 m/s turning (rotation rate median ~80 deg/s), lines drawn from their own pose, imu 200 Hz";
  if (name == "hand-shake") return "grid-walk at 0.5 m/s with a hand's tremor (1 deg at 4 Hz), lines from their own pose, imu 200 Hz";
  if (name == "robot-vibration")
    return "a robot at 1.5 m/s looking up, 0.1 deg / 0.5 mm vibration at 25 Hz, lines from their own pose, imu 400 Hz";
  throw std::invalid_argument("unknown preset '" + name + "' (vlcloc_simulate --list-presets)");
}

SimulationScene simulation_preset(const std::string& name) {
  if (name == "grid-walk") return grid_walk();
  if (name == "walk-turn") {
    // Walking at 1 m/s and turning: |yaw rate| from 0 to ~150 deg/s, median ~70 deg/s
    // (with the walk's tilt sway: ~80 deg/s of total rotation rate).
    SimulationScene s = moving_walk(name);
    s.trajectory.speed_mps = 1.0;
    s.trajectory.turn_rate_rad_s = deg_to_rad(120.0);
    s.trajectory.turn_period_s = 2.5;
    return s;
  }
  if (name == "hand-shake") {
    // A slow walk (0.5 m/s) with a hand's tremor: 1 deg at 4 Hz and 0.5 deg at 6.8 Hz.
    SimulationScene s = moving_walk(name);
    s.trajectory.speed_mps = 0.5;
    s.trajectory.shake_rad = deg_to_rad(1.0);
    s.trajectory.shake_frequency_hz = 4.0;
    return s;
  }
  if (name == "robot-vibration") {
    // A robot at 1.5 m/s, camera looking straight up (no sway), turning at its corners,
    // vibrating 0.1 deg and 0.5 mm at 25 Hz; its angle sensor at 400 Hz.
    SimulationScene s = moving_walk(name);
    s.trajectory.speed_mps = 1.5;
    s.trajectory.max_tilt_rad = deg_to_rad(1.0);
    s.trajectory.turn_rate_rad_s = deg_to_rad(40.0);
    s.trajectory.turn_period_s = 4.0;
    s.trajectory.vibration_rad = deg_to_rad(0.1);
    s.trajectory.vibration_m = 0.0005;
    s.trajectory.vibration_frequency_hz = 25.0;
    s.imu_rate_hz = 400.0;
    return s;
  }
  if (name == "no-imu") {
    SimulationScene s = grid_walk();
    s.name = name;
    s.write_imu = false;
    s.frames = 90;
    return s;
  }
  if (name == "two-lamps-static" || name == "one-lamp") {
    SimulationScene s;
    s.name = name;
    s.camera = phone_camera();
    s.render.ambient = 0.04;
    s.render.lamp_brightness = 0.85;
    s.render.blur_sigma_px = 0.5;
    s.render.read_noise = 0.002;
    s.render.full_well_electrons = 10000.0;
    s.frame_rate_hz = 2.0;  // one frame per held pose
    s.trajectory.kind = Trajectory::Kind::kStatic;
    if (name == "two-lamps-static") {
      s.leds.map_north_rad = deg_to_rad(30.0);
      s.leds.lamps = {Lamp{"L01", {0.0, 0.0, 3.0}, 0.075, 1800.0, 0.35},
                      Lamp{"L02", {1.2, 0.0, 3.0}, 0.075, 2600.0, 0.6}};
      // Poses under the pair, both lamps in view: 1.2-2.4 m below, tilt <= 20 deg.
      const double P[][6] = {{0.6, 0.0, 1.0, 0, 0, 0},     {0.6, 0.1, 1.4, 20, 8, 90},
                             {0.5, -0.1, 0.8, -15, 12, 0}, {0.7, 0.2, 1.6, 170, 8, 45},
                             {0.6, 0.0, 1.2, 95, 5, 180},  {0.4, 0.05, 0.6, 10, 10, 200},
                             {0.8, -0.05, 1.1, -20, 10, 270}, {0.6, 0.1, 1.4, 10, 5, 120},
                             {0.55, -0.25, 1.3, 200, 6, 300}, {0.65, 0.0, 1.7, 5, 6, 30},
                             {0.6, 0.15, 0.9, -20, 9, 60}, {0.6, 0.0, 1.0, 160, 10, 330}};
      for (const auto& p : P) s.trajectory.poses.push_back(upward_pose({p[0], p[1], p[2]}, p[3], p[4], p[5]));
    } else {
      s.leds.map_north_rad = deg_to_rad(-20.0);
      s.leds.lamps = {Lamp{"L01", {0.0, 0.0, 2.8}, 0.06, 2200.0, 0.4}};
      const double P[][6] = {{0.0, 0.0, 1.0, 0, 0, 0},     {0.2, 0.1, 1.2, 30, 10, 90},
                             {-0.3, 0.2, 0.8, -20, 15, 10}, {0.1, -0.3, 1.5, 120, 20, 200},
                             {0.0, 0.4, 0.5, 200, 8, 270}, {-0.2, -0.2, 1.7, 75, 25, 135},
                             {0.35, 0.0, 1.1, -60, 12, 320}, {0.0, 0.0, 1.3, 160, 5, 45}};
      for (const auto& p : P) s.trajectory.poses.push_back(upward_pose({p[0], p[1], p[2]}, p[3], p[4], p[5]));
    }
    return s;
  }
  if (name == "hard") {
    SimulationScene s = grid_walk();
    s.name = name;
    s.leds = lamp_grid(3, 4, 1.2, 3.2, 0.05, 1200.0, 1.08, deg_to_rad(75.0));
    s.camera.distortion << -0.26, 0.08, 0.0008, -0.0006, -0.01, 0, 0, 0;  // a wide, barrel lens
    s.camera.exposure_s = 90e-6;
    s.render.ambient = 0.08;
    s.render.lamp_brightness = 1.15;  // lamps saturate when on
    s.render.blur_sigma_px = 1.6;
    s.render.read_noise = 0.01;
    s.render.full_well_electrons = 2500.0;
    s.render.gain = 1.3;
    using K = Distractor::Kind;
    // A skylight, two steady lamps between the modulated ones, and reflections of
    // lamps on glossy ceiling fittings next to them (same stripes, dimmer, blurred).
    s.render.distractors = {
        {K::kWindow, {0.0, 1.9, 3.2}, 0.0, {1.4, 0.5}, 0.0, 1.0, 0, 0.0},
        {K::kUnmodulatedLamp, {0.0, -0.6, 3.2}, 0.05, {0, 0}, 0.0, 0.9, 0, 0.0},
        {K::kUnmodulatedLamp, {-1.2, 0.6, 3.2}, 0.07, {0, 0}, 0.0, 0.7, 0, 0.0},
        {K::kReflection, {-1.8 + 0.22, -1.2 + 0.1, 3.2}, 0.06, {0, 0}, 0.0, 0.35, 0, 2.0},
        {K::kReflection, {0.6 - 0.2, 0.0 + 0.18, 3.2}, 0.07, {0, 0}, 0.0, 0.3, 6, 2.5},
        {K::kReflection, {1.8, 1.2 - 0.25, 3.2}, 0.05, {0, 0}, 0.0, 0.4, 11, 1.5},
    };
    // Lower and more tilted, so lamps are cut by the border in many frames.
    s.trajectory.waypoints = {{-1.9, -1.0, 0.9}, {1.9, -0.9, 1.4}, {1.9, 1.1, 0.6}, {-1.9, 1.0, 1.2}};
    s.trajectory.max_tilt_rad = deg_to_rad(30.0);
    s.trajectory.speed_mps = 1.0;
    s.attitude_noise.gravity_sigma_rad = deg_to_rad(0.5);
    s.attitude_noise.yaw_sigma_rad = deg_to_rad(6.0);
    s.frames = 120;
    return s;
  }
  if (name.rfind("real-optics-", 0) == 0) return real_optics_preset(name);
  throw std::invalid_argument("unknown preset '" + name + "' (vlcloc_simulate --list-presets)");
}

// ---- Scene YAML ---------------------------------------------------------------------
namespace {

struct Yaml {
  std::string file;

  [[noreturn]] void fail(const YAML::Node& n, const std::string& field, const std::string& msg) const {
    const int line = n.IsDefined() && n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
    throw DatasetError(file, line, field, msg);
  }
  template <typename T>
  T as(const YAML::Node& n, const std::string& field) const {
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      fail(n, field, "wrong type");
    }
  }
  double number(const YAML::Node& parent, const std::string& key, const std::string& path, double def) const {
    const YAML::Node n = parent[key];
    if (!n) return def;
    const double v = as<double>(n, path + key);
    if (!std::isfinite(v)) fail(n, path + key, "must be finite");
    return v;
  }
  double required(const YAML::Node& parent, const std::string& key, const std::string& path) const {
    if (!parent[key]) fail(parent, path + key, "missing");
    return number(parent, key, path, 0.0);
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vec(const YAML::Node& n, const std::string& field) const {
    if (!n.IsSequence() || n.size() != N) fail(n, field, "must be a sequence of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) {
      v[i] = as<double>(n[i], field);
      if (!std::isfinite(v[i])) fail(n, field, "must be finite");
    }
    return v;
  }
};

void parse_camera(const Yaml& y, const YAML::Node& n, Camera& cam) {
  const std::string p = "camera.";
  if (n["image_width"]) cam.width = y.as<int>(n["image_width"], p + "image_width");
  if (n["image_height"]) cam.height = y.as<int>(n["image_height"], p + "image_height");
  if (n["camera_matrix"]) {
    const YAML::Node m = n["camera_matrix"];
    if (!m.IsSequence() || m.size() != 9) y.fail(m, p + "camera_matrix", "must be 9 numbers, row-major");
    for (int i = 0; i < 9; ++i) cam.K(i / 3, i % 3) = y.as<double>(m[i], p + "camera_matrix");
  }
  for (const char* k : {"fx", "fy", "cx", "cy"})
    if (n[k]) {
      const double v = y.number(n, k, p, 0.0);
      const std::string key = k;
      if (key == "fx") cam.K(0, 0) = v;
      if (key == "fy") cam.K(1, 1) = v;
      if (key == "cx") cam.K(0, 2) = v;
      if (key == "cy") cam.K(1, 2) = v;
    }
  if (n["distortion_coefficients"]) {
    const YAML::Node d = n["distortion_coefficients"];
    if (!d.IsSequence() || (d.size() != 0 && d.size() != 4 && d.size() != 5 && d.size() != 8))
      y.fail(d, p + "distortion_coefficients", "must be 0, 4, 5 or 8 numbers");
    cam.distortion.setZero();
    for (std::size_t i = 0; i < d.size(); ++i)
      cam.distortion[static_cast<int>(i)] = y.as<double>(d[i], p + "distortion_coefficients");
  }
  cam.line_time_s = y.number(n, "line_time_s", p, cam.line_time_s);
  cam.exposure_s = y.number(n, "exposure_s", p, cam.exposure_s);
  if (n["readout"]) {
    const auto r = y.as<std::string>(n["readout"], p + "readout");
    if (r == "rows") cam.readout = Readout::kRows;
    else if (r == "columns") cam.readout = Readout::kColumns;
    else y.fail(n["readout"], p + "readout", "must be rows or columns, found '" + r + "'");
  }
  if (const auto e = validate(cam)) y.fail(n, "camera", std::string(*e));
}

Lamp parse_lamp(const Yaml& y, const YAML::Node& n, const std::string& p) {
  Lamp l;
  if (!n["id"]) y.fail(n, p + "id", "missing");
  l.id = y.as<std::string>(n["id"], p + "id");
  if (!n["position"]) y.fail(n, p + "position", "missing");
  l.position = y.vec<3>(n["position"], p + "position");
  l.radius = y.required(n, "radius", p);
  l.frequency_hz = y.required(n, "frequency_hz", p);
  l.duty_cycle = y.required(n, "duty_cycle", p);
  if (const auto e = validate(l)) y.fail(n, p.substr(0, p.size() - 1), *e);
  return l;
}

Distractor parse_distractor(const Yaml& y, const YAML::Node& n, const std::string& p, const LedMap& leds) {
  Distractor d;
  const std::string kind = n["kind"] ? y.as<std::string>(n["kind"], p + "kind") : "";
  if (kind == "window") d.kind = Distractor::Kind::kWindow;
  else if (kind == "unmodulated_lamp") d.kind = Distractor::Kind::kUnmodulatedLamp;
  else if (kind == "reflection") d.kind = Distractor::Kind::kReflection;
  else y.fail(n, p + "kind", "must be window, unmodulated_lamp or reflection, found '" + kind + "'");
  if (!n["position"]) y.fail(n, p + "position", "missing");
  d.position = y.vec<3>(n["position"], p + "position");
  d.radius_m = y.number(n, "radius_m", p, d.radius_m);
  if (n["size_m"]) d.size_m = y.vec<2>(n["size_m"], p + "size_m");
  d.yaw_rad = deg_to_rad(y.number(n, "yaw_deg", p, 0.0));
  d.brightness = y.number(n, "brightness", p, d.brightness);
  d.blur_sigma_px = y.number(n, "blur_sigma_px", p, d.blur_sigma_px);
  if (d.kind == Distractor::Kind::kReflection) {
    if (!n["source_lamp"]) y.fail(n, p + "source_lamp", "missing (the id of the reflected lamp)");
    const auto id = y.as<std::string>(n["source_lamp"], p + "source_lamp");
    const auto i = leds.index_of(id);
    if (!i) y.fail(n["source_lamp"], p + "source_lamp", "no lamp '" + id + "' in the map");
    d.source_lamp = *i;
  }
  if (!(d.radius_m > 0.0) || !(d.size_m.minCoeff() > 0.0) || !(d.brightness >= 0.0) || !(d.blur_sigma_px >= 0.0))
    y.fail(n, p.substr(0, p.size() - 1), "radius_m and size_m must be > 0, brightness and blur_sigma_px >= 0");
  return d;
}

// render.radiance, render.glare, render.response (lamp_optics.hpp): each key
// optional, ranges as render_frame checks them.
void parse_optics(const Yaml& y, const YAML::Node& r, RenderOptions& o) {
  const auto range = [&](const YAML::Node& n, const std::string& field, double v, double lo, double hi, bool lo_open,
                         bool hi_open) {
    if ((lo_open ? !(v > lo) : !(v >= lo)) || (hi_open ? !(v < hi) : !(v <= hi)))
      y.fail(n, field,
             std::string("must be in ") + (lo_open ? "(" : "[") + std::to_string(lo) + ", " + std::to_string(hi) +
                 (hi_open ? ")" : "]"));
    return v;
  };
  const auto num = [&](const YAML::Node& m, const std::string& path, const char* key, double& v, double lo, double hi,
                       bool lo_open, bool hi_open) {
    if (!m[key]) return;
    v = range(m[key], path + key, y.number(m, key, path, v), lo, hi, lo_open, hi_open);
  };
  constexpr double kBig = 1e9;
  if (const YAML::Node m = r["radiance"]) {
    if (!m.IsMap()) y.fail(m, "render.radiance", "must be a map");
    const std::string p = "render.radiance.";
    LampRadiance& a = o.radiance;
    num(m, p, "centre_gain", a.centre_gain, 0.0, kBig, false, false);
    num(m, p, "centre_width", a.centre_width, 0.0, kBig, true, false);
    num(m, p, "ring_gain", a.ring_gain, 0.0, kBig, false, false);
    num(m, p, "ring_radius", a.ring_radius, 0.0, 1.0, true, false);
    num(m, p, "ring_width", a.ring_width, 0.0, kBig, true, false);
    num(m, p, "edge_level", a.edge_level, 0.0, 1.0, false, false);
    num(m, p, "unevenness", a.unevenness, 0.0, 1.0, false, true);
  }
  if (const YAML::Node m = r["glare"]) {
    if (!m.IsMap()) y.fail(m, "render.glare", "must be a map");
    const std::string p = "render.glare.";
    num(m, p, "halo_fraction", o.glare.halo_fraction, 0.0, 1.0, false, true);
    num(m, p, "halo_width_px", o.glare.halo_width_px, 0.0, 200.0, true, false);
    num(m, p, "halo_beta", o.glare.halo_beta, 1.0, 10.0, true, false);
  }
  if (const YAML::Node m = r["response"]) {
    if (!m.IsMap()) y.fail(m, "render.response", "must be a map");
    const std::string p = "render.response.";
    CameraResponse& c = o.response;
    num(m, p, "vignetting_loss", c.vignetting_loss, 0.0, 1.0, false, true);
    num(m, p, "gamma", c.gamma, 1.0, 4.0, false, false);
    for (const char* k : {"lamp_colour_bgr", "ambient_colour_bgr"})
      if (m[k]) {
        const Eigen::Vector3d v = y.vec<3>(m[k], p + k);
        if (!(v.minCoeff() >= 0.0)) y.fail(m[k], p + k, "must be >= 0");
        (std::string(k) == "lamp_colour_bgr" ? c.lamp_colour_bgr : c.ambient_colour_bgr) = v;
      }
  }
}

}  // namespace

SimulationScene load_simulation_scene(const std::string& path) {
  const Yaml y{path};
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw DatasetError(path, 0, "file", "cannot open");
  } catch (const YAML::ParserException& e) {
    throw DatasetError(path, e.mark.line + 1, "yaml", e.msg);
  }
  if (!root.IsMap()) throw DatasetError(path, 1, "scene", "must be a YAML map");
  const fs::path dir = fs::path(path).parent_path();
  SimulationScene s = grid_walk();
  if (root["preset"]) {
    const auto name = y.as<std::string>(root["preset"], "preset");
    try {
      s = simulation_preset(name);
    } catch (const std::invalid_argument& e) {
      y.fail(root["preset"], "preset", e.what());
    }
  }
  s.name = root["name"] ? y.as<std::string>(root["name"], "name") : fs::path(path).stem().string();

  // Camera: a calibration file (any form dataset.hpp reads), then inline keys.
  if (root["camera_file"]) {
    const auto f = (dir / y.as<std::string>(root["camera_file"], "camera_file")).string();
    s.camera = load_camera(f);
  }
  if (root["camera"]) {
    if (!root["camera"].IsMap()) y.fail(root["camera"], "camera", "must be a map");
    parse_camera(y, root["camera"], s.camera);
  }

  // Lamps: a leds.yaml, a generated grid, or an inline list.
  if (root["leds_file"]) s.leds = load_led_map((dir / y.as<std::string>(root["leds_file"], "leds_file")).string());
  if (const YAML::Node g = root["lamp_grid"]) {
    const std::string p = "lamp_grid.";
    const int rows = g["rows"] ? y.as<int>(g["rows"], p + "rows") : 3;
    const int cols = g["cols"] ? y.as<int>(g["cols"], p + "cols") : 4;
    if (rows < 1 || cols < 1 || rows * cols > 400) y.fail(g, p + "rows", "rows, cols must be >= 1, rows * cols <= 400");
    const double ratio = y.number(g, "frequency_ratio", p, 1.09);
    if (!(ratio > 1.0)) y.fail(g, p + "frequency_ratio", "must be > 1");
    s.leds = lamp_grid(rows, cols, y.number(g, "spacing_m", p, 1.2), y.number(g, "z_m", p, 3.0),
                       y.number(g, "radius_m", p, 0.075), y.number(g, "min_frequency_hz", p, 1500.0), ratio,
                       deg_to_rad(y.number(g, "map_north_deg", p, 0.0)));
  }
  if (const YAML::Node l = root["leds"]) {
    if (!l.IsSequence() || l.size() == 0) y.fail(l, "leds", "must be a non-empty sequence");
    s.leds.lamps.clear();
    for (std::size_t i = 0; i < l.size(); ++i)
      s.leds.lamps.push_back(parse_lamp(y, l[i], "leds[" + std::to_string(i) + "]."));
  }
  if (root["map_north_deg"]) s.leds.map_north_rad = deg_to_rad(y.number(root, "map_north_deg", "", 0.0));
  if (const auto e = validate(s.leds)) y.fail(root["leds"] ? root["leds"] : root, "leds", *e);

  if (const YAML::Node t = root["trajectory"]) {
    const std::string p = "trajectory.";
    const std::string type = t["type"] ? y.as<std::string>(t["type"], p + "type") : "";
    if (type == "static") {
      s.trajectory = Trajectory{};
      s.trajectory.kind = Trajectory::Kind::kStatic;
      const YAML::Node poses = t["poses"];
      if (!poses || !poses.IsSequence() || poses.size() == 0) y.fail(t, p + "poses", "must be a non-empty sequence");
      for (std::size_t i = 0; i < poses.size(); ++i) {
        const YAML::Node q = poses[i];
        const std::string pp = p + "poses[" + std::to_string(i) + "].";
        if (!q["position"]) y.fail(q, pp + "position", "missing");
        const Eigen::Vector3d pos = y.vec<3>(q["position"], pp + "position");
        if (q["q_wxyz"]) {
          const Eigen::Vector4d w = y.vec<4>(q["q_wxyz"], pp + "q_wxyz");
          if (std::abs(w.norm() - 1.0) > 1e-3) y.fail(q["q_wxyz"], pp + "q_wxyz", "must be a unit quaternion");
          s.trajectory.poses.push_back(Pose::from_quaternion(Eigen::Quaterniond(w[0], w[1], w[2], w[3]), pos));
        } else {
          s.trajectory.poses.push_back(upward_pose(pos, y.number(q, "yaw_deg", pp, 0.0),
                                                   y.number(q, "tilt_deg", pp, 0.0),
                                                   y.number(q, "tilt_axis_deg", pp, 0.0)));
        }
      }
      s.trajectory.frames_per_pose = t["frames_per_pose"] ? y.as<int>(t["frames_per_pose"], p + "frames_per_pose") : 1;
      if (s.trajectory.frames_per_pose < 1) y.fail(t["frames_per_pose"], p + "frames_per_pose", "must be >= 1");
      s.frame_rate_hz = 2.0;
      s.frames = 0;
    } else if (type == "walk") {
      s.trajectory.kind = Trajectory::Kind::kWalk;
      const YAML::Node w = t["waypoints"];
      if (!w || !w.IsSequence() || w.size() < 2) y.fail(t, p + "waypoints", "must be a sequence of >= 2 [x, y, z]");
      s.trajectory.waypoints.clear();
      for (std::size_t i = 0; i < w.size(); ++i)
        s.trajectory.waypoints.push_back(y.vec<3>(w[i], p + "waypoints[" + std::to_string(i) + "]"));
      s.trajectory.speed_mps = y.number(t, "speed_mps", p, s.trajectory.speed_mps);
      s.trajectory.max_tilt_rad = deg_to_rad(y.number(t, "max_tilt_deg", p, rad_to_deg(s.trajectory.max_tilt_rad)));
      s.trajectory.sway_period_s = y.number(t, "sway_period_s", p, s.trajectory.sway_period_s);
      if (!(s.trajectory.speed_mps > 0.0)) y.fail(t, p + "speed_mps", "must be > 0");
      if (!(s.trajectory.sway_period_s > 0.0)) y.fail(t, p + "sway_period_s", "must be > 0");
      auto& tr = s.trajectory;
      tr.turn_rate_rad_s = deg_to_rad(y.number(t, "turn_rate_deg_s", p, rad_to_deg(tr.turn_rate_rad_s)));
      tr.turn_period_s = y.number(t, "turn_period_s", p, tr.turn_period_s);
      tr.shake_rad = deg_to_rad(y.number(t, "shake_deg", p, rad_to_deg(tr.shake_rad)));
      tr.shake_frequency_hz = y.number(t, "shake_frequency_hz", p, tr.shake_frequency_hz);
      tr.vibration_rad = deg_to_rad(y.number(t, "vibration_deg", p, rad_to_deg(tr.vibration_rad)));
      tr.vibration_m = y.number(t, "vibration_m", p, tr.vibration_m);
      tr.vibration_frequency_hz = y.number(t, "vibration_frequency_hz", p, tr.vibration_frequency_hz);
      if (!(tr.turn_period_s > 0.0)) y.fail(t, p + "turn_period_s", "must be > 0");
      if (!(tr.shake_frequency_hz > 0.0)) y.fail(t, p + "shake_frequency_hz", "must be > 0");
      if (!(tr.vibration_frequency_hz > 0.0)) y.fail(t, p + "vibration_frequency_hz", "must be > 0");
    } else {
      y.fail(t, p + "type", "must be static or walk, found '" + type + "'");
    }
    s.frame_rate_hz = y.number(t, "frame_rate_hz", p, s.frame_rate_hz);
    if (t["frames"]) s.frames = y.as<int>(t["frames"], p + "frames");
    if (t["motion_during_readout"]) s.motion_during_readout = y.as<bool>(t["motion_during_readout"], p + "motion_during_readout");
    if (!(s.frame_rate_hz > 0.0) || s.frame_rate_hz > 1000.0) y.fail(t, p + "frame_rate_hz", "must be in (0, 1000]");
    if (s.frames < 0) y.fail(t["frames"], p + "frames", "must be >= 0");
  }
  s.start_time_s = y.number(root, "start_time_s", "", s.start_time_s);
  if (!(s.start_time_s >= 0.0) || s.start_time_s > 1e9) y.fail(root["start_time_s"], "start_time_s", "must be in [0, 1e9]");

  if (const YAML::Node im = root["imu"]) {
    const std::string p = "imu.";
    if (im["enabled"]) s.write_imu = y.as<bool>(im["enabled"], p + "enabled");
    s.imu_rate_hz = y.number(im, "rate_hz", p, s.imu_rate_hz);
    auto& a = s.attitude_noise;
    a.gravity_sigma_rad = deg_to_rad(y.number(im, "gravity_sigma_deg", p, rad_to_deg(a.gravity_sigma_rad)));
    a.yaw_sigma_rad = deg_to_rad(y.number(im, "yaw_sigma_deg", p, rad_to_deg(a.yaw_sigma_rad)));
    a.correlation_time_s = y.number(im, "correlation_time_s", p, a.correlation_time_s);
    a.white_fraction = y.number(im, "white_fraction", p, a.white_fraction);
    a.bias_step_s = y.number(im, "bias_step_s", p, a.bias_step_s);
    if (!(a.bias_step_s >= 0.0)) y.fail(im["bias_step_s"], p + "bias_step_s", "must be >= 0");
    if (!(s.imu_rate_hz > 0.0) || s.imu_rate_hz > 10000.0) y.fail(im, p + "rate_hz", "must be in (0, 10000]");
    if (!(a.gravity_sigma_rad >= 0.0) || !(a.yaw_sigma_rad >= 0.0)) y.fail(im, p + "gravity_sigma_deg", "sigmas must be >= 0");
    if (!(a.correlation_time_s > 0.0)) y.fail(im, p + "correlation_time_s", "must be > 0");
    if (!(a.white_fraction >= 0.0 && a.white_fraction <= 1.0)) y.fail(im, p + "white_fraction", "must be in [0, 1]");
  }

  if (const YAML::Node r = root["render"]) {
    const std::string p = "render.";
    auto& o = s.render;
    if (r["bit_depth"]) o.bit_depth = y.as<int>(r["bit_depth"], p + "bit_depth");
    if (r["channels"]) o.channels = y.as<int>(r["channels"], p + "channels");
    if (r["supersample"]) o.supersample = y.as<int>(r["supersample"], p + "supersample");
    if (r["phase_seed"]) o.phase_seed = y.as<std::uint64_t>(r["phase_seed"], p + "phase_seed");
    o.exposure_s = y.number(r, "exposure_s", p, o.exposure_s);
    o.lamp_brightness = y.number(r, "lamp_brightness", p, o.lamp_brightness);
    o.ambient = y.number(r, "ambient", p, o.ambient);
    o.blur_sigma_px = y.number(r, "blur_sigma_px", p, o.blur_sigma_px);
    o.isp_blur_sigma_px = y.number(r, "isp_blur_sigma_px", p, o.isp_blur_sigma_px);
    o.read_noise = y.number(r, "read_noise", p, o.read_noise);
    o.full_well_electrons = y.number(r, "full_well_electrons", p, o.full_well_electrons);
    o.gain = y.number(r, "gain", p, o.gain);
    if (o.bit_depth != 8 && o.bit_depth != 16) y.fail(r["bit_depth"], p + "bit_depth", "must be 8 or 16");
    if (o.channels != 1 && o.channels != 3) y.fail(r["channels"], p + "channels", "must be 1 or 3");
    if (o.supersample < 1 || o.supersample > 32) y.fail(r["supersample"], p + "supersample", "must be in [1, 32]");
    for (const char* k : {"exposure_s", "lamp_brightness", "ambient", "blur_sigma_px", "isp_blur_sigma_px", "read_noise",
                          "full_well_electrons", "gain"})
      if (r[k] && !(y.number(r, k, p, 0.0) >= 0.0)) y.fail(r[k], p + k, "must be >= 0");
    parse_optics(y, r, o);
    if (o.blur_sigma_px > 50.0) y.fail(r["blur_sigma_px"], p + "blur_sigma_px", "must be <= 50");
    if (o.isp_blur_sigma_px > 50.0) y.fail(r["isp_blur_sigma_px"], p + "isp_blur_sigma_px", "must be <= 50");
  }
  if (const YAML::Node f = root["image_format"]) {
    const auto v = y.as<std::string>(f, "image_format");
    if (v == "png") s.image_format = SimulationScene::ImageFormat::kPng;
    else if (v == "jpeg") s.image_format = SimulationScene::ImageFormat::kJpeg;
    else y.fail(f, "image_format", "must be png or jpeg, found '" + v + "'");
  }
  if (const YAML::Node q = root["jpeg_quality"]) {
    s.jpeg_quality = y.as<int>(q, "jpeg_quality");
    if (s.jpeg_quality < 1 || s.jpeg_quality > 100) y.fail(q, "jpeg_quality", "must be in [1, 100]");
  }
  if (s.image_format == SimulationScene::ImageFormat::kJpeg && s.render.bit_depth != 8)
    y.fail(root["image_format"] ? root["image_format"] : root, "image_format", "jpeg needs render.bit_depth 8");
  if (const YAML::Node d = root["distractors"]) {
    if (!d.IsSequence()) y.fail(d, "distractors", "must be a sequence");
    s.render.distractors.clear();
    for (std::size_t i = 0; i < d.size(); ++i)
      s.render.distractors.push_back(parse_distractor(y, d[i], "distractors[" + std::to_string(i) + "].", s.leds));
  }
  for (const auto& dd : s.render.distractors)
    if (dd.kind == Distractor::Kind::kReflection && dd.source_lamp >= s.leds.lamps.size())
      y.fail(root, "distractors", "a reflection's source lamp is not in the map (redefine distractors)");
  return s;
}

// ---- Dataset writer -------------------------------------------------------------------
SimulationSummary simulate_dataset(const SimulationScene& scene, const std::string& out_dir, std::uint64_t seed,
                                   int frames_override, const std::function<void(int, int)>& progress) {
  if (const auto e = validate(scene.camera)) throw std::invalid_argument("simulate: camera: " + std::string(*e));
  if (const auto e = validate(scene.leds)) throw std::invalid_argument("simulate: leds: " + *e);
  if (!(scene.frame_rate_hz > 0.0)) throw std::invalid_argument("simulate: frame_rate_hz must be > 0");
  if (scene.write_imu && !(scene.imu_rate_hz > 0.0)) throw std::invalid_argument("simulate: imu_rate_hz must be > 0");
  const bool jpeg = scene.image_format == SimulationScene::ImageFormat::kJpeg;
  if (jpeg && scene.render.bit_depth != 8) throw std::invalid_argument("simulate: JPEG frames need render.bit_depth 8");
  if (jpeg && (scene.jpeg_quality < 1 || scene.jpeg_quality > 100))
    throw std::invalid_argument("simulate: jpeg_quality must be in [1, 100]");
  const int n = frames_override > 0 ? frames_override : scene_frame_count(scene);
  const std::int64_t start_ns = static_cast<std::int64_t>(std::llround(scene.start_time_s * 1e9));
  const auto frame_ns = [&](int i) {
    return start_ns + static_cast<std::int64_t>(std::llround(i * 1e9 / scene.frame_rate_hz));
  };

  Dataset ds;
  ds.root = out_dir;
  ds.camera = scene.camera;
  ds.leds = scene.leds;
  for (int i = 0; i < n; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, jpeg ? "%06d.jpg" : "%06d.png", i);
    const std::int64_t t = frame_ns(i);
    ds.frames.push_back({t, name});
    ds.groundtruth.push_back({t, trajectory_pose(scene.trajectory, scene.frame_rate_hz, (t - start_ns) * 1e-9)});
  }
  if (scene.write_imu) {
    // Samples from 0.2 s before the first frame to 0.2 s after the last.
    const auto& a = scene.attitude_noise;
    const double dt = 1.0 / scene.imu_rate_hz;
    const double phi = std::exp(-dt / a.correlation_time_s);
    const double wf = std::clamp(a.white_fraction, 0.0, 1.0);
    const Eigen::Vector3d sigma(a.gravity_sigma_rad, a.gravity_sigma_rad, a.yaw_sigma_rad);
    const Eigen::Vector3d s_bias = sigma * std::sqrt(1.0 - wf), s_white = sigma * std::sqrt(wf);
    std::mt19937_64 rng(splitmix64(seed ^ 0x1A2B3C4D5E6F7081ull));
    std::normal_distribution<double> N(0.0, 1.0);
    Eigen::Vector3d bias(s_bias.x() * N(rng), s_bias.y() * N(rng), s_bias.z() * N(rng));  // stationary start
    const double t_end = (frame_ns(n - 1) - start_ns) * 1e-9 + 0.2;
    const Eigen::Matrix3d R_enu_map = enu_from_map(scene.leds.map_north_rad);
    // bias_step_s > 0: the Gauss-Markov values at knots bias_step_s apart, linear between.
    const double step = a.bias_step_s;
    const double phi_knot = step > 0.0 ? std::exp(-step / a.correlation_time_s) : 0.0;
    Eigen::Vector3d knot0 = bias, knot1 = bias;
    double knot1_t = -0.2;
    const auto advance_knot = [&] {
      knot0 = knot1;
      for (int j = 0; j < 3; ++j) knot1[j] = phi_knot * knot1[j] + s_bias[j] * std::sqrt(1.0 - phi_knot * phi_knot) * N(rng);
      knot1_t += step;
    };
    for (long k = 0;; ++k) {
      const double t = -0.2 + k * dt;
      if (t > t_end) break;
      if (step > 0.0) {
        while (knot1_t < t || k == 0) {
          advance_knot();
          if (k == 0) break;
        }
        const double u = std::clamp(1.0 - (knot1_t - t) / step, 0.0, 1.0);
        bias = (1.0 - u) * knot0 + u * knot1;
      } else if (k > 0) {
        for (int j = 0; j < 3; ++j) bias[j] = phi * bias[j] + s_bias[j] * std::sqrt(1.0 - phi * phi) * N(rng);
      }
      const Eigen::Vector3d e(bias.x() + s_white.x() * N(rng), bias.y() + s_white.y() * N(rng),
                              bias.z() + s_white.z() * N(rng));
      const Eigen::Matrix3d R_true = R_enu_map * trajectory_pose(scene.trajectory, scene.frame_rate_hz, t).R;
      const Eigen::Matrix3d R_meas = rot_z(e.z()) * rot_x(e.x()) * rot_y(e.y()) * R_true;
      ds.imu.push_back({start_ns + static_cast<std::int64_t>(std::llround(t * 1e9)),
                        Eigen::Quaterniond(R_meas).normalized()});
    }
  }
  write_dataset_index(out_dir, ds);

  const std::string truth_path = (fs::path(out_dir) / "truth.csv").string();
  std::FILE* truth = std::fopen(truth_path.c_str(), "w");
  if (!truth) throw DatasetError(truth_path, 0, "file", "cannot write");
  std::fprintf(truth,
               "timestamp_ns,frame,lamp_id,map_index,on_border,center_u,center_v,ellipse_u,ellipse_v,"
               "semi_major_px,semi_minor_px,angle_deg,stripe_period_lines,phase_cycles,frequency_hz,duty_cycle,"
               "c11,c12,c13,c22,c23,c33\n");
  RenderOptions ro = scene.render;
  ro.phase_seed = splitmix64(seed ^ splitmix64(scene.render.phase_seed));
  SimulationSummary sum;
  sum.frames = n;
  sum.imu_samples = static_cast<int>(ds.imu.size());
  long visible_total = 0;
  std::vector<double> blur;
  for (int i = 0; i < n; ++i) {
    const auto& f = ds.frames[static_cast<std::size_t>(i)];
    const std::uint64_t frame_seed = splitmix64(seed + 0x5157ull * (i + 1));
    RenderedFrame r;
    if (scene.motion_during_readout) {
      // Line k from the pose at timestamp + k * line_time_s (groundtruth.csv: the pose at line 0).
      const double t_frame = (f.timestamp_ns - start_ns) * 1e-9;
      const PoseAtReadoutTime pose_at = [&](double tau) {
        return trajectory_pose(scene.trajectory, scene.frame_rate_hz, t_frame + tau);
      };
      r = render_frame_moving(scene.camera, scene.leds, pose_at, f.timestamp_ns * 1e-9, ro, frame_seed);
      blur.push_back(r.motion_blur_px);
    } else {
      r = render_frame(scene.camera, scene.leds, ds.groundtruth[static_cast<std::size_t>(i)].map_from_cam,
                       f.timestamp_ns * 1e-9, ro, frame_seed);
    }
    if (jpeg) write_image(ds.frame_path(static_cast<std::size_t>(i)), r.image, scene.jpeg_quality);
    else write_png(ds.frame_path(static_cast<std::size_t>(i)), r.image);
    int visible = 0;
    for (const LampTruth& l : r.lamps) {
      if (!l.visible) continue;
      ++visible;
      const Eigen::Matrix3d& C = l.conic_undistorted.C;
      std::fprintf(truth,
                   "%" PRId64 ",%d,%s,%zu,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%.6f,%.6f,%.6f,%.6f,"
                   "%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n",
                   f.timestamp_ns, i, l.id.c_str(), l.map_index, l.on_border ? 1 : 0, l.center_px.x(),
                   l.center_px.y(), l.ellipse.center.x(), l.ellipse.center.y(), l.ellipse.semi_major,
                   l.ellipse.semi_minor, rad_to_deg(l.ellipse.angle_rad), l.stripe_period_lines, l.phase,
                   l.frequency_hz, l.duty_cycle, C(0, 0), C(0, 1), C(0, 2), C(1, 1), C(1, 2), C(2, 2));
    }
    visible_total += visible;
    if (visible == 0) ++sum.frames_without_lamp;
    if (progress) progress(i + 1, n);
  }
  if (std::fclose(truth) != 0) throw DatasetError(truth_path, 0, "file", "write failed");
  sum.mean_lamps_visible = n > 0 ? static_cast<double>(visible_total) / n : 0.0;
  if (!blur.empty()) {
    std::sort(blur.begin(), blur.end());
    sum.median_motion_blur_px = blur[blur.size() / 2];
    sum.max_motion_blur_px = blur.back();
  }
  return sum;
}

}  // namespace vlcloc
