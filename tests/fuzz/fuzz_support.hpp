// Shared by the fuzz targets: a private scratch folder (the parsers read files),
// and the checks every target applies to what comes back: clean errors only,
// nothing non-finite out. A violation aborts, which libFuzzer reports as a crash.
#pragma once

#include <vlcloc/camera.hpp>
#include <vlcloc/common.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/led_map.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <unistd.h>

namespace vlcloc::fuzz {

[[noreturn]] inline void fail(std::string_view what) {
  std::fprintf(stderr, "fuzz check failed: %.*s\n", static_cast<int>(what.size()), what.data());
  std::abort();
}

inline void require(bool ok, std::string_view what) {
  if (!ok) fail(what);
}

// One folder per process (libFuzzer's -fork/-jobs run several processes).
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const auto p = std::filesystem::temp_directory_path() / ("vlcloc_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p;
  }();
  return dir;
}

inline void write_bytes(const std::filesystem::path& p, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) fail("cannot write the scratch file " + p.string());
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  write_bytes(p, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

inline void check_camera(const Camera& cam) {
  require(!validate(cam).has_value(), "a loaded camera does not validate");
}

inline void check_map(const LedMap& map) {
  require(!validate(map).has_value(), "a loaded LED map does not validate");
}

inline void check_ellipse(const Ellipse& e) {
  require(is_finite(e.center_px) && is_finite(e.semi_major_px) && is_finite(e.semi_minor_px) && is_finite(e.angle_rad),
          "non-finite ellipse");
}

inline void check_decode(const DecodeResult& r, std::size_t map_size) {
  require(is_finite(r.decode_ms), "non-finite decode_ms");
  for (const DetectedLamp& l : r.lamps) {
    check_ellipse(l.ellipse);
    for (const auto& p : l.rim_points_px) require(is_finite(p), "non-finite rim point");
    if (l.conic_undistorted) require(is_finite(l.conic_undistorted->C), "non-finite undistorted conic");
    require(is_finite(l.confidence) && l.confidence >= 0.0 && l.confidence <= 1.0, "confidence not in [0, 1]");
    for (double v : {l.rim_rms_px, l.frequency_hz, l.duty_cycle, l.period_lines, l.phase, l.periods_in_view,
                     l.area_px, l.modulation, l.blur_sigma_px})
      require(is_finite(v), "non-finite lamp feature");
    if (l.map_index) require(*l.map_index < map_size, "map_index out of range");
    if (l.reason == Reason::kOk) require(l.map_index.has_value(), "kOk without a map index");
  }
  for (const RejectedBlob& b : r.rejected) require(is_finite(b.center_px) && is_finite(b.size_px), "non-finite rejected blob");
}

}  // namespace vlcloc::fuzz
