// The LED map: where each ceiling lamp is and how it blinks (leds.yaml).
#pragma once

#include <vlcloc/common.hpp>

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace vlcloc {

struct Lamp {
  std::string id;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // centre of the emitting disk, map frame
  double radius_m = 0.0;                                 // metres; the disk is horizontal, facing down
  double frequency_hz = 0.0;                            // PWM frequency
  double duty_cycle = 0.5;                              // fraction of each period the lamp is on
  // leds.yaml `surveyed` (default true): the position is measured and trusted;
  // false marks a rough prior (a floor plan) that a survey may move
  // (vlcloc/survey.hpp). Localization ignores it.
  bool surveyed = true;
};

struct LedMap {
  double map_north_rad = 0.0;  // bearing of the map's +Y axis from north, eastward positive
  std::vector<Lamp> lamps;

  // Index of the lamp with this id, or nullopt.
  std::optional<std::size_t> index_of(const std::string& id) const {
    for (std::size_t i = 0; i < lamps.size(); ++i)
      if (lamps[i].id == id) return i;
    return std::nullopt;
  }
  const Lamp* find(const std::string& id) const {
    const auto i = index_of(id);
    return i ? &lamps[*i] : nullptr;
  }
};

// What is wrong with one lamp, or nullopt.
inline std::optional<std::string> validate(const Lamp& l) {
  if (l.id.empty()) return std::string("id is empty");
  if (!is_finite(l.position_m)) return "lamp " + l.id + ": position is not finite";
  if (!is_finite(l.radius_m) || !(l.radius_m > 0.0)) return "lamp " + l.id + ": radius must be > 0";
  if (!is_finite(l.frequency_hz) || !(l.frequency_hz > 0.0))
    return "lamp " + l.id + ": frequency_hz must be > 0";
  if (!is_finite(l.duty_cycle) || !(l.duty_cycle > 0.0) || !(l.duty_cycle < 1.0))
    return "lamp " + l.id + ": duty_cycle must be in (0, 1)";
  return std::nullopt;
}

// What is wrong with the map (first problem found), or nullopt.
inline std::optional<std::string> validate(const LedMap& m) {
  if (!is_finite(m.map_north_rad)) return std::string("map_north_deg is not finite");
  for (std::size_t i = 0; i < m.lamps.size(); ++i) {
    if (auto e = validate(m.lamps[i])) return "leds[" + std::to_string(i) + "]: " + *e;
    for (std::size_t j = 0; j < i; ++j)
      if (m.lamps[j].id == m.lamps[i].id)
        return "leds[" + std::to_string(i) + "]: duplicate id " + m.lamps[i].id;
  }
  return std::nullopt;
}

}  // namespace vlcloc
