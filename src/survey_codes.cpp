// The code-plan check (docs/survey.md): which pairs of lamp codes the decoder
// confuses on a given camera at a given lamp size. Pairs whose codes are close in
// the decoder's own tolerance units are rendered with the simulator (each lamp
// alone, straight above the camera, at the distance that gives min_radius_px) and
// decoded against a map of the two; a pair is confused when a render of one is
// read as the other or reported ambiguous.
#include <vlcloc/survey.hpp>

#include <vlcloc/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace vlcloc {

double code_distance(const Lamp& a, const Lamp& b, const DecoderOptions& d) {
  const double fm = 0.5 * (a.frequency_hz + b.frequency_hz);
  const double df = (a.frequency_hz - b.frequency_hz) / (fm * d.frequency_tolerance);
  const double dd = (a.duty_cycle - b.duty_cycle) / d.duty_tolerance;
  return std::sqrt(df * df + dd * dd);
}

namespace {

// A small camera with the user's line time, exposure, readout and focal length,
// the lamp image centred: the stripes depend on the lines, not on the frame size.
Camera crop_camera(const Camera& cam, double radius_px) {
  Camera c = cam;
  const int size = std::max(64, static_cast<int>(std::ceil(6.0 * radius_px)));
  c.width = c.height = size;
  c.K(0, 2) = c.K(1, 2) = 0.5 * (size - 1);
  c.distortion.setZero();
  return c;
}

enum class Read { kRight, kOther, kAmbiguous, kNone };

// Renders lamp `lamp` alone at radius_px and decodes it against {lamp, other}.
Read render_and_read(const Camera& cam, const Lamp& lamp, const Lamp& other, double radius_px,
                     const CodeCheckOptions& o, int k) {
  const double f = 0.5 * (cam.fx() + cam.fy());
  Lamp l = lamp;
  l.position_m = Eigen::Vector3d(0.0, 0.0, f * lamp.radius_m / radius_px);  // camera at the origin, looking up
  LedMap render_map;
  render_map.lamps = {l};
  RenderOptions ro = o.render;
  ro.phase_seed = o.seed * 7919u + static_cast<std::uint64_t>(k);
  const double t = 0.013 * k + 1e-4 * static_cast<double>(o.seed % 97);
  const RenderedFrame fr = render_frame(cam, render_map, Pose{}, t, ro, o.seed * 104729u + static_cast<std::uint64_t>(k));
  LedMap decode_map;
  Lamp b = other;
  b.position_m = Eigen::Vector3d(0.3, 0.0, l.position_m.z());
  decode_map.lamps = {l, b};
  const StripeDecoder dec(cam, decode_map, o.decoder);
  const DecodeResult r = dec.decode(fr.image.view());
  const Eigen::Vector2d centre = cam.principal_point();
  const DetectedLamp* best = nullptr;
  for (const DetectedLamp& d : r.lamps)
    if (!best || (d.ellipse.center_px - centre).norm() < (best->ellipse.center_px - centre).norm()) best = &d;
  if (!best || (best->ellipse.center_px - centre).norm() > std::max(3.0, 0.3 * radius_px)) return Read::kNone;
  if (best->reason == Reason::kAmbiguous) return Read::kAmbiguous;
  if (best->reason != Reason::kOk || !best->map_index) return Read::kNone;
  return *best->map_index == 0 ? Read::kRight : Read::kOther;
}

struct Tally {
  int renders = 0, other = 0, ambiguous = 0, none = 0;
};

Tally render_pair(const Camera& cam, const Lamp& a, const Lamp& b, const CodeCheckOptions& o) {
  Tally t;
  for (int k = 0; k < o.renders_per_lamp; ++k) {
    for (const bool first : {true, false}) {
      const Read r = first ? render_and_read(cam, a, b, o.min_radius_px, o, 2 * k)
                           : render_and_read(cam, b, a, o.min_radius_px, o, 2 * k + 1);
      ++t.renders;
      t.other += r == Read::kOther;
      t.ambiguous += r == Read::kAmbiguous;
      t.none += r == Read::kNone;
    }
  }
  return t;
}

// Frequencies the camera can read: at least the decoder's min_periods stripe periods
// across the lamp, a period of at least 4 lines, and an exposure of at most half
// a period (longer ones average the stripes out).
void readable_band(const Camera& cam, const CodeCheckOptions& o, double exposure_s, double* lo, double* hi) {
  const double diameter_lines = 2.0 * o.min_radius_px;
  *lo = o.decoder.min_periods / (diameter_lines * cam.line_time_s);
  *hi = 1.0 / (4.0 * cam.line_time_s);
  if (exposure_s > 0.0) *hi = std::min(*hi, 0.5 / exposure_s);
}

}  // namespace

