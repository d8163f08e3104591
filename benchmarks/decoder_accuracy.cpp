// Decoder accuracy on rendered frames (render_frame): ID accuracy, wrong IDs and
// centre error by lamp size and stripe periods in view. Prints the markdown tables
// of docs/decoding.md.
//
//   build/<dir>/benchmarks/decoder_accuracy [frames_per_cell=25] [seed=1] [phone_frames=60]
//
// Suite 1: 1920x1080 frames, 3x3 lamp grids of radius 12-50 px, 2.5-5 periods,
// a third of the frames JPEG-compressed. Suite 2 ("phone"): 6000x4000 JPEGs like
// a 24 MP phone photo: lamps of 20-50 px radius with 2-5 periods, more optics and
// ISP blur, long exposures (6-16 lines), more noise, distractors next to the lamps.
// DECODER_DEBUG=1 prints every miss and every distractor read as a lamp.
#include <support/jpeg.hpp>
#include <support/decoder_scenes.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/simulator.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <vector>

using namespace vlcloc;
using namespace vlcloc::testing;

namespace {

struct Cell {
  int lamps = 0, correct = 0, unknown = 0, wrong = 0;
  std::vector<double> centre_err, freq_err, duty_err;
  void add(const Cell& c) {
    lamps += c.lamps, correct += c.correct, unknown += c.unknown, wrong += c.wrong;
    centre_err.insert(centre_err.end(), c.centre_err.begin(), c.centre_err.end());
  }
};

int radius_bin(double r) { return r < 12 ? 0 : r < 20 ? 1 : r < 35 ? 2 : 3; }
const char* radius_name(int b) {
  static const char* n[] = {"< 12", "12-20", "20-35", ">= 35"};
  return n[b];
}
int period_bin(double p) { return p < 3 ? 0 : p < 5 ? 1 : 2; }
const char* period_name(int b) {
  static const char* n[] = {"2-3", "3-5", ">= 5"};
  return n[b];
}

struct Suite {
  std::map<std::tuple<int, int, int>, Cell> cells;  // readout, radius bin, period bin
  int wrong_distractor = 0, frames = 0, missed = 0, jpeg_frames = 0, erased = 0;
  std::vector<double> decode_ms;
  // on_level / median on_level of the frame's other identified lamps: real lamps
  // (identified or not) and blobs rejected as "dim for a lamp" (reflections).
  std::vector<double> lamp_level_ratio, dim_level_ratio;
};

// DECODER_FRAMES="3,17,250": decode only these frames (index over both suites, 1080p
// first; the others are generated but not rendered, so the random stream is the same).
bool frame_selected(int index) {
  const char* env = std::getenv("DECODER_FRAMES");
  if (!env || !*env) return true;
  std::string list = std::string(",") + env + ",";
  return list.find("," + std::to_string(index) + ",") != std::string::npos;
}

// DECODER_DUMP=dir: the frame as dir/<prefix>_<frame>.png and, next to it, what the
// decoder reported (every lamp and every rejected blob) as dir/<prefix>_<frame>.txt.
void dump_frame(const char* prefix, int frame, const Image& image, const DecodeResult& res) {
  const char* dir = std::getenv("DECODER_DUMP");
  if (!dir) return;
  const std::string base = std::string(dir) + "/" + prefix + "_" + std::to_string(frame);
  const cv::Mat m(image.height, image.width, CV_8UC(image.channels), const_cast<std::uint8_t*>(image.bytes.data()));
  cv::imwrite(base + ".png", m);
  if (std::FILE* f = std::fopen((base + ".txt").c_str(), "w")) {
    for (const DetectedLamp& l : res.lamps)
      std::fprintf(f,
                   "lamp (%.2f, %.2f) axes %.2f x %.2f angle %.3f id '%s' f=%.1f d=%.3f P=%.2f mod=%.2f blur=%.2f "
                   "rms=%.2f: %s\n",
                   l.ellipse.center_px.x(), l.ellipse.center_px.y(), l.ellipse.semi_major_px, l.ellipse.semi_minor_px,
                   l.ellipse.angle_rad, l.id.c_str(), l.frequency_hz, l.duty_cycle, l.period_lines, l.modulation,
                   l.blur_sigma_px, l.rim_rms_px, l.why.c_str());
    for (const RejectedBlob& b : res.rejected)
      std::fprintf(f, "rejected (%.1f, %.1f) box %.0f x %.0f: %s\n", b.center_px.x(), b.center_px.y(), b.size_px.x(),
                   b.size_px.y(), b.why.c_str());
    std::fclose(f);
  }
}

// Scores one decoded frame against its truth.
void score(const RenderedFrame& fr, const Image& image, const DecoderScene& sc, const DecodeResult& res, Suite& s) {
  const int ro = sc.camera.readout == Readout::kRows ? 0 : 1;
  std::vector<bool> used(res.lamps.size(), false);
  for (const LampTruth& t : fr.lamps) {
    if (!t.visible || t.on_border) continue;
    const double rad = t.ellipse.semi_major_px;
    const Ellipse& e = t.ellipse;
    const double ca = std::cos(e.angle_rad), sa = std::sin(e.angle_rad);
    const double ext = ro == 0 ? 2.0 * std::hypot(e.semi_major_px * sa, e.semi_minor_px * ca)
                               : 2.0 * std::hypot(e.semi_major_px * ca, e.semi_minor_px * sa);
    const double pv = ext / t.stripe_period_lines;
    if (pv < 2.0) continue;  // not identifiable by construction: not scored
    // An exposure close to a whole number of stripe periods erases the stripes
    // (fundamental attenuated by |sinc(E / P)|): not identifiable either; counted apart.
    const double x = kPi * sc.render.exposure_s / sc.camera.line_time_s / t.stripe_period_lines;
    if (std::abs(std::sin(x) / x) < 0.2) {
      ++s.erased;
      continue;
    }
    Cell& c = s.cells[{ro, radius_bin(rad), period_bin(pv)}];
    ++c.lamps;
    int best = -1;
    double bd = 1e9;
    for (std::size_t j = 0; j < res.lamps.size(); ++j) {
      const double d = (res.lamps[j].ellipse.center_px - t.ellipse.center_px).norm();
      if (d < bd) {
        bd = d;
        best = static_cast<int>(j);
      }
    }
    if (best < 0 || bd > std::max(3.0, 0.3 * rad)) {
      ++c.unknown;
      ++s.missed;
      if (std::getenv("DECODER_DEBUG")) {
        std::string why = "no blob";
        double wd = 1e9;
        for (const auto& rj : res.rejected)
          if ((rj.center_px - t.ellipse.center_px).norm() < wd)
            wd = (rj.center_px - t.ellipse.center_px).norm(), why = rj.why;
        std::fprintf(stderr,
                     "MISSED %s r=%.1f pv=%.2f P=%.2f E=%.2f at (%.1f, %.1f): nearest rejected blob %.1f px away: %s"
                     " | frame %d, nearest lamp %.1f px away; true d=%.2f, isp %.2f, optics %.2f, brightness %.2f%s\n",
                     ro == 0 ? "rows" : "cols", rad, pv, t.stripe_period_lines,
                     sc.camera.exposure_s / sc.camera.line_time_s, t.ellipse.center_px.x(), t.ellipse.center_px.y(), wd,
                     why.c_str(), s.frames, bd, t.duty_cycle, sc.render.isp_blur_sigma_px, sc.render.blur_sigma_px,
                     sc.render.lamp_brightness,
                     image.bytes.size() == fr.image.bytes.size() && image.bytes == fr.image.bytes ? "" : ", jpeg");
        dump_frame("missed", s.frames, image, res);
      }
      continue;
    }
    used[best] = true;
    const DetectedLamp& L = res.lamps[best];
    c.centre_err.push_back(bd);
    if (L.frequency_hz > 0) {
      c.freq_err.push_back(std::abs(L.frequency_hz / t.frequency_hz - 1.0));
      c.duty_err.push_back(std::abs(L.duty_cycle - t.duty_cycle));
    }
    if (std::getenv("DECODER_DEBUG") && (!L.map_index || *L.map_index != t.map_index))
      std::fprintf(stderr,
                   "%s r=%.1f pv=%.2f true f=%.1f d=%.2f P=%.2f isp=%.2f optics=%.2f bright=%.2f%s | got f=%.1f d=%.3f "
                   "P=%.2f blur=%.2f isp=%.2f "
                   "mod=%.2f E=%.2f on=%.0f | frame %d | %s\n",
                   ro == 0 ? "rows" : "cols", rad, pv, t.frequency_hz, t.duty_cycle, t.stripe_period_lines,
                   sc.render.isp_blur_sigma_px, sc.render.blur_sigma_px, sc.render.lamp_brightness,
                   image.bytes.size() == fr.image.bytes.size() && image.bytes == fr.image.bytes ? "" : " jpeg",
                   L.frequency_hz, L.duty_cycle, L.period_lines, L.blur_sigma_px, L.stripe_blur_lines, L.modulation,
                   sc.camera.exposure_s / sc.camera.line_time_s, L.on_level, s.frames, L.why.c_str());
    if (!L.map_index)
      ++c.unknown;
    else if (*L.map_index == t.map_index)
      ++c.correct;
    else
      ++c.wrong;
  }
  for (std::size_t j = 0; j < res.lamps.size(); ++j) {
    std::vector<double> others;
    for (std::size_t k = 0; k < res.lamps.size(); ++k)
      if (k != j && res.lamps[k].map_index) others.push_back(res.lamps[k].on_level);
    if (others.empty() || !(res.lamps[j].frequency_hz > 0.0)) continue;
    const double ratio = res.lamps[j].on_level / percentile(others, 0.5);
    if (used[j])
      s.lamp_level_ratio.push_back(ratio);
    else if (res.lamps[j].why.rfind("dim for", 0) == 0)
      s.dim_level_ratio.push_back(ratio);
  }
  // Identified detections that are no visible lamp (a distractor read as a lamp).
  for (std::size_t j = 0; j < res.lamps.size(); ++j) {
    if (used[j] || !res.lamps[j].map_index) continue;
    bool near_lamp = false;
    for (const LampTruth& t : fr.lamps)
      near_lamp =
          near_lamp || (t.visible && t.map_index == *res.lamps[j].map_index &&
                        (res.lamps[j].ellipse.center_px - t.ellipse.center_px).norm() <
                            (t.on_border ? t.ellipse.semi_major_px : std::max(3.0, 0.3 * t.ellipse.semi_major_px)));
    if (!near_lamp) {
      ++s.wrong_distractor;
      if (std::getenv("DECODER_DEBUG"))
        std::fprintf(stderr, "identified %s at (%.1f, %.1f) is no lamp: blur %.2f, %.1f Hz, rim rms %.2f\n",
                     res.lamps[j].id.c_str(), res.lamps[j].ellipse.center_px.x(), res.lamps[j].ellipse.center_px.y(),
                     res.lamps[j].blur_sigma_px, res.lamps[j].frequency_hz, res.lamps[j].rim_rms_px);
      if (const char* dir = std::getenv("DECODER_DUMP")) {
        const std::string path = std::string(dir) + "/distractor_" + std::to_string(s.frames) + ".png";
        const cv::Mat m(image.height, image.width, CV_8UC(image.channels), const_cast<std::uint8_t*>(image.bytes.data()));
        cv::imwrite(path, m);
      }
    }
  }
}

void print_suite(const char* title, Suite& s, double secs) {
  std::printf("\n### %s\n\n", title);
  std::printf("| readout | radius px | periods in view | lamps | correct ID | unknown | wrong ID | centre err median px | centre err p95 px | freq err median | duty err median |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  Cell crit, big;
  for (auto& [key, c] : s.cells) {
    const auto [ro, rb, pb] = key;
    std::printf("| %s | %s | %s | %d | %.2f%% | %.2f%% | %d | %.3f | %.3f | %.2f%% | %.3f |\n", ro == 0 ? "rows" : "columns",
                radius_name(rb), period_name(pb), c.lamps, 100.0 * c.correct / std::max(1, c.lamps),
                100.0 * c.unknown / std::max(1, c.lamps), c.wrong, percentile(c.centre_err, 0.5),
                percentile(c.centre_err, 0.95), 100.0 * percentile(c.freq_err, 0.5), percentile(c.duty_err, 0.5));
    if (rb >= 1 && pb >= 1) crit.add(c);
    if (rb >= 2) big.add(c);
  }
  std::printf("\nRadius >= 12 px and >= 3 periods in view: %d lamps, correct %.2f%%, unknown %.2f%%, wrong %d, "
              "median centre error %.3f px\n",
              crit.lamps, 100.0 * crit.correct / std::max(1, crit.lamps), 100.0 * crit.unknown / std::max(1, crit.lamps),
              crit.wrong, percentile(crit.centre_err, 0.5));
  std::printf("Radius >= 20 px, any periods >= 2: %d lamps, correct %.2f%%, unknown %.2f%%, wrong %d, median centre "
              "error %.3f px\n",
              big.lamps, 100.0 * big.correct / std::max(1, big.lamps), 100.0 * big.unknown / std::max(1, big.lamps), big.wrong,
              percentile(big.centre_err, 0.5));
  std::printf("Not scored: %d lamps whose stripes the exposure erases (|sinc(E/P)| < 0.2).\n", s.erased);
  std::printf("Distractors read as a map lamp: %d; lamps not detected: %d; frames: %d (%d JPEG); decode median %.2f ms, "
              "p95 %.2f ms; run %.0f s\n",
              s.wrong_distractor, s.missed, s.frames, s.jpeg_frames, percentile(s.decode_ms, 0.5),
              percentile(s.decode_ms, 0.95), secs);
  std::printf("On-level / median of the other identified lamps: lamps (%zu) min %.2f, p1 %.2f, median %.2f; blobs "
              "rejected as dim (%zu) median %.2f, max %.2f\n",
              s.lamp_level_ratio.size(), percentile(s.lamp_level_ratio, 0.0), percentile(s.lamp_level_ratio, 0.01),
              percentile(s.lamp_level_ratio, 0.5), s.dim_level_ratio.size(), percentile(s.dim_level_ratio, 0.5),
              percentile(s.dim_level_ratio, 1.0));
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 25;
  const unsigned seed = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 1u;
  const int phone_frames = argc > 3 ? std::atoi(argv[3]) : 60;
  cv::setNumThreads(1);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);

  // ---- Suite 1: 1920x1080 ----------------------------------------------------------
  Suite hd;
  const double radii[] = {12, 16, 22, 30, 40, 50};
  const double periods[] = {2.5, 3.5, 5.0};
  auto t0 = std::chrono::steady_clock::now();
  for (int ro = 0; ro < 2; ++ro)
    for (double r : radii)
      for (double per : periods)
        for (int k = 0; k < frames; ++k) {
          DecoderSceneOptions o;
          o.radius_px = r;
          o.periods = per;
          o.readout = ro == 0 ? Readout::kRows : Readout::kColumns;
          o.blur_sigma_px = 0.5 + 1.2 * U(rng);
          o.isp_blur_sigma_px = 0.3 + 0.6 * U(rng);
          o.lamp_brightness = 0.6 + 0.7 * U(rng);  // a third of the frames saturate
          o.exposure_s = 30e-6 + 70e-6 * U(rng);
          o.read_noise = 0.002 + 0.006 * U(rng);
          const bool jpeg = U(rng) < 1.0 / 3.0;
          const int quality = 85 + static_cast<int>(6 * U(rng));
          const DecoderScene sc = make_decoder_scene(rng, o);
          const std::uint64_t render_seed = rng();
          if (!frame_selected(hd.frames)) {  // DECODER_FRAMES: only these frames (the rng stays in step)
            ++hd.frames;
            continue;
          }
          const RenderedFrame fr = render_frame(sc.camera, sc.map, sc.map_from_cam, 0.0, sc.render, render_seed);
          const Image im = jpeg ? jpeg_round_trip(fr.image, quality) : fr.image;
          const StripeDecoder dec(sc.camera, sc.map);
          const DecodeResult res = dec.decode(im.view());
          hd.decode_ms.push_back(res.decode_ms);
          hd.jpeg_frames += jpeg;
          score(fr, im, sc, res, hd);
          ++hd.frames;
        }
  const double hd_secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // ---- Suite 2: 6000x4000 phone JPEGs ------------------------------------------------
  Suite phone;
  t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < phone_frames; ++k) {
    DecoderSceneOptions o;
    o.width = 6000;
    o.height = 4000;
    o.radius_px = 20.0 + 30.0 * U(rng);
    o.periods = 2.0 + 3.0 * U(rng);
    o.period_spread = 1.3;
    o.readout = k % 2 == 0 ? Readout::kRows : Readout::kColumns;
    o.spacing_radii = 6.0 + 6.0 * U(rng);  // distractors half a spacing from a lamp
    o.max_tilt_rad = deg_to_rad(25.0);
    o.blur_sigma_px = 1.0 + 1.5 * U(rng);      // small pixels: more optics blur in pixels
    o.isp_blur_sigma_px = 0.6 + 0.6 * U(rng);  // demosaicing + noise reduction
    o.lamp_brightness = 0.7 + 0.8 * U(rng);
    o.exposure_s = 50e-6 + 75e-6 * U(rng);     // 1/20000-1/8000 s = 6-16 lines of 8 us
    o.read_noise = 0.005 + 0.01 * U(rng);
    o.full_well_electrons = 3000.0 + 5000.0 * U(rng);
    const int quality = 85 + static_cast<int>(6 * U(rng));
    const DecoderScene sc = make_decoder_scene(rng, o);
    const std::uint64_t render_seed = rng();
    if (!frame_selected(hd.frames + phone.frames)) {
      ++phone.frames;
      continue;
    }
    const RenderedFrame fr = render_frame(sc.camera, sc.map, sc.map_from_cam, 0.0, sc.render, render_seed);
    const Image im = jpeg_round_trip(fr.image, quality);
    const StripeDecoder dec(sc.camera, sc.map);
    const DecodeResult res = dec.decode(im.view());
    phone.decode_ms.push_back(res.decode_ms);
    ++phone.jpeg_frames;
    score(fr, im, sc, res, phone);
    ++phone.frames;
  }
  const double phone_secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  print_suite("1920x1080, a third JPEG (quality 85-90)", hd, hd_secs);
  print_suite("6000x4000 phone JPEGs (quality 85-90)", phone, phone_secs);
  return 0;
}
