// vlcloc_decode: find the PWM lamps in one image, read their IDs, print them
// (table or JSON) and optionally draw an overlay; or measure the rolling-shutter
// line time from a photo of a lamp of known frequency.
#include <vlcloc/dataset.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

using namespace vlcloc;

namespace {

constexpr const char* kUsage =
    "usage: vlcloc_decode IMAGE --camera camera.yaml --leds leds.yaml [--json] [--overlay out.png]\n"
    "       vlcloc_decode IMAGE --estimate-line-time FREQ_HZ [--camera camera.yaml] [--readout rows|columns]\n"
    "                     [--exposure-s SECONDS] [--json]\n"
    "\n"
    "Finds each PWM lamp in IMAGE (PNG/JPEG/..., 8/16-bit, grey or colour), measures its\n"
    "ellipse on sub-pixel rim points, reads its stripes (frequency, duty) and matches them\n"
    "to the LED map. Pixel coordinates: (0,0) is the centre of the top-left pixel.\n"
    "\n"
    "  --camera FILE          camera calibration with line_time_s (OpenCV/ROS/Kalibr YAML)\n"
    "  --leds FILE            LED map (leds.yaml)\n"
    "  --json                 print one JSON object instead of the table\n"
    "  --overlay FILE.png     draw ellipses, ids, rim points, border flags, rejected blobs\n"
    "  --estimate-line-time F photograph a lamp of PWM frequency F Hz (or let it light the\n"
    "                         whole sensor through a diffuser); prints line_time_s\n"
    "  --readout rows|columns rolling-shutter direction for --estimate-line-time (default:\n"
    "                         the camera's, or rows)\n"
    "  --exposure-s S         line exposure for --estimate-line-time (default: the camera's)\n"
    "  -h, --help             this text\n"
    "\n"
    "Exit status: 0 on success (also when no lamp is found), 1 on bad input, 2 on usage errors.\n";


// JSON numbers: never NaN/Inf (not valid JSON).
std::string num(double v, int prec = 6) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", prec, v);
  return b;
}

