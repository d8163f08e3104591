// vlcloc_convert: a dataset folder with its frames re-encoded (PNG/JPEG/TIFF
// stills or one FFV1/H.264 video), the rest of the index carried over.
#include <vlcloc/dataset.hpp>

#include "cli.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

using namespace vlcloc;

namespace {

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: vlcloc_convert DATASET --out DIR --to FORMAT [--jpeg-quality Q] [--crf N]\n"
               "Writes DATASET's frames in another encoding into DIR (may be DATASET itself)\n"
               "and copies camera.yaml, leds.yaml, imu.csv, groundtruth.csv, truth.csv.\n\n"
               "  --to png|jpeg|tiff  stills, named like the originals\n"
               "  --to mkv            one video frames/video.mkv, FFV1 (lossless)\n"
               "  --to mp4            one video frames/video.mp4, H.264 (lossy: x264, preset medium)\n"
               "  --jpeg-quality Q    1-100 (default 95)\n"
               "  --crf N             x264's constant rate factor for mp4, 0-51, lower keeps more\n"
               "                      (default %d; x264's own 23 moves the lamps' rims: docs/dataset.md)\n"
               "  --quiet             no progress\n"
               "Exit status: 0 on success, 1 for a dataset or encoding error, 2 for bad arguments.\n",
               kDefaultH264Crf);
}

}  // namespace

int main(int argc, char** argv) {
  std::string in, out, to;
  int quality = 95, crf = kDefaultH264Crf;
  bool quiet = false;
  for (cli::ArgReader args("vlcloc_convert", argc, argv); args.next();) {
    const std::string& a = args.arg();
    if (a == "-h" || a == "--help") {
      usage(stdout);
      return 0;
    } else if (a == "--out") {
      out = args.value();
    } else if (a == "--to") {
      to = args.value();
    } else if (a == "--jpeg-quality") {
      quality = args.int_value(1, 100);
    } else if (a == "--crf") {
      crf = args.int_value(0, 51);
    } else if (a == "--quiet") {
      quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "vlcloc_convert: unknown option %s (see --help)\n", a.c_str());
      return 2;
    } else if (in.empty()) {
      in = a;
    } else {
      std::fprintf(stderr, "vlcloc_convert: more than one dataset given\n");
      return 2;
    }
  }
  FrameEncoding enc;
  enc.jpeg_quality = quality;
  enc.h264_crf = crf;
  if (to == "png" || to == "jpeg" || to == "tiff") {
    enc.still_extension = to == "png" ? ".png" : to == "jpeg" ? ".jpg" : ".tiff";
  } else if (to == "mkv" || to == "mp4") {
    enc.kind = FrameEncoding::Kind::kVideo;
    enc.codec = to == "mkv" ? VideoCodec::kFfv1 : VideoCodec::kH264;
  } else {
    std::fprintf(stderr, "vlcloc_convert: --to takes png, jpeg, tiff, mkv or mp4\n");
    usage(stderr);
    return 2;
  }
  if (in.empty() || out.empty()) {
    std::fprintf(stderr, "vlcloc_convert: give DATASET and --out DIR\n");
    usage(stderr);
    return 2;
  }
  try {
    int last_decile = -1;
    convert_dataset(in, out, enc, [&](std::size_t done, std::size_t total) {
      if (quiet) return;
      const int d = static_cast<int>(done * 10 / total);
      if (d != last_decile) {
        last_decile = d;
        std::fprintf(stderr, "vlcloc_convert: %zu/%zu frames\n", done, total);
      }
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vlcloc_convert: %s\n", e.what());
    return 1;
  }
  return 0;
}
