// Rolling-shutter frame simulator: renders what a camera sees of a map of
// PWM-modulated ceiling lamps, with the exact ground truth of every lamp's image.
//
// Physics (docs/simulator.md):
//  - geometry: each lamp is a horizontal disk; its image in ideal pixels is the
//    exact conic disk_image_conic(K, pose, centre, radius). A (distorted) pixel is
//    inside the lamp when its undistorted position is inside that conic. Pixels
//    the rim crosses are supersampled (supersample^2 samples), the rest are 0 or 1.
//  - rolling shutter: line k (row or column, Camera::readout) integrates light over
//    [t0 + k * line_time_s, t0 + k * line_time_s + exposure]. The PWM wave of a lamp
//    is on for the first `duty` of each cycle; its cycle count at time t is
//    f * t + phase_offset. The integral of the square wave over the window is
//    evaluated in closed form (pwm_on_fraction), not sampled.
//  - optics blur (Gaussian, on the light only) acts on the scene BEFORE the
//    readout: pixel = (blur * disk)(pixel) * m(line), so the lens softens a lamp's
//    outline but not its stripes (only the exposure integral smooths those).
//  - then, in this order: post-readout (ISP: demosaicing, denoising) Gaussian blur
//    on the light, which does smooth the stripes, ambient, shot noise (Poisson,
//    Gaussian approximation), gain, read noise, saturation at full scale,
//    quantisation to 8 or 16 bits.
//  - render_frame holds the pose fixed during the readout of one frame;
//    render_frame_moving draws each line from its own pose, the pose at the start of
//    that line's exposure (t0 + k * line_time_s): a moving camera's lamps are sheared
//    and displaced as a rolling shutter sees them. The pose is held during one line's
//    exposure (no motion blur within a line; RenderedFrame::motion_blur_px says how
//    much that neglects).
//  - real optics (lamp_optics.hpp, all off by default): a radiance pattern across each
//    lamp's face (weights the coverage), a glare halo (with the optics blur, before
//    the readout, so the stripes cross the halo too), vignetting, colour and a tone
//    curve in the sensor stage.
// Deterministic by seed; no global state; safe to call from several threads.
#pragma once

#include <vlcloc/camera.hpp>
#include <vlcloc/conic.hpp>
#include <vlcloc/image.hpp>
#include <vlcloc/lamp_optics.hpp>
#include <vlcloc/led_map.hpp>
#include <vlcloc/pose.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace vlcloc {

// A light source that is not in the LED map: what a decoder must reject.
struct Distractor {
  enum class Kind {
    kUnmodulatedLamp,  // a horizontal disk of radius_m at position, steady light
    kWindow,           // a horizontal rectangle (skylight) size_m at position, turned by yaw_rad about z
    kReflection,       // a horizontal disk carrying the PWM of map lamp `source_lamp` (a glossy
                       // fixture or ceiling panel reflecting a lamp), dimmer and blurred
  };
  Kind kind = Kind::kUnmodulatedLamp;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // centre, map frame
  double radius_m = 0.05;                               // disks
  Eigen::Vector2d size_m = Eigen::Vector2d(0.6, 0.9);   // window: extent along its own x, y
  double yaw_rad = 0.0;                                 // window: turn about map z
  double brightness = 0.9;                              // fraction of full scale when on all exposure
  std::size_t source_lamp = 0;                          // reflection: index into LedMap::lamps
  double blur_sigma_px = 0.0;                           // extra blur of this source (reflections)
};

struct RenderOptions {
  int bit_depth = 8;            // 8 or 16
  int channels = 1;             // 1 (grey) or 3 (grey replicated into B, G, R)
  int supersample = 4;          // samples per pixel axis in the pixels the rim crosses
  // Exposure of one line. 0 -> camera.exposure_s; if that is 0 too, 100 us (a phone's
  // shortest exposures are 1/8000-1/20000 s, the regime where stripes are visible).
  double exposure_s = 0.0;
  double lamp_brightness = 0.9;  // fraction of full scale of a lamp on for the whole exposure
  double ambient = 0.03;         // fraction of full scale everywhere (ceiling, walls)
  double blur_sigma_px = 0.0;    // Gaussian optics blur of all light sources (before the readout)
  // Gaussian blur after the readout (a phone ISP's demosaicing / noise reduction):
  // the only blur that smooths the stripes. 0 = a raw sensor.
  double isp_blur_sigma_px = 0.6;
  double read_noise = 0.0;       // standard deviation, fraction of full scale
  double full_well_electrons = 0.0;  // electrons at full scale; 0 = no shot noise
  double gain = 1.0;             // multiplies signal and shot noise (ISO gain)
  // Each lamp's PWM phase offset (cycles) is drawn from (phase_seed, lamp index), so
  // it stays the same from frame to frame as a free-running lamp driver's does.
  std::uint64_t phase_seed = 0;
  std::vector<Distractor> distractors;
  // Real optics (lamp_optics.hpp, docs/simulator.md "Real optics"); the defaults are
  // off and leave the output unchanged.
  LampRadiance radiance;    // brightness across each map lamp's face
  GlarePsf glare;           // halo around every source, before the readout
  CameraResponse response;  // vignetting, colour, tone curve
};

