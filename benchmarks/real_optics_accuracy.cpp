// Decoder accuracy on the real-optics suite (issue 15; docs/simulator.md "Real
// optics"): per class 1-4 separately, on frames rendered by render_frame with the
// lamp radiance, glare and camera-response options, scored against the renderer's
// truth (never against the decoder's own model of a lamp).
//
//   build/<dir>/benchmarks/real_optics_accuracy [frames_per_class=30] [seed=1] [classes=12345]
//   build/<dir>/benchmarks/real_optics_accuracy --figure OUT.png   (docs/figures/real_optics.png)
//
// A lamp is scored when its core's image radius (LampTruth::ellipse.semi_major_px) is
// >= 12 px, its projected centre is inside the frame and its stripes show >= 2
// periods over the lines it lights in the frame (LampTruth lit lines: a lift of the
// stored value by >= 0.1 of full scale, halo included). Lamps cut by the border
// are scored (class 4 cuts them on purpose) and counted apart too. A lamp whose
// stripes the exposure erases (|sinc(E / P)| < 0.2) is not scored (counted apart).
// A fifth suite has all the effects at once (module: reflectors at low frequencies
// stored as a camera does; phone: bare LEDs stored as a phone does).
// Matched: the nearest detection within max(3 px, 0.3 r) of the core's ellipse
// centre (max(3 px, 0.5 r) for a cut lamp). Identified: that detection carries the
// lamp's map index; wrong: another lamp's; unknown: no index (reason: its note);
// missed: no detection (reason: the nearest rejected blob within the lit radius).
// Distractors: identified detections near no visible lamp of that ID.
// DECODER_DEBUG=1 prints every miss and wrong ID; DECODER_DUMP=dir writes them.
#include <support/jpeg.hpp>
#include <support/real_optics_scenes.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/simulator.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

using namespace vlcloc;
using namespace vlcloc::testing;

