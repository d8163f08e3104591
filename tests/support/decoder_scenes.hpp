// Rendered decoder scenes (render_frame): a grid of ceiling lamps with distinct
// (frequency, duty) seen from below at a chosen image radius and stripe count,
// with blur, noise, distortion and distractors (an unmodulated lamp, a window, a
// dimmer blurred reflection of a lamp). Used by test_decoder, bench_decoder and
// decoder_accuracy so that all three decode the same kind of frame.
#pragma once

#include <support/scenes.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/simulator.hpp>

#include <algorithm>
#include <random>
#include <vector>

namespace vlcloc::testing {

// Between the lamps of a square grid (decoder_map order): an ordinary light of
// `steady_brightness`, a window turned by window_yaw_rad, and a dimmer, blurred
// reflection of the middle lamp.
inline void add_grid_distractors(RenderOptions& r, const LedMap& map, double spacing, double radius_m,
                                 double steady_brightness, double window_yaw_rad) {
  const std::size_t n = map.lamps.size();
  Distractor d;
  d.kind = Distractor::Kind::kUnmodulatedLamp;
  d.position_m = map.lamps[0].position_m + Eigen::Vector3d(0.5 * spacing, 0.0, 0.0);
  d.radius_m = 0.8 * radius_m;
  d.brightness = steady_brightness;
  r.distractors.push_back(d);
  Distractor w;
  w.kind = Distractor::Kind::kWindow;
  w.position_m = map.lamps[n - 1].position_m + Eigen::Vector3d(-0.5 * spacing, 0.0, 0.0);
  w.size_m = Eigen::Vector2d(1.5 * radius_m, 2.5 * radius_m);
  w.yaw_rad = window_yaw_rad;
  w.brightness = 0.7;
  r.distractors.push_back(w);
  Distractor rf;
  rf.kind = Distractor::Kind::kReflection;
  rf.source_lamp = n / 2;
  rf.position_m = map.lamps[n / 2].position_m + Eigen::Vector3d(0.0, 0.5 * spacing, 0.0);
  rf.radius_m = 1.2 * radius_m;
  rf.brightness = 0.35;
  rf.blur_sigma_px = 3.0;
  r.distractors.push_back(rf);
}

struct DecoderSceneOptions {
  double radius_px = 30.0;      // lamp radius in the image (untilted, at the image centre)
  double periods = 3.0;         // stripe periods across a lamp's diameter (mean over the map)
  double period_spread = 1.6;   // map frequencies span this ratio around `periods`
  int grid = 3;                 // grid x grid lamps
  double spacing_radii = 7.0;   // lamp spacing in lamp radii
  double max_tilt_rad = deg_to_rad(15.0);
  Readout readout = Readout::kRows;
  bool distortion = true;
  bool distractors = true;
  double blur_sigma_px = 1.0;      // optics (before the readout: softens the outline only)
  double isp_blur_sigma_px = 0.6;  // after the readout (smooths the stripes too)
  double read_noise = 0.004;
  double full_well_electrons = 20000.0;
  double exposure_s = 60e-6;
  double lamp_brightness = 0.9;  // > 1 saturates the lamp
  int bit_depth = 8;
  int channels = 1;
  int width = 1920, height = 1080;
};

struct DecoderScene {
  Camera camera;
  LedMap map;
  Pose map_from_cam;
  RenderOptions render;
};

// Frequencies for a map: geometric steps of 12% (3 frequency tolerances) so that
// no two lamps of the map are confusable, duties cycling 0.3/0.5/0.7.
inline std::vector<std::pair<double, double>> decoder_map_codes(int n, double f_mid) {
  std::vector<std::pair<double, double>> out;
  const double step = 1.12;
  const double f0 = f_mid / std::pow(step, 0.5 * (n - 1));
  const double duties[3] = {0.3, 0.5, 0.7};
  for (int i = 0; i < n; ++i) out.emplace_back(f0 * std::pow(step, i), duties[i % 3]);
  return out;
}

template <typename Rng>
DecoderScene make_decoder_scene(Rng& rng, const DecoderSceneOptions& o) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const auto lerp = [&](double a, double b) { return a + (b - a) * U(rng); };
  DecoderScene s;
  Camera& cam = s.camera;
  cam.width = o.width;
  cam.height = o.height;
  const double f = 1400.0 * o.width / 1920.0;
  cam.K << f, 0.0, 0.5 * (o.width - 1), 0.0, f, 0.5 * (o.height - 1), 0.0, 0.0, 1.0;
  cam.readout = o.readout;
  cam.line_time_s = 1.0 / (30.0 * (o.readout == Readout::kRows ? o.height : o.width) * 1.04);
  cam.exposure_s = o.exposure_s;
  if (o.distortion) {
    cam.distortion.setZero();
    cam.distortion[0] = lerp(-0.15, 0.05);
    cam.distortion[1] = lerp(-0.02, 0.05);
    cam.distortion[2] = lerp(-5e-4, 5e-4);
    cam.distortion[3] = lerp(-5e-4, 5e-4);
  }
  const double depth = 2.5;  // metres below the lamp plane
  const double radius_m = o.radius_px * depth / f;
  const double lamp_z = 3.0;
  const int n = o.grid * o.grid;
  // Period in lines P = 2 r / periods  ->  f = 1 / (P line_time).
  const double f_mid = 1.0 / ((2.0 * o.radius_px / o.periods) * cam.line_time_s);
  auto codes = decoder_map_codes(n, f_mid);
  std::shuffle(codes.begin(), codes.end(), rng);
  const double spacing = o.spacing_radii * radius_m;
  s.map.map_north_rad = 0.0;
  for (int i = 0; i < n; ++i) {
    Lamp l;
    l.id = "L" + std::to_string(i + 1);
    l.position_m = Eigen::Vector3d(((i % o.grid) - 0.5 * (o.grid - 1)) * spacing,
                                   ((i / o.grid) - 0.5 * (o.grid - 1)) * spacing, lamp_z);
    l.radius_m = radius_m;
    l.frequency_hz = codes[i].first;
    l.duty_cycle = codes[i].second;
    s.map.lamps.push_back(l);
  }
  s.map_from_cam.R = upward_camera_rotation(lerp(-kPi, kPi), lerp(0.0, o.max_tilt_rad), lerp(-kPi, kPi));
  s.map_from_cam.t = Eigen::Vector3d(lerp(-0.5, 0.5) * spacing, lerp(-0.5, 0.5) * spacing, lamp_z - depth);

  RenderOptions& r = s.render;
  r.bit_depth = o.bit_depth;
  r.channels = o.channels;
  r.exposure_s = o.exposure_s;
  r.lamp_brightness = o.lamp_brightness;
  r.ambient = lerp(0.02, 0.08);
  r.blur_sigma_px = o.blur_sigma_px;
  r.isp_blur_sigma_px = o.isp_blur_sigma_px;
  r.read_noise = o.read_noise;
  r.full_well_electrons = o.full_well_electrons;
  r.phase_seed = static_cast<std::uint64_t>(U(rng) * 1e9);
  if (o.distractors) add_grid_distractors(r, s.map, spacing, radius_m, 0.8, lerp(0.0, kPi));
  return s;
}

}  // namespace vlcloc::testing
