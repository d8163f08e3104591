// Decoder accuracy on rendered frames (render_frame): ID accuracy, wrong IDs and
// centre error by lamp size and stripe periods in view. Prints the markdown table
// of docs/decoding.md.
//
//   build/<dir>/benchmarks/decoder_accuracy [frames_per_cell=25] [seed=1]
#include <support/decoder_scenes.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/simulator.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>
#include <vector>

using namespace vlcloc;
using namespace vlcloc::testing;

namespace {

struct Cell {
  int lamps = 0, correct = 0, unknown = 0, wrong = 0;
  std::vector<double> centre_err, freq_err, duty_err;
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

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 25;
  const unsigned seed = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 1u;
  std::mt19937_64 rng(seed);
  // key: readout, radius bin, period bin
  std::map<std::tuple<int, int, int>, Cell> cells;
  int wrong_distractor = 0, frames_done = 0, missed_total = 0;
  std::vector<double> decode_ms;
  const double radii[] = {12, 16, 22, 30, 40, 50};
  const double periods[] = {2.5, 3.5, 5.0};
  const auto t_start = std::chrono::steady_clock::now();
  for (int ro = 0; ro < 2; ++ro)
    for (double r : radii)
      for (double per : periods)
        for (int k = 0; k < frames; ++k) {
          DecoderSceneOptions o;
          o.radius_px = r;
          o.periods = per;
          o.readout = ro == 0 ? Readout::kRows : Readout::kColumns;
          std::uniform_real_distribution<double> U(0.0, 1.0);
          o.blur_sigma_px = 0.5 + 1.2 * U(rng);
          o.lamp_brightness = 0.6 + 0.7 * U(rng);  // a third of the frames saturate
          o.exposure_s = 30e-6 + 70e-6 * U(rng);
          o.read_noise = 0.002 + 0.006 * U(rng);
          const DecoderScene sc = make_decoder_scene(rng, o);
          const RenderedFrame fr = render_frame(sc.camera, sc.map, sc.map_from_cam, 0.0, sc.render, rng());
          const StripeDecoder dec(sc.camera, sc.map);
          const DecodeResult res = dec.decode(fr.image.view());
          decode_ms.push_back(res.decode_ms);
          ++frames_done;
          std::vector<bool> used(res.lamps.size(), false);
          for (const LampTruth& t : fr.lamps) {
            if (!t.visible || t.on_border) continue;
            const double rad = t.ellipse.semi_major;
            const Ellipse& e = t.ellipse;
            const double ca = std::cos(e.angle_rad), sa = std::sin(e.angle_rad);
            const double ext = o.readout == Readout::kRows ? 2.0 * std::hypot(e.semi_major * sa, e.semi_minor * ca)
                                                           : 2.0 * std::hypot(e.semi_major * ca, e.semi_minor * sa);
            const double pv = ext / t.stripe_period_lines;
            if (pv < 2.0) continue;  // not identifiable by construction: not scored
            Cell& c = cells[{ro, radius_bin(rad), period_bin(pv)}];
            ++c.lamps;
            int best = -1;
            double bd = 1e9;
            for (std::size_t j = 0; j < res.lamps.size(); ++j) {
              const double d = (res.lamps[j].ellipse.center - t.ellipse.center).norm();
              if (d < bd) {
                bd = d;
                best = static_cast<int>(j);
              }
            }
            if (best < 0 || bd > std::max(3.0, 0.3 * rad)) {
              ++c.unknown;
              ++missed_total;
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
              std::fprintf(stderr, "r=%.1f pv=%.2f true f=%.1f d=%.2f P=%.2f | got f=%.1f d=%.3f P=%.2f blur=%.2f mod=%.2f E=%.2f | %s\n",
                           rad, pv, t.frequency_hz, t.duty_cycle, t.stripe_period_lines, L.frequency_hz, L.duty_cycle,
                           L.period_lines, L.blur_sigma_px, L.modulation, o.exposure_s / sc.camera.line_time_s, L.note.c_str());
            if (!L.map_index)
              ++c.unknown;
            else if (*L.map_index == t.map_index)
              ++c.correct;
            else
              ++c.wrong;
          }
          // Identified detections that are no visible lamp (a distractor read as a lamp).
          for (std::size_t j = 0; j < res.lamps.size(); ++j) {
            if (used[j] || !res.lamps[j].map_index) continue;
            bool near_lamp = false;
            for (const LampTruth& t : fr.lamps)
              near_lamp = near_lamp || (t.visible && t.map_index == *res.lamps[j].map_index &&
                                        (res.lamps[j].ellipse.center - t.ellipse.center).norm() <
                                            (t.on_border ? t.ellipse.semi_major : std::max(3.0, 0.3 * t.ellipse.semi_major)));
            if (!near_lamp) {
              ++wrong_distractor;
              if (std::getenv("DECODER_DEBUG"))
                std::fprintf(stderr, "identified %s at (%.1f, %.1f) is no lamp: blur %.2f, %.1f Hz\n",
                             res.lamps[j].id.c_str(), res.lamps[j].ellipse.center.x(), res.lamps[j].ellipse.center.y(),
                             res.lamps[j].blur_sigma_px, res.lamps[j].frequency_hz);
            }
          }
        }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::printf("| readout | radius px | periods in view | lamps | correct ID | unknown | wrong ID | centre err median px | centre err p95 px | freq err median | duty err median |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  Cell crit;
  for (auto& [key, c] : cells) {
    const auto [ro, rb, pb] = key;
    std::printf("| %s | %s | %s | %d | %.2f%% | %.2f%% | %d | %.3f | %.3f | %.2f%% | %.3f |\n", ro == 0 ? "rows" : "columns",
                radius_name(rb), period_name(pb), c.lamps, 100.0 * c.correct / std::max(1, c.lamps),
                100.0 * c.unknown / std::max(1, c.lamps), c.wrong, percentile(c.centre_err, 0.5),
                percentile(c.centre_err, 0.95), 100.0 * percentile(c.freq_err, 0.5), percentile(c.duty_err, 0.5));
    if (rb >= 1 && pb >= 1) {
      crit.lamps += c.lamps;
      crit.correct += c.correct;
      crit.unknown += c.unknown;
      crit.wrong += c.wrong;
      crit.centre_err.insert(crit.centre_err.end(), c.centre_err.begin(), c.centre_err.end());
    }
  }
  std::printf("\nRadius >= 12 px and >= 3 periods in view: %d lamps, correct %.2f%%, unknown %.2f%%, wrong %d, "
              "median centre error %.3f px\n",
              crit.lamps, 100.0 * crit.correct / std::max(1, crit.lamps), 100.0 * crit.unknown / std::max(1, crit.lamps),
              crit.wrong, percentile(crit.centre_err, 0.5));
  std::printf("Distractors read as a map lamp: %d; lamps not detected: %d; frames: %d; decode median %.2f ms; run %.0f s\n",
              wrong_distractor, missed_total, frames_done, percentile(decode_ms, 0.5), secs);
  return 0;
}
