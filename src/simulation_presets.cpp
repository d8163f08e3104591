// The simulator's built-in scenes (vlcloc_simulate --list-presets) and the camera
// trajectories they follow (include/vlcloc/simulator.hpp, docs/simulator.md).
#include "simulation_scenes.hpp"

#include <vlcloc/attitude.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>
#include <string>

namespace vlcloc {
namespace detail {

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

// The permutations are k -> k * p mod n with p coprime to n.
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
      l.position_m = Eigen::Vector3d((c - 0.5 * (cols - 1)) * spacing, (r - 0.5 * (rows - 1)) * spacing, z);
      l.radius_m = radius;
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

}  // namespace detail
namespace {

using detail::grid_walk;
using detail::lamp_grid;
using detail::phone_camera;
using detail::upward_pose;
using detail::upward_rotation;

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
    l.position_m = Eigen::Vector3d(c * spacing, r * spacing, z);
    l.radius_m = radius;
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
  s.leds = lamp_rows(spacing, z, 0.005,
                     {{2000.0, 0.5}, {2180.0, 0.3}, {2380.0, 0.7}, {2600.0, 0.4}, {2830.0, 0.6}, {3090.0, 0.35}});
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
            {{{0.0, 0.0, 1.3, 0, 0, 0}},
             {{0.2, 0.1, 1.1, 20, 6, 90}},
             {{-0.2, -0.1, 1.5, -10, 8, 0}},
             {{0.1, 0.2, 1.2, 180, 5, 45}},
             {{0.0, -0.2, 1.4, 90, 7, 200}},
             {{-0.1, 0.1, 1.25, 10, 4, 300}}});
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
  s.leds = lamp_rows(spacing, z, 0.07,
                     {{1500.0, 0.5}, {1850.0, 0.3}, {2300.0, 0.7}, {2850.0, 0.4}, {3550.0, 0.6}, {4400.0, 0.35}});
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
            {{{0.0, 0.0, 2.6, 0, 0, 0}},
             {{0.1, 0.1, 2.4, 15, 6, 90}},
             {{-0.1, -0.05, 2.8, -20, 8, 0}},
             {{0.05, 0.1, 2.2, 170, 5, 45}},
             {{0.0, -0.1, 2.5, 95, 7, 200}},
             {{-0.1, 0.05, 2.7, 5, 4, 300}}});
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

SimulationScene wide_bands_scene(const std::string& name) {
  // Low frequencies at a module's long line time: periods 25-60 lines, dark runs
  // 13-26 lines (after the 2-line exposure), 2.4-7 periods across 71-92 px lamps.
  SimulationScene s;
  s.name = name;
  s.camera = module8_camera();
  const double z = 2.8, spacing = 1.0;
  s.leds = lamp_rows(spacing, z, 0.06,
                     {{880.0, 0.55}, {1050.0, 0.45}, {1250.0, 0.6}, {1480.0, 0.4}, {1760.0, 0.5}, {2100.0, 0.35}});
  s.render.ambient = 0.04;
  s.render.lamp_brightness = 0.85;
  s.render.blur_sigma_px = 1.0;
  s.render.isp_blur_sigma_px = 0.6;
  s.render.read_noise = 0.004;
  s.render.full_well_electrons = 8000.0;
  add_poses(s, spacing, z,
            {{{0.0, 0.0, 2.0, 0, 0, 0}},
             {{0.1, 0.1, 1.8, 15, 6, 90}},
             {{-0.1, -0.05, 2.2, -20, 8, 0}},
             {{0.05, 0.1, 1.7, 170, 5, 45}},
             {{0.0, -0.1, 1.9, 95, 7, 200}},
             {{-0.1, 0.05, 2.1, 5, 4, 300}}});
  return s;
}

// The bare LEDs as a phone stores them, held lower and tilted so that lamps are
// cut by the border in some frames.
SimulationScene phone_output_scene(const std::string& name) {
  SimulationScene s = bare_led_scene(name);
  camera_output(s, 70, 0.5);
  s.render.ambient = 0.02;
  add_poses(s, 0.45, 2.8,
            {{{0.0, 0.0, 1.3, 0, 0, 0}},
             {{0.9, 0.3, 1.1, 20, 12, 0}},
             {{-0.6, -0.2, 1.2, -10, 14, 180}},
             {{0.1, 0.5, 1.2, 180, 10, 90}},
             {{0.0, -0.3, 1.4, 90, 7, 200}},
             {{-0.8, 0.1, 1.0, 10, 9, 300}}});
  return s;
}

// The reflector downlights as an 8 MP module stores them.
SimulationScene module_output_scene(const std::string& name) {
  SimulationScene s = reflector_scene(name);
  camera_output(s, 65, 0.4);
  s.render.ambient = 0.02;
  add_poses(s, 1.1, 3.0,
            {{{0.0, 0.0, 2.6, 0, 0, 0}},
             {{0.7, 0.2, 2.2, 15, 12, 0}},
             {{-0.6, -0.1, 2.4, -20, 14, 180}},
             {{0.05, 0.4, 2.3, 170, 10, 90}},
             {{0.0, -0.3, 2.5, 95, 7, 200}},
             {{-0.7, 0.05, 2.0, 5, 9, 300}}});
  return s;
}

