// Speed of the dataset I/O that replay pays per frame and per dataset, on a
// rendered 1920x1080 frame with 4 lamps, 8- and 16-bit, clean and with sensor
// noise (noise makes PNGs bigger and slower):
//  - the reading paths side by side: OpenCV's imread (what read_image was),
//    libspng (when installed), read_image (its libdeflate PNG reader), the grey read of a grey and
//    of a colour PNG, JPEG, and a video frame (FFV1 .mkv, H.264 .mp4) read in order;
//  - decoding ahead: read + StripeDecoder::decode one after the other, against a
//    reader thread one frame ahead of the decoder;
//  - write_png, and read_dataset of an index with 1000 frames, 1000 ground-truth
//    rows and 20000 imu rows.
//   build: cmake --preset bench; run: bench_dataset
#include <vlcloc/dataset.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/simulator.hpp>
#include <vlcloc/video.hpp>

#include <support/scenes.hpp>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#ifdef VLCLOC_BENCH_SPNG
#include <spng.h>
#endif

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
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

LedMap bench_map() {
  LedMap map;
  const double f[] = {2000.0, 2400.0, 2900.0, 3500.0}, duty[] = {0.3, 0.45, 0.6, 0.75};
  for (int i = 0; i < 4; ++i)
    map.lamps.push_back(Lamp{"L" + std::to_string(i), Eigen::Vector3d(-0.6 + 1.2 * (i % 2), -0.3 + 0.6 * (i / 2), 3.0),
                             0.075, f[i], duty[i]});
  return map;
}

Camera bench_camera() {
  Camera cam = vlcloc::testing::test_camera();
  cam.exposure_s = 60e-6;
  return cam;
}

