// Speed of the dataset I/O that replay pays per frame and per dataset: PNG decode
// (read_image) and encode (write_png) of a rendered 1920x1080 frame with 4 lamps,
// 8- and 16-bit, clean and with sensor noise (noise makes PNGs bigger and slower);
// and read_dataset of an index with 1000 frames, 1000 ground-truth rows and 20000 imu rows.
//   build: cmake -DVLCLOC_BUILD_BENCHMARKS=ON ...; run: bench_dataset
#include <vlcloc/dataset.hpp>
#include <vlcloc/simulator.hpp>

#include <support/scenes.hpp>

#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>

namespace {

namespace fs = std::filesystem;
using namespace vlcloc;

struct Scratch {
  fs::path dir;
  Scratch() {
    dir = fs::temp_directory_path() /
          ("vlcloc_bench_dataset_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    fs::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

Image rendered_frame(int bit_depth, bool noise) {
  Camera cam = vlcloc::testing::test_camera();
  cam.exposure_s = 60e-6;
  LedMap map;
  const double f[] = {2000.0, 2400.0, 2900.0, 3500.0}, duty[] = {0.3, 0.45, 0.6, 0.75};
  for (int i = 0; i < 4; ++i)
    map.lamps.push_back(Lamp{"L" + std::to_string(i), Eigen::Vector3d(-0.6 + 1.2 * (i % 2), -0.3 + 0.6 * (i / 2), 3.0),
                             0.075, f[i], duty[i]});
  Pose pose;
  pose.R = vlcloc::testing::upward_camera_rotation(0.3, deg_to_rad(10.0), 0.5);
  pose.t = Eigen::Vector3d(0.05, 0.02, 1.0);
  RenderOptions o;
  o.bit_depth = bit_depth;
  if (noise) {
    o.read_noise = 0.004;
    o.full_well_electrons = 6000.0;
  }
  return render_frame(cam, map, pose, 0.0, o, 1).image;
}

void BM_ReadImage(benchmark::State& state) {
  const Image img = rendered_frame(static_cast<int>(state.range(0)), state.range(1) != 0);
  Scratch s;
  const std::string p = (s.dir / "frame.png").string();
  write_png(p, img);
  for (auto _ : state) {
    const Image back = read_image(p);
    benchmark::DoNotOptimize(back.bytes.data());
  }
  state.counters["png_kB"] = static_cast<double>(fs::file_size(p)) / 1024.0;
}

void BM_WritePng(benchmark::State& state) {
  const Image img = rendered_frame(static_cast<int>(state.range(0)), state.range(1) != 0);
  Scratch s;
  const std::string p = (s.dir / "frame.png").string();
  for (auto _ : state) write_png(p, img);
  state.counters["png_kB"] = static_cast<double>(fs::file_size(p)) / 1024.0;
}

void BM_ReadDatasetIndex(benchmark::State& state) {
  Dataset ds;
  ds.camera = vlcloc::testing::test_camera();
  ds.leds.lamps.push_back(Lamp{"L0", Eigen::Vector3d(0, 0, 3), 0.075, 2000.0, 0.5});
  std::mt19937 rng(1);
  std::normal_distribution<double> n;
  for (int i = 0; i < 1000; ++i) {
    const std::int64_t t = 1'000'000'000 + i * 33'333'333LL;
    ds.frames.push_back({t, std::to_string(i) + ".png"});
    ds.groundtruth.push_back(
        {t, Pose::from_quaternion(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)), Eigen::Vector3d(n(rng), n(rng), 1))});
  }
  for (int i = 0; i < 20000; ++i)
    ds.imu.push_back({900'000'000 + i * 2'000'000LL, Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized()});
  Scratch s;
  write_dataset_index(s.dir.string(), ds);
  for (auto _ : state) {
    const Dataset d = read_dataset(s.dir.string());
    benchmark::DoNotOptimize(d.imu.data());
  }
}

}  // namespace

// Args: bit depth, noise (0/1).
BENCHMARK(BM_ReadImage)->Args({8, 0})->Args({8, 1})->Args({16, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WritePng)->Args({8, 0})->Args({8, 1})->Args({16, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadDatasetIndex)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
