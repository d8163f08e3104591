// Decoder speed on one core: a 1920x1080 frame with 2-4 lamps (radius ~30 px,
// 3-4 stripe periods across, blur, noise, distortion, distractors), full-frame
// search and tracking mode; and a 33 MP phone frame (7712x4352, the real-optics
// phone camera) of bare LEDs in their glare halo (grey) or of diffuser lamps stored
// as a colour JPEG. OpenCV's own thread pool is set to one thread.
#include <support/decoder_scenes.hpp>
#include <support/jpeg.hpp>
#include <support/real_optics_scenes.hpp>
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/simulator.hpp>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <random>
#include <stdexcept>

using namespace vlcloc;
using namespace vlcloc::testing;

namespace {

struct Fixture {
  DecoderScene scene;
  RenderedFrame frame;
  int lamps = 0;
};

Fixture make(Readout readout) {
  cv::setNumThreads(1);
  DecoderSceneOptions o;
  o.radius_px = 30.0;
  o.periods = 3.5;
  o.readout = readout;
  o.spacing_radii = 20.0;
  // Draw until 2-4 map lamps are fully in view.
  for (unsigned seed = 1; seed < 1000; ++seed) {
    std::mt19937_64 rng(seed);
    Fixture f;
    f.scene = make_decoder_scene(rng, o);
    f.frame = render_frame(f.scene.camera, f.scene.map, f.scene.map_from_cam, 0.0, f.scene.render, seed);
    f.lamps = 0;
    for (const auto& t : f.frame.lamps) f.lamps += t.visible && !t.on_border;
    if (f.lamps >= 2 && f.lamps <= 4) return f;
  }
  throw std::runtime_error("bench_decoder: no scene with 2-4 lamps in view");
}

void BM_DecodeFullFrame(benchmark::State& state) {
  const Fixture f = make(state.range(0) == 0 ? Readout::kRows : Readout::kColumns);
  const StripeDecoder dec(f.scene.camera, f.scene.map);
  std::size_t found = 0;
  for (auto _ : state) {
    const DecodeResult r = dec.decode(f.frame.image.view());
    found = r.lamps.size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["lamps_in_view"] = f.lamps;
  state.counters["lamps_found"] = static_cast<double>(found);
}
BENCHMARK(BM_DecodeFullFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_DecodeTracking(benchmark::State& state) {
  const Fixture f = make(state.range(0) == 0 ? Readout::kRows : Readout::kColumns);
  const StripeDecoder dec(f.scene.camera, f.scene.map);
  const DecodeResult prev = dec.decode(f.frame.image.view());
  bool tracked = false;
  for (auto _ : state) {
    const DecodeResult r = dec.track(f.frame.image.view(), prev);
    tracked = r.used_tracking;
    benchmark::DoNotOptimize(r.lamps.data());
  }
  state.counters["used_tracking"] = tracked;
  state.counters["lamps_in_view"] = f.lamps;
}
BENCHMARK(BM_DecodeTracking)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A 33 MP frame of the real-optics phone camera (tests/support/real_optics_scenes.hpp,
// as real_optics_accuracy renders it), rendered once: Arg 2 = class 2 (bare LEDs,
// 8-bit grey), Arg 4 = class 4 (diffuser lamps, colour JPEG, cut by the border).
// Drawn until at least 5 lamps are whole in view.
struct PhoneFixture {
  OpticsScene os;
  Image image;
  int lamps = 0;
};

PhoneFixture make_phone(int cls) {
  cv::setNumThreads(1);
  std::mt19937_64 rng(33u + static_cast<unsigned>(cls));
  for (int attempt = 0; attempt < 100; ++attempt) {
    OpticsSceneOptions o;
    o.cls = static_cast<OpticsClass>(cls);
    o.phone = true;
    PhoneFixture f;
    f.os = make_optics_scene(rng, o);
    const DecoderScene& sc = f.os.scene;
    const RenderedFrame fr = render_frame(sc.camera, sc.map, sc.map_from_cam, 0.0, sc.render, rng());
    for (const auto& t : fr.lamps) f.lamps += t.visible && !t.on_border;
    if (f.lamps < 5) continue;
    f.image = f.os.jpeg_quality > 0 ? jpeg_round_trip(fr.image, f.os.jpeg_quality) : fr.image;
    return f;
  }
  throw std::runtime_error("bench_decoder: no phone scene with 5 lamps in view");
}

// Arg 0: the class (2 bare LEDs grey, 4 diffuser lamps colour JPEG); Arg 1: 1 with
// DecoderOptions::coarse_search (coarse to fine), 0 the default search.
void BM_DecodePhone33MP(benchmark::State& state) {
  const PhoneFixture f = make_phone(static_cast<int>(state.range(0)));
  DecoderOptions o;
  o.coarse_search = state.range(1) != 0;
  const StripeDecoder dec(f.os.scene.camera, f.os.scene.map, o);
  std::size_t identified = 0;
  for (auto _ : state) {
    const DecodeResult r = dec.decode(f.image.view());
    identified = 0;
    for (const auto& l : r.lamps) identified += l.map_index.has_value();
    benchmark::DoNotOptimize(identified);
  }
  state.counters["lamps_in_view"] = f.lamps;
  state.counters["identified"] = static_cast<double>(identified);
}
BENCHMARK(BM_DecodePhone33MP)->Args({2, 0})->Args({2, 1})->Args({4, 0})->Args({4, 1})->Unit(benchmark::kMillisecond);

// The reference the issue states its targets against: a bare OpenCV pass
// (threshold + close along the readout axis + findContours + fitEllipse), no
// sub-pixel rim, no stripes, no ID. Run side by side with the decoder, it gives the
// machine's speed: the decoder's targets (< 2 ms, < 0.3 ms) were set where this
// pass took ~1.1 ms full frame and ~0.2 ms on two boxes.
std::size_t opencv_pass(const cv::Mat& grey, int close_lines, bool columns) {
  cv::Mat bw;
  cv::threshold(grey, bw, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, columns ? cv::Size(close_lines, 1) : cv::Size(1, close_lines));
  cv::morphologyEx(bw, bw, cv::MORPH_CLOSE, k);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(bw, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::size_t n = 0;
  for (const auto& c : contours)
    if (c.size() >= 20) {
      benchmark::DoNotOptimize(cv::fitEllipse(c));
      ++n;
    }
  return n;
}

cv::Mat grey_of(const Fixture& f) {
  const Image& im = f.frame.image;
  return cv::Mat(im.height, im.width, CV_8UC1, const_cast<std::uint8_t*>(im.bytes.data()));
}

void BM_OpenCvBaselineFullFrame(benchmark::State& state) {
  const Fixture f = make(state.range(0) == 0 ? Readout::kRows : Readout::kColumns);
  const cv::Mat grey = grey_of(f);
  std::size_t n = 0;
  for (auto _ : state) n = opencv_pass(grey, 15, state.range(0) == 1);
  state.counters["ellipses"] = static_cast<double>(n);
}
BENCHMARK(BM_OpenCvBaselineFullFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The same pass on the boxes the decoder's tracking searches (each lamp's box grown
// as DecoderOptions::roi_growth / roi_margin_px say); Arg = number of boxes (2, or
// all the lamps found).
void BM_OpenCvBaselineBoxes(benchmark::State& state) {
  const Fixture f = make(Readout::kRows);
  const cv::Mat grey = grey_of(f);
  const DecodeResult prev = StripeDecoder(f.scene.camera, f.scene.map).decode(f.frame.image.view());
  const DecoderOptions o;
  std::vector<cv::Rect> boxes;
  for (const DetectedLamp& l : prev.lamps) {
    if (!l.map_index || static_cast<int>(boxes.size()) >= state.range(0)) continue;
    const double a = l.ellipse.semi_major_px, g = 1.0 + 2.0 * o.roi_growth;
    const int side = static_cast<int>(2.0 * a * g + 2.0 * o.roi_margin_px);
    const cv::Rect r(static_cast<int>(l.ellipse.center_px.x() - 0.5 * side),
                     static_cast<int>(l.ellipse.center_px.y() - 0.5 * side), side, side);
    boxes.push_back(r & cv::Rect(0, 0, grey.cols, grey.rows));
  }
  std::size_t n = 0;
  for (auto _ : state)
    for (const cv::Rect& r : boxes) n = opencv_pass(grey(r), 15, false);
  state.counters["boxes"] = static_cast<double>(boxes.size());
  benchmark::DoNotOptimize(n);
}
BENCHMARK(BM_OpenCvBaselineBoxes)->Arg(2)->Arg(8)->Unit(benchmark::kMillisecond);

void BM_FitConicDirect200(benchmark::State& state) {
  std::vector<Eigen::Vector2d> pts;
  for (int k = 0; k < 200; ++k) {
    const double t = 2.0 * kPi * k / 200.0;
    pts.emplace_back(500.0 + 40.0 * std::cos(t), 300.0 + 25.0 * std::sin(t));
  }
  for (auto _ : state) benchmark::DoNotOptimize(fit_conic_direct(pts));
}
BENCHMARK(BM_FitConicDirect200)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
