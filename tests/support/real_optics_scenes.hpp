// Real-optics decoder scenes (issue 15, "What real lamps look like" 1-4), one class
// at a time, drawn at random in the parameter ranges of real lamps and cameras
// (docs/simulator.md "Real optics"): a 3x3 grid of lamps with distinct codes seen
// from below, with the distractors of decoder_scenes.hpp. The cameras are those of
// the real-optics-* presets. Used by real_optics_accuracy and test_lamp_optics.
#pragma once

#include <support/decoder_scenes.hpp>
#include <vlcloc/lamp_optics.hpp>
#include <vlcloc/simulator.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace vlcloc::testing {

enum class OpticsClass {
  kWideBands = 1,     // low frequencies at a long line time: periods 25-62 lines, dark runs 12-30 lines
  kBareLed = 2,       // a small saturated core and a striped glare halo, no crisp rim
  kReflector = 3,     // a bright centre, a reflector ring, brightness varying 2-5x inside a lamp
  kCameraOutput = 4,  // colour JPEG (quality 50-75), tone curve, vignetting, border cuts, 2-4 periods
  kCombined = 5,      // all at once: module -> 1 + 3 + 4 (reflectors at low frequencies), phone -> 2 + 4
};

inline const char* optics_class_name(OpticsClass c) {
  switch (c) {
    case OpticsClass::kWideBands: return "1 wide dark bands";
    case OpticsClass::kBareLed: return "2 bare LED + halo";
    case OpticsClass::kReflector: return "3 reflector / uneven";
    case OpticsClass::kCameraOutput: return "4 camera output";
    case OpticsClass::kCombined: return "1-4 combined";
  }
  return "?";
}

struct OpticsSceneOptions {
  OpticsClass cls = OpticsClass::kWideBands;
  Readout readout = Readout::kRows;
  bool phone = false;      // kCameraOutput, kCombined: the 33 MP phone (else the 8 MP module)
  double crop = 1.0;       // keep this fraction of the sensor (centred; same pixels and line time)
  bool distractors = true;
};

struct OpticsScene {
  DecoderScene scene;    // camera, map, pose, render options
  int jpeg_quality = 0;  // > 0: the frame is stored as a JPEG of this quality
};

// Largest / smallest radiance over the lamp's face (rho <= 1), sampled.
inline double radiance_ratio(const LampRadiance& r) {
  double lo = 1e300, hi = 0.0;
  for (int i = 0; i <= 40; ++i)
    for (int k = 0; k < 36; ++k) {
      const double L = lamp_radiance(r, i / 40.0, 2.0 * kPi * k / 36.0);
      lo = std::min(lo, L), hi = std::max(hi, L);
    }
  return lo > 0.0 ? hi / lo : 1e300;
}

