// The stripe decoder on rendered frames (render_frame gives the exact truth).
#include <support/decoder_scenes.hpp>
#include <vlcloc/dataset.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/simulator.hpp>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <iostream>
#include <limits>
#include <random>
#include <string>

using namespace vlcloc;
using namespace vlcloc::testing;

namespace {

struct Scored {
  int lamps = 0, correct = 0, wrong = 0;
  std::vector<double> centre_err;
};

// Every fully visible lamp: the detection nearest its centre and whether its ID is right.
Scored score(const RenderedFrame& fr, const DecodeResult& r) {
  Scored s;
  for (const LampTruth& t : fr.lamps) {
    if (!t.visible || t.on_border) continue;
    ++s.lamps;
    for (const DetectedLamp& l : r.lamps) {
      const double d = (l.ellipse.center_px - t.ellipse.center_px).norm();
      if (d > 3.0) continue;
      s.centre_err.push_back(d);
      if (l.map_index && *l.map_index == t.map_index) ++s.correct;
      if (l.map_index && *l.map_index != t.map_index) ++s.wrong;
    }
  }
  // Identified detections that are no lamp at all count as wrong.
  for (const DetectedLamp& l : r.lamps) {
    if (!l.map_index) continue;
    bool near = false;
    // (a lamp cut by the border is fitted on part of its rim: its centre may be off by more)
    for (const LampTruth& t : fr.lamps)
      near =
          near || (t.visible && t.map_index == *l.map_index &&
                   (l.ellipse.center_px - t.ellipse.center_px).norm() < (t.on_border ? t.ellipse.semi_major_px : 3.0));
    if (!near) {
      ++s.wrong;
      std::cerr << ("identified " + l.id) << " at (" << l.ellipse.center_px.x() << ", " << l.ellipse.center_px.y()
                << ") is no lamp: blur " << l.blur_sigma_px << " px, axes " << l.ellipse.semi_major_px << " x "
                << l.ellipse.semi_minor_px << ", " << l.frequency_hz << " Hz\n";
    }
  }
  return s;
}

DecoderScene scene(std::uint64_t seed, Readout readout, double radius = 30.0, double periods = 4.0) {
  std::mt19937_64 rng(seed);
  DecoderSceneOptions o;
  o.radius_px = radius;
  o.periods = periods;
  o.readout = readout;
  o.blur_sigma_px = 0.8;
  return make_decoder_scene(rng, o);
}

RenderedFrame render(const DecoderScene& s, std::uint64_t seed) {
  return render_frame(s.camera, s.map, s.map_from_cam, 0.0, s.render, seed);
}

}  // namespace

TEST_CASE("decoder identifies rendered lamps with sub-pixel centres (rows and columns)") {
  for (const Readout ro : {Readout::kRows, Readout::kColumns}) {
    int lamps = 0, correct = 0, wrong = 0;
    std::vector<double> err;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const DecoderScene s = scene(seed, ro);
      const RenderedFrame fr = render(s, seed);
      const StripeDecoder dec(s.camera, s.map);
      const DecodeResult r = dec.decode(fr.image.view());
      const Scored sc = score(fr, r);
      lamps += sc.lamps;
      correct += sc.correct;
      wrong += sc.wrong;
      err.insert(err.end(), sc.centre_err.begin(), sc.centre_err.end());
      CHECK(r.width == s.camera.width);
      for (const DetectedLamp& l : r.lamps) {
        CHECK(std::isfinite(l.confidence));
        CHECK(l.confidence >= 0.0);
        CHECK(l.confidence <= 1.0);
        if (l.map_index) {
          CHECK(l.rim_points_px.size() >= 20);
          CHECK(l.conic_undistorted.has_value());
          CHECK(l.stripes >= 1);
        }
      }
    }
    INFO("readout " << (ro == Readout::kRows ? "rows" : "columns") << ": " << correct << "/" << lamps);
    REQUIRE(lamps >= 6);
    CHECK(wrong == 0);
    CHECK(correct == lamps);
    CHECK(percentile(err, 0.5) < 0.1);
  }
}

TEST_CASE("stripe features match the truth: frequency, duty, phase") {
  const DecoderScene s = scene(7, Readout::kRows, 40.0, 5.0);
  const RenderedFrame fr = render(s, 7);
  const DecodeResult r = StripeDecoder(s.camera, s.map).decode(fr.image.view());
  int checked = 0;
  for (const LampTruth& t : fr.lamps) {
    if (!t.visible || t.on_border) continue;
    for (const DetectedLamp& l : r.lamps) {
      if ((l.ellipse.center_px - t.ellipse.center_px).norm() > 2.0) continue;
      ++checked;
      CHECK(l.frequency_hz == Approx(t.frequency_hz).epsilon(0.01));
      CHECK(l.period_lines == Approx(t.stripe_period_lines).epsilon(0.01));
      CHECK(std::abs(l.duty_cycle - t.duty_cycle) < 0.04);
    }
  }
  CHECK(checked >= 2);
}

