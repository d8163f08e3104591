// Sensor stage of the renderer (src/simulator.cpp): the light of every source to stored
// pixel values (ambient, shot and read noise, gain, vignetting, colour, saturation, the
// tone curve, quantisation). Internal to src/.
#pragma once

#include <vlcloc/camera.hpp>
#include <vlcloc/image.hpp>
#include <vlcloc/simulator.hpp>

#include "render_raster.hpp"

#include <cstdint>
#include <utility>
#include <vector>

namespace vlcloc::detail {

// The lines (in-frame, clipped to the image) on which a source's full-on light
// (box buffer `light` times `brightness`) lifts the stored value of some pixel by
// >= LampTruth::kLitRise above the ambient (green channel in colour).
std::pair<int, int> lit_line_range(const std::vector<float>& light, const Box& box, double brightness,
                                   const Camera& cam, const RenderOptions& o);

// The frame the sensor stores from `light` (one row per image row, empty where no
// source reaches: ambient only), the noise drawn from `seed`.
Image expose_sensor(const std::vector<std::vector<float>>& light, const Camera& cam, const RenderOptions& o,
                    std::uint64_t seed);

}  // namespace vlcloc::detail
