// Real lamp and camera optics (lamp_optics.hpp) against independent measurements
// on rendered frames: one frame of each real-optics class (support/real_optics_scenes.hpp),
// checked for what the truth says is there: the core where it is projected, the halo
// striped at the lamp's period, dark runs of the designed length, a 2-5x brightness
// range inside a reflector lamp, vignetting and colour JPEG output.
#include <vlcloc/dataset.hpp>
#include <vlcloc/lamp_optics.hpp>
#include <vlcloc/simulator.hpp>

#include <support/real_optics_scenes.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

using namespace vlcloc;
using namespace vlcloc::testing;

namespace {

// Value of pixel (x, y), channel c, as a fraction of full scale.
double px(const Image& im, int x, int y, int c = 0) {
  const std::size_t i = (static_cast<std::size_t>(y) * im.width + x) * im.channels + c;
  if (im.depth == PixelDepth::k8U) return im.bytes[i] / 255.0;
  std::uint16_t v;
  std::memcpy(&v, &im.bytes[2 * i], 2);
  return v / 65535.0;
}

// The scene without noise, 16-bit, optionally with every lamp always on (duty 1).
RenderedFrame render_clean(const DecoderScene& s, bool always_on, bool distractors = false) {
  RenderOptions o = s.render;
  o.read_noise = 0.0;
  o.full_well_electrons = 0.0;
  o.bit_depth = 16;
  if (!distractors) o.distractors.clear();
  LedMap m = s.map;
  if (always_on)
    for (auto& l : m.lamps) l.duty_cycle = 1.0;
  return render_frame(s.camera, m, s.map_from_cam, 0.0, o, 7);
}

// The largest whole lamp with >= 2 lit periods and its centre >= margin px inside.
const LampTruth* pick_lamp(const RenderedFrame& fr, const Camera& cam, double margin_radii) {
  const LampTruth* best = nullptr;
  for (const LampTruth& t : fr.lamps) {
    if (!t.visible || t.on_border || lit_periods(t) < 2.0) continue;
    const double m = margin_radii * t.ellipse.semi_major_px;
    const Eigen::Vector2d c = t.ellipse.center_px;
    if (c.x() < m || c.y() < m || c.x() > cam.width - m || c.y() > cam.height - m) continue;
    if (!best || t.ellipse.semi_major_px > best->ellipse.semi_major_px) best = &t;
  }
  return best;
}

template <typename Rng>
OpticsScene scene_of(Rng& rng, OpticsClass cls, double crop, bool phone = false) {
  OpticsSceneOptions o;
  o.cls = cls;
  o.crop = crop;
  o.phone = phone;
  return make_optics_scene(rng, o);
}

}  // namespace

TEST_CASE("optics options that are off leave the render unchanged, byte for byte", "[lamp_optics]") {
  std::mt19937_64 rng(3);
  const OpticsScene os = scene_of(rng, OpticsClass::kWideBands, 0.4);
  const DecoderScene& s = os.scene;
  RenderOptions off = s.render;
  off.glare.halo_width_px = 55.0;  // width and tail without a fraction: no halo
  off.glare.halo_beta = 1.5;
  off.radiance.centre_width = 0.5;  // widths and radius without a gain: uniform
  off.radiance.ring_radius = 0.5;
  off.radiance.ring_width = 0.2;
  off.response = CameraResponse{};
  const auto a = render_frame(s.camera, s.map, s.map_from_cam, 0.0, s.render, 11);
  const auto b = render_frame(s.camera, s.map, s.map_from_cam, 0.0, off, 11);
  CHECK(a.image.bytes == b.image.bytes);
}

