// The decoder on real-optics renders (issue 15; docs/decoding.md "Real optics"),
// scored against the renderer's truth as benchmarks/real_optics_accuracy scores it:
// lamps of core radius >= 12 px, wholly in the frame, with >= 2 stripe periods over
// the lines they light and stripes the exposure does not erase.
//   - camera output (colour JPEG, tone curve v^(1/2.2), vignetting): the tone curve
//     biases the duty the linear stripe model reads; the duty tolerance widened by
//     the ramps' width (DecoderOptions::tone_curve) lets the frequency carry the ID;
//   - bare LEDs (a saturated core in a striped glare halo): a dark band across the
//     core leaves caps that fit no ellipse and a rim centre far off along the readout
//     axis; the halo's own centre and stripes identify the lamp, once, at its core.
#include <vlcloc/decoder.hpp>
#include <vlcloc/simulator.hpp>

#include <support/jpeg.hpp>
#include <support/real_optics_scenes.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace vlcloc;
using namespace vlcloc::testing;

namespace {

struct Score {
  int scored = 0, identified = 0, wrong = 0, off_centre = 0, distractors = 0;
};

// Scores one decode against the truth (the benchmark's rules, whole lamps only).
void score(const RenderedFrame& fr, const Camera& cam, const RenderOptions& ro, const DecodeResult& res, Score& s) {
  std::vector<bool> used(res.lamps.size(), false);
  for (const LampTruth& t : fr.lamps) {
    if (!t.visible || t.on_border || t.ellipse.semi_major_px < 12.0 || lit_periods(t) < 2.0) continue;
    const double x = kPi * ro.exposure_s / cam.line_time_s / t.stripe_period_lines;
    if (std::abs(std::sin(x) / x) < 0.2) continue;  // stripes erased by the exposure
    ++s.scored;
    const double tol = std::max(3.0, 0.3 * t.ellipse.semi_major_px);
    for (std::size_t j = 0; j < res.lamps.size(); ++j) {
      const DetectedLamp& L = res.lamps[j];
      if (!L.map_index || (L.ellipse.center_px - t.ellipse.center_px).norm() > 2.0 * t.ellipse.semi_major_px) continue;
      used[j] = true;
      if (*L.map_index != t.map_index) {
        ++s.wrong;
      } else if ((L.ellipse.center_px - t.ellipse.center_px).norm() <= tol) {
        ++s.identified;
      } else {
        ++s.off_centre;
      }
    }
  }
  // Identified detections near no lamp of their ID (a reflection, one band of a lamp).
  for (std::size_t j = 0; j < res.lamps.size(); ++j) {
    if (used[j] || !res.lamps[j].map_index) continue;
    bool near = false;
    for (const LampTruth& t : fr.lamps)
      near = near || (t.visible && t.map_index == *res.lamps[j].map_index &&
                      (res.lamps[j].ellipse.center_px - t.ellipse.center_px).norm() < 2.0 * t.ellipse.semi_major_px);
    s.distractors += !near;
  }
}

// Frame k of a class-2 (bare LED) stream as real_optics_accuracy draws it: rows and
// columns readout alternating, phone and module cameras alternating in pairs; the
// scene and the seed of its render, both taken from rng.
struct BareLedFrame {
  OpticsScene scene;
  std::uint64_t render_seed = 0;
};
BareLedFrame next_bare_led_frame(std::mt19937_64& rng, int k) {
  OpticsSceneOptions o;
  o.cls = OpticsClass::kBareLed;
  o.readout = k % 2 == 0 ? Readout::kRows : Readout::kColumns;
  o.phone = (k / 2) % 2 == 0;
  BareLedFrame f{make_optics_scene(rng, o)};
  f.render_seed = rng();
  return f;
}

}  // namespace