TEST_CASE("fit_stripe_profile recovers period and duty of an exposure-smoothed square wave") {
  // Independent construction: the simulator's exact on-fraction of the PWM over each line's exposure.
  std::mt19937 rng(3);
  std::normal_distribution<double> N(0.0, 1.0);
  for (double duty : {0.25, 0.5, 0.75})
    for (double P : {6.0, 15.0}) {
      const double E = 2.5, phase = 0.3, first = 100.0;
      std::vector<double> y;
      for (int i = 0; i < static_cast<int>(3.0 * P); ++i)
        y.push_back(12.0 + 180.0 * pwm_on_fraction((first + i) / P + phase, E / P, duty) + 0.5 * N(rng));
      const StripeFit f = fit_stripe_profile(y, first, E, 0.0, 0.0, 12.0);
      INFO("duty " << duty << " P " << P);
      REQUIRE(f.ok());
      CHECK(f.period_lines == Approx(P).epsilon(0.01));
      CHECK(std::abs(f.duty - duty) < 0.03);
      CHECK(std::abs(std::remainder(f.phase - phase, 1.0)) < 0.03);
      CHECK(f.r2 > 0.99);
    }
  // Exposure longer than a period (E/P in 1-2: a fast column readout under a long
  // exposure): sinc(E/P) < 0 inverts the fundamental, so its phase is half a cycle
  // off the pulse's; the fit must start from the flipped phase.
  for (double duty : {0.3, 0.5, 0.7}) {
    const double P = 10.0, E = 14.0, phase = 0.6, first = 40.0;
    std::vector<double> y;
    for (int i = 0; i < 45; ++i)
      y.push_back(12.0 + 180.0 * pwm_on_fraction((first + i) / P + phase, E / P, duty) + 0.3 * N(rng));
    const StripeFit f = fit_stripe_profile(y, first, E, 0.0, 0.0, 12.0);
    INFO("long exposure, duty " << duty);
    REQUIRE(f.ok());
    CHECK(f.period_lines == Approx(P).epsilon(0.01));
    CHECK(std::abs(f.duty - duty) < 0.05);
    CHECK(f.r2 > 0.95);
    // The fit's own uncertainty is reported, finite and small for this clean profile.
    CHECK(f.duty_sigma > 0.0);
    CHECK(f.duty_sigma < 0.05);
    CHECK(f.period_sigma_lines > 0.0);
    CHECK(f.period_sigma_lines < 0.1);
  }
  // Failures come back with a reason and a sentence; a success has neither.
  const StripeFit short_fit = fit_stripe_profile({1, 2, 3}, 0.0, 1.0);
  CHECK(short_fit.reason == Reason::kInvalidInput);
  CHECK_FALSE(short_fit.why.empty());
  const StripeFit flat = fit_stripe_profile(std::vector<double>(50, 7.0), 0.0, 1.0);  // flat: no stripes
  CHECK(flat.reason == Reason::kDegenerateGeometry);
  CHECK(flat.why.find("flat") != std::string::npos);
  std::vector<double> with_nan(50, 7.0);
  with_nan[9] = std::numeric_limits<double>::quiet_NaN();
  CHECK(fit_stripe_profile(with_nan, 0.0, 1.0).reason == Reason::kInvalidInput);
}

namespace {
// A line profile built independently of the fit's model: the simulator's exact
// on-fraction of the PWM over each line's exposure, then a discrete Gaussian across
// lines (the ISP's blur after the readout), then noise.
std::vector<double> smoothed_profile(int lines, double first, double P, double E, double duty, double phase,
                                     double isp_sigma, double noise, std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  const int r = static_cast<int>(std::ceil(4.0 * isp_sigma));
  std::vector<double> raw(lines + 2 * r), y(lines);
  for (int i = 0; i < lines + 2 * r; ++i) raw[i] = 12.0 + 180.0 * pwm_on_fraction((first + i - r) / P + phase, E / P, duty);
  for (int i = 0; i < lines; ++i) {
    double v = 0.0, z = 0.0;
    for (int j = -r; j <= r; ++j) {
      const double w = isp_sigma > 0.0 ? std::exp(-0.5 * j * j / (isp_sigma * isp_sigma)) : (j == 0 ? 1.0 : 0.0);
      v += w * raw[i + r + j];
      z += w;
    }
    y[i] = v / z + noise * N(rng);
  }
  return y;
}

StripeCode code_of(double P, double duty) {
  StripeCode c;
  c.period_lines = P;
  c.period_tolerance_lines = 0.04 * P;
  c.duty = duty;
  c.duty_tolerance = 0.08;
  return c;
}
}  // namespace