Image rendered_frame(int bit_depth, bool noise) {
  const Camera cam = bench_camera();
  const LedMap map = bench_map();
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

Image bgr_of(const Image& grey) {
  const cv::Mat g(grey.height, grey.width, grey.depth == PixelDepth::k8U ? CV_8UC1 : CV_16UC1,
                  const_cast<std::uint8_t*>(grey.bytes.data()));
  cv::Mat c;
  cv::cvtColor(g, c, cv::COLOR_GRAY2BGR);
  Image out(grey.width, grey.height, 3, grey.depth);
  std::memcpy(out.bytes.data(), c.data, out.bytes.size());
  return out;
}

// Args: bit depth, noise (0/1), channels (1 grey, 3 BGR: a phone's colour frame of the scene).
Image bench_frame(const benchmark::State& state) {
  const Image grey = rendered_frame(static_cast<int>(state.range(0)), state.range(1) != 0);
  return state.range(2) == 3 ? bgr_of(grey) : grey;
}

// OpenCV's imread into an Image: read_image's path before libspng (and its fallback).
void BM_ReadPngOpenCV(benchmark::State& state) {
  Scratch s;
  const std::string p = (s.dir / "frame.png").string();
  write_png(p, bench_frame(state));
  for (auto _ : state) {
    const cv::Mat m = cv::imread(p, cv::IMREAD_UNCHANGED);
    Image img(m.cols, m.rows, m.channels(), m.depth() == CV_8U ? PixelDepth::k8U : PixelDepth::k16U);
    std::memcpy(img.bytes.data(), m.data, img.bytes.size());
    benchmark::DoNotOptimize(img.bytes.data());
  }
  state.counters["file_kB"] = static_cast<double>(fs::file_size(p)) / 1024.0;
}

#ifdef VLCLOC_BENCH_SPNG
// libspng 0.7 (Debian libspng-dev), file read into memory, SPNG_FMT_PNG (as stored,
// 16-bit in host order), no RGB->BGR swap: a lower bound on what it would cost.
void BM_ReadPngSpng(benchmark::State& state) {
  Scratch s;
  const std::string p = (s.dir / "frame.png").string();
  write_png(p, bench_frame(state));
  std::vector<std::uint8_t> out;
  for (auto _ : state) {
    std::FILE* f = std::fopen(p.c_str(), "rb");
    std::vector<std::uint8_t> buf(fs::file_size(p));
    const std::size_t got = std::fread(buf.data(), 1, buf.size(), f);
    std::fclose(f);
    spng_ctx* ctx = spng_ctx_new(0);
    spng_set_png_buffer(ctx, buf.data(), got);
    std::size_t n = 0;
    spng_decoded_image_size(ctx, SPNG_FMT_PNG, &n);
    out.resize(n);
    if (spng_decode_image(ctx, out.data(), n, SPNG_FMT_PNG, 0) != 0) state.SkipWithError("spng_decode_image failed");
    spng_ctx_free(ctx);
    benchmark::DoNotOptimize(out.data());
  }
}
#endif

// read_image as stored (the fast reader when built with it) and grey (what replay reads).
void read_image_bench(benchmark::State& state, ImageReadMode mode, const char* ext) {
  Scratch s;
  const std::string p = (s.dir / (std::string("frame") + ext)).string();
  write_image(p, bench_frame(state), 95);
  for (auto _ : state) {
    const Image back = read_image(p, mode);
    benchmark::DoNotOptimize(back.bytes.data());
  }
  state.counters["file_kB"] = static_cast<double>(fs::file_size(p)) / 1024.0;
}
void BM_ReadImage(benchmark::State& state) { read_image_bench(state, ImageReadMode::kAsStored, ".png"); }
void BM_ReadImageGrey(benchmark::State& state) { read_image_bench(state, ImageReadMode::kGrey, ".png"); }
void BM_ReadJpegGrey(benchmark::State& state) { read_image_bench(state, ImageReadMode::kGrey, ".jpg"); }

// One frame of a 30-frame video read in order, grey (what replay does with a
// NAME#INDEX row); the reader is reopened when the video ends (not timed).
void video_bench(benchmark::State& state, VideoCodec codec) {
  Scratch s;
  const std::string p = (s.dir / (codec == VideoCodec::kFfv1 ? "v.mkv" : "v.mp4")).string();
  const Image frame = bench_frame(state);
  {
    VideoWriter w(p, codec, frame.width, frame.height, frame.channels == 3);
    for (int k = 0; k < 30; ++k) w.write(frame.view());
  }
  auto reader = std::make_unique<VideoReader>(p, /*grey=*/true);
  Image img;
  for (auto _ : state) {
    if (!reader->read(img)) {
      state.PauseTiming();
      reader = std::make_unique<VideoReader>(p, true);
      state.ResumeTiming();
      reader->read(img);
    }
    benchmark::DoNotOptimize(img.bytes.data());
  }
  state.counters["file_kB_per_frame"] = static_cast<double>(fs::file_size(p)) / 1024.0 / 30.0;
}
void BM_ReadVideoFfv1(benchmark::State& state) { video_bench(state, VideoCodec::kFfv1); }
void BM_ReadVideoH264(benchmark::State& state) { video_bench(state, VideoCodec::kH264); }

// Decoding ahead: 8 frames (files) read and decoded one after the other, against
// a reader thread that reads frame k+1 while the decoder works on frame k. On a
// free machine it overlaps reading with decoding; it does not make either cheaper.
void read_and_decode(benchmark::State& state, bool ahead) {
  Scratch s;
  const Image frame = bench_frame(state);
  std::vector<std::string> paths;
  for (int k = 0; k < 8; ++k) {
    paths.push_back((s.dir / ("f" + std::to_string(k) + ".png")).string());
    write_png(paths.back(), frame);
  }
  const StripeDecoder decoder(bench_camera(), bench_map());
  for (auto _ : state) {
    std::size_t lamps = 0;
    if (!ahead) {
      for (const auto& p : paths) lamps += decoder.decode(read_image(p, ImageReadMode::kGrey).view()).lamps.size();
    } else {
      std::future<Image> next = std::async(std::launch::async, [&] { return read_image(paths[0], ImageReadMode::kGrey); });
      for (std::size_t k = 0; k < paths.size(); ++k) {
        const Image img = next.get();
        if (k + 1 < paths.size())
          next = std::async(std::launch::async, [&, k] { return read_image(paths[k + 1], ImageReadMode::kGrey); });
        lamps += decoder.decode(img.view()).lamps.size();
      }
    }
    benchmark::DoNotOptimize(lamps);
  }
  state.counters["frames_per_s"] = benchmark::Counter(8.0 * state.iterations(), benchmark::Counter::kIsRate);
}
void BM_ReadThenDecode(benchmark::State& state) { read_and_decode(state, false); }
void BM_ReadAheadDecode(benchmark::State& state) { read_and_decode(state, true); }

void BM_WritePng(benchmark::State& state) {
  const Image img = rendered_frame(static_cast<int>(state.range(0)), state.range(1) != 0);  // grey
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

// Args: bit depth, noise (0/1), channels (1/3).
#define VLCLOC_READ_ARGS ->Args({8, 0, 1})->Args({8, 1, 1})->Args({16, 1, 1})->Args({8, 1, 3})->Unit(benchmark::kMillisecond)
BENCHMARK(BM_ReadPngOpenCV) VLCLOC_READ_ARGS;
#ifdef VLCLOC_BENCH_SPNG
BENCHMARK(BM_ReadPngSpng) VLCLOC_READ_ARGS;
#endif
BENCHMARK(BM_ReadImage) VLCLOC_READ_ARGS;
BENCHMARK(BM_ReadImageGrey) VLCLOC_READ_ARGS;
BENCHMARK(BM_ReadJpegGrey)->Args({8, 1, 1})->Args({8, 1, 3})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadVideoFfv1)->Args({8, 1, 1})->Args({8, 1, 3})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadVideoH264)->Args({8, 1, 1})->Args({8, 1, 3})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadThenDecode)->Args({8, 1, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadAheadDecode)->Args({8, 1, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_WritePng)->Args({8, 0})->Args({8, 1})->Args({16, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadDatasetIndex)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