TEST_CASE("camera output (colour JPEG, tone curve): lamps identified by the frequency where the duty is biased",
          "[decoder][real_optics]") {
  // Class 4 scenes of the phone and the module, rows and columns, as the benchmark
  // draws them (its own seed stream, not its frames). The tone curve moves the duty
  // the stripe model reads by up to the ramps' width over the period (measured:
  // +0.08-0.13 at duties 0.3-0.7); kAuto takes colour frames as display-encoded.
  std::mt19937_64 rng(20261218);
  Score with_curve, linear;
  for (int k = 0; k < 4; ++k) {
    OpticsSceneOptions o;
    o.cls = OpticsClass::kCameraOutput;
    o.readout = k % 2 == 0 ? Readout::kRows : Readout::kColumns;
    o.phone = k / 2 == 0;
    o.crop = 0.5;
    const OpticsScene os = make_optics_scene(rng, o);
    const DecoderScene& sc = os.scene;
    const RenderedFrame fr = render_frame(sc.camera, sc.map, sc.map_from_cam, 0.0, sc.render, rng());
    const Image im = jpeg_round_trip(fr.image, os.jpeg_quality);
    REQUIRE(im.channels == 3);
    score(fr, sc.camera, sc.render, StripeDecoder(sc.camera, sc.map).decode(im.view()), with_curve);
    DecoderOptions lin;
    lin.tone_curve = ToneCurve::kLinear;
    score(fr, sc.camera, sc.render, StripeDecoder(sc.camera, sc.map, lin).decode(im.view()), linear);
  }
  INFO(with_curve.identified << " of " << with_curve.scored << " identified (tone curve unknown), " << linear.identified
                             << " (taken as linear)");
  CHECK(with_curve.scored >= 12);
  CHECK(with_curve.identified == with_curve.scored);
  CHECK(with_curve.wrong == 0);
  CHECK(with_curve.off_centre == 0);
  CHECK(with_curve.distractors == 0);
  // The same frames read as linear lose lamps to "matches no lamp" (the biased duty).
  CHECK(linear.identified < with_curve.identified);
  CHECK(linear.wrong == 0);
}

TEST_CASE("bare LEDs split into bands by their stripes: one lamp each, centred on the core", "[decoder][real_optics]") {
  // Class 2 scenes (33 MP phone, 14-31 px saturated cores, 46-80-line periods: a dark
  // band often crosses the core), rows and columns. Each lamp is identified once,
  // within 0.3 core radii of its centre: no band of it carries the ID elsewhere.
  std::mt19937_64 rng(20261219);
  Score s;
  for (int k = 0; k < 4; ++k) {
    OpticsSceneOptions o;
    o.cls = OpticsClass::kBareLed;
    o.readout = k % 2 == 0 ? Readout::kRows : Readout::kColumns;
    o.crop = 0.5;
    const OpticsScene os = make_optics_scene(rng, o);
    const DecoderScene& sc = os.scene;
    const RenderedFrame fr = render_frame(sc.camera, sc.map, sc.map_from_cam, 0.0, sc.render, rng());
    const DecodeResult res = StripeDecoder(sc.camera, sc.map).decode(fr.image.view());
    score(fr, sc.camera, sc.render, res, s);
  }
  INFO(s.identified << " of " << s.scored << " identified at their core, " << s.off_centre << " off-centre");
  CHECK(s.scored >= 12);
  CHECK(s.identified >= 0.9 * s.scored);
  CHECK(s.wrong == 0);
  CHECK(s.off_centre == 0);
  CHECK(s.distractors == 0);
}