// ---- Held poses and walks under the 1080p phone ---------------------------------------
// Lamps held over a phone: one frame per pose, the poses {x, y, z, yaw, tilt, tilt
// axis} in metres and degrees.
SimulationScene held_scene(const std::string& name, const std::vector<std::array<double, 6>>& P) {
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
  for (const auto& p : P) s.trajectory.poses.push_back(upward_pose({p[0], p[1], p[2]}, p[3], p[4], p[5]));
  return s;
}

SimulationScene two_lamps_static_scene(const std::string& name) {
  // Poses under the pair, both lamps in view: 1.2-2.4 m below, tilt <= 20 deg.
  SimulationScene s = held_scene(name, {{{0.6, 0.0, 1.0, 0, 0, 0}},
                                        {{0.6, 0.1, 1.4, 20, 8, 90}},
                                        {{0.5, -0.1, 0.8, -15, 12, 0}},
                                        {{0.7, 0.2, 1.6, 170, 8, 45}},
                                        {{0.6, 0.0, 1.2, 95, 5, 180}},
                                        {{0.4, 0.05, 0.6, 10, 10, 200}},
                                        {{0.8, -0.05, 1.1, -20, 10, 270}},
                                        {{0.6, 0.1, 1.4, 10, 5, 120}},
                                        {{0.55, -0.25, 1.3, 200, 6, 300}},
                                        {{0.65, 0.0, 1.7, 5, 6, 30}},
                                        {{0.6, 0.15, 0.9, -20, 9, 60}},
                                        {{0.6, 0.0, 1.0, 160, 10, 330}}});
  s.leds.map_north_rad = deg_to_rad(30.0);
  s.leds.lamps = {Lamp{"L01", {0.0, 0.0, 3.0}, 0.075, 1800.0, 0.35}, Lamp{"L02", {1.2, 0.0, 3.0}, 0.075, 2600.0, 0.6}};
  return s;
}

SimulationScene one_lamp_scene(const std::string& name) {
  SimulationScene s = held_scene(name, {{{0.0, 0.0, 1.0, 0, 0, 0}},
                                        {{0.2, 0.1, 1.2, 30, 10, 90}},
                                        {{-0.3, 0.2, 0.8, -20, 15, 10}},
                                        {{0.1, -0.3, 1.5, 120, 20, 200}},
                                        {{0.0, 0.4, 0.5, 200, 8, 270}},
                                        {{-0.2, -0.2, 1.7, 75, 25, 135}},
                                        {{0.35, 0.0, 1.1, -60, 12, 320}},
                                        {{0.0, 0.0, 1.3, 160, 5, 45}}});
  s.leds.map_north_rad = deg_to_rad(-20.0);
  s.leds.lamps = {Lamp{"L01", {0.0, 0.0, 2.8}, 0.06, 2200.0, 0.4}};
  return s;
}

SimulationScene grid_walk_scene(const std::string&) { return grid_walk(); }

SimulationScene no_imu_scene(const std::string& name) {
  SimulationScene s = grid_walk();
  s.name = name;
  s.write_imu = false;
  s.frames = 90;
  return s;
}