TEST_CASE("test_stripe_hypothesis: where the stripes are sharp it is the standard errors' Mahalanobis distance") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<double> rel;
  for (int k = 0; k < 200; ++k) {
    const double P = 8.0 + 12.0 * U(rng), duty = 0.3 + 0.4 * U(rng), E = 1.5, phase = U(rng), first = 50.0;
    const std::vector<double> y = smoothed_profile(static_cast<int>(3.5 * P), first, P, E, duty, phase, 0.0, 1.0, rng);
    const StripeFit f = fit_stripe_profile(y, first, E, 0.0, 0.0, 12.0);
    REQUIRE(f.ok());
    for (double dd : {0.0, 0.06, -0.12, 0.2}) {
      const double d = std::clamp(duty + dd, 0.05, 0.95);
      const StripeHypothesis h = test_stripe_hypothesis(y, first, E, 0.0, 12.0, 0.0, 0.0, f, code_of(P, d));
      REQUIRE(h.ok());
      CHECK(std::isfinite(h.distance));
      // Quadratic: the duty's offset over diag(tol^2) + the fit's variance (the
      // period is the true one, a small fraction of its tolerance off).
      const double vd = f.duty - d;
      const double dq = std::abs(vd) / std::sqrt(0.08 * 0.08 + f.duty_sigma * f.duty_sigma);
      INFO("P " << P << " duty " << duty << " code duty " << d << " exact " << h.distance << " quadratic " << dq);
      // Sharp stripes have one basin: a deeper free minimum, if any, is the same
      // solution polished further.
      if (h.free_fit) CHECK(std::abs(h.free_fit->duty - f.duty) < 3.0 * f.duty_sigma + 1e-3);
      if (dd != 0.0) rel.push_back(std::abs(h.distance / dq - 1.0));
      CHECK(h.distance < 0.1 + 1.5 * dq);
      CHECK(h.distance > 0.7 * dq - 0.1);
    }
  }
  std::sort(rel.begin(), rel.end());
  const double med = rel[rel.size() / 2], p95 = rel[rel.size() * 95 / 100];
  std::cout << "sharp stripes: exact / quadratic distance - 1: median " << med << ", p95 " << p95 << ", max "
            << rel.back() << " (" << rel.size() << " codes)\n";
  CHECK(med < 0.05);
  StripeFit bad;
  CHECK_FALSE(test_stripe_hypothesis({1, 2, 3}, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, bad, code_of(5.0, 0.5)).ok());
  const std::vector<double> y = smoothed_profile(30, 0.0, 6.0, 1.0, 0.5, 0.2, 0.0, 0.5, rng);
  const StripeFit f = fit_stripe_profile(y, 0.0, 1.0, 0.0, 0.0, 12.0);
  const StripeHypothesis bad_duty = test_stripe_hypothesis(y, 0.0, 1.0, 0.0, 12.0, 0.0, 0.0, f, code_of(6.0, 1.5));
  CHECK(bad_duty.reason == Reason::kInvalidInput);
  CHECK(bad_duty.why.find("code") != std::string::npos);
  CHECK_FALSE(test_stripe_hypothesis(y, 0.0, 1.0, 0.0, 12.0, 0.0, 0.0, f, code_of(-6.0, 0.5)).ok());
  // Not-a-number anywhere: !ok, never a NaN distance.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int field = 0; field < 6; ++field) {
    StripeFit g = f;
    double* v[6] = {&g.period_lines, &g.phase, &g.duty, &g.amplitude, &g.offset, &g.blur_sigma_lines};
    *v[field] = nan;
    const StripeHypothesis h = test_stripe_hypothesis(y, 0.0, 1.0, 0.0, 12.0, 0.0, 0.0, g, code_of(6.0, 0.5));
    CHECK_FALSE(h.ok());
    CHECK(std::isfinite(h.distance));
  }
  std::vector<double> ynan = y;
  ynan[3] = nan;
  CHECK_FALSE(test_stripe_hypothesis(ynan, 0.0, 1.0, 0.0, 12.0, 0.0, 0.0, f, code_of(6.0, 0.5)).ok());
  CHECK_FALSE(test_stripe_hypothesis(y, nan, 1.0, 0.0, 12.0, 0.0, 0.0, f, code_of(6.0, 0.5)).ok());
  StripeCode c = code_of(6.0, 0.5);
  c.duty_tolerance = nan;
  CHECK_FALSE(test_stripe_hypothesis(y, 0.0, 1.0, 0.0, 12.0, 0.0, 0.0, f, c).ok());
}

TEST_CASE("test_stripe_hypothesis: where only the fundamental survives, the true code is found the fit missed") {
  // Periods of 3.5-6 lines, exposure 1.5-3 lines, ISP blur 0.5-0.9 lines: the
  // harmonics are gone, duty and blur trade off, and the free fit (blur prior
  // 0.6 +- 0.4, as the decoder's default) may settle on another duty.
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int quad_ok = 0, exact_ok = 0, total = 0, exact_ok_quad_missed = 0, quad_ok_exact_missed = 0;
  std::vector<double> wrong;
  for (int k = 0; k < 400; ++k) {
    const double duties[3] = {0.3, 0.5, 0.7};
    const double P = 3.5 + 2.5 * U(rng), duty = duties[k % 3], E = 1.5 + 1.5 * U(rng), isp = 0.5 + 0.4 * U(rng);
    const double phase = U(rng), first = 20.0;
    const std::vector<double> y = smoothed_profile(28, first, P, E, duty, phase, isp, 1.0, rng);
    const StripeFit f = fit_stripe_profile(y, first, E, 0.0, 0.6, 12.0, 0.4);
    if (!f.ok()) continue;
    ++total;
    const double dq = std::hypot((f.duty - duty) / std::hypot(0.08, f.duty_sigma),
                                 (f.period_lines - P) / std::hypot(0.04 * P, f.period_sigma_lines));
    const StripeHypothesis h = test_stripe_hypothesis(y, first, E, 0.0, 12.0, 0.6, 0.4, f, code_of(P, duty));
    REQUIRE(h.ok());
    quad_ok += dq <= 1.0;
    exact_ok += h.distance <= 1.0;
    exact_ok_quad_missed += h.distance <= 1.0 && dq > 1.0;
    quad_ok_exact_missed += h.distance > 1.0 && dq <= 1.0;
    // The other duties of the map at the same period: never nearer than the true
    // code by the decoder's ambiguity margin (0.5), which would be a wrong ID.
    for (double other : duties)
      if (other != duty) {
        const double d = test_stripe_hypothesis(y, first, E, 0.0, 12.0, 0.6, 0.4, f, code_of(P, other)).distance;
        wrong.push_back(d);
        INFO("P " << P << " E " << E << " isp " << isp << " duty " << duty << " (" << h.distance << ") vs " << other);
        CHECK(d > h.distance - 0.5);
      }
  }
  int wrong_within = 0;
  for (double d : wrong) wrong_within += d <= 1.0;
  std::cout << "fundamental-only profiles: " << total << ", true code within 1: standard errors " << quad_ok
            << ", exact " << exact_ok << " (exact only " << exact_ok_quad_missed << ", standard errors only "
            << quad_ok_exact_missed << "); other duties within 1: " << wrong_within << " of " << wrong.size() << "\n";
  CHECK(total > 390);
  CHECK(exact_ok > quad_ok);
}

TEST_CASE("unmodulated lights and windows are rejected, never identified") {
  std::mt19937_64 rng(11);
  DecoderSceneOptions o;
  o.radius_px = 30.0;
  DecoderScene s = make_decoder_scene(rng, o);
  // Steady light only: every map lamp always on (duty 1), plus the scene's
  // unmodulated lamp, window and (now steady) reflection.
  LedMap steady = s.map;
  for (Lamp& l : steady.lamps) l.duty_cycle = 1.0;
  const RenderedFrame fr = render_frame(s.camera, steady, s.map_from_cam, 0.0, s.render, 5);
  const DecodeResult r = StripeDecoder(s.camera, s.map).decode(fr.image.view());
  for (const DetectedLamp& l : r.lamps) CHECK_FALSE(l.map_index.has_value());
  CHECK(r.rejected.size() >= 3);
}

