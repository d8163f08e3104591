// Speed of render_frame: a 1920x1080 frame with 4 lamps (radius ~50 px, 2 m below
// a 1.2 m grid), in the configurations the presets use.
//   build: cmake -DVLCLOC_BUILD_BENCHMARKS=ON ...; run: bench_simulator
#include <vlcloc/simulator.hpp>

#include <support/scenes.hpp>

#include <benchmark/benchmark.h>

namespace {

using namespace vlcloc;

struct Setup {
  Camera camera = vlcloc::testing::test_camera();
  LedMap map;
  Pose pose;
  RenderOptions options;
};

Setup make_setup(bool noise, bool blur, bool distortion) {
  Setup s;
  s.camera.exposure_s = 60e-6;
  if (distortion) s.camera.distortion << -0.12, 0.05, 0.0005, -0.0003, 0.0, 0, 0, 0;
  const double f[] = {2000.0, 2400.0, 2900.0, 3500.0}, duty[] = {0.3, 0.45, 0.6, 0.75};
  for (int i = 0; i < 4; ++i)
    s.map.lamps.push_back(Lamp{"L" + std::to_string(i),
                               Eigen::Vector3d(-0.6 + 1.2 * (i % 2), -0.3 + 0.6 * (i / 2), 3.0), 0.075, f[i],
                               duty[i]});
  s.pose.R = vlcloc::testing::upward_camera_rotation(0.3, deg_to_rad(10.0), 0.5);
  s.pose.t = Eigen::Vector3d(0.05, 0.02, 1.0);
  if (noise) {
    s.options.read_noise = 0.004;
    s.options.full_well_electrons = 6000.0;
  }
  if (blur) s.options.blur_sigma_px = 1.0;
  return s;
}

void run(benchmark::State& state, const Setup& s) {
  std::uint64_t seed = 1;
  for (auto _ : state) {
    const RenderedFrame f = render_frame(s.camera, s.map, s.pose, 0.01 * seed, s.options, seed);
    benchmark::DoNotOptimize(f.image.bytes.data());
    ++seed;
  }
  int visible = 0;
  for (const auto& l : render_frame(s.camera, s.map, s.pose, 0.0, s.options, 0).lamps) visible += l.visible;
  state.counters["lamps_visible"] = visible;
}

void BM_Render_Clean(benchmark::State& state) { run(state, make_setup(false, false, false)); }
void BM_Render_Noise(benchmark::State& state) { run(state, make_setup(true, false, false)); }
void BM_Render_NoiseBlur(benchmark::State& state) { run(state, make_setup(true, true, false)); }
void BM_Render_NoiseBlurDistortion(benchmark::State& state) { run(state, make_setup(true, true, true)); }

}  // namespace

BENCHMARK(BM_Render_Clean)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render_Noise)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render_NoiseBlur)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render_NoiseBlurDistortion)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