TEST_CASE("radiance, halo kernel and vignetting: closed forms against sums", "[lamp_optics]") {
  LampRadiance r;
  CHECK(lamp_radiance(r, 0.3, 1.0) == 1.0);
  r.centre_gain = 2.0;
  r.edge_level = 0.5;
  r.unevenness = 0.2;
  CHECK(lamp_radiance(r, 0.0, 0.0) == Approx(1.2 + 2.0));
  CHECK(lamp_radiance(r, 1.0, kPi) == Approx(0.5 * 0.8 + 2.0 * std::exp(-0.5 / 0.09)));
  GlarePsf g;
  g.halo_fraction = 0.2;
  g.halo_width_px = 6.0;
  g.halo_beta = 2.2;
  const int R = glare_halo_radius_px(g);
  CHECK(R == static_cast<int>(std::ceil(6.0 * std::sqrt(std::pow(1000.0, 1.0 / 2.2) - 1.0))));
  double sum = 0.0;
  for (int y = -R; y <= R; ++y)
    for (int x = -R; x <= R; ++x) sum += glare_halo_profile(g, std::hypot(x, y));
  CHECK(sum == Approx(1.0).epsilon(1e-9));
  CHECK(glare_halo_profile(g, R + 1.0) == 0.0);
  CHECK(glare_halo_profile(g, R) / glare_halo_profile(g, 0.0) <= 1e-3);
  CHECK(glare_halo_profile(g, R - 1.0) / glare_halo_profile(g, 0.0) > 1e-3);
  CameraResponse c;
  CHECK(vignetting_factor(c, 1.0) == 1.0);
  c.vignetting_loss = 0.4;
  CHECK(vignetting_factor(c, 1.0) == Approx(0.6));
  CHECK(vignetting_factor(c, 0.0) == 1.0);
}

TEST_CASE("class 2: the core is where it is projected, the halo carries the stripes", "[lamp_optics]") {
  std::mt19937_64 rng(5);
  for (int attempt = 0; attempt < 20; ++attempt) {
    const OpticsScene os = scene_of(rng, OpticsClass::kBareLed, 0.3);
    const DecoderScene& s = os.scene;
    const RenderedFrame on = render_clean(s, true), lit = render_clean(s, false);
    const LampTruth* t = pick_lamp(lit, s.camera, 3.0);
    if (!t) continue;
    const bool rows = s.camera.readout == Readout::kRows;
    const double r = t->ellipse.semi_major_px;
    const Eigen::Vector2d c = t->ellipse.center_px;
    // Core: the centroid of the saturated pixels of the always-on render.
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int n = 0;
    for (int y = static_cast<int>(c.y() - 1.5 * r); y <= c.y() + 1.5 * r; ++y)
      for (int x = static_cast<int>(c.x() - 1.5 * r); x <= c.x() + 1.5 * r; ++x)
        if (px(on.image, x, y) > 0.999) sum += Eigen::Vector2d(x, y), ++n;
    REQUIRE(n > 0);
    INFO("r " << r << ", saturated px " << n);
    CHECK((sum / n - c).norm() < 0.5);
    CHECK((t->center_px - c).norm() < 1.0);
    // No crisp rim: the light lit region reaches well beyond the core (halo 2-4 radii).
    const int lit_lines = t->lit_last_line - t->lit_first_line + 1;
    CHECK(lit_lines > 3.0 * t->ellipse.semi_minor_px);
    // The halo annulus 1.4-2.6 r: its brightness when always on is well above the
    // ambient, and each line's share of it follows the PWM: the profile's strongest
    // period is the lamp's.
    std::vector<double> m;
    for (int line = t->lit_first_line; line <= t->lit_last_line; ++line) {
      double a = 0.0, b = 0.0;
      for (int k = -static_cast<int>(3 * r); k <= 3 * r; ++k) {
        const int x = rows ? static_cast<int>(std::lround(c.x())) + k : line;
        const int y = rows ? line : static_cast<int>(std::lround(c.y())) + k;
        if (x < 0 || y < 0 || x >= s.camera.width || y >= s.camera.height) continue;
        const double d = (Eigen::Vector2d(x, y) - c).norm();
        if (d < 1.4 * r || d > 2.6 * r) continue;
        a += px(lit.image, x, y) - s.render.ambient;
        b += px(on.image, x, y) - s.render.ambient;
      }
      if (b > 0.02) m.push_back(a / b);
    }
    REQUIRE(m.size() > 20);
    const double lo = *std::min_element(m.begin(), m.end()), hi = *std::max_element(m.begin(), m.end());
    CHECK(hi - lo > 0.4);
    double mean = 0.0;
    for (double v : m) mean += v / m.size();
    double best_p = 0.0, best_pow = -1.0;
    for (double P = 0.5 * t->stripe_period_lines; P <= 2.0 * t->stripe_period_lines; P *= 1.002) {
      double re = 0.0, im = 0.0;
      for (std::size_t i = 0; i < m.size(); ++i) {
        re += (m[i] - mean) * std::cos(2.0 * kPi * i / P);
        im += (m[i] - mean) * std::sin(2.0 * kPi * i / P);
      }
      if (re * re + im * im > best_pow) best_pow = re * re + im * im, best_p = P;
    }
    INFO("period " << t->stripe_period_lines << " lines, lit lines " << lit_lines);
    CHECK(best_p / t->stripe_period_lines == Approx(1.0).epsilon(0.06));
    return;
  }
  FAIL("no class-2 frame with a whole lamp of >= 2 lit periods in 20 draws");
}