TEST_CASE("lamps cut by the image border are flagged") {
  const DecoderScene s = scene(3, Readout::kRows);
  const RenderedFrame fr = render(s, 3);
  // A view starting at the centre column of one lamp cuts it in half (also exercises strides).
  const LampTruth* t = nullptr;
  for (const auto& l : fr.lamps)
    if (l.visible && !l.on_border) t = &l;
  REQUIRE(t != nullptr);
  const int x0 = static_cast<int>(std::lround(t->ellipse.center_px.x()));
  ImageView v = fr.image.view();
  v.data = fr.image.bytes.data() + x0;
  v.width = fr.image.width - x0;
  const DecodeResult r = StripeDecoder(s.camera, s.map).decode(v);
  bool found = false;
  for (const DetectedLamp& l : r.lamps)
    if (std::abs(l.ellipse.center_px.y() - t->ellipse.center_px.y()) < 0.5 * t->ellipse.semi_minor_px &&
        l.ellipse.center_px.x() < t->ellipse.semi_major_px) {
      found = true;
      CHECK(l.on_border);
    }
  CHECK(found);
  // Lamps away from the border are not flagged.
  const DecodeResult full = StripeDecoder(s.camera, s.map).decode(fr.image.view());
  for (const DetectedLamp& l : full.lamps)
    if (l.map_index) {
      const Ellipse& e = l.ellipse;
      if (e.center_px.x() > e.semi_major_px + 5 && e.center_px.y() > e.semi_major_px + 5 &&
          e.center_px.x() < s.camera.width - e.semi_major_px - 5 &&
          e.center_px.y() < s.camera.height - e.semi_major_px - 5)
        CHECK_FALSE(l.on_border);
    }
}

TEST_CASE("a lamp that is not in the map is reported unknown, never matched") {
  const DecoderScene s = scene(4, Readout::kRows);
  const RenderedFrame fr = render(s, 4);
  LedMap other = s.map;
  for (Lamp& l : other.lamps) l.frequency_hz *= 1.06;  // half-way between the map's 12% frequency steps
  const DecodeResult r = StripeDecoder(s.camera, other).decode(fr.image.view());
  int unknown = 0;
  for (const DetectedLamp& l : r.lamps) {
    CHECK_FALSE(l.map_index.has_value());
    CHECK(l.id.empty());
    unknown += l.reason == Reason::kUnknownLamp && l.frequency_hz > 0.0;
  }
  CHECK(unknown >= 2);
}

TEST_CASE("tracking finds the lamps again in their boxes and falls back when lost") {
  const DecoderScene s = scene(5, Readout::kRows);
  const StripeDecoder dec(s.camera, s.map);
  const RenderedFrame f0 = render(s, 5);
  const DecodeResult d0 = dec.decode(f0.image.view());
  // Next frame: the camera moved 1 cm, 1/30 s later.
  Pose p1 = s.map_from_cam;
  p1.t += Eigen::Vector3d(0.01, -0.005, 0.0);
  const RenderedFrame f1 = render_frame(s.camera, s.map, p1, 1.0 / 30.0, s.render, 6);
  const DecodeResult t1 = dec.track(f1.image.view(), d0);
  CHECK(t1.used_tracking);
  const Scored sc = score(f1, t1);
  CHECK(sc.wrong == 0);
  CHECK(sc.correct == sc.lamps);
  // Nothing before: the full frame is searched.
  const DecodeResult t2 = dec.track(f1.image.view(), DecodeResult{});
  CHECK_FALSE(t2.used_tracking);
  CHECK(score(f1, t2).correct == sc.lamps);
  // The lamps are gone from the boxes (a black frame): fall back, find nothing, no crash.
  Image black(s.camera.width, s.camera.height, 1, PixelDepth::k8U);
  const DecodeResult t3 = dec.track(black.view(), d0);
  CHECK_FALSE(t3.used_tracking);
  CHECK(t3.lamps.empty());
}

TEST_CASE("tracking reports the same lamps and IDs as a full decode of the same frame (rows and columns)") {
  // Tracking thresholds each box on its own statistics (not the frame's) and refits
  // the stripes from the previous frame's fit, so the rim points and the fit's end
  // point differ slightly; the identified lamps must be the same. Observed on 40
  // such frames: centre <= 0.11 px apart, frequency <= 0.06%, duty <= 0.002.
  int compared = 0;
  for (int k = 0; k < 8; ++k) {
    const DecoderScene s = scene(500 + k, k % 2 ? Readout::kColumns : Readout::kRows);
    const StripeDecoder dec(s.camera, s.map);
    const DecodeResult d0 = dec.decode(render(s, 40 + k).image.view());
    Pose p1 = s.map_from_cam;
    p1.t += Eigen::Vector3d(0.01, -0.005, 0.0);
    const RenderedFrame f1 = render_frame(s.camera, s.map, p1, 1.0 / 30.0, s.render, 80 + k);
    const DecodeResult t1 = dec.track(f1.image.view(), d0);
    const DecodeResult d1 = dec.decode(f1.image.view());
    CHECK(t1.used_tracking);
    int identified_t = 0, identified_d = 0;
    for (const DetectedLamp& b : d1.lamps) identified_d += b.map_index.has_value();
    for (const DetectedLamp& a : t1.lamps) {
      if (!a.map_index) continue;
      ++identified_t;
      const DetectedLamp* m = nullptr;
      for (const DetectedLamp& b : d1.lamps)
        if (b.map_index == a.map_index) m = &b;
      REQUIRE(m != nullptr);
      ++compared;
      CHECK((a.ellipse.center_px - m->ellipse.center_px).norm() < 0.3);
      CHECK(a.frequency_hz == Approx(m->frequency_hz).epsilon(0.003));
      CHECK(a.duty_cycle == Approx(m->duty_cycle).margin(0.01));
    }
    CHECK(identified_t == identified_d);
  }
  CHECK(compared >= 16);
}