CodeCheckResult check_codes(const Camera& camera, const LedMap& map, const CodeCheckOptions& o) {
  if (const auto e = validate(camera)) throw std::invalid_argument("camera: " + std::string(*e));
  if (const auto e = validate(map)) throw std::invalid_argument("map: " + *e);
  if (!(camera.line_time_s > 0.0)) throw std::invalid_argument("camera: line_time_s must be > 0 to check codes");
  if (!(o.min_radius_px >= 4.0) || !std::isfinite(o.min_radius_px) || !(o.screen_distance > 0.0) ||
      !std::isfinite(o.screen_distance) || o.renders_per_lamp < 1)
    throw std::invalid_argument("code check options: min_radius_px >= 4, screen_distance > 0, renders_per_lamp >= 1");
  CodeCheckResult res;
  res.line_time_s = camera.line_time_s;
  res.exposure_s = o.render.exposure_s > 0.0 ? o.render.exposure_s : camera.exposure_s;
  const Camera cam = crop_camera(camera, o.min_radius_px);
  double lo = 0.0, hi = 0.0;
  readable_band(camera, o, res.exposure_s, &lo, &hi);
  for (const Lamp& l : map.lamps) {
    LampCode c;
    c.id = l.id;
    c.frequency_hz = l.frequency_hz;
    c.duty_cycle = l.duty_cycle;
    c.period_lines = 1.0 / (l.frequency_hz * camera.line_time_s);
    c.periods_in_view = 2.0 * o.min_radius_px / c.period_lines;
    if (l.frequency_hz < lo)
      c.why = "fewer than the decoder's min_periods stripe periods across a lamp of this size: frequency not measured";
    else if (l.frequency_hz > hi)
      c.why = "stripe period under 4 lines or exposure over half a period: stripes smoothed away";
    res.lamps.push_back(std::move(c));
  }
  const std::size_t n = map.lamps.size();
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      CodePairCheck p;
      p.a = a;
      p.b = b;
      p.distance = code_distance(map.lamps[a], map.lamps[b], o.decoder);
      if (p.distance < o.screen_distance) {
        const Tally t = render_pair(cam, map.lamps[a], map.lamps[b], o);
        p.rendered = true;
        p.renders = t.renders;
        p.read_as_other = t.other;
        p.ambiguous = t.ambiguous;
        p.unread = t.none;
        p.confused = t.other + t.ambiguous > 0;
      }
      res.pairs.push_back(p);
    }
  std::sort(res.pairs.begin(), res.pairs.end(),
            [](const CodePairCheck& x, const CodePairCheck& y) { return x.distance < y.distance; });
  // Suggestions: for lamp b of a confused pair, the readable frequency nearest to
  // its own (0.5% steps) whose code is >= screen_distance from every other lamp's.
  for (CodePairCheck& p : res.pairs) {
    if (!p.confused) continue;
    const Lamp& lb = map.lamps[p.b];
    double best = 0.0;
    for (int step = 1; step <= 400 && best == 0.0; ++step)
      for (const double sgn : {1.0, -1.0}) {
        const double f = lb.frequency_hz * std::pow(1.005, sgn * step);
        if (f < lo || f > hi) continue;
        Lamp cand = lb;
        cand.frequency_hz = f;
        bool clear = true;
        for (std::size_t j = 0; j < n && clear; ++j)
          if (j != p.b && code_distance(cand, map.lamps[j], o.decoder) < o.screen_distance) clear = false;
        if (clear) {
          best = f;
          break;
        }
      }
    char buf[240];
    if (best > 0.0) {
      Lamp cand = lb;
      cand.frequency_hz = best;
      const Tally t = render_pair(cam, map.lamps[p.a], cand, o);
      p.suggested_frequency_hz = best;
      p.suggestion_verified = t.other + t.ambiguous == 0 && t.none == 0;
      std::snprintf(buf, sizeof buf, "set %s to %.0f Hz (duty %.2f): %s", lb.id.c_str(), best, lb.duty_cycle,
                    p.suggestion_verified ? "renders of the two then decode apart"
                                          : "still not read apart in every render; change the duty too");
    } else {
      std::snprintf(buf, sizeof buf, "no free frequency in the readable band %.0f-%.0f Hz; change %s's duty cycle",
                    lo, hi, lb.id.c_str());
    }
    p.suggestion = buf;
  }
  return res;
}

