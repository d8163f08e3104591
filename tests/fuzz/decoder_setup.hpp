// The camera and LED map the decoder fuzz targets decode against: a small
// upward-looking camera (160 x 120, the size of the seeds make_synthetic_seeds.py
// writes) under two lamps of distinct PWM.
#pragma once

#include <vlcloc/camera.hpp>
#include <vlcloc/led_map.hpp>

namespace vlcloc::fuzz {

inline Camera decoder_camera(Readout readout = Readout::kRows) {
  Camera c;
  c.width = 160;
  c.height = 120;
  c.K << 200.0, 0.0, 79.5, 0.0, 200.0, 59.5, 0.0, 0.0, 1.0;
  c.distortion[0] = -0.05;
  c.line_time_s = 3.0e-5;
  c.exposure_s = 1.0e-4;
  c.readout = readout;
  return c;
}

inline LedMap decoder_map() {
  LedMap m;
  m.lamps.push_back({"A", {-0.3, 0.1, 3.0}, 0.08, 1000.0, 0.5});
  m.lamps.push_back({"B", {0.35, -0.1, 3.0}, 0.08, 1600.0, 0.35});
  return m;
}

}  // namespace vlcloc::fuzz