// Ground truth of one map lamp in one rendered frame.
struct LampTruth {
  std::size_t map_index = 0;
  std::string id;
  bool in_front = false;    // the whole disk is in front of the camera
  bool visible = false;     // some of its image falls inside the frame (and it was rendered)
  bool on_border = false;   // visible but cut by the frame border
  // The lamp's image: for a camera without distortion the exact ellipse of the conic;
  // with distortion the least-squares ellipse through 360 distorted rim points
  // (the distorted image of a circle is not exactly an ellipse).
  Ellipse ellipse;
  ImageConic conic_undistorted;  // exact conic in ideal pixels (disk_image_conic)
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  // image of the disk centre, distorted pixels
  double stripe_period_lines = 0.0;  // 1 / (frequency * line_time_s)
  double phase = 0.0;                // PWM cycle position at the start of exposure of line 0, [0, 1)
  double frequency_hz = 0.0;
  double duty_cycle = 0.0;
  // The in-frame lines (rows, or columns for Readout::kColumns) on which the lamp's
  // own light, were it on for the whole exposure, raises the stored value of some
  // pixel by >= kLitRise of full scale above the ambient there (after vignetting,
  // gain, clipping and the tone curve; green channel in colour): the region its
  // stripes can be read over, halo included. -1, -1 when there is none.
  static constexpr double kLitRise = 0.1;
  int lit_first_line = -1;
  int lit_last_line = -1;
  // Angle (radians, from map +x towards +y) of the lamp's unevenness
  // (LampRadiance::unevenness), drawn from (phase_seed, lamp index).
  double radiance_angle_rad = 0.0;
};

struct RenderedFrame {
  Image image;
  std::vector<LampTruth> lamps;  // one per map lamp, in map order
  // render_frame_moving: the largest image motion of a rendered lamp's centre during
  // one line's exposure (pixels), the motion blur the per-line render neglects. 0 for
  // render_frame.
  double motion_blur_px = 0.0;
};

// Fraction of the window [c0, c0 + width_cycles] (in PWM cycles) during which a square
// wave that is on for the first `duty` of each cycle is on; exact closed form.
double pwm_on_fraction(double c0, double width_cycles, double duty) noexcept;

// Renders one frame. frame_time_s is the start of exposure of line 0 (the dataset's
// timestamp). Lamps may have duty_cycle in [0, 1] here (1 = always on, used to
// measure geometry). Throws std::invalid_argument for an invalid camera, map or
// options (message names the field).
RenderedFrame render_frame(const Camera& camera, const LedMap& leds, const Pose& map_from_cam,
                           double frame_time_s, const RenderOptions& options, std::uint64_t seed);

// The camera's pose as a function of the time since the start of exposure of line 0
// (seconds): map_from_cam_at(k * line_time_s) is the pose line k is read from.
using PoseAtReadoutTime = std::function<Pose(double tau_s)>;

// Renders one frame of a camera that moves during the readout: line k (row or
// column, Camera::readout) is drawn from map_from_cam_at(k * line_time_s), lamps and
// distractor disks per line (each line's exact conic), windows from the pose at
// their centre's line. LampTruth holds the lamp's image from the pose at the line of
// its centre's image (self-consistent: that line is where the centre is seen). With a
// constant pose the image equals render_frame's. Throws as render_frame does, and
// std::invalid_argument when a pose is not finite.
RenderedFrame render_frame_moving(const Camera& camera, const LedMap& leds, const PoseAtReadoutTime& map_from_cam_at,
                                  double frame_time_s, const RenderOptions& options, std::uint64_t seed);

// ---- Scenes and datasets (what vlcloc_simulate runs) --------------------------------

// Errors of the angle sensor, applied to the true R_enu_cam as
//   R_measured = Rz(e_yaw) Rx(e_x) Ry(e_y) R_enu_cam,
// each error the sum of a first-order Gauss-Markov process (the slowly wandering,
// bias-like error a phone's sensor fusion makes; stationary from the first sample)
// and white noise. Sigmas are of the total: sigma^2 = sigma_bias^2 + sigma_white^2.
struct AttitudeNoise {
  double gravity_sigma_rad = deg_to_rad(0.3);  // per horizontal axis (e_x, e_y)
  double yaw_sigma_rad = deg_to_rad(3.0);      // compass (e_yaw)
  double correlation_time_s = 5.0;             // of the Gauss-Markov part
  double white_fraction = 0.2;                 // share of the variance that is white
  // 0: a new Gauss-Markov value at every sample. > 0: values at knots this far apart,
  // interpolated linearly between them: a fused sensor's error changes smoothly, so
  // the relative rotation over a frame's readout is the gyro's (with
  // white_fraction ~ 0). The motion presets use 1 s.
  double bias_step_s = 0.0;
};