std::string code_check_text(const CodeCheckResult& r, const LedMap& map) {
  std::ostringstream os;
  char buf[400];
  std::snprintf(buf, sizeof buf, "line time %.3f us, exposure %.1f us\n", 1e6 * r.line_time_s, 1e6 * r.exposure_s);
  os << buf;
  for (const LampCode& c : r.lamps) {
    std::snprintf(buf, sizeof buf, "%-8s %8.1f Hz duty %.2f  period %.1f lines, %.1f periods across%s%s\n",
                  c.id.c_str(), c.frequency_hz, c.duty_cycle, c.period_lines, c.periods_in_view,
                  c.why.empty() ? "" : "  -- ", c.why.c_str());
    os << buf;
  }
  int shown = 0;
  for (const CodePairCheck& p : r.pairs) {
    if (!p.rendered) continue;
    ++shown;
    std::snprintf(buf, sizeof buf, "%-8s %-8s distance %.2f: %s (%d renders: %d read as the other, %d ambiguous, %d unread)%s%s\n",
                  map.lamps[p.a].id.c_str(), map.lamps[p.b].id.c_str(), p.distance,
                  p.confused ? "CONFUSED" : "separated", p.renders, p.read_as_other, p.ambiguous, p.unread,
                  p.suggestion.empty() ? "" : "\n    suggestion: ", p.suggestion.c_str());
    os << buf;
  }
  std::snprintf(buf, sizeof buf, "%zu pairs, %d close enough to render, %zu confused\n", r.pairs.size(), shown,
                r.confused_pairs());
  os << buf;
  return os.str();
}

std::string code_check_json(const CodeCheckResult& r, const LedMap& map) {
  std::ostringstream os;
  os.precision(10);
  os << "{\n  \"line_time_s\": " << r.line_time_s << ",\n  \"exposure_s\": " << r.exposure_s << ",\n  \"lamps\": [";
  for (std::size_t i = 0; i < r.lamps.size(); ++i) {
    const LampCode& c = r.lamps[i];
    os << (i ? "," : "") << "\n    {\"id\": " << json_string(c.id) << ", \"frequency_hz\": " << c.frequency_hz
       << ", \"duty_cycle\": " << c.duty_cycle << ", \"period_lines\": " << c.period_lines
       << ", \"periods_in_view\": " << c.periods_in_view << ", \"why\": " << json_string(c.why) << "}";
  }
  os << "\n  ],\n  \"pairs\": [";
  for (std::size_t i = 0; i < r.pairs.size(); ++i) {
    const CodePairCheck& p = r.pairs[i];
    os << (i ? "," : "") << "\n    {\"a\": " << json_string(map.lamps[p.a].id) << ", \"b\": " << json_string(map.lamps[p.b].id)
       << ", \"distance\": " << p.distance << ", \"rendered\": " << (p.rendered ? "true" : "false")
       << ", \"renders\": " << p.renders << ", \"read_as_other\": " << p.read_as_other << ", \"ambiguous\": " << p.ambiguous
       << ", \"unread\": " << p.unread << ", \"confused\": " << (p.confused ? "true" : "false")
       << ", \"suggested_frequency_hz\": " << p.suggested_frequency_hz
       << ", \"suggestion_verified\": " << (p.suggestion_verified ? "true" : "false")
       << ", \"suggestion\": " << json_string(p.suggestion) << "}";
  }
  os << "\n  ]\n}\n";
  return os.str();
}

}  // namespace vlcloc