SimulationScene hard_scene(const std::string& name) {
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

// ---- Cameras that move during the readout ----------------------------------------------
// The motion a walk adds: Trajectory's fields, in degrees where they are angles
// (max_tilt_deg < 0: grid-walk's sway). A zero amplitude makes its frequency moot.
struct WalkMotion {
  double speed_mps, max_tilt_deg, turn_rate_deg_s, turn_period_s, shake_deg, shake_frequency_hz, vibration_deg,
      vibration_m, vibration_frequency_hz, imu_rate_hz;
};

// A walk under the grid-walk lamps with motion during the readout, an angle sensor
// whose error changes smoothly (bias_step_s) with a gyro-grade relative rotation
// (white part ~0.01 deg in yaw).
SimulationScene moving_walk(const std::string& name, const WalkMotion& m) {
  SimulationScene s = grid_walk();
  s.name = name;
  s.motion_during_readout = true;
  s.attitude_noise.bias_step_s = 1.0;
  s.attitude_noise.white_fraction = 1e-5;
  s.frames = 150;
  Trajectory& t = s.trajectory;
  t.speed_mps = m.speed_mps;
  if (m.max_tilt_deg >= 0.0) t.max_tilt_rad = deg_to_rad(m.max_tilt_deg);
  t.turn_rate_rad_s = deg_to_rad(m.turn_rate_deg_s);
  t.turn_period_s = m.turn_period_s;
  t.shake_rad = deg_to_rad(m.shake_deg);
  t.shake_frequency_hz = m.shake_frequency_hz;
  t.vibration_rad = deg_to_rad(m.vibration_deg);
  t.vibration_m = m.vibration_m;
  t.vibration_frequency_hz = m.vibration_frequency_hz;
  s.imu_rate_hz = m.imu_rate_hz;
  return s;
}

// Walking at 1 m/s and turning: |yaw rate| from 0 to ~150 deg/s, median ~70 deg/s
// (with the walk's tilt sway: ~80 deg/s of total rotation rate).
SimulationScene walk_turn_scene(const std::string& name) {
  return moving_walk(name, {1.0, -1.0, 120.0, 2.5, 0.0, 9.0, 0.0, 0.0, 25.0, 200.0});
}
// A slow walk (0.5 m/s) with a hand's tremor: 1 deg at 4 Hz and 0.5 deg at 6.8 Hz.
SimulationScene hand_shake_scene(const std::string& name) {
  return moving_walk(name, {0.5, -1.0, 0.0, 2.0, 1.0, 4.0, 0.0, 0.0, 25.0, 200.0});
}
// A robot at 1.5 m/s, camera looking straight up (no sway), turning at its corners,
// vibrating 0.1 deg and 0.5 mm at 25 Hz; its angle sensor at 400 Hz.
SimulationScene robot_vibration_scene(const std::string& name) {
  return moving_walk(name, {1.5, 1.0, 40.0, 4.0, 0.0, 9.0, 0.1, 0.0005, 25.0, 400.0});
}

struct Preset {
  const char* name;
  const char* description;
  SimulationScene (*make)(const std::string& name);
};

// Every built-in scene, in the order --list-presets prints them.
constexpr Preset kPresets[] = {
    {"two-lamps-static", "2 lamps, 12 held poses below them, 1920x1080", two_lamps_static_scene},
    {"grid-walk", "the default: a 3x4 grid, a 5 s walk at 0.8 m/s, 150 frames, 1920x1080", grid_walk_scene},
    {"hard", "grid-walk with a barrel lens, blur, noise, saturation and distractors, 120 frames", hard_scene},
    {"one-lamp", "1 lamp, 8 held poses", one_lamp_scene},
    {"no-imu", "grid-walk without imu.csv, 90 frames", no_imu_scene},
    {"real-optics-wide-bands",
     "8 MP module (19 us/line), 0.9-2.1 kHz: 25-60-line periods, 13-26-line dark bands; 6 poses", wide_bands_scene},
    {"real-optics-bare-led",
     "33 MP phone (7 us/line), bare LEDs: 20-27 px saturated core, striped glare halo to 2-4x; 6 poses",
     bare_led_scene},
    {"real-optics-reflector",
     "8 MP module, 70 px reflector downlights: bright centre, ring, ~4x uneven; 1.5-4.4 kHz; 6 poses", reflector_scene},
    {"real-optics-phone",
     "real-optics-bare-led as a phone stores it: colour JPEG q70, tone curve, vignetting, border cuts",
     phone_output_scene},
    {"real-optics-module",
     "real-optics-reflector as a module stores it: colour JPEG q65, tone curve, vignetting, border cuts",
     module_output_scene},
    {"walk-turn",
     "grid-walk at 1 m/s turning (rotation rate median ~80 deg/s), lines drawn from their own pose, imu 200 Hz",
     walk_turn_scene},
    {"hand-shake", "grid-walk at 0.5 m/s with a hand's tremor (1 deg at 4 Hz), lines from their own pose, imu 200 Hz",
     hand_shake_scene},
    {"robot-vibration",
     "a robot at 1.5 m/s looking up, 0.1 deg / 0.5 mm vibration at 25 Hz, lines from their own pose, imu 400 Hz",
     robot_vibration_scene},
};

const Preset& find_preset(const std::string& name) {
  for (const Preset& p : kPresets)
    if (name == p.name) return p;
  throw std::invalid_argument("unknown preset '" + name + "' (vlcloc_simulate --list-presets)");
}

// The motion a walk's turning, a hand's shake and a robot's vibration add
// (Trajectory): yaw and tilt offsets and a vertical offset, smooth in time.
Pose walk_motion(const Trajectory& tr, double t_s, double yaw, Eigen::Vector2d tilt, Eigen::Vector3d p) {
  if (tr.turn_rate_rad_s != 0.0) {
    // Two sinusoids, peak rates 0.7 and 0.3 x turn_rate: |rate| spreads from 0 to turn_rate.
    const double w1 = 2.0 * kPi / tr.turn_period_s, w2 = w1 / 0.37;
    yaw +=
        0.7 * tr.turn_rate_rad_s / w1 * std::sin(w1 * t_s) + 0.3 * tr.turn_rate_rad_s / w2 * std::sin(w2 * t_s + 1.0);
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

}  // namespace

std::vector<std::string> simulation_preset_names() {
  std::vector<std::string> names;
  for (const Preset& p : kPresets) names.emplace_back(p.name);
  return names;
}

std::string simulation_preset_description(const std::string& name) { return find_preset(name).description; }

SimulationScene simulation_preset(const std::string& name) { return find_preset(name).make(name); }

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

}  // namespace vlcloc