// The camera's path. kStatic: frame i is taken at poses[i / frames_per_pose] (the
// camera holds each pose from halfway since the previous frame to halfway to the
// next). kWalk: the optical centre moves along the polyline `waypoints` at speed_mps
// (ping-pong at the ends), looking up, heading along the path, with a step-rhythm
// sway of the tilt (|tilt| <= max_tilt_rad) and a 2 cm vertical bob.
//
// Motion on top of a walk (all 0 by default, as the walk above):
//  - turning: the heading oscillates with two sinusoids (periods turn_period_s and
//    0.37 turn_period_s) whose peak yaw rates are 0.7 and 0.3 x turn_rate_rad_s;
//  - a hand's shake: tilt and yaw tremor of amplitude shake_rad at shake_frequency_hz
//    (and at 1.7x it, half the amplitude);
//  - a robot's vibration: tilt of amplitude vibration_rad and a vertical motion of
//    vibration_m at vibration_frequency_hz.
struct Trajectory {
  enum class Kind { kStatic, kWalk };
  Kind kind = Kind::kStatic;
  std::vector<Pose> poses;
  int frames_per_pose = 1;
  std::vector<Eigen::Vector3d> waypoints;
  double speed_mps = 0.7;
  double max_tilt_rad = deg_to_rad(20.0);
  double sway_period_s = 1.1;
  double turn_rate_rad_s = 0.0;
  double turn_period_s = 2.0;
  double shake_rad = 0.0;
  double shake_frequency_hz = 9.0;
  double vibration_rad = 0.0;
  double vibration_m = 0.0;
  double vibration_frequency_hz = 25.0;
};

struct SimulationScene {
  std::string name;
  Camera camera;
  LedMap leds;
  RenderOptions render;
  Trajectory trajectory;
  double frame_rate_hz = 30.0;
  int frames = 0;               // 0: static -> poses * frames_per_pose; walk -> 150
  double start_time_s = 1000.0;  // timestamp of the first frame
  bool write_imu = true;
  double imu_rate_hz = 100.0;
  AttitudeNoise attitude_noise;
  // Frame files: PNG (lossless, the default) or JPEG at jpeg_quality in [1, 100] (what
  // a phone or a camera module stores; 8-bit only).
  enum class ImageFormat { kPng, kJpeg };
  ImageFormat image_format = ImageFormat::kPng;
  int jpeg_quality = 90;
  // true: each line is rendered from the trajectory's pose at its own time
  // (render_frame_moving); false: the frame from the pose at its timestamp.
  bool motion_during_readout = false;
};

// Pose of the camera at time t_s (seconds since the first frame).
Pose trajectory_pose(const Trajectory& trajectory, double frame_rate_hz, double t_s);
// Number of frames the scene renders (SimulationScene::frames, or its default).
int scene_frame_count(const SimulationScene& scene);

// Built-in scenes: two-lamps-static, grid-walk, hard, one-lamp, no-imu, and the
// Built-in scenes: two-lamps-static, grid-walk, hard, one-lamp, no-imu, the
// real-optics-* family (real-optics-wide-bands, -bare-led, -reflector, -phone, -module),
// and cameras moving during the readout: walk-turn, hand-shake, robot-vibration.
std::vector<std::string> simulation_preset_names();
// Throws std::invalid_argument for an unknown name.
SimulationScene simulation_preset(const std::string& name);
// One line saying what the preset renders (vlcloc_simulate --help). Throws
// std::invalid_argument for an unknown name.
std::string simulation_preset_description(const std::string& name);
// Reads a scene YAML file (docs/simulator.md). Throws DatasetError naming file,
// line and field.
SimulationScene load_simulation_scene(const std::string& path);

struct SimulationSummary {
  int frames = 0;
  int imu_samples = 0;
  double mean_lamps_visible = 0.0;  // per frame
  int frames_without_lamp = 0;
  // Motion during the readout: the per-frame motion_blur_px, median and largest.
  double median_motion_blur_px = 0.0;
  double max_motion_blur_px = 0.0;
};

// Writes the dataset folder (camera.yaml, leds.yaml, frames.csv, frames/*.png or *.jpg,
// imu.csv unless !write_imu, groundtruth.csv) plus truth.csv, the per-frame, per-lamp
// ground truth of the rendered lamps (docs/simulator.md). frames_override > 0
// replaces the scene's frame count. progress(done, total) is called after each frame.
// Deterministic by seed: the same scene and seed give the same bytes.
SimulationSummary simulate_dataset(const SimulationScene& scene, const std::string& out_dir,
                                   std::uint64_t seed, int frames_override = 0,
                                   const std::function<void(int, int)>& progress = {});

}  // namespace vlcloc