TEST_CASE("16-bit and colour frames decode like 8-bit grey") {
  for (const auto& [depth, channels] : {std::pair<int, int>{16, 1}, {8, 3}, {16, 3}}) {
    DecoderScene s = scene(6, Readout::kRows);
    s.render.bit_depth = depth;
    s.render.channels = channels;
    const RenderedFrame fr = render(s, 6);
    const DecodeResult r = StripeDecoder(s.camera, s.map).decode(fr.image.view());
    const Scored sc = score(fr, r);
    INFO("bit depth " << depth << ", channels " << channels);
    CHECK(sc.lamps >= 2);
    CHECK(sc.correct == sc.lamps);
    CHECK(sc.wrong == 0);
  }
}

TEST_CASE("bad images return cleanly") {
  const DecoderScene s = scene(1, Readout::kRows);
  const StripeDecoder dec(s.camera, s.map);
  CHECK(dec.decode(ImageView{}).lamps.empty());
  Image one(1, 1, 1, PixelDepth::k8U);
  one.bytes[0] = 255;
  CHECK(dec.decode(one.view()).lamps.empty());
  Image black(1920, 1080, 1, PixelDepth::k8U);
  CHECK(dec.decode(black.view()).lamps.empty());
  Image white(1920, 1080, 1, PixelDepth::k8U);
  std::memset(white.bytes.data(), 255, white.bytes.size());
  CHECK(dec.decode(white.view()).lamps.empty());
  Image noise(1920, 1080, 1, PixelDepth::k8U);
  std::mt19937 rng(1);
  for (auto& b : noise.bytes) b = static_cast<std::uint8_t>(rng() & 0xff);
  const DecodeResult rn = dec.decode(noise.view());
  for (const auto& l : rn.lamps) CHECK_FALSE(l.map_index.has_value());
  Image noise16(640, 480, 1, PixelDepth::k16U);
  for (auto& b : noise16.bytes) b = static_cast<std::uint8_t>(rng() & 0xff);
  CHECK(dec.decode(noise16.view()).lamps.empty());
  ImageView two = black.view();
  two.channels = 2;  // unsupported layout
  CHECK(dec.decode(two).lamps.empty());
  ImageView bad_stride = black.view();
  bad_stride.stride_bytes = 10;
  CHECK(dec.decode(bad_stride).lamps.empty());
  Image huge(8000, 8000, 1, PixelDepth::k8U);
  const DecodeResult rh = dec.decode(huge.view());
  CHECK(rh.lamps.empty());
  CHECK(rh.width == 8000);
  CHECK_THROWS_AS(StripeDecoder(Camera{}, s.map), std::invalid_argument);
}

TEST_CASE("line time is measured from a photo of a lamp of known frequency") {
  for (const Readout ro : {Readout::kRows, Readout::kColumns}) {
    const DecoderScene s = scene(8, ro, 40.0, 5.0);
    const RenderedFrame fr = render(s, 8);
    // The largest, most-striped lamp is used; its frequency:
    const LineTimeEstimate e0 = estimate_line_time_s(fr.image.view(), 1000.0, ro, s.camera.exposure_s);
    REQUIRE(e0.reason == Reason::kOk);
    const LampTruth* best = nullptr;
    for (const auto& t : fr.lamps)
      if (t.visible && !t.on_border && std::abs(t.stripe_period_lines - e0.period_lines) < 0.05 * t.stripe_period_lines)
        best = &t;
    REQUIRE(best != nullptr);
    const LineTimeEstimate e = estimate_line_time_s(fr.image.view(), best->frequency_hz, ro, s.camera.exposure_s);
    REQUIRE(e.reason == Reason::kOk);
    CHECK(e.line_time_s == Approx(s.camera.line_time_s).epsilon(0.01));
  }
  Image black(640, 480, 1, PixelDepth::k8U);
  CHECK(estimate_line_time_s(black.view(), 1000.0).reason == Reason::kNoLamp);
  CHECK(estimate_line_time_s(black.view(), -1.0).reason == Reason::kInvalidInput);
}

TEST_CASE("line time from a real flat-field frame (1000 Hz LED through a diffuser, tests/data/realdata)") {
  // A Nikon 1 J1 video frame, bands across the whole sensor and no lamp outline; its
  // authors measured the readout as 15.730 ms over 1080 rows: 14.565 us a line.
  const Image img = read_image(std::string(VLCLOC_SOURCE_DIR) + "/tests/data/realdata/rs_1000hz_nikon1j1_1080p.png");
  const double truth_s = 15.730e-3 / 1080.0;
  for (const double exposure_s : {0.0, 1.0 / 16000.0}) {
    const LineTimeEstimate e = estimate_line_time_s(img.view(), 1000.0, Readout::kRows, exposure_s);
    REQUIRE(e.reason == Reason::kOk);
    CHECK(e.flat_field);
    CHECK(e.periods_in_view > 15.0);
    CHECK(std::abs(e.line_time_s / truth_s - 1.0) < 0.005);
  }
  // The same frame turned by 90 degrees, read as a column-readout sensor: the same period.
  REQUIRE(img.channels == 3);
  cv::Mat m(img.height, img.width, CV_8UC3, const_cast<std::uint8_t*>(img.bytes.data()),
            static_cast<std::size_t>(img.stride_bytes())),
      mt;
  cv::transpose(m, mt);
  const ImageView vt{mt.data, mt.cols, mt.rows, 3, PixelDepth::k8U, static_cast<std::ptrdiff_t>(mt.step)};
  const LineTimeEstimate et = estimate_line_time_s(vt, 1000.0, Readout::kColumns);
  REQUIRE(et.reason == Reason::kOk);
  CHECK(std::abs(et.line_time_s / truth_s - 1.0) < 0.005);
  // Read as rows, the turned frame has no bands along its lines: no estimate.
  CHECK(estimate_line_time_s(vt, 1000.0, Readout::kRows).reason == Reason::kNoLamp);
}