namespace {

// A decoder message without its numbers: "not an ellipse (rim RMS 2.3 px)" -> "not an ellipse".
std::string reason_key(const std::string& why) {
  std::string k;
  for (char c : why) {
    if (c == '(' || c == ':' || c == ';' || (c >= '0' && c <= '9')) break;
    k += c;
  }
  while (!k.empty() && (k.back() == ' ' || k.back() == ',')) k.pop_back();
  return k.empty() ? why : k;
}

struct ClassStats {
  int frames = 0, lamps = 0, identified = 0, wrong = 0, unknown = 0, missed = 0, distractors = 0;
  int cut = 0, cut_identified = 0, erased = 0, too_few_periods = 0;
  std::vector<double> decode_ms, render_ms, centre_err, freq_err, radius_px, lit_periods_v, core_periods_v;
  std::map<std::string, int> reasons;  // "missed: ..." and "unknown: ..."
};

void score(const RenderedFrame& fr, const Camera& cam, const RenderOptions& ro, const DecodeResult& res, ClassStats& s,
           int frame) {
  const bool rows = cam.readout == Readout::kRows;
  const bool debug = std::getenv("DECODER_DEBUG") != nullptr;
  std::vector<bool> used(res.lamps.size(), false);
  for (const LampTruth& t : fr.lamps) {
    if (!t.visible) continue;
    const double rad = t.ellipse.semi_major_px;
    if (rad < 12.0) continue;
    if (!(t.center_px.x() >= -0.5 && t.center_px.y() >= -0.5 && t.center_px.x() <= cam.width - 0.5 &&
          t.center_px.y() <= cam.height - 0.5))
      continue;
    const double pv = lit_periods(t);
    if (pv < 2.0) {
      ++s.too_few_periods;
      continue;
    }
    const double x = kPi * ro.exposure_s / cam.line_time_s / t.stripe_period_lines;
    if (std::abs(std::sin(x) / x) < 0.2) {
      ++s.erased;
      continue;
    }
    ++s.lamps;
    s.cut += t.on_border;
    s.radius_px.push_back(rad);
    s.lit_periods_v.push_back(pv);
    const Ellipse& e = t.ellipse;
    const double ca = std::cos(e.angle_rad), sa = std::sin(e.angle_rad);
    const double ext = rows ? 2.0 * std::hypot(e.semi_major_px * sa, e.semi_minor_px * ca)
                            : 2.0 * std::hypot(e.semi_major_px * ca, e.semi_minor_px * sa);
    s.core_periods_v.push_back(ext / t.stripe_period_lines);
    int best = -1;
    double bd = 1e300;
    for (std::size_t j = 0; j < res.lamps.size(); ++j) {
      const double d = (res.lamps[j].ellipse.center_px - t.ellipse.center_px).norm();
      if (d < bd) bd = d, best = static_cast<int>(j);
    }
    const double tol = std::max(3.0, (t.on_border ? 0.5 : 0.3) * rad);
    if (best < 0 || bd > tol) {
      ++s.missed;
      std::string why = "no blob";
      double wd = 0.5 * (t.lit_last_line - t.lit_first_line + 1);
      for (const auto& rj : res.rejected) {
        const double d = (rj.center_px - t.ellipse.center_px).norm();
        if (d < wd) wd = d, why = rj.why;
      }
      ++s.reasons["missed: " + reason_key(why)];
      if (debug)
        std::fprintf(stderr, "MISSED frame %d r=%.1f lit periods %.2f P=%.1f at (%.1f, %.1f)%s: %s\n", frame, rad, pv,
                     t.stripe_period_lines, t.ellipse.center_px.x(), t.ellipse.center_px.y(), t.on_border ? " cut" : "",
                     why.c_str());
      continue;
    }
    used[static_cast<std::size_t>(best)] = true;
    const DetectedLamp& L = res.lamps[static_cast<std::size_t>(best)];
    s.centre_err.push_back(bd);
    if (L.frequency_hz > 0.0) s.freq_err.push_back(std::abs(L.frequency_hz / t.frequency_hz - 1.0));
    if (!L.map_index) {
      ++s.unknown;
      ++s.reasons["unknown: " + reason_key(L.why)];
    } else if (*L.map_index == t.map_index) {
      ++s.identified;
      s.cut_identified += t.on_border;
    } else {
      ++s.wrong;
    }
    if (debug && (!L.map_index || *L.map_index != t.map_index))
      std::fprintf(stderr, "%s frame %d r=%.1f lit periods %.2f true f=%.1f d=%.2f | got f=%.1f d=%.3f: %s\n",
                   L.map_index ? "WRONG" : "UNKNOWN", frame, rad, pv, t.frequency_hz, t.duty_cycle, L.frequency_hz,
                   L.duty_cycle, L.why.c_str());
  }
  for (std::size_t j = 0; j < res.lamps.size(); ++j) {
    if (used[j] || !res.lamps[j].map_index) continue;
    bool near_lamp = false;
    for (const LampTruth& t : fr.lamps)
      near_lamp =
          near_lamp || (t.visible && t.map_index == *res.lamps[j].map_index &&
                        (res.lamps[j].ellipse.center_px - t.ellipse.center_px).norm() <
                            std::max(3.0, t.on_border ? t.ellipse.semi_major_px : 0.3 * t.ellipse.semi_major_px));
    if (!near_lamp) {
      ++s.distractors;
      if (debug)
        std::fprintf(stderr, "DISTRACTOR frame %d: %s at (%.1f, %.1f)\n", frame, res.lamps[j].id.c_str(),
                     res.lamps[j].ellipse.center_px.x(), res.lamps[j].ellipse.center_px.y());
    }
  }
}

double pct(int a, int b) { return 100.0 * a / std::max(1, b); }

// One render per class side by side: the largest whole lamp of the first frame of
// each class (class 4 as its JPEG), cropped to its lit region, 360 px panels.
int write_figure(const std::string& path) {
  const OpticsClass classes[] = {OpticsClass::kWideBands, OpticsClass::kBareLed, OpticsClass::kReflector,
                                 OpticsClass::kCameraOutput};
  std::vector<cv::Mat> panels;
  for (const OpticsClass cls : classes) {
    std::mt19937_64 rng(100 + static_cast<unsigned>(cls));
    for (int attempt = 0; attempt < 50; ++attempt) {
      OpticsSceneOptions o;
      o.cls = cls;
      o.phone = cls == OpticsClass::kCameraOutput;
      const OpticsScene os = make_optics_scene(rng, o);
      const DecoderScene& sc = os.scene;
      const RenderedFrame fr = render_frame(sc.camera, sc.map, sc.map_from_cam, 0.0, sc.render, rng());
      const Image im = os.jpeg_quality > 0 ? jpeg_round_trip(fr.image, os.jpeg_quality) : fr.image;
      const LampTruth* best = nullptr;
      for (const LampTruth& t : fr.lamps)
        if (t.visible && !t.on_border && lit_periods(t) >= 2.5 &&
            (!best || t.ellipse.semi_major_px > best->ellipse.semi_major_px))
          best = &t;
      if (!best) continue;
      const double half =
          std::max(0.6 * (best->lit_last_line - best->lit_first_line + 1), 1.3 * best->ellipse.semi_major_px);
      const int x0 = std::max(0, static_cast<int>(best->ellipse.center_px.x() - half));
      const int y0 = std::max(0, static_cast<int>(best->ellipse.center_px.y() - half));
      const int x1 = std::min(im.width, static_cast<int>(best->ellipse.center_px.x() + half));
      const int y1 = std::min(im.height, static_cast<int>(best->ellipse.center_px.y() + half));
      const cv::Mat m(im.height, im.width, CV_8UC(im.channels), const_cast<std::uint8_t*>(im.bytes.data()));
      cv::Mat crop = m(cv::Rect(x0, y0, x1 - x0, y1 - y0)).clone(), panel;
      if (crop.channels() == 1) cv::cvtColor(crop, crop, cv::COLOR_GRAY2BGR);
      cv::resize(crop, panel, cv::Size(360, 360), 0, 0, crop.cols > 360 ? cv::INTER_AREA : cv::INTER_LINEAR);
      char label[96];
      std::snprintf(label, sizeof label, "%s: r %.0f px, P %.0f lines", optics_class_name(cls),
                    best->ellipse.semi_major_px, best->stripe_period_lines);
      cv::rectangle(panel, cv::Rect(0, 0, 360, 22), cv::Scalar(0, 0, 0), cv::FILLED);
      cv::putText(panel, label, cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      panels.push_back(panel);
      break;
    }
  }
  if (panels.size() != 4) {
    std::fprintf(stderr, "real_optics_accuracy: no lamp to show for some class\n");
    return 1;
  }
  cv::Mat out;
  cv::hconcat(panels, out);
  if (!cv::imwrite(path, out)) {
    std::fprintf(stderr, "real_optics_accuracy: cannot write %s\n", path.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--figure") == 0) return write_figure(argv[2]);
  const int frames = argc > 1 ? std::atoi(argv[1]) : 30;
  const unsigned seed = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 1u;
  cv::setNumThreads(1);
  const OpticsClass classes[] = {OpticsClass::kWideBands, OpticsClass::kBareLed, OpticsClass::kReflector,
                                 OpticsClass::kCameraOutput, OpticsClass::kCombined};
  std::map<int, ClassStats> stats;
  const auto t_run = std::chrono::steady_clock::now();
  const std::string only = argc > 3 ? argv[3] : "12345";  // the classes to run, by number
  const auto run = [&](OpticsClass cls) { return only.find(static_cast<char>('0' + static_cast<int>(cls))) != std::string::npos; };
  for (const OpticsClass cls : classes) {
    if (!run(cls)) continue;
    // One stream per class, so that a class's frames do not depend on the others'.
    std::mt19937_64 rng(seed * 1000003ull + static_cast<unsigned>(cls));
    ClassStats& s = stats[static_cast<int>(cls)];
    for (int k = 0; k < frames; ++k) {
      OpticsSceneOptions o;
      o.cls = cls;
      o.readout = k % 2 == 0 ? Readout::kRows : Readout::kColumns;
      o.phone = (k / 2) % 2 == 0;
      const OpticsScene os = make_optics_scene(rng, o);
      const DecoderScene& sc = os.scene;
      const std::uint64_t render_seed = rng();
      const auto t0 = std::chrono::steady_clock::now();
      const RenderedFrame fr = render_frame(sc.camera, sc.map, sc.map_from_cam, 0.0, sc.render, render_seed);
      const Image im = os.jpeg_quality > 0 ? jpeg_round_trip(fr.image, os.jpeg_quality) : fr.image;
      s.render_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      const StripeDecoder dec(sc.camera, sc.map);
      const DecodeResult res = dec.decode(im.view());
      s.decode_ms.push_back(res.decode_ms);
      score(fr, sc.camera, sc.render, res, s, k);
      if (const char* dir = std::getenv("DECODER_DUMP")) {
        const std::string path = std::string(dir) + "/class" + std::to_string(static_cast<int>(cls)) + "_" +
                                 std::to_string(k) + (os.jpeg_quality > 0 ? ".jpg" : ".png");
        const cv::Mat m(im.height, im.width, CV_8UC(im.channels), const_cast<std::uint8_t*>(im.bytes.data()));
        cv::imwrite(path, m);
      }
      ++s.frames;
    }
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_run).count();

  std::printf("### Real-optics suite: %d frames per class, seed %u\n\n", frames, seed);
  std::printf("Scored: core radius >= 12 px, centre in the frame, >= 2 stripe periods over the lit lines.\n\n");
  std::printf("| class | frames | lamps | identified | wrong ID | unknown | missed | distractors | cut lamps (identified) "
              "| core radius px | lit periods | core periods | centre err median px | freq err median | decode median ms |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const OpticsClass cls : classes) {
    if (!run(cls)) continue;
    ClassStats& s = stats[static_cast<int>(cls)];
    std::printf("| %s | %d | %d | %.2f%% | %d | %d | %d | %d | %d (%d) | %.0f-%.0f | %.1f-%.1f | %.1f-%.1f | %.2f | %.2f%% | %.1f |\n",
                optics_class_name(cls), s.frames, s.lamps, pct(s.identified, s.lamps), s.wrong, s.unknown, s.missed,
                s.distractors, s.cut, s.cut_identified, percentile(s.radius_px, 0.0), percentile(s.radius_px, 1.0),
                percentile(s.lit_periods_v, 0.0), percentile(s.lit_periods_v, 1.0), percentile(s.core_periods_v, 0.0),
                percentile(s.core_periods_v, 1.0), percentile(s.centre_err, 0.5), 100.0 * percentile(s.freq_err, 0.5),
                percentile(s.decode_ms, 0.5));
  }
  std::printf("\nWhy lamps were not identified (count per reason, numbers stripped):\n\n");
  for (const OpticsClass cls : classes) {
    if (!run(cls)) continue;
    ClassStats& s = stats[static_cast<int>(cls)];
    std::vector<std::pair<int, std::string>> v;
    for (const auto& [k, c] : s.reasons) v.emplace_back(c, k);
    std::sort(v.rbegin(), v.rend());
    std::printf("- class %s:", optics_class_name(cls));
    if (v.empty()) std::printf(" none");
    for (std::size_t i = 0; i < v.size(); ++i) std::printf("%s %d x %s", i ? ";" : "", v[i].first, v[i].second.c_str());
    std::printf(" (not scored: %d with < 2 lit periods, %d erased by the exposure; render median %.0f ms)\n",
                s.too_few_periods, s.erased, percentile(s.render_ms, 0.5));
  }
  std::printf("\nRun %.0f s (one thread).\n", secs);
  return 0;
}