TEST_CASE("class 1: dark runs of the designed length", "[lamp_optics]") {
  std::mt19937_64 rng(8);
  int runs = 0;
  for (int attempt = 0; attempt < 20 && runs < 3; ++attempt) {
    const OpticsScene os = scene_of(rng, OpticsClass::kWideBands, 0.5);
    const DecoderScene& s = os.scene;
    const RenderedFrame fr = render_clean(s, false);
    const LampTruth* t = pick_lamp(fr, s.camera, 1.2);
    if (!t) continue;
    const bool rows = s.camera.readout == Readout::kRows;
    const Eigen::Vector2d c = t->ellipse.center_px;
    const double half = 0.8 * t->ellipse.semi_minor_px;
    const double on = s.render.lamp_brightness;
    // Along the readout through the centre: runs of lines below 10% of the on level.
    std::vector<bool> dark;
    for (int k = static_cast<int>(-half); k <= half; ++k) {
      const int x = rows ? static_cast<int>(std::lround(c.x())) : static_cast<int>(std::lround(c.x())) + k;
      const int y = rows ? static_cast<int>(std::lround(c.y())) + k : static_cast<int>(std::lround(c.y()));
      dark.push_back(px(fr.image, x, y) - s.render.ambient < 0.1 * std::min(on, 1.0));
    }
    const double E = s.render.exposure_s / s.camera.line_time_s;
    const double expected = (1.0 - t->duty_cycle) * t->stripe_period_lines - E;
    for (std::size_t i = 1; i < dark.size(); ++i) {
      if (!dark[i] || dark[i - 1]) continue;
      std::size_t j = i;
      while (j < dark.size() && dark[j]) ++j;
      if (j == dark.size()) break;  // not closed inside the lamp
      const double len = static_cast<double>(j - i);
      INFO("P " << t->stripe_period_lines << " duty " << t->duty_cycle << " E " << E);
      CHECK(len >= 10.0);
      CHECK(len <= 32.0);
      CHECK(std::abs(len - expected) <= 2.5);
      ++runs;
      i = j;
    }
  }
  CHECK(runs >= 3);
}

TEST_CASE("class 3: brightness inside a reflector lamp varies 2-5x", "[lamp_optics]") {
  std::mt19937_64 rng(13);
  int lamps = 0;
  for (int attempt = 0; attempt < 10 && lamps < 2; ++attempt) {
    OpticsScene os = scene_of(rng, OpticsClass::kReflector, 0.5);
    DecoderScene& s = os.scene;
    const double ratio = radiance_ratio(s.render.radiance);
    REQUIRE(ratio >= 2.0);
    REQUIRE(ratio <= 5.0);
    s.render.lamp_brightness = 0.9 / (ratio * lamp_radiance(s.render.radiance, 0.0, 0.0));  // nothing saturates
    s.render.isp_blur_sigma_px = 0.0;
    const RenderedFrame fr = render_clean(s, true);
    const LampTruth* t = pick_lamp(fr, s.camera, 1.2);
    if (!t || t->ellipse.semi_minor_px < 40.0) continue;
    const Ellipse& e = t->ellipse;
    const double ca = std::cos(e.angle_rad), sa = std::sin(e.angle_rad);
    double lo = 1e9, hi = 0.0;
    for (int y = static_cast<int>(e.center_px.y() - e.semi_major_px); y <= e.center_px.y() + e.semi_major_px; ++y)
      for (int x = static_cast<int>(e.center_px.x() - e.semi_major_px); x <= e.center_px.x() + e.semi_major_px; ++x) {
        const double dx = x - e.center_px.x(), dy = y - e.center_px.y();
        const double u = (ca * dx + sa * dy) / e.semi_major_px, v = (-sa * dx + ca * dy) / e.semi_minor_px;
        if (u * u + v * v > 0.85 * 0.85) continue;  // away from the rim's blur
        const double l = px(fr.image, x, y) - s.render.ambient;
        lo = std::min(lo, l), hi = std::max(hi, l);
      }
    INFO("pattern ratio " << ratio << ", rendered " << hi / lo);
    CHECK(hi / lo > 1.8);
    CHECK(hi / lo < 5.5);
    ++lamps;
  }
  CHECK(lamps >= 1);
}