TEST_CASE("reflector rings and uneven emitters: the outline's blur is read at its own height",
          "[decoder][real_optics]") {
  // Class 3 scenes (8 MP module, 30-90 px lamps with a bright centre, a reflector ring
  // and 2-5x brightness across the face), rows and columns, with the benchmark's
  // reflection of the middle lamp (a uniform disk, 3 px blur of its own). Against the
  // line's plateau (the bright centre's level) the rim read 4-6 px of blur and real
  // lamps were rejected as "blurred outline"; the step fitted at the edge's own height
  // reads the rendered blur: on the reflection's uniform edge to 0.3 px of
  // hypot(3 px, optics, ISP); on a lamp's 0.4-0.6 px above hypot(optics, ISP) (its
  // ring and its diffuser's fall-off rise within the fitted window), 1.5-2.3 px in all
  // against the reflection's 3.2-3.4 px, which the blur filter still rejects.
  std::mt19937_64 rng(20261220);
  Score s;
  int reflections = 0, measured = 0;
  for (int k = 0; k < 4; ++k) {
    OpticsSceneOptions o;
    o.cls = OpticsClass::kReflector;
    o.readout = k % 2 == 0 ? Readout::kRows : Readout::kColumns;
    o.crop = 0.6;
    const OpticsScene os = make_optics_scene(rng, o);
    const DecoderScene& sc = os.scene;
    const RenderedFrame fr = render_frame(sc.camera, sc.map, sc.map_from_cam, 0.0, sc.render, rng());
    const DecodeResult res = StripeDecoder(sc.camera, sc.map).decode(fr.image.view());
    score(fr, sc.camera, sc.render, res, s);
    // The outline's blur: the optics blur and the ISP's, which both soften the rim
    // (and for the reflection its own 3 px).
    const double truth = std::hypot(sc.render.blur_sigma_px, sc.render.isp_blur_sigma_px);
    double reflection_blur_px = 0.0;
    for (const Distractor& d : sc.render.distractors)
      if (d.kind == Distractor::Kind::kReflection) reflection_blur_px = std::hypot(d.blur_sigma_px, truth);
    REQUIRE(reflection_blur_px > 0.0);
    for (const DetectedLamp& L : res.lamps) {
      INFO("frame " << k << ": " << L.why << ", rim blur " << L.blur_sigma_px << " px, rendered " << truth
                    << " (reflection " << reflection_blur_px << ")");
      if (L.why.find("blurred outline") != std::string::npos) {
        ++reflections;
        CHECK(std::abs(L.blur_sigma_px - reflection_blur_px) < 0.3);
      }
      if (!L.map_index || L.on_border || !L.conic_usable) continue;
      ++measured;
      CHECK(L.blur_sigma_px > truth - 0.3);
      CHECK(L.blur_sigma_px < truth + 0.8);
    }
  }
  INFO(s.identified << " of " << s.scored << " identified; " << reflections << " reflections rejected as blurred; "
                    << measured << " rim blurs measured");
  CHECK(s.scored >= 12);
  CHECK(s.identified == s.scored);
  CHECK(s.wrong == 0);
  CHECK(s.distractors == 0);
  CHECK(reflections >= 3);
  CHECK(measured >= 12);
}

TEST_CASE("saturated lamps of one map are not read as dim: their on-level above the clip is an extrapolation",
          "[decoder][real_optics]") {
  // Class 2 (33 MP phone, every lamp of a frame at one radiance, 5-20x full scale):
  // the cores whose rim is a conic keep their stripe fit inside the rim, clipped,
  // whose on-level (offset + amplitude) the plateaus leave loose: two such lamps'
  // on-levels can differ by more than 2x, and the one read lower was dropped as a
  // reflection. No reflection is rendered: a detection at a lamp's core (within 0.3
  // core radii) is never dim (a band of a halo away from its core may be). The
  // benchmark's frame where this happened (real_optics_accuracy seed 1, class 2,
  // frame 4: two of its lamps), replayed from its seed stream, and 8 frames of the
  // test's own stream.
  const auto count = [](std::mt19937_64& rng, int frames, int keep_from, int& at_core, int& dim) {
    for (int k = 0; k < frames; ++k) {
      const BareLedFrame f = next_bare_led_frame(rng, k);
      const DecoderScene& sc = f.scene.scene;
      if (k < keep_from) continue;
      const RenderedFrame fr = render_frame(sc.camera, sc.map, sc.map_from_cam, 0.0, sc.render, f.render_seed);
      for (const DetectedLamp& L : StripeDecoder(sc.camera, sc.map).decode(fr.image.view()).lamps) {
        bool core = false;
        for (const LampTruth& t : fr.lamps)
          core = core ||
                 (t.visible && t.ellipse.semi_major_px >= 12.0 &&
                  (L.ellipse.center_px - t.ellipse.center_px).norm() <= std::max(3.0, 0.3 * t.ellipse.semi_major_px));
        if (!core) continue;
        ++at_core;
        dim += L.why.rfind("dim for a lamp", 0) == 0;
      }
    }
  };
  int at_core = 0, dim = 0;
  std::mt19937_64 bench(1 * 1000003ull + static_cast<unsigned>(OpticsClass::kBareLed));
  count(bench, 5, 4, at_core, dim);
  std::mt19937_64 own(20261220);
  count(own, 8, 0, at_core, dim);
  INFO(at_core << " detections at a lamp's core, " << dim << " rejected as dim");
  CHECK(at_core >= 40);
  CHECK(dim == 0);
}

