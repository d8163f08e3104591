// Load test (docs/robustness.md): replays one dataset several times on all
// threads in one process and prints, per run, a hash of every frame's outcome
// (TUM trajectory bytes plus reason, method, lamps, residual, pose and covariance
// at full precision; timings left out) and the process's resident memory after
// the run. Identical hashes = identical outputs run to run; flat RSS = no growth.
//   load_replay DATASET [runs = 4] [threads = 0 (all cores)]
#include <vlcloc/dataset.hpp>
#include <vlcloc/replay.hpp>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>
#include <string>

using namespace vlcloc;

namespace {

// FNV-1a, 64 bit.
std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 1469598103934665603ull) {
  for (const unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string outcome_text(const FrameOutcome& f) {
  const auto& r = f.result;
  std::string s;
  char b[64];
  const auto num = [&](double v) {
    std::snprintf(b, sizeof b, "%.17g,", v);
    s += b;
  };
  s += std::to_string(f.index) + "," + std::string(to_string(r.reason)) + "," + std::string(to_string(r.method)) + "," +
       (r.refined ? "1," : "0,") + std::to_string(r.lamps_detected) + "," + std::to_string(r.lamps_matched) + ",";
  for (const auto& id : r.lamp_ids) s += id + ";";
  num(r.residual_px);
  num(r.position_sigma_m);
  for (int i = 0; i < 9; ++i) num(r.map_from_cam.R(i));
  for (int i = 0; i < 3; ++i) num(r.map_from_cam.t(i));
  for (int i = 0; i < 36; ++i) num(r.covariance(i));
  s += r.why + "|" + f.warning + "\n";
  return s;
}

long status_kb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::string k = std::string(key) + ":";
  while (std::getline(in, line))
    if (line.compare(0, k.size(), k) == 0) return std::strtol(line.c_str() + k.size(), nullptr, 10);
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: load_replay DATASET [runs] [threads]\n");
    return 2;
  }
  const int runs = argc > 2 ? std::atoi(argv[2]) : 4;
  ReplayOptions opt;
  opt.threads = argc > 3 ? std::atoi(argv[3]) : 0;
  const Dataset ds = read_dataset(argv[1]);
  const auto tum = std::filesystem::temp_directory_path() / ("load_replay_" + std::to_string(::getpid()) + ".tum");
  std::printf("dataset %s: %zu frames, %dx%d, solver %s\n", argv[1], ds.frames.size(), ds.camera.width,
              ds.camera.height, std::string(to_string(opt.localizer.solver)).c_str());
  std::printf("| run | threads | wall s | frames/s | localized | outcome hash | TUM hash | RSS after (MiB) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  std::uint64_t first = 0, first_tum = 0;
  bool identical = true;
  for (int k = 0; k < runs; ++k) {
    std::uint64_t h = 1469598103934665603ull, ht = 0;
    ReplaySummary s;
    {
      const ReplayResult r = replay_dataset(ds, opt);
      s = r.summary;
      for (const auto& f : r.frames) h = fnv1a(outcome_text(f), h);
      write_tum_trajectory(tum.string(), r);
      std::ifstream in(tum, std::ios::binary);
      ht = fnv1a(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()));
    }
    if (k == 0) {
      first = h;
      first_tum = ht;
    }
    identical = identical && h == first && ht == first_tum;
    std::printf("| %d | %d | %.1f | %.1f | %zu/%zu | %016llx | %016llx | %.1f |\n", k + 1, s.threads, s.wall_s,
                s.frames_per_s, s.localized, s.frames, static_cast<unsigned long long>(h),
                static_cast<unsigned long long>(ht), status_kb("VmRSS") / 1024.0);
  }
  std::filesystem::remove(tum);
  std::printf("peak RSS (VmHWM): %.1f MiB; outputs %s run to run\n", status_kb("VmHWM") / 1024.0,
              identical ? "identical" : "DIFFER");
  return identical ? 0 : 1;
}
