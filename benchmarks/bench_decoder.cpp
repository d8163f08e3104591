// Decoder speed on one core: a 1920x1080 frame with 2-4 lamps (radius ~30 px,
// 3-4 stripe periods across, blur, noise, distortion, distractors), full-frame
// search and tracking mode. OpenCV's own thread pool is set to one thread.
#include <support/decoder_scenes.hpp>
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/simulator.hpp>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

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