TEST_CASE("a 6000x4000 phone JPEG: lamps of 20-50 px with 2-5 periods, distractors, rows and columns") {
  // As hard as a 24 MP phone photo: small pixels (optics blur 1.8 px, ISP blur
  // 0.9 px), exposure 50 us (6 lines of rows, 9 of columns: stripe contrast
  // sinc(E / P) 0.6-0.85), JPEG quality 88, an unmodulated lamp, a window and
  // a blurred reflection half a spacing from the lamps.
  for (const Readout readout : {Readout::kRows, Readout::kColumns}) {
    std::mt19937_64 rng(readout == Readout::kRows ? 21 : 22);
    DecoderSceneOptions o;
    o.width = 6000;
    o.height = 4000;
    o.radius_px = 32.0;
    o.periods = 3.5;
    o.period_spread = 1.3;
    o.readout = readout;
    o.spacing_radii = 8.0;
    o.blur_sigma_px = 1.8;
    o.isp_blur_sigma_px = 0.9;
    o.exposure_s = 50e-6;
    o.read_noise = 0.01;
    o.full_well_electrons = 5000.0;
    o.lamp_brightness = 1.1;
    const DecoderScene sc = make_decoder_scene(rng, o);
    const RenderedFrame fr = render_frame(sc.camera, sc.map, sc.map_from_cam, 0.0, sc.render, 5);
    const cv::Mat m(fr.image.height, fr.image.width, CV_8UC1, const_cast<std::uint8_t*>(fr.image.bytes.data()));
    std::vector<std::uint8_t> jpeg;
    REQUIRE(cv::imencode(".jpg", m, jpeg, {cv::IMWRITE_JPEG_QUALITY, 88}));
    const cv::Mat d = cv::imdecode(jpeg, cv::IMREAD_GRAYSCALE);
    const ImageView view{d.data, d.cols, d.rows, 1, PixelDepth::k8U, static_cast<std::ptrdiff_t>(d.step)};
    const StripeDecoder dec(sc.camera, sc.map);
    const DecodeResult res = dec.decode(view);
    const Scored s = score(fr, res);
    INFO("readout " << (readout == Readout::kRows ? "rows" : "columns") << ": " << s.correct << " of " << s.lamps
                    << " lamps identified, decode " << res.decode_ms << " ms");
    CHECK(s.lamps >= 4);
    CHECK(s.wrong == 0);
    CHECK(s.correct == s.lamps);
  }
}

// A reflection carrying the PWM of a map lamp that is itself out of view, so that no
// duplicate rule can demote it. It is sharp (a glass panel: no extra blur), so only
// its brightness tells it from a lamp. lamp_brightness and reflection_brightness are
// fractions of full scale (> 1: the lamps clip).
static void check_reflection_read_as_dim(double lamp_brightness, double reflection_brightness) {
  std::mt19937_64 rng(21);
  DecoderSceneOptions o;
  o.radius_px = 30.0;
  o.periods = 3.0;
  o.distortion = false;
  o.blur_sigma_px = 0.8;
  o.lamp_brightness = lamp_brightness;
  DecoderScene s = make_decoder_scene(rng, o);
  const Distractor* rf = nullptr;
  for (Distractor& d : s.render.distractors)
    if (d.kind == Distractor::Kind::kReflection) {
      d.blur_sigma_px = 0.3;
      d.brightness = reflection_brightness;
      rf = &d;
    }
  REQUIRE(rf != nullptr);
  const std::size_t src = rf->source_lamp;
  // The reflected lamp is moved far out of view for the render only; the decoder
  // keeps the map (it reads codes, not positions).
  LedMap rendered = s.map;
  rendered.lamps[src].position_m.x() += 100.0;
  const RenderedFrame fr = render_frame(s.camera, rendered, s.map_from_cam, 0.0, s.render, 9);
  REQUIRE_FALSE(fr.lamps[src].visible);
  const auto centre = project(s.camera, s.map_from_cam.to_camera(rf->position_m));
  REQUIRE(centre.has_value());
  const auto near_reflection = [&](const DecodeResult& r) -> const DetectedLamp* {
    for (const DetectedLamp& l : r.lamps)
      if ((l.ellipse.center_px - *centre).norm() < 6.0) return &l;
    return nullptr;
  };
  DecoderOptions no_test;
  no_test.min_brightness_ratio = 0.0;
  const DecodeResult before = StripeDecoder(s.camera, s.map, no_test).decode(fr.image.view());
  const DecodeResult after = StripeDecoder(s.camera, s.map).decode(fr.image.view());
  const DetectedLamp* b = near_reflection(before);
  const DetectedLamp* a = near_reflection(after);
  REQUIRE(b != nullptr);
  REQUIRE(a != nullptr);
  // Its stripes do read as the lamp's code: without the brightness test it is that lamp.
  CHECK(b->map_index == std::optional<std::size_t>(src));
  CHECK_FALSE(a->map_index.has_value());
  CHECK(a->reason == Reason::kOutlier);
  INFO(a->why);
  CHECK(a->why.find("reflection") != std::string::npos);
  // The lamps in view are all still identified, none wrongly.
  const Scored sc = score(fr, after);
  REQUIRE(sc.lamps >= 4);
  CHECK(sc.correct == sc.lamps);
  CHECK(sc.wrong == 0);
}

