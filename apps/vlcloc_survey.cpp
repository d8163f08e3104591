// vlcloc_survey: measures the lamp map (leds.yaml) from a recorded walk, or checks
// a code plan before installation (docs/survey.md).
#include <vlcloc/survey.hpp>

#include "cli.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>

using namespace vlcloc;

namespace {

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: vlcloc_survey DATASET --out MAP.yaml [--report survey.json] [--plot survey.png] [options]\n"
               "       vlcloc_survey --check-codes --camera camera.yaml --leds leds.yaml [--min-radius-px R]\n\n"
               "Survey: measures each lamp's position and radius from the dataset's frames, starting from its\n"
               "leds.yaml as the prior map. With groundtruth.csv the poses are taken from it; without, the lamps\n"
               "with `surveyed: true` (the default) are anchors held in place and the others are fitted jointly\n"
               "with the camera poses, using imu.csv's angle sensor (needs >= 2 anchors).\n"
               "Writes MAP.yaml in the leds.yaml format (lamps never seen, or seen fully in too few frames, are\n"
               "left as they were) and, per lamp: frames seen, position and 1 sigma, shift from the prior, the\n"
               "code as measured against the map's.\n\n"
               "survey options:\n"
               "  --out FILE           the surveyed map (required)\n"
               "  --report FILE        JSON report\n"
               "  --plot FILE          PNG from above: prior, surveyed, 1 sigma, camera path\n"
               "  --ignore-groundtruth fit the poses even when groundtruth.csv is present\n"
               "  --min-frames N       frames a lamp must be seen fully in to be surveyed (default 3)\n"
               "  --prior-sigma-m S    1 sigma of the prior map's positions (default 0.10)\n"
               "  --gravity-sigma-deg S  the angle sensor's tilt error, 1 sigma per axis (default 0.3)\n"
               "  --yaw-sigma-deg S      its compass error, 1 sigma (default 3)\n"
               "  --threads N          decoding threads (default: all cores)\n"
               "  --quiet              no progress output\n\n"
               "code check (before installing the lamps):\n"
               "  --check-codes        render and decode each close pair of codes on this camera\n"
               "  --camera FILE        camera.yaml (its line_time_s and exposure_s)\n"
               "  --leds FILE          leds.yaml with the planned codes\n"
               "  --min-radius-px R    smallest lamp image radius, pixels (default 20)\n"
               "  --report FILE        JSON of the check\n\n"
               "  -h, --help           this text\n"
               "Exit status: 0 on success (code check: no pair confused), 1 for a broken dataset or too few\n"
               "anchors (the message names file and field) or a failed fit, 2 for bad arguments, 3 when the code\n"
               "check finds a confused pair.\n");
}

double number_arg(const std::string& v, const char* name, double lo, double hi) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (!end || *end || !(x >= lo) || !(x <= hi)) {
    std::fprintf(stderr, "vlcloc_survey: %s takes a number in [%g, %g]\n", name, lo, hi);
    std::exit(2);
  }
  return x;
}

bool write_text(const std::string& path, const std::string& s) {
  std::ofstream os(path);
  os << s;
  return static_cast<bool>(os);
}

}  // namespace