TEST_CASE("class 4: vignetting, colour, JPEG frames, lamps cut by the border", "[lamp_optics]") {
  std::mt19937_64 rng(21);
  OpticsScene os = scene_of(rng, OpticsClass::kCameraOutput, 0.5);
  DecoderScene& s = os.scene;
  REQUIRE(os.jpeg_quality >= 50);
  REQUIRE(s.render.channels == 3);
  // Ambient only: the stored corner / centre value is V(corner)^(1 / gamma) per channel.
  RenderOptions o = s.render;
  o.lamp_brightness = 0.0;
  o.distractors.clear();
  o.read_noise = 0.0;
  o.full_well_electrons = 0.0;
  o.bit_depth = 16;
  const auto amb = render_frame(s.camera, s.map, s.map_from_cam, 0.0, o, 1);
  const int cx = static_cast<int>(std::lround(s.camera.K(0, 2))), cy = static_cast<int>(std::lround(s.camera.K(1, 2)));
  const double d_corner = Eigen::Vector2d(s.camera.width - 1 - cx, s.camera.height - 1 - cy).norm();
  const double d_max = std::max({Eigen::Vector2d(cx + 0.5, cy + 0.5).norm(),
                                 Eigen::Vector2d(s.camera.width - 0.5 - cx, cy + 0.5).norm(),
                                 Eigen::Vector2d(cx + 0.5, s.camera.height - 0.5 - cy).norm(),
                                 Eigen::Vector2d(s.camera.width - 0.5 - cx, s.camera.height - 0.5 - cy).norm()});
  const double V = vignetting_factor(s.render.response, d_corner / d_max);
  for (int ch = 0; ch < 3; ++ch) {
    const double ratio = px(amb.image, s.camera.width - 1, s.camera.height - 1, ch) / px(amb.image, cx, cy, ch);
    CHECK(ratio == Approx(std::pow(V, 1.0 / s.render.response.gamma)).epsilon(2e-3));
  }
  // Blue and red differ by the ambient's colour.
  CHECK(px(amb.image, cx, cy, 0) < px(amb.image, cx, cy, 2));
  // A JPEG frame: colour, the same size, close to the render.
  RenderOptions quiet = s.render;  // without noise (which JPEG smooths away)
  quiet.read_noise = 0.0;
  quiet.full_well_electrons = 0.0;
  const RenderedFrame fr = render_frame(s.camera, s.map, s.map_from_cam, 0.0, quiet, 2);
  const std::string path = (std::filesystem::temp_directory_path() / "vlcloc_test_lamp_optics.jpg").string();
  write_image(path, fr.image, os.jpeg_quality);
  const Image back = read_image(path);
  std::filesystem::remove(path);
  REQUIRE(back.channels == 3);
  REQUIRE(back.width == fr.image.width);
  REQUIRE(back.height == fr.image.height);
  double diff = 0.0;
  for (std::size_t i = 0; i < back.bytes.size(); ++i) diff += std::abs(back.bytes[i] - fr.image.bytes[i]);
  CHECK(diff / back.bytes.size() < 2.0);
  CHECK_THROWS_AS(write_image(path, amb.image, 80), DatasetError);  // 16-bit
  // The grid is pushed to the border: over a few draws, lamps are cut.
  int cut = 0;
  for (int k = 0; k < 4; ++k) {
    OpticsScene q = scene_of(rng, OpticsClass::kCameraOutput, 0.5);
    q.scene.render.distractors.clear();
    q.scene.render.lamp_brightness = 0.0;  // geometry only
    for (const auto& t : render_frame(q.scene.camera, q.scene.map, q.scene.map_from_cam, 0.0, q.scene.render, 1).lamps)
      cut += t.on_border;
  }
  CHECK(cut > 0);
}