TEST_CASE("bare LEDs in their halo: centre, duty and frequency read on the halo match the renderer's truth",
          "[decoder][real_optics]") {
  // Six frames of the benchmark's class-2 stream (real_optics_accuracy seed 1, class
  // 2: frames 2, 4, 10, 13, 26, 29), replayed from its seeds, where the halo reading
  // had failed for three causes:
  //   - the ambient, the median around the search component, lay inside the glow
  //     (2-14 grey levels high): line levels biased towards the off level, the duty
  //     read 0.09-0.12 low (frames 4, 29), beyond the map's tolerance;
  //   - free line levels absorbed the envelope's fall-off along the readout axis:
  //     with one band across the core the centre stopped 8-10 px off (frames 13, 26);
  //   - another source's light in the disk's outer bins (a window, a neighbour's
  //     glow) kept far lines "lit" and their levels in the profile (frames 2, 10).
  // Every lamp the benchmark scores is identified at its core, and its features are
  // those of the render: duty within the map's tolerance, frequency within 1%.
  std::mt19937_64 rng(1 * 1000003ull + static_cast<unsigned>(OpticsClass::kBareLed));
  const std::vector<int> frames = {2, 4, 10, 13, 26, 29};
  Score s;
  std::vector<double> centre_err_r;  // centre error / core radius
  int checked = 0;
  for (int k = 0; k <= frames.back(); ++k) {
    const BareLedFrame f = next_bare_led_frame(rng, k);
    const DecoderScene& sc = f.scene.scene;
    if (std::find(frames.begin(), frames.end(), k) == frames.end()) continue;
    const RenderedFrame fr = render_frame(sc.camera, sc.map, sc.map_from_cam, 0.0, sc.render, f.render_seed);
    const DecodeResult res = StripeDecoder(sc.camera, sc.map).decode(fr.image.view());
    score(fr, sc.camera, sc.render, res, s);
    for (const LampTruth& t : fr.lamps) {
      if (!t.visible || t.on_border || t.ellipse.semi_major_px < 12.0 || lit_periods(t) < 2.0) continue;
      for (const DetectedLamp& L : res.lamps) {
        const double d = (L.ellipse.center_px - t.ellipse.center_px).norm();
        if (!L.map_index || *L.map_index != t.map_index || d > 0.3 * t.ellipse.semi_major_px) continue;
        INFO("frame " << k << " " << t.id << ": f " << L.frequency_hz << " (true " << t.frequency_hz << "), duty "
                      << L.duty_cycle << " (" << t.duty_cycle << "), centre " << d << " px off");
        CHECK(std::abs(L.duty_cycle - t.duty_cycle) < 0.08);
        CHECK(std::abs(L.frequency_hz / t.frequency_hz - 1.0) < 0.01);
        centre_err_r.push_back(d / t.ellipse.semi_major_px);
        ++checked;
      }
    }
  }
  INFO(s.identified << " of " << s.scored << " identified at their core, " << s.off_centre << " off-centre");
  CHECK(s.scored >= 40);
  CHECK(s.identified == s.scored);
  CHECK(checked == s.scored);
  CHECK(s.wrong == 0);
  CHECK(s.off_centre == 0);
  CHECK(s.distractors == 0);
  // The centre is the core's: a median error of a few hundredths of its radius (the
  // halo's free line levels left 0.3-0.45 radii on the lamps above).
  REQUIRE(!centre_err_r.empty());
  std::nth_element(centre_err_r.begin(), centre_err_r.begin() + centre_err_r.size() / 2, centre_err_r.end());
  CHECK(centre_err_r[centre_err_r.size() / 2] < 0.05);
}
