// vlcloc_replay: localizes every frame of a dataset folder and compares with the
// ground truth when present (shared/spec/dataset-format.md).
#include <vlcloc/replay.hpp>

#include "cli.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <unistd.h>

using namespace vlcloc;

namespace {

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: vlcloc_replay DATASET [options]\n"
               "Localizes every frame of a dataset folder (camera.yaml, leds.yaml, frames.csv,\n"
               "frames/, optional imu.csv and groundtruth.csv) and prints a summary.\n\n"
               "options:\n"
               "  --out FILE        TUM trajectory (timestamp_s x y z qx qy qz qw, w last)\n"
               "  --csv FILE        per-frame table (lamps, method, residual, sigma, reason)\n"
               "  --report FILE     JSON summary (coverage, error statistics, timing)\n"
               "  --plot FILE       PNG with the position error over time and the top view\n"
               "  --overlay DIR     one PNG per frame with the decoded lamps drawn\n"
               "  --solver NAME     patent | exact | refined (default: refined)\n"
               "  --threads N       worker threads (default: all cores)\n"
               "  --gravity-sigma-deg S  the angle sensor's tilt error, 1 sigma per axis (default 0.3)\n"
               "  --yaw-sigma-deg S      its compass error, 1 sigma (default 3)\n"
               "  --per-line-motion      the time model: each lamp seen from the pose at its lines'\n"
               "                    time (docs/localizer.md; the default)\n"
               "  --frame-as-one-pose    every lamp seen at the frame's timestamp\n"
               "  --block N         frames one worker replays with one track (default 60; 0: all,\n"
               "                    on one thread)\n"
               "  --warm-up N       warm each block's track on the previous block's last N frames\n"
               "                    (default 4; 0: each block starts a new track)\n"
               "  --no-yaw-offset   do not carry the compass's yaw offset along the track\n"
               "  --no-tilt-offset  do not carry the angle sensor's tilt offset along the track\n"
               "  --quiet           no progress bar\n"
               "  -h, --help        this text\n"
               "Exit status: 0 on success, 1 for a broken dataset (the message names file, line, field),\n"
               "2 for bad arguments. Frames that cannot be read or localized are reported and skipped.\n");
}

struct Progress {
  bool enabled = true;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  std::size_t last_drawn = 0;
  void operator()(std::size_t done, std::size_t total) {
    if (!enabled || total == 0) return;
    const bool tty = isatty(STDERR_FILENO);
    const std::size_t step = std::max<std::size_t>(1, total / (tty ? 200 : 10));
    if (done != total && done - last_drawn < step) return;
    last_drawn = done;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const int width = 30, filled = static_cast<int>(width * done / total);
    std::fprintf(stderr, "%s[%.*s%*s] %zu/%zu frames, %.1f frames/s%s", tty ? "\r" : "", filled,
                 "##############################", width - filled, "", done, total, s > 0 ? done / s : 0.0,
                 tty && done != total ? "" : "\n");
    std::fflush(stderr);
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string dataset_dir, out, csv, report, plot, overlay;
  ReplayOptions opt;
  opt.localizer.solver = SolverChoice::kRefined;
  bool quiet = false;
  for (cli::ArgReader args("vlcloc_replay", argc, argv); args.next();) {
    const std::string& a = args.arg();
    if (a == "-h" || a == "--help") {
      usage(stdout);
      return 0;
    } else if (a == "--out") {
      out = args.value();
    } else if (a == "--csv") {
      csv = args.value();
    } else if (a == "--report") {
      report = args.value();
    } else if (a == "--plot") {
      plot = args.value();
    } else if (a == "--overlay") {
      overlay = args.value();
    } else if (a == "--solver") {
      const auto s = parse_solver_choice(args.value());
      if (!s) {
        std::fprintf(stderr, "vlcloc_replay: --solver takes patent, exact or refined\n");
        return 2;
      }
      opt.localizer.solver = *s;
    } else if (a == "--threads") {
      const std::string v = args.value();
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (!end || *end || n < 0 || n > 1024) {
        std::fprintf(stderr, "vlcloc_replay: --threads takes a whole number from 0 to 1024\n");
        return 2;
      }
      opt.threads = static_cast<int>(n);
    } else if (a == "--warm-up" || a == "--block") {
      const std::string v = args.value();
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (!end || *end || n < 0 || n > 1000000) {
        std::fprintf(stderr, "vlcloc_replay: %s takes a whole number of frames from 0 to 1000000\n", a.c_str());
        return 2;
      }
      (a == "--block" ? opt.block_frames : opt.warm_up_frames) = static_cast<int>(n);
    } else if (a == "--no-yaw-offset") {
      opt.localizer.carry_yaw_offset = false;
    } else if (a == "--no-tilt-offset") {
      opt.localizer.carry_tilt_offset = false;
    } else if (a == "--gravity-sigma-deg" || a == "--yaw-sigma-deg") {
      // The sensor's stated accuracy weights its priors in the refinement and
      // bounds how far a refined attitude may move from it.
      const std::string v = args.value();
      char* end = nullptr;
      const double deg = std::strtod(v.c_str(), &end);
      if (!end || *end || !(deg > 0.0) || !(deg <= 90.0)) {
        std::fprintf(stderr, "vlcloc_replay: %s takes degrees in (0, 90]\n", a.c_str());
        return 2;
      }
      (a == "--gravity-sigma-deg" ? opt.localizer.gravity_sigma_rad : opt.localizer.yaw_sigma_rad) = deg_to_rad(deg);
    } else if (a == "--frame-as-one-pose") {
      opt.localizer.per_line_motion = false;
    } else if (a == "--per-line-motion") {
      opt.localizer.per_line_motion = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "vlcloc_replay: unknown option %s (see --help)\n", a.c_str());
      return 2;
    } else if (dataset_dir.empty()) {
      dataset_dir = a;
    } else {
      std::fprintf(stderr, "vlcloc_replay: one dataset folder only (see --help)\n");
      return 2;
    }
  }
  if (dataset_dir.empty()) {
    usage(stderr);
    return 2;
  }