TEST_CASE("real-optics presets: cameras, descriptions, JPEG datasets, scene YAML keys", "[lamp_optics][dataset]") {
  for (const auto& name : simulation_preset_names()) CHECK_FALSE(simulation_preset_description(name).empty());
  CHECK_THROWS_AS(simulation_preset_description("nope"), std::invalid_argument);
  const SimulationScene phone = simulation_preset("real-optics-phone"), module = simulation_preset("real-optics-module");
  CHECK(phone.camera.width == 7712);
  CHECK(phone.camera.height == 4352);
  CHECK(phone.camera.line_time_s == 7e-6);
  CHECK(module.camera.width == 3264);
  CHECK(module.camera.line_time_s == 19e-6);
  CHECK(phone.image_format == SimulationScene::ImageFormat::kJpeg);
  CHECK(phone.render.glare.enabled());
  CHECK(!module.render.radiance.is_uniform());
  const auto dir = std::filesystem::temp_directory_path() / "vlcloc_test_real_optics_module";
  std::filesystem::remove_all(dir);
  simulate_dataset(module, dir.string(), 3, 1);
  const Image im = read_image((dir / "frames" / "000000.jpg").string());
  CHECK(im.channels == 3);
  CHECK(im.width == 3264);
  CHECK(read_dataset(dir.string()).frames.size() == 1);
  std::filesystem::remove_all(dir);

  const auto yaml = std::filesystem::temp_directory_path() / "vlcloc_test_optics_scene.yaml";
  const auto write = [&](const std::string& text) {
    std::ofstream(yaml) << text;
    return yaml.string();
  };
  const SimulationScene s = load_simulation_scene(
      write("preset: one-lamp\nimage_format: jpeg\njpeg_quality: 60\nrender:\n  glare: {halo_fraction: 0.2, halo_width_px: 30}\n"
            "  radiance: {centre_gain: 1.5, ring_gain: 0.5, unevenness: 0.2}\n"
            "  response: {gamma: 2.2, vignetting_loss: 0.4, lamp_colour_bgr: [1, 0.9, 0.8]}\n"));
  CHECK(s.image_format == SimulationScene::ImageFormat::kJpeg);
  CHECK(s.jpeg_quality == 60);
  CHECK(s.render.glare.halo_fraction == 0.2);
  CHECK(s.render.glare.halo_width_px == 30.0);
  CHECK(s.render.radiance.centre_gain == 1.5);
  CHECK(s.render.response.lamp_colour_bgr.z() == 0.8);
  try {
    load_simulation_scene(write("render:\n  glare:\n    halo_beta: 0.5\n"));
    FAIL("no throw");
  } catch (const DatasetError& e) {
    CHECK(std::string(e.what()).find("render.glare.halo_beta") != std::string::npos);
    CHECK(std::string(e.what()).find(":3:") != std::string::npos);
  }
  CHECK_THROWS_AS(load_simulation_scene(write("image_format: gif\n")), DatasetError);
  CHECK_THROWS_AS(load_simulation_scene(write("image_format: jpeg\nrender: {bit_depth: 16}\n")), DatasetError);
  std::filesystem::remove(yaml);
  RenderOptions bad;
  bad.glare.halo_fraction = 1.0;
  CHECK_THROWS_WITH(render_frame(phone.camera, phone.leds, phone.trajectory.poses[0], 0.0, bad, 1),
                    Catch::Contains("glare.halo_fraction"));
}