TEST_CASE("a reflection carrying a lamp's code, the lamp itself out of view, is not read as that lamp") {
  // The misread the accuracy bench found (docs/decoding.md).
  check_reflection_read_as_dim(0.9, 0.35);
}

TEST_CASE("a reflection of a lamp that clips is compared with the lamps' extrapolated level") {
  // hard's distractors: lamps 1.5x over full scale and a reflection at a third of that,
  // half the clip level. Against the lamps' plateaus it would pass the 0.5 ratio.
  check_reflection_read_as_dim(1.5, 0.5);
}

TEST_CASE("small lamps with short periods: the stripe ID test identifies more, never wrongly") {
  // Radius 12-16 px, 5-8 periods across (periods of 3-6 lines), exposure and ISP
  // blur as in docs/decoding.md's suite: only the stripes' fundamental survives,
  // the regime where the standard errors' match misses (the duty-blur valley).
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int lamps = 0, with_test = 0, without = 0, wrong = 0;
  for (int k = 0; k < 24; ++k) {
    DecoderSceneOptions o;
    o.radius_px = 12.0 + 4.0 * U(rng);
    o.periods = 5.0 + 3.0 * U(rng);
    o.readout = k % 2 == 0 ? Readout::kRows : Readout::kColumns;
    o.blur_sigma_px = 0.5 + 1.2 * U(rng);
    o.isp_blur_sigma_px = 0.3 + 0.6 * U(rng);
    o.lamp_brightness = 0.6 + 0.7 * U(rng);
    o.exposure_s = 30e-6 + 70e-6 * U(rng);
    const DecoderScene s = make_decoder_scene(rng, o);
    const RenderedFrame fr = render_frame(s.camera, s.map, s.map_from_cam, 0.0, s.render, rng());
    DecoderOptions off;
    off.stripe_id_test = false;
    const Scored a = score(fr, StripeDecoder(s.camera, s.map).decode(fr.image.view()));
    const Scored b = score(fr, StripeDecoder(s.camera, s.map, off).decode(fr.image.view()));
    lamps += a.lamps;
    with_test += a.correct;
    without += b.correct;
    wrong += a.wrong + b.wrong;
  }
  std::cout << "small lamps, short periods: " << lamps << " lamps, identified " << with_test << " with the stripe test, "
            << without << " without\n";
  CHECK(wrong == 0);
  CHECK(with_test > without);
}

TEST_CASE("a window between two lamps along the readout axis, nearer than the widest dark stripe, hides neither") {
  // The search closes gaps along the readout axis up to the map's widest dark stripe
  // (15 lines here), so a lamp, a window 10 px beyond its cap and the next lamp
  // beyond that were one blob, no ellipse: both lamps were lost (the accuracy
  // bench's "lamps never detected"). The blob is split at its widest gap instead.
  for (const Readout ro : {Readout::kRows, Readout::kColumns})
    for (std::uint64_t seed = 31; seed <= 33; ++seed) {
      std::mt19937_64 rng(seed);
      DecoderSceneOptions o;
      o.radius_px = 14.0;
      o.periods = 2.5;
      o.spacing_radii = 6.0;
      o.readout = ro;
      o.blur_sigma_px = 0.8;
      DecoderScene s = make_decoder_scene(rng, o);
      // Camera turned so that the grid is about square to the image (tilted 8 deg).
      s.map_from_cam.R = upward_camera_rotation(0.1 * static_cast<double>(seed - 32), deg_to_rad(8.0), 0.7 * seed);
      // The neighbouring lamps most nearly along the readout axis in the image.
      const double spacing = (s.map.lamps[1].position_m - s.map.lamps[0].position_m).norm();
      std::size_t li = 0, lj = 0;
      double best = 0.0;
      for (std::size_t i = 0; i < s.map.lamps.size(); ++i)
        for (std::size_t j = i + 1; j < s.map.lamps.size(); ++j) {
          if ((s.map.lamps[i].position_m - s.map.lamps[j].position_m).norm() > 1.1 * spacing) continue;
          const auto pi = project(s.camera, s.map_from_cam.to_camera(s.map.lamps[i].position_m));
          const auto pj = project(s.camera, s.map_from_cam.to_camera(s.map.lamps[j].position_m));
          if (!pi || !pj) continue;
          const Eigen::Vector2d d = *pj - *pi;
          const double along = std::abs(ro == Readout::kRows ? d.y() : d.x()) / d.norm();
          if (along > best) best = along, li = i, lj = j;
        }
      REQUIRE(best > 0.9);
      // A square window (2.4 lamp radii) halfway between them: ~0.5 radius from each cap.
      Distractor* w = nullptr;
      for (Distractor& d : s.render.distractors)
        if (d.kind == Distractor::Kind::kWindow) w = &d;
      REQUIRE(w != nullptr);
      w->position_m = 0.5 * (s.map.lamps[li].position_m + s.map.lamps[lj].position_m);
      w->size_m = Eigen::Vector2d::Constant(2.4 * s.map.lamps[0].radius_m);
      w->yaw_rad = 0.0;
      const RenderedFrame fr = render_frame(s.camera, s.map, s.map_from_cam, 0.0, s.render, seed);
      const DecodeResult r = StripeDecoder(s.camera, s.map).decode(fr.image.view());
      for (const std::size_t k : {li, lj}) {
        const LampTruth& t = fr.lamps[k];
        REQUIRE(t.visible);
        REQUIRE_FALSE(t.on_border);
        // Found: the nearest detection within the accuracy bench's max(3 px, 0.3 r).
        const DetectedLamp* found = nullptr;
        double nearest = std::max(3.0, 0.3 * t.ellipse.semi_major_px);
        for (const DetectedLamp& l : r.lamps)
          if ((l.ellipse.center_px - t.ellipse.center_px).norm() < nearest) {
            nearest = (l.ellipse.center_px - t.ellipse.center_px).norm();
            found = &l;
          }
        INFO((ro == Readout::kRows ? "rows" : "columns")
             << ", seed " << seed << ", lamp " << t.id << " at (" << t.ellipse.center_px.x() << ", "
             << t.ellipse.center_px.y() << ")");
        REQUIRE(found != nullptr);
        CHECK(found->map_index == std::optional<std::size_t>(k));
      }
      const Scored sc = score(fr, r);
      CHECK(sc.wrong == 0);
    }
}