int main(int argc, char** argv) {
  std::string dataset_dir, out, report, plot, camera_path, leds_path;
  bool check = false, quiet = false;
  SurveyOptions opt;
  CodeCheckOptions cco;
  for (cli::ArgReader args("vlcloc_survey", argc, argv); args.next();) {
    const std::string& a = args.arg();
    if (a == "-h" || a == "--help") {
      usage(stdout);
      return 0;
    } else if (a == "--out") {
      out = args.value();
    } else if (a == "--report") {
      report = args.value();
    } else if (a == "--plot") {
      plot = args.value();
    } else if (a == "--ignore-groundtruth") {
      opt.ignore_groundtruth = true;
    } else if (a == "--min-frames") {
      opt.min_frames = static_cast<int>(number_arg(args.value(), "--min-frames", 1, 1e6));
    } else if (a == "--prior-sigma-m") {
      opt.prior_position_sigma_m = number_arg(args.value(), "--prior-sigma-m", 1e-4, 100.0);
    } else if (a == "--gravity-sigma-deg" || a == "--yaw-sigma-deg") {
      // The sensor's stated accuracy weights its priors on the poses (without ground
      // truth), as in vlcloc_replay.
      const double deg = number_arg(args.value(), a.c_str(), 1e-3, 90.0);
      (a == "--gravity-sigma-deg" ? opt.localizer.gravity_sigma_rad : opt.localizer.yaw_sigma_rad) = deg_to_rad(deg);
    } else if (a == "--threads") {
      opt.threads = static_cast<int>(number_arg(args.value(), "--threads", 0, 1024));
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--check-codes") {
      check = true;
    } else if (a == "--camera") {
      camera_path = args.value();
    } else if (a == "--leds") {
      leds_path = args.value();
    } else if (a == "--min-radius-px") {
      cco.min_radius_px = number_arg(args.value(), "--min-radius-px", 4.0, 5000.0);
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "vlcloc_survey: unknown option %s (see --help)\n", a.c_str());
      return 2;
    } else if (dataset_dir.empty()) {
      dataset_dir = a;
    } else {
      std::fprintf(stderr, "vlcloc_survey: one dataset folder only (see --help)\n");
      return 2;
    }
  }

  if (check) {
    if (camera_path.empty() || leds_path.empty() || !dataset_dir.empty()) {
      std::fprintf(stderr, "vlcloc_survey: --check-codes takes --camera FILE and --leds FILE (no dataset)\n");
      return 2;
    }
    try {
      const Camera cam = load_camera(camera_path);
      const LedMap map = load_led_map(leds_path);
      if (!quiet) std::fprintf(stderr, "rendering and decoding the close pairs of %zu codes...\n", map.lamps.size());
      const CodeCheckResult r = check_codes(cam, map, cco);
      std::fputs(code_check_text(r, map).c_str(), stdout);
      if (!report.empty() && !write_text(report, code_check_json(r, map))) {
        std::fprintf(stderr, "vlcloc_survey: cannot write %s\n", report.c_str());
        return 1;
      }
      return r.confused_pairs() ? 3 : 0;
    } catch (const DatasetError& e) {
      std::fprintf(stderr, "vlcloc_survey: %s\n", e.what());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "vlcloc_survey: %s\n", e.what());
      return 1;
    }
  }

  if (dataset_dir.empty() || out.empty()) {
    usage(stderr);
    return 2;
  }
  if (!survey_available()) {
    std::fprintf(stderr, "vlcloc_survey: built without Ceres: the survey's fits are not available\n");
    return 1;
  }
  const auto start = std::chrono::steady_clock::now();
  if (!quiet) {
    std::size_t last = 0;
    opt.progress = [last](std::size_t done, std::size_t total) mutable {
      if (done != total && done - last < std::max<std::size_t>(1, total / 10)) return;
      last = done;
      std::fprintf(stderr, "  decoded %zu/%zu frames\n", done, total);
    };
    opt.log = [start](const std::string& m) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "[%6.1f s] %s\n", s, m.c_str());
    };
  }
  try {
    const Dataset ds = read_dataset(dataset_dir);
    const SurveyResult r = survey_dataset(ds, opt);
    std::fputs(survey_summary_text(r).c_str(), stdout);
    if (!report.empty() && !write_text(report, survey_report_json(r, ds))) {
      std::fprintf(stderr, "vlcloc_survey: cannot write %s\n", report.c_str());
      return 1;
    }
    if (!plot.empty()) write_survey_plot(plot, r);
    if (!r.ok()) {
      std::fprintf(stderr, "vlcloc_survey: %s\n", r.why.c_str());
      return 1;
    }
    save_led_map(r.map, out);
    std::printf("wrote %s\n", out.c_str());
  } catch (const DatasetError& e) {
    std::fprintf(stderr, "vlcloc_survey: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vlcloc_survey: %s\n", e.what());
    return 1;
  }
  return 0;
}