  Dataset ds;
  try {
    ds = read_dataset(dataset_dir);
  } catch (const DatasetError& e) {
    std::fprintf(stderr, "vlcloc_replay: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vlcloc_replay: %s: %s\n", dataset_dir.c_str(), e.what());
    return 1;
  }
  std::printf("dataset %s: %zu frames, %zu lamps, camera %dx%d (%s), %s, %s\n", dataset_dir.c_str(), ds.frames.size(),
              ds.leds.lamps.size(), ds.camera.width, ds.camera.height, std::string(to_string(ds.camera_format)).c_str(),
              ds.has_imu() ? "imu.csv" : "no imu.csv", ds.has_groundtruth() ? "groundtruth.csv" : "no groundtruth.csv");
  opt.keep_decodes = !overlay.empty();
  Progress progress;
  progress.enabled = !quiet;
  opt.progress = [&progress](std::size_t d, std::size_t t) { progress(d, t); };

  ReplayResult result;
  try {
    result = replay_dataset(ds, opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vlcloc_replay: %s\n", e.what());
    return 1;
  }
  // Per-frame problems (unreadable image, no attitude, no lamp in view, unknown
  // lamps, ...): the first few on stderr, all of them in the --csv table.
  constexpr std::size_t kMaxWarnings = 20;
  std::size_t warnings = 0;
  const auto warn = [&warnings](const FrameOutcome& f, const std::string& what) {
    if (warnings++ < kMaxWarnings)
      std::fprintf(stderr, "warning: frame %zu (%s): %s\n", f.index, f.filename.c_str(), what.c_str());
  };
  for (const auto& f : result.frames) {
    if (!f.warning.empty()) warn(f, f.warning);
    if (f.image_read && !f.result.ok())
      warn(f, "not localized (" + std::string(to_string(f.result.reason)) + "): " + f.result.why);
  }
  if (warnings > kMaxWarnings)
    std::fprintf(stderr, "warning: %zu more frame warnings not shown%s\n", warnings - kMaxWarnings,
                 csv.empty() ? " (--csv FILE lists every frame)" : " (see the --csv table)");
  std::printf("%s", summary_text(result.summary).c_str());
  try {
    if (!out.empty()) write_tum_trajectory(out, result), std::printf("trajectory: %s\n", out.c_str());
    if (!csv.empty()) write_frame_table_csv(csv, result), std::printf("per-frame table: %s\n", csv.c_str());
    if (!report.empty()) write_report_json(report, result, ds), std::printf("report: %s\n", report.c_str());
    if (!plot.empty()) write_error_plot(plot, result, ds), std::printf("plot: %s\n", plot.c_str());
    if (!overlay.empty()) {
      std::filesystem::create_directories(overlay);
      for (const auto& f : result.frames) {
        if (!f.image_read) continue;
        const Image img = read_image(ds.frame_path(f.index));
        const Image drawn = draw_decode_overlay(img.view(), f.result.decode);
        const std::string name = std::filesystem::path(f.filename).stem().string() + "_overlay.png";
        write_png((std::filesystem::path(overlay) / name).string(), drawn);
      }
      std::printf("overlays: %s\n", overlay.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vlcloc_replay: %s\n", e.what());
    return 1;
  }
  return 0;
}
