// vlcloc_simulate: writes a dataset folder (dataset-format.md) of rendered
// rolling-shutter frames, from a built-in preset or a scene YAML file.
#include <vlcloc/dataset.hpp>
#include <vlcloc/simulator.hpp>

#include "cli.hpp"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <optional>
#include <string>
#include <unistd.h>

using namespace vlcloc;

namespace {

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: vlcloc_simulate --preset NAME --out DIR [--seed N] [--frames N] [--video [mkv|mp4]] [--crf N]\n"
               "       vlcloc_simulate SCENE.yaml --out DIR [--seed N] [--frames N] [--video [mkv|mp4]] [--crf N]\n"
               "       vlcloc_simulate --list-presets\n"
               "\n"
               "Renders rolling-shutter frames of PWM-modulated ceiling lamps and writes a\n"
               "dataset folder: camera.yaml, leds.yaml, frames.csv + frames/*.png (.jpg), imu.csv\n"
               "(attitude with gravity/compass errors), groundtruth.csv, and truth.csv (the\n"
               "exact ellipse, centre image and stripe period of every visible lamp per frame).\n"
               "The same scene and seed give the same bytes. Scene format: docs/simulator.md.\n"
               "\n"
               "  --preset NAME     a built-in scene (--list-presets)\n"
               "  --out DIR         output folder (created; existing index files are replaced)\n"
               "  --seed N          random seed (default 1)\n"
               "  --frames N        number of frames (default: the scene's)\n"
               "  --list-presets    print the preset names, one per line\n"
               "  --quiet           no progress bar\n"
               "  --video [mkv|mp4] write the frames as one video frames/video.mkv (FFV1, lossless;\n"
               "                    the default) or frames/video.mp4 (H.264, lossy) instead of PNGs;\n"
               "                    frames.csv then names video.mkv#0, #1, ...\n"
               "  --crf N           x264's constant rate factor for --video mp4, 0-51 (default %d)\n"
               "\n"
               "Presets:\n",
               kDefaultH264Crf);
  for (const auto& n : simulation_preset_names())
    std::fprintf(out, "  %-24s %s\n", n.c_str(), simulation_preset_description(n).c_str());
  std::fprintf(out,
               "\nThe real-optics-* presets render what real photos of lamps show beyond a uniform\n"
               "disk: wide dark bands, glare halos the stripes cross, reflector rings and uneven\n"
               "emitters, colour JPEG with vignetting (docs/simulator.md, \"Real optics\").\n");
}

bool parse_u64(const std::string& text, std::uint64_t& v) {
  const char* s = text.c_str();
  char* end = nullptr;
  errno = 0;
  const unsigned long long x = std::strtoull(s, &end, 10);
  if (errno || end == s || *end || s[0] == '-') return false;
  v = x;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string preset, scene_file, out;
  std::uint64_t seed = 1, frames = 0;
  bool quiet = false;
  std::optional<VideoCodec> video;
  int crf = kDefaultH264Crf;
  for (cli::ArgReader args("vlcloc_simulate", argc, argv); args.next();) {
    const std::string& a = args.arg();
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--list-presets") {
      for (const auto& n : simulation_preset_names()) std::printf("%s\n", n.c_str());
      return 0;
    } else if (a == "--preset") {
      preset = args.value();
    } else if (a == "--out") {
      out = args.value();
    } else if (a == "--seed") {
      if (!parse_u64(args.value(), seed)) {
        std::fprintf(stderr, "vlcloc_simulate: --seed must be a non-negative integer\n");
        return 2;
      }
    } else if (a == "--frames") {
      if (!parse_u64(args.value(), frames) || frames == 0 || frames > 1000000) {
        std::fprintf(stderr, "vlcloc_simulate: --frames must be an integer in [1, 1000000]\n");
        return 2;
      }
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--video") {
      video = VideoCodec::kFfv1;
      const char* codec = args.peek();
      if (codec && (std::strcmp(codec, "mkv") == 0 || std::strcmp(codec, "mp4") == 0)) {
        video = std::strcmp(codec, "mp4") == 0 ? VideoCodec::kH264 : VideoCodec::kFfv1;
        args.skip();
      }
    } else if (a == "--crf") {
      crf = args.int_value(0, 51);
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "vlcloc_simulate: unknown option %s\n", a.c_str());
      usage(stderr);
      return 2;
    } else if (scene_file.empty()) {
      scene_file = a;
    } else {
      std::fprintf(stderr, "vlcloc_simulate: more than one scene file given\n");
      return 2;
    }
  }
  if (preset.empty() == scene_file.empty() || out.empty()) {
    std::fprintf(stderr, "vlcloc_simulate: give exactly one of --preset NAME or SCENE.yaml, and --out DIR\n");
    usage(stderr);
    return 2;
  }
  try {
    const SimulationScene scene = preset.empty() ? load_simulation_scene(scene_file) : simulation_preset(preset);
    const bool tty = isatty(fileno(stderr));
    const auto t0 = std::chrono::steady_clock::now();
    int last_decile = -1;
    // On a terminal a bar redrawn with \r; in a log one line per 10%.
    const auto progress = [&](int done, int total) {
      if (quiet) return;
      if (tty) {
        const int width = 30, filled = done * width / total;
        std::fprintf(stderr, "\r[%.*s%.*s] %d/%d frames", filled, "##############################",
                     width - filled, "                              ", done, total);
        if (done == total) std::fprintf(stderr, "\n");
      } else if (done * 10 / total != last_decile) {
        last_decile = done * 10 / total;
        std::fprintf(stderr, "vlcloc_simulate: %d/%d frames\n", done, total);
      }
    };
    const SimulationSummary s = simulate_dataset(scene, out, seed, static_cast<int>(frames), progress);
    if (video) {
      FrameEncoding enc;
      enc.kind = FrameEncoding::Kind::kVideo;
      enc.codec = *video;
      enc.fps = scene.frame_rate_hz;
      enc.h264_crf = crf;
      if (!quiet) std::fprintf(stderr, "vlcloc_simulate: encoding the frames as one video\n");
      convert_dataset(out, out, enc);
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr,
                 "vlcloc_simulate: %s: %d frames, %d imu samples, %.2f lamps visible per frame, "
                 "%d frames without a lamp, %.1f s -> %s\n",
                 scene.name.c_str(), s.frames, s.imu_samples, s.mean_lamps_visible, s.frames_without_lamp, secs,
                 out.c_str());
    if (scene.motion_during_readout)
      std::fprintf(stderr,
                   "vlcloc_simulate: each line rendered from its own pose; motion within one line's exposure "
                   "(not rendered): median %.3f px, max %.3f px per frame\n",
                   s.median_motion_blur_px, s.max_motion_blur_px);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vlcloc_simulate: %s\n", e.what());
    return 1;
  }
  return 0;
}