template <typename Rng>
OpticsScene make_optics_scene(Rng& rng, const OpticsSceneOptions& o) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const auto lerp = [&](double a, double b) { return a + (b - a) * U(rng); };
  const bool phone = o.cls == OpticsClass::kBareLed ||
                     ((o.cls == OpticsClass::kCameraOutput || o.cls == OpticsClass::kCombined) && o.phone);
  // The class whose lamps this scene draws (combined: the phone's bare LEDs or the
  // module's reflectors, at the module's low frequencies), and whether it is stored
  // as a camera does.
  const bool combined = o.cls == OpticsClass::kCombined;
  const OpticsClass lamp_cls = combined ? (phone ? OpticsClass::kBareLed : OpticsClass::kReflector) : o.cls;
  const bool output = o.cls == OpticsClass::kCameraOutput || combined;
  OpticsScene out;
  DecoderScene& s = out.scene;
  Camera& cam = s.camera;
  cam = simulation_preset(phone ? "real-optics-bare-led" : "real-optics-reflector").camera;
  if (o.crop < 1.0) {
    const int w = std::max(64, static_cast<int>(cam.width * o.crop)), h = std::max(64, static_cast<int>(cam.height * o.crop));
    cam.K(0, 2) -= 0.5 * (cam.width - w);
    cam.K(1, 2) -= 0.5 * (cam.height - h);
    cam.width = w;
    cam.height = h;
  }
  cam.readout = o.readout;
  const double lt = cam.line_time_s, fpx = cam.K(0, 0);

  // Lamp size in the image, stripe period, exposure: by class.
  double radius_px = 30.0, f_mid = 0.0;
  RenderOptions& r = s.render;
  r.bit_depth = 8;
  r.channels = 1;
  r.ambient = lerp(0.02, 0.06);
  r.blur_sigma_px = lerp(0.7, 1.5);
  r.isp_blur_sigma_px = lerp(0.4, 0.9);
  r.read_noise = lerp(0.002, 0.008);
  r.full_well_electrons = lerp(4000.0, 12000.0);
  r.lamp_brightness = lerp(0.7, 1.3);
  std::vector<std::pair<double, double>> codes;
  const int n = 9;
  switch (lamp_cls) {
    case OpticsClass::kCombined: break;  // never: lamp_cls is one of 1-4
    case OpticsClass::kWideBands: {
      radius_px = lerp(35.0, 90.0);
      r.exposure_s = lerp(20e-6, 60e-6);
      // Periods 25-62 lines in 12% steps; duties that leave dark runs of 12-30 lines
      // after the exposure smoothing ((1 - duty) P - E lines).
      const double E = r.exposure_s / lt;
      for (int i = 0; i < n; ++i) {
        const double P = 25.0 * std::pow(1.12, i);
        const double dark = lerp(12.0, std::min(30.0, 0.7 * P));
        codes.emplace_back(1.0 / (P * lt), std::clamp(1.0 - (dark + E) / P, 0.2, 0.8));
      }
      break;
    }
    case OpticsClass::kBareLed: {
      radius_px = lerp(12.0, 30.0);
      r.exposure_s = lerp(30e-6, 80e-6);
      r.lamp_brightness = 5.0 * std::pow(4.0, U(rng));  // 5-20x full scale: the core saturates
      r.glare.halo_fraction = lerp(0.2, 0.4);
      r.glare.halo_width_px = lerp(1.0, 2.0) * radius_px;
      r.glare.halo_beta = lerp(1.5, 2.5);
      // The halo reaches ~3 core radii: 2-4.5 periods over it.
      f_mid = 1.0 / ((2.0 * 3.0 * radius_px / lerp(2.0, 4.5)) * lt);
      break;
    }
    case OpticsClass::kReflector: {
      radius_px = lerp(30.0, 90.0);
      r.exposure_s = lerp(20e-6, 60e-6);
      LampRadiance& a = r.radiance;
      do {
        a.centre_gain = lerp(0.5, 2.0);
        a.centre_width = lerp(0.2, 0.4);
        a.ring_gain = lerp(0.3, 1.2);
        a.ring_radius = lerp(0.75, 0.92);
        a.ring_width = lerp(0.03, 0.07);
        a.edge_level = lerp(0.5, 1.0);
        a.unevenness = lerp(0.0, 0.3);
      } while (radiance_ratio(a) < 2.0 || radiance_ratio(a) > 5.0);
      double peak = 0.0;
      for (int i = 0; i <= 40; ++i) peak = std::max(peak, lamp_radiance(a, i / 40.0, 0.0) * (1.0 + a.unevenness));
      r.lamp_brightness = lerp(0.7, 1.5) / peak;  // the brightest part at 0.7-1.5 of full scale
      if (combined) {  // the module's reflectors at low frequencies: wide dark bands
        const double E = r.exposure_s / lt;
        for (int i = 0; i < n; ++i) {
          const double P = 25.0 * std::pow(1.12, i);
          codes.emplace_back(1.0 / (P * lt), std::clamp(1.0 - (lerp(12.0, std::min(30.0, 0.7 * P)) + E) / P, 0.2, 0.8));
        }
      }
      f_mid = 1.0 / ((2.0 * radius_px / lerp(2.0, 6.0)) * lt);
      break;
    }
    case OpticsClass::kCameraOutput: {
      radius_px = lerp(15.0, phone ? 50.0 : 60.0);
      r.exposure_s = phone ? lerp(30e-6, 80e-6) : lerp(20e-6, 60e-6);
      f_mid = 1.0 / ((2.0 * radius_px / lerp(2.0, 4.0)) * lt);
      break;
    }
  }
  if (output) {
    r.channels = 3;
    r.response.gamma = 2.2;
    r.response.vignetting_loss = lerp(0.3, 0.6);
    r.response.lamp_colour_bgr = Eigen::Vector3d(lerp(0.9, 1.0), lerp(0.93, 1.0), lerp(0.8, 0.95));
    r.response.ambient_colour_bgr = Eigen::Vector3d(lerp(0.75, 0.95), lerp(0.9, 1.0), 1.0);
    r.ambient = lerp(0.01, 0.04);
    out.jpeg_quality = static_cast<int>(lerp(50.0, 75.0));
  }
  if (codes.empty()) codes = decoder_map_codes(n, f_mid);
  std::shuffle(codes.begin(), codes.end(), rng);
  cam.exposure_s = r.exposure_s;

  const double depth = lamp_cls == OpticsClass::kBareLed ? 1.3 : 2.5;  // metres below the lamp plane
  const double radius_m = radius_px * depth / fpx;
  const double lamp_z = 3.0;
  // Bare LEDs are small for their spacing; the others 6-9 radii apart.
  const double spacing = lamp_cls == OpticsClass::kBareLed ? lerp(10.0, 14.0) * radius_m : lerp(6.0, 9.0) * radius_m;
  s.map.map_north_rad = 0.0;
  for (int i = 0; i < n; ++i) {
    Lamp l;
    l.id = "L" + std::to_string(i + 1);
    l.position_m = Eigen::Vector3d(((i % 3) - 1.0) * spacing, ((i / 3) - 1.0) * spacing, lamp_z);
    l.radius_m = radius_m;
    l.frequency_hz = codes[static_cast<std::size_t>(i)].first;
    l.duty_cycle = codes[static_cast<std::size_t>(i)].second;
    s.map.lamps.push_back(l);
  }
  const double tilt = lerp(0.0, deg_to_rad(output ? 20.0 : 12.0));
  s.map_from_cam.R = upward_camera_rotation(lerp(-kPi, kPi), tilt, lerp(-kPi, kPi));
  // Camera output: the grid is pushed towards a corner of the view, so that lamps are
  // cut by the border; elsewhere it is near the centre.
  double shift = 0.5 * spacing;
  if (output) {
    const double half_w = 0.5 * cam.width * depth / fpx, half_h = 0.5 * cam.height * depth / fpx;
    shift = std::max(0.5 * spacing, std::min(half_w, half_h) - 0.5 * spacing);
  }
  s.map_from_cam.t = Eigen::Vector3d(lerp(-1.0, 1.0) * shift, lerp(-1.0, 1.0) * shift, lamp_z - depth);
  r.phase_seed = static_cast<std::uint64_t>(U(rng) * 1e9);
  if (o.distractors)  // as decoder_scenes.hpp; a bare LED's steady neighbour is half as bright
    add_grid_distractors(r, s.map, spacing, radius_m, lamp_cls == OpticsClass::kBareLed ? 0.5 * r.lamp_brightness : 0.8,
                         lerp(0.0, kPi));
  return out;
}

// Periods of a lamp's stripes over the lines it lights in the frame (LampTruth's
// lit lines: the core and, with a halo, the halo).
inline double lit_periods(const LampTruth& t) {
  if (t.lit_first_line < 0 || !(t.stripe_period_lines > 0.0)) return 0.0;
  return (t.lit_last_line - t.lit_first_line + 1) / t.stripe_period_lines;
}

}  // namespace vlcloc::testing