TEST_CASE("a saturated lamp's rim blur is read on its unclipped lines: not rejected as a blurred reflection") {
  // Lamps 1.1x over full scale with wide stripes (2.5 periods across 30 px, 1.3
  // lines of exposure): every line of a bright stripe is clipped and only one or two
  // lines per stripe edge are not. The stripe model's amplitude rests on those and
  // came out up to 1.8x too high; the rim blur read against that level was 2.5-6 px
  // for an optics blur of 1.3 px, and the lamps were rejected as "blurred outline: a
  // reflection?" (the accuracy bench's large rows lamps).
  int lamps = 0, scored = 0, correct = 0;
  for (std::uint64_t seed = 41; seed <= 44; ++seed) {
    std::mt19937_64 rng(seed);
    DecoderSceneOptions o;
    o.radius_px = 30.0;
    o.periods = 2.5;
    o.readout = Readout::kRows;
    o.blur_sigma_px = 1.3;
    o.isp_blur_sigma_px = 0.5;
    o.exposure_s = 40e-6;  // 1.3 lines
    o.lamp_brightness = 1.1;
    const DecoderScene s = make_decoder_scene(rng, o);
    const RenderedFrame fr = render(s, seed);
    const DecodeResult r = StripeDecoder(s.camera, s.map).decode(fr.image.view());
    for (const LampTruth& t : fr.lamps) {
      if (!t.visible || t.on_border) continue;
      for (const DetectedLamp& l : r.lamps) {
        if ((l.ellipse.center_px - t.ellipse.center_px).norm() > 3.0) continue;
        ++lamps;
        INFO("seed " << seed << ", " << t.id << ": rim blur " << l.blur_sigma_px << " px, " << l.why);
        CHECK(l.blur_sigma_px < 2.0);
        CHECK(l.why.find("blurred outline") == std::string::npos);
        // (identified when >= 2 periods are in view along the readout axis, as in the bench)
        const Ellipse& e = t.ellipse;
        const double extent =
            2.0 * std::hypot(e.semi_major_px * std::sin(e.angle_rad), e.semi_minor_px * std::cos(e.angle_rad));
        if (extent < 2.0 * t.stripe_period_lines) continue;
        ++scored;
        correct += l.map_index == std::optional<std::size_t>(t.map_index);
      }
    }
  }
  INFO(correct << " of " << scored << " lamps with >= 2 periods identified");
  CHECK(lamps >= 20);
  CHECK(scored >= 20);
  CHECK(correct == scored);
}

TEST_CASE("bare LEDs (saturated core, striped glare halo): identified from the halo, centre only") {
  // The real-optics-bare-led preset (33 MP phone, 20-27 px cores 12x over full scale,
  // a Moffat halo to 2-4 core radii: docs/simulator.md), its first pose, rows and
  // columns readout. Its rim is no ellipse: such a lamp comes back identified with
  // conic_usable false, its stripes read over the halo, its centre the envelope's.
  SimulationScene sc = simulation_preset("real-optics-bare-led");
  Camera cam = sc.camera;
  cam.exposure_s = sc.render.exposure_s;
  for (const Readout readout : {Readout::kRows, Readout::kColumns}) {
    cam.readout = readout;
    const RenderedFrame fr = render_frame(cam, sc.leds, sc.trajectory.poses.at(0), 0.0, sc.render, 7);
    const DecodeResult res = StripeDecoder(cam, sc.leds).decode(fr.image.view());
    int centre_only = 0, off_centre = 0;
    for (const DetectedLamp& l : res.lamps) {
      if (!l.map_index) continue;
      // Identified: the right lamp (0 wrong IDs: the ID is one of the lamps in view,
      // and its frequency within the decoder's frequency_tolerance, 4%, of that
      // lamp's: the halo reads some of these 12 lamps 2-3% off (their far halo
      // lines, 12x full scale; one lamp of the columns frame when its blob is
      // delimited at full resolution, 33 MP frames being searched coarse to fine).
      const LampTruth* t = nullptr;
      for (const LampTruth& c : fr.lamps)
        if (c.visible && c.map_index == *l.map_index) t = &c;
      REQUIRE(t != nullptr);
      INFO("lamp " << l.id << " r " << t->ellipse.semi_major_px << " px, rim RMS " << l.rim_rms_px << ", centre error "
                   << (l.ellipse.center_px - t->ellipse.center_px).norm() << " px");
      CHECK(l.frequency_hz ==
            Approx(sc.leds.lamps[t->map_index].frequency_hz).epsilon(DecoderOptions{}.frequency_tolerance));
      // Centre within 0.3 of the core's radius of the truth (the real-optics
      // benchmark's match radius, 7 px here): a blob split into bands by a dark
      // stripe across the core has its centre searched over the whole component
      // (read_halo_profile), not left on one band.
      if ((l.ellipse.center_px - t->ellipse.center_px).norm() < 0.3 * t->ellipse.semi_major_px)
        centre_only += !l.conic_usable;
      else
        ++off_centre;
    }
    CHECK(centre_only >= 2);
    CHECK(off_centre == 0);
    std::cout << "bare LEDs (" << (readout == Readout::kRows ? "rows" : "columns") << "): " << centre_only
              << " identified centre-only within 0.3 r, " << off_centre << " identified off-centre\n";
  }
}
