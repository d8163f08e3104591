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
//  - then, in this order: optics blur (Gaussian, on the light only), ambient,
//    shot noise (Poisson, Gaussian approximation), gain, read noise, saturation at
//    full scale, quantisation to 8 or 16 bits.
//  - the pose is held fixed during the readout of one frame (no motion blur or
//    rolling-shutter skew from motion).
// Deterministic by seed; no global state; safe to call from several threads.
#pragma once

#include <vlcloc/camera.hpp>
#include <vlcloc/conic.hpp>
#include <vlcloc/image.hpp>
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
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // centre, map frame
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
  double blur_sigma_px = 0.0;    // Gaussian optics blur of all light sources
  double read_noise = 0.0;       // standard deviation, fraction of full scale
  double full_well_electrons = 0.0;  // electrons at full scale; 0 = no shot noise
  double gain = 1.0;             // multiplies signal and shot noise (ISO gain)
  // Each lamp's PWM phase offset (cycles) is drawn from (phase_seed, lamp index), so
  // it stays the same from frame to frame as a free-running lamp driver's does.
  std::uint64_t phase_seed = 0;
  std::vector<Distractor> distractors;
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
};

struct RenderedFrame {
  Image image;
  std::vector<LampTruth> lamps;  // one per map lamp, in map order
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

}  // namespace vlcloc