int usage_error(const std::string& msg) {
  std::cerr << "vlcloc_decode: " << msg << "\n" << kUsage;
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string image_path, camera_path, leds_path, overlay_path, readout_arg;
  bool json = false;
  std::optional<double> estimate_hz, exposure_arg;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&](const char* name) -> std::optional<std::string> {
      if (i + 1 >= argc) return std::nullopt;
      (void)name;
      return std::string(argv[++i]);
    };
    const auto number = [](const std::string& s) -> std::optional<double> {
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (end == s.c_str() || *end != '\0' || !std::isfinite(v)) return std::nullopt;
      return v;
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--json") {
      json = true;
    } else if (a == "--camera" || a == "--leds" || a == "--overlay" || a == "--readout") {
      const auto v = value(a.c_str());
      if (!v) return usage_error(a + " needs a value");
      (a == "--camera" ? camera_path : a == "--leds" ? leds_path : a == "--overlay" ? overlay_path : readout_arg) = *v;
    } else if (a == "--estimate-line-time" || a == "--exposure-s") {
      const auto v = value(a.c_str());
      const auto x = v ? number(*v) : std::nullopt;
      if (!x || !(*x > 0.0)) return usage_error(a + " needs a positive number");
      (a == "--estimate-line-time" ? estimate_hz : exposure_arg) = *x;
    } else if (!a.empty() && a[0] == '-') {
      return usage_error("unknown option " + a);
    } else if (image_path.empty()) {
      image_path = a;
    } else {
      return usage_error("more than one IMAGE given");
    }
  }
  if (image_path.empty()) return usage_error("no IMAGE given");
  if (!readout_arg.empty() && readout_arg != "rows" && readout_arg != "columns")
    return usage_error("--readout must be rows or columns");
  if (!estimate_hz && (camera_path.empty() || leds_path.empty()))
    return usage_error("--camera and --leds are required (or --estimate-line-time)");

  try {
    std::optional<Camera> camera;
    if (!camera_path.empty()) camera = load_camera(camera_path);
    const Image image = read_image(image_path);

    if (estimate_hz) {
      Readout readout = camera ? camera->readout : Readout::kRows;
      if (!readout_arg.empty()) readout = readout_arg == "rows" ? Readout::kRows : Readout::kColumns;
      const double exposure = exposure_arg ? *exposure_arg : camera ? camera->exposure_s : 0.0;
      const LineTimeEstimate e = estimate_line_time_s(image.view(), *estimate_hz, readout, exposure);
      if (json) {
        std::cout << "{\"image\": " << json_string(image_path) << ", \"reason\": " << json_string(std::string(to_string(e.reason)))
                  << ", \"line_time_s\": " << (e.reason == Reason::kOk ? num(e.line_time_s, 9) : "null")
                  << ", \"period_lines\": " << num(e.period_lines) << ", \"periods_in_view\": " << num(e.periods_in_view)
                  << ", \"lamps_used\": " << e.lamps_used << ", \"flat_field\": " << (e.flat_field ? "true" : "false")
                  << "}\n";
      } else if (e.reason == Reason::kOk) {
        std::printf("line_time_s: %.9g\n", e.line_time_s);
        if (e.flat_field)
          std::printf("(band period %.3f lines over the whole frame, %.1f periods in view: a flat field, no lamp outline)\n",
                      e.period_lines, e.periods_in_view);
        else
          std::printf("(stripe period %.3f lines, %.1f periods in view, %d modulated blob(s) seen)\n", e.period_lines,
                      e.periods_in_view, e.lamps_used);
      } else {
        std::printf("no estimate: %s (need one lamp, or bands across the frame, with >= 1.5 periods in view)\n",
                    std::string(to_string(e.reason)).c_str());
      }
      return e.reason == Reason::kOk ? 0 : 1;
    }

    const LedMap map = load_led_map(leds_path);
    const StripeDecoder decoder(*camera, map);
    const DecodeResult r = decoder.decode(image.view());
    if (image.width != camera->width || image.height != camera->height)
      std::cerr << "vlcloc_decode: warning: image is " << image.width << "x" << image.height << ", camera.yaml says "
                << camera->width << "x" << camera->height << "\n";
    if (json) {
      std::ostringstream o;
      o << "{\"image\": " << json_string(image_path) << ", \"width\": " << r.width << ", \"height\": " << r.height
        << ", \"decode_ms\": " << num(r.decode_ms, 4) << ", \"lamps\": [";
      for (std::size_t i = 0; i < r.lamps.size(); ++i) {
        const DetectedLamp& l = r.lamps[i];
        const Ellipse& e = l.ellipse;
        o << (i ? ", " : "") << "{\"id\": " << (l.id.empty() ? "null" : json_string(l.id))
          << ", \"confidence\": " << num(l.confidence, 4) << ", \"center_px\": [" << num(e.center_px.x(), 8) << ", "
          << num(e.center_px.y(), 8) << "], \"semi_axes_px\": [" << num(e.semi_major_px, 7) << ", "
          << num(e.semi_minor_px, 7) << "], \"angle_deg\": " << num(rad_to_deg(e.angle_rad), 7)
          << ", \"frequency_hz\": " << num(l.frequency_hz, 7) << ", \"duty_cycle\": " << num(l.duty_cycle, 4)
          << ", \"stripes\": " << l.stripes << ", \"on_border\": " << (l.on_border ? "true" : "false")
          << ", \"reason\": " << json_string(std::string(to_string(l.reason))) << ", \"why\": " << json_string(l.why)
          << ", \"period_lines\": " << num(l.period_lines) << ", \"area_px\": " << num(l.area_px)
          << ", \"rim_points\": " << l.rim_points_px.size() << ", \"rim_rms_px\": " << num(l.rim_rms_px, 4) << "}";
      }
      o << "]}\n";
      std::cout << o.str();
    } else {
      std::printf("%s: %dx%d, %zu lamp(s), %zu rejected blob(s), %.2f ms\n", image_path.c_str(), r.width, r.height,
                  r.lamps.size(), r.rejected.size(), r.decode_ms);
      std::printf("%-10s %5s %21s %17s %7s %10s %5s %7s %6s  %s\n", "id", "conf", "centre px", "axes px", "angle",
                  "freq Hz", "duty", "stripes", "border", "why");
      for (const DetectedLamp& l : r.lamps) {
        const Ellipse& e = l.ellipse;
        std::printf("%-10s %5.2f (%9.3f, %9.3f) (%7.3f, %7.3f) %7.2f %10.1f %5.2f %7d %6s  %s\n",
                    l.id.empty() ? "unknown" : l.id.c_str(), l.confidence, e.center_px.x(), e.center_px.y(),
                    e.semi_major_px, e.semi_minor_px, rad_to_deg(e.angle_rad), l.frequency_hz, l.duty_cycle, l.stripes,
                    l.on_border ? "yes" : "no", l.why.c_str());
      }
      for (const RejectedBlob& b : r.rejected)
        std::printf("rejected   at (%.0f, %.0f), %.0fx%.0f px: %s\n", b.center_px.x(), b.center_px.y(), b.size_px.x(),
                    b.size_px.y(), b.why.c_str());
    }
    if (!overlay_path.empty()) write_png(overlay_path, draw_decode_overlay(image.view(), r));
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "vlcloc_decode: " << e.what() << "\n";
    return 1;
  }
}
