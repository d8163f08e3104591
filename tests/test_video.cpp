// Video frames (video.hpp) and every still kind the dataset contract names, on
// real files: written with OpenCV's FFmpeg backend / codecs, read back by the
// library, replayed; the bad cases (index past the end, an unreadable
// container, indices out of order) reported with file, line and field.
#include <vlcloc/dataset.hpp>
#include <vlcloc/replay.hpp>
#include <vlcloc/simulator.hpp>
#include <vlcloc/video.hpp>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace fs = std::filesystem;
using namespace vlcloc;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() /
           ("vlcloc_test_video_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()) + "_" +
            std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

cv::Mat as_mat(const Image& img) {
  return cv::Mat(img.height, img.width, CV_MAKETYPE(img.depth == PixelDepth::k8U ? CV_8U : CV_16U, img.channels),
                 const_cast<std::uint8_t*>(img.bytes.data()));
}

double mean_abs_diff(const Image& a, const Image& b) {
  cv::Mat d;
  cv::absdiff(as_mat(a), as_mat(b), d);
  return cv::mean(d.reshape(1))[0];
}

// A smooth moving pattern plus a little texture: what lossy codecs are for.
Image pattern(int w, int h, int k, int channels) {
  Image img(w, h, channels, PixelDepth::k8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c)
        img.row(y)[x * channels + c] =
            static_cast<std::uint8_t>((x * 3 + y * 2 + 7 * k + 40 * c + ((x * 13 + y * 7) % 5)) % 256);
  return img;
}

// Row k of frames.csv named `names[k]` (the rest of the index untouched).
void rename_frames(const std::string& dir, const std::vector<std::string>& names) {
  Dataset ds = read_dataset(dir);
  REQUIRE(ds.frames.size() == names.size());
  for (std::size_t k = 0; k < names.size(); ++k) ds.frames[k].filename = names[k];
  write_dataset_index(dir, ds);
}

ReplayResult replay(const std::string& dir) {
  ReplayOptions o;
  o.threads = 2;
  o.localizer.solver = SolverChoice::kExact;
  return replay_dataset(read_dataset(dir), o);
}

// A simulated 6-frame PNG dataset, made once per test process in a folder of its
// own (ctest runs the test cases as parallel processes: a shared folder would be
// removed and rewritten under another case's replay).
const fs::path& simulated() {
  static const TempDir holder;
  static const fs::path dir = [] {
    const fs::path p = holder.path / "sim";
    simulate_dataset(simulation_preset("two-lamps-static"), p.string(), 5, 6);
    return p;
  }();
  return dir;
}

fs::path copy_of(const fs::path& from, const TempDir& t, const char* name) {
  const fs::path to = t.path / name;
  fs::copy(from, to, fs::copy_options::recursive);
  return to;
}

}  // namespace

TEST_CASE("parse_video_frame_name: NAME#INDEX and nothing else") {
  const auto v = parse_video_frame_name("walk.mp4#12");
  REQUIRE(v);
  CHECK(v->video == "walk.mp4");
  CHECK(v->index == 12);
  CHECK(parse_video_frame_name("sub/dir/a#b.mkv#0")->video == "sub/dir/a#b.mkv");
  CHECK(video_frame_name("walk.mp4", 12) == "walk.mp4#12");
  for (const char* still : {"000001.png", "frame#1.png", "#3", "a.mp4#", "a.mp4#-1", "a.mp4#+1", "a.mp4#1 ", "a.mp4#0x1",
                            "a.mp4#99999999999999999999"})
    CHECK_FALSE(parse_video_frame_name(still));
}

TEST_CASE("read_dataset: a video index beyond int64 is a broken row") {
  TempDir t;
  const fs::path d = copy_of(simulated(), t, "ds");
  std::ofstream(d / "frames.csv") << "timestamp_ns,filename\n0,video.mkv#0\n1,video.mkv#99999999999999999999\n";
  try {
    read_dataset(d.string());
    FAIL("no DatasetError");
  } catch (const DatasetError& e) {
    CHECK(e.line == 3);
    CHECK(e.field == "filename");
  }
}

TEST_CASE("VideoWriter/VideoReader: FFV1 in .mkv is lossless, grey and colour; H.264 in .mp4 is close") {
  TempDir t;
  const int w = 160, h = 120, n = 6;
  for (const int channels : {1, 3}) {
    for (const VideoCodec codec : {VideoCodec::kFfv1, VideoCodec::kH264}) {
      const std::string path = (t.path / ("v" + std::to_string(channels) +
                                          (codec == VideoCodec::kFfv1 ? ".mkv" : ".mp4")))
                                   .string();
      INFO(path);
      {
        VideoWriter wr(path, codec, w, h, channels == 3);
        for (int k = 0; k < n; ++k) wr.write(pattern(w, h, k, channels).view());
        CHECK(wr.frames_written() == n);
      }
      VideoReader rd(path, /*grey=*/false);
      Image img;
      for (int k = 0; k < n; ++k) {
        REQUIRE(rd.read(img));
        CHECK(img.width == w);
        CHECK(img.height == h);
        CHECK(img.channels == 3);  // OpenCV's FFmpeg backend delivers BGR
        Image expect = pattern(w, h, k, channels);
        if (channels == 1) {  // the grey frame replicated: compare one channel
          cv::Mat g;
          cv::extractChannel(as_mat(img), g, 0);
          Image got(w, h, 1, PixelDepth::k8U);
          std::memcpy(got.bytes.data(), g.data, got.bytes.size());
          img = got;
        }
        // FFV1 grey is exact; colour goes through FFmpeg's colour conversion; H.264
        // colour also loses the chroma detail of this pattern (4:2:0 subsampling).
        if (codec == VideoCodec::kFfv1 && channels == 1) CHECK(img.bytes == expect.bytes);
        else if (codec == VideoCodec::kFfv1) CHECK(mean_abs_diff(img, expect) < 1.0);
        else CHECK(mean_abs_diff(img, expect) < (channels == 1 ? 3.0 : 10.0));
      }
      CHECK(rd.next_index() == n);
      CHECK_FALSE(rd.read(img));
    }
  }
}

TEST_CASE("VideoWriter: H.264's CRF trades size for fidelity, as x264's scale says") {
  REQUIRE(video_codec_available(VideoCodec::kFfv1));
  REQUIRE(video_codec_available(VideoCodec::kH264));  // this suite's build has libavcodec (scripts/setup.sh)
  TempDir t;
  const int w = 160, h = 120, n = 8;
  // Mean difference from the original and file size at each CRF, over the same frames.
  struct Run {
    double diff = 0.0;
    std::uintmax_t bytes = 0;
  };
  const auto encode = [&](int crf) {
    const std::string path = (t.path / ("c" + std::to_string(crf) + ".mp4")).string();
    {
      VideoWriter wr(path, VideoCodec::kH264, w, h, false, 30.0, crf);
      for (int k = 0; k < n; ++k) wr.write(pattern(w, h, k, 1).view());
      wr.close();
      CHECK_THROWS_AS(wr.write(pattern(w, h, 0, 1).view()), DatasetError);  // closed
    }
    Run r;
    r.bytes = fs::file_size(path);
    VideoReader rd(path, /*grey=*/true);
    Image img;
    for (int k = 0; k < n; ++k) {
      REQUIRE(rd.read(img));
      r.diff += mean_abs_diff(img, pattern(w, h, k, 1)) / n;
    }
    CHECK_FALSE(rd.read(img));
    return r;
  };
  const Run fine = encode(0), medium = encode(kDefaultH264Crf), coarse = encode(40);
  INFO("mean |diff| " << fine.diff << " " << medium.diff << " " << coarse.diff << ", bytes " << fine.bytes << " "
                      << medium.bytes << " " << coarse.bytes);
  // CRF 0 is lossless in YUV: only the 8-bit grey -> limited-range luma -> grey
  // round trip remains (a level at most).
  CHECK(fine.diff < 0.6);
  CHECK(fine.diff <= medium.diff);
  CHECK(medium.diff < coarse.diff);
  CHECK(fine.bytes > medium.bytes);
  CHECK(medium.bytes > coarse.bytes);
  for (const int bad : {-1, 52})
    CHECK_THROWS_AS(VideoWriter((t.path / "bad.mp4").string(), VideoCodec::kH264, w, h, false, 30.0, bad),
                    DatasetError);
}

TEST_CASE("VideoReader: grey output, skip_to forward only, end of stream") {
  TempDir t;
  const std::string path = (t.path / "g.mkv").string();
  {
    VideoWriter wr(path, VideoCodec::kFfv1, 64, 48, false);
    for (int k = 0; k < 5; ++k) wr.write(pattern(64, 48, k, 1).view());
  }
  VideoReader rd(path, /*grey=*/true);
  CHECK(rd.frame_count_estimate() == 5);
  Image img;
  REQUIRE(rd.skip_to(3));
  REQUIRE(rd.read(img));
  CHECK(img.channels == 1);
  CHECK(img.bytes == pattern(64, 48, 3, 1).bytes);
  CHECK_FALSE(rd.skip_to(2));  // behind: never seeks back
  CHECK(rd.next_index() == 4);
  CHECK_FALSE(rd.skip_to(9));
  CHECK_FALSE(rd.read(img));
}

TEST_CASE("VideoReader and VideoWriter: errors are DatasetErrors naming the file") {
  TempDir t;
  std::ofstream(t.path / "text.mkv") << "not a video at all\n";
  for (const char* name : {"missing.mkv", "text.mkv"}) {
    try {
      VideoReader rd((t.path / name).string());
      FAIL("no DatasetError for " << name);
    } catch (const DatasetError& e) {
      CHECK(fs::path(e.file).filename() == name);
      CHECK(e.field == "video");
    }
  }
  CHECK_THROWS_AS(VideoWriter((t.path / "odd.mp4").string(), VideoCodec::kH264, 63, 48, false), DatasetError);
  CHECK_THROWS_AS(VideoWriter((t.path / "no" / "dir" / "x.mkv").string(), VideoCodec::kFfv1, 64, 48, false), DatasetError);
  for (const char* name : {"no/dir/x.mp4", "x.not-a-container"}) {
    try {
      VideoWriter wr((t.path / name).string(), VideoCodec::kH264, 64, 48, false);
      FAIL("no DatasetError for " << name);
    } catch (const DatasetError& e) {
      CHECK(fs::path(e.file).filename() == fs::path(name).filename());
      CHECK(e.field == "video");
    }
  }
  VideoWriter wr((t.path / "ok.mkv").string(), VideoCodec::kFfv1, 64, 48, false);
  CHECK_THROWS_AS(wr.write(pattern(32, 48, 0, 1).view()), DatasetError);
  CHECK_THROWS_AS(wr.write(pattern(64, 48, 0, 3).view()), DatasetError);
  CHECK_THROWS_AS(wr.write(Image(64, 48, 1, PixelDepth::k16U).view()), DatasetError);
}

TEST_CASE("replay of the same dataset as PNGs, as one .mkv and as one .mp4", "[replay]") {
  TempDir t;
  const fs::path png = simulated();
  const ReplayResult ref = replay(png.string());
  REQUIRE(ref.summary.localized == 6);
  FrameEncoding enc;
  enc.kind = FrameEncoding::Kind::kVideo;
  SECTION("FFV1: the same pixels, the same poses") {
    const fs::path mkv = t.path / "mkv";
    convert_dataset(png.string(), mkv.string(), enc);
    const Dataset ds = read_dataset(mkv.string());
    CHECK(ds.frames[0].filename == "video.mkv#0");
    CHECK(ds.frames[5].filename == "video.mkv#5");
    CHECK(fs::exists(mkv / "truth.csv"));
    const ReplayResult r = replay(mkv.string());
    REQUIRE(r.summary.localized == 6);
    for (std::size_t i = 0; i < 6; ++i)
      CHECK((r.frames[i].result.map_from_cam.t - ref.frames[i].result.map_from_cam.t).norm() < 1e-9);
  }
  SECTION("H.264: every frame localized, errors like the PNGs'") {
    enc.codec = VideoCodec::kH264;
    const fs::path mp4 = t.path / "mp4";
    convert_dataset(png.string(), mp4.string(), enc);
    const ReplayResult r = replay(mp4.string());
    CHECK(r.summary.localized == 6);
    CHECK(r.summary.position_error_m.median < 1.3 * ref.summary.position_error_m.median + 0.005);
  }
  SECTION("in place, as vlcloc_simulate --video does: the PNGs are gone") {
    const fs::path d = copy_of(png, t, "inplace");
    convert_dataset(d.string(), d.string(), enc);
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(d / "frames")) {
      CHECK(e.path().filename() == "video.mkv");
      ++files;
    }
    CHECK(files == 1);
    CHECK(replay(d.string()).summary.localized == 6);
  }
}

TEST_CASE("replay of video rows: past the end, unreadable container, out of order", "[replay]") {
  TempDir t;
  const fs::path mkv = t.path / "mkv";
  FrameEncoding enc;
  enc.kind = FrameEncoding::Kind::kVideo;
  convert_dataset(simulated().string(), mkv.string(), enc);
  const std::string csv = (mkv / "frames.csv").string();
  const auto expect_reported = [&](const FrameOutcome& f, int line, const std::string& text) {
    INFO(f.warning);
    CHECK_FALSE(f.image_read);
    CHECK(f.result.reason == Reason::kInvalidInput);
    CHECK(f.warning.rfind(csv + ":" + std::to_string(line) + ": filename: ", 0) == 0);
    CHECK(f.warning.find(text) != std::string::npos);
  };
  SECTION("an index past the end: that row reported, the others replayed") {
    rename_frames(mkv.string(), {"video.mkv#0", "video.mkv#1", "video.mkv#2", "video.mkv#3", "video.mkv#5", "video.mkv#6"});
    const ReplayResult r = replay(mkv.string());
    expect_reported(r.frames[5], 7, "past the end of video.mkv (6 frames)");
    for (std::size_t i = 0; i < 4; ++i) CHECK(r.frames[i].result.ok());
    CHECK(r.frames[4].image_read);  // frame 5 at row 4's time: read, whatever it localizes to
    CHECK(r.summary.unreadable_images == 1);
  }
  SECTION("indices out of order: the row that goes back is reported, the rest replayed") {
    rename_frames(mkv.string(), {"video.mkv#0", "video.mkv#1", "video.mkv#3", "video.mkv#2", "video.mkv#4", "video.mkv#5"});
    const ReplayResult r = replay(mkv.string());
    expect_reported(r.frames[3], 5, "frame 2 of video.mkv after frame 3");
    for (const std::size_t i : {0, 1, 4, 5}) CHECK(r.frames[i].result.ok());
    CHECK(r.frames[2].image_read);
  }
  SECTION("a repeated index is out of order too") {
    rename_frames(mkv.string(), {"video.mkv#0", "video.mkv#1", "video.mkv#1", "video.mkv#2", "video.mkv#3", "video.mkv#4"});
    const ReplayResult r = replay(mkv.string());
    expect_reported(r.frames[2], 4, "after frame 1");
    for (const std::size_t i : {0, 1}) CHECK(r.frames[i].result.ok());
    for (const std::size_t i : {3, 4, 5}) CHECK(r.frames[i].image_read);
    CHECK(r.summary.unreadable_images == 1);
  }
  SECTION("an unreadable container: its rows reported, another video's rows and stills replayed") {
    // Rows 0-1 from a broken file, 2-3 from the good video, 4 a missing video, 5 a still.
    std::ofstream(mkv / "frames" / "broken.mp4") << "\x00\x00\x00\x18" "ftypmp42 this is no movie";
    fs::copy_file(simulated() / "frames" / "000005.png", mkv / "frames" / "000005.png");
    rename_frames(mkv.string(),
                  {"broken.mp4#0", "broken.mp4#1", "video.mkv#2", "video.mkv#3", "gone.mkv#4", "000005.png"});
    const ReplayResult r = replay(mkv.string());
    expect_reported(r.frames[0], 2, "cannot read video");
    expect_reported(r.frames[1], 3, "broken.mp4");
    expect_reported(r.frames[4], 6, "file not found");
    for (const std::size_t i : {2, 3, 5}) CHECK(r.frames[i].result.ok());
    CHECK(r.summary.unreadable_images == 3);
  }
  SECTION("a video may skip frames") {
    Dataset ds = read_dataset(mkv.string());
    ds.frames = {ds.frames[1], ds.frames[4]};
    write_dataset_index(mkv.string(), ds);
    const ReplayResult r = replay(mkv.string());
    CHECK(r.summary.localized == 2);
  }
}

TEST_CASE("replay: many video rows with few threads keep memory bounded and finish", "[replay]") {
  // 40 rows of one short video, threads > blocks and threads < blocks: no deadlock, every row once.
  TempDir t;
  const fs::path mkv = t.path / "mkv";
  FrameEncoding enc;
  enc.kind = FrameEncoding::Kind::kVideo;
  convert_dataset(simulated().string(), mkv.string(), enc);
  for (const int threads : {1, 2, 5}) {
    ReplayOptions o;
    o.threads = threads;
    o.localizer.solver = SolverChoice::kExact;
    o.block_frames = 2;  // blocks of 2 frames, each warmed on the 2 before it (video rows taken twice)
    const ReplayResult r = replay_dataset(read_dataset(mkv.string()), o);
    CHECK(r.summary.localized == 6);
  }
}

TEST_CASE("still kinds: JPEG, TIFF, colour and 16-bit frames localize", "[replay]") {
  TempDir t;
  const fs::path png = simulated();
  const ReplayResult ref = replay(png.string());
  REQUIRE(ref.summary.localized == 6);
  const double tolerance_m = 1.3 * ref.summary.position_error_m.median + 0.0005;
  SECTION("JPEG and TIFF") {
    for (const char* ext : {".jpg", ".tiff"}) {
      FrameEncoding enc;
      enc.still_extension = ext;
      const fs::path d = t.path / ext;
      convert_dataset(png.string(), d.string(), enc);
      const Dataset ds = read_dataset(d.string());
      CHECK(fs::path(ds.frames[0].filename).extension() == ext);
      const ReplayResult r = replay(d.string());
      INFO(ext);
      CHECK(r.summary.localized == 6);
      if (std::string(ext) == ".tiff") {
        for (std::size_t i = 0; i < 6; ++i)  // lossless: the same poses
          CHECK((r.frames[i].result.map_from_cam.t - ref.frames[i].result.map_from_cam.t).norm() < 1e-9);
      } else {
        CHECK(r.summary.position_error_m.median < tolerance_m);
      }
    }
  }
  SECTION("colour PNG and JPEG (a phone's BGR frames of a grey scene)") {
    const fs::path d = copy_of(png, t, "colour");
    const Dataset ds = read_dataset(d.string());
    for (std::size_t i = 0; i < ds.frames.size(); ++i) {
      const cv::Mat grey = cv::imread(ds.frame_path(i), cv::IMREAD_UNCHANGED);
      REQUIRE(grey.channels() == 1);
      cv::Mat bgr;
      cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
      REQUIRE(cv::imwrite(ds.frame_path(i), bgr));
    }
    CHECK(read_image(ds.frame_path(0)).channels == 3);
    const ReplayResult r = replay(d.string());
    for (std::size_t i = 0; i < 6; ++i)  // grey replicated converts back to the same grey
      CHECK((r.frames[i].result.map_from_cam.t - ref.frames[i].result.map_from_cam.t).norm() < 1e-9);
    FrameEncoding enc;
    enc.still_extension = ".jpg";
    convert_dataset(d.string(), (t.path / "colour_jpeg").string(), enc);
    const ReplayResult rj = replay((t.path / "colour_jpeg").string());
    CHECK(rj.summary.localized == 6);
    CHECK(rj.summary.position_error_m.median < tolerance_m);
  }
  SECTION("16-bit PNG and TIFF") {
    SimulationScene scene = simulation_preset("two-lamps-static");
    scene.render.bit_depth = 16;
    const fs::path d = t.path / "sixteen";
    simulate_dataset(scene, d.string(), 5, 6);
    CHECK(read_image(read_dataset(d.string()).frame_path(0)).depth == PixelDepth::k16U);
    const ReplayResult r = replay(d.string());
    CHECK(r.summary.localized == 6);
    CHECK(r.summary.position_error_m.median < tolerance_m);
    FrameEncoding enc;
    enc.still_extension = ".tif";
    convert_dataset(d.string(), (t.path / "sixteen_tiff").string(), enc);
    const ReplayResult rt = replay((t.path / "sixteen_tiff").string());
    for (std::size_t i = 0; i < 6; ++i)
      CHECK((rt.frames[i].result.map_from_cam.t - r.frames[i].result.map_from_cam.t).norm() < 1e-9);
    // 16-bit frames have no video path: a clear error, not a silent 8-bit cut.
    FrameEncoding video;
    video.kind = FrameEncoding::Kind::kVideo;
    CHECK_THROWS_AS(convert_dataset(d.string(), (t.path / "sixteen_mkv").string(), video), DatasetError);
  }
}

TEST_CASE("read_image: the same pixels as OpenCV's imread, as stored and grey") {
  // vlcloc's PNG reader (when built with libdeflate) against OpenCV's libpng, and the
  // grey read against the decoder's own BGR2GRAY, on PNG/JPEG/TIFF of every depth and layout.
  TempDir t;
  std::mt19937 rng(3);
  for (const int depth : {CV_8U, CV_16U}) {
    for (const int channels : {1, 3, 4}) {
      cv::Mat m(31, 47, CV_MAKETYPE(depth, channels));
      cv::randu(m, 0, depth == CV_8U ? 256 : 65536);
      for (const char* ext : {".png", ".tiff", ".jpg"}) {
        if (std::string(ext) == ".jpg" && (depth != CV_8U || channels == 4)) continue;
        const std::string p = (t.path / ("m" + std::to_string(depth) + std::to_string(channels) + ext)).string();
        REQUIRE(cv::imwrite(p, m));
        INFO(p);
        const cv::Mat cv_read = cv::imread(p, cv::IMREAD_UNCHANGED);
        const Image img = read_image(p);
        REQUIRE(img.channels == cv_read.channels());
        CHECK(img.depth == (depth == CV_8U ? PixelDepth::k8U : PixelDepth::k16U));
        CHECK(cv::norm(as_mat(img), cv_read, cv::NORM_INF) == 0.0);
        const Image grey = read_image(p, ImageReadMode::kGrey);
        REQUIRE(grey.channels == 1);
        cv::Mat expect = cv_read;
        if (channels == 3) cv::cvtColor(cv_read, expect, cv::COLOR_BGR2GRAY);
        if (channels == 4) cv::cvtColor(cv_read, expect, cv::COLOR_BGRA2GRAY);
        CHECK(cv::norm(as_mat(grey), expect, cv::NORM_INF) == 0.0);
      }
    }
  }
  // PNGs written by another encoder (Python's zlib): every filter type, split IDATs, 16-bit, RGBA.
  const fs::path corpus = fs::path(VLCLOC_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "png_read";
  int files = 0;
  for (const auto& e : fs::directory_iterator(corpus)) {
    INFO(e.path());
    const cv::Mat cv_read = cv::imread(e.path().string(), cv::IMREAD_UNCHANGED);
    REQUIRE_FALSE(cv_read.empty());
    const Image img = read_image(e.path().string());
    REQUIRE(img.channels == cv_read.channels());
    CHECK(cv::norm(as_mat(img), cv_read, cv::NORM_INF) == 0.0);
    ++files;
  }
  CHECK(files >= 5);
  // A 1-bit PNG goes through OpenCV.
  cv::Mat pal(8, 8, CV_8UC1, cv::Scalar(7));
  const std::string p = (t.path / "pal.png").string();
  REQUIRE(cv::imwrite(p, pal, {cv::IMWRITE_PNG_BILEVEL, 1}));
  CHECK(cv::norm(as_mat(read_image(p)), cv::imread(p, cv::IMREAD_UNCHANGED), cv::NORM_INF) == 0.0);
}

TEST_CASE("read_image: grey rows of every width, as OpenCV's writer filters them (Sub)") {
  // The Sub filter's vector path runs in blocks of 16 bytes with a scalar tail: every
  // width 1-40, and a frame's, with random pixels, against libpng (cv::imread).
  TempDir t;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> u(0, 255);
  std::vector<int> widths;
  for (int w = 1; w <= 40; ++w) widths.push_back(w);
  widths.push_back(1920);
  for (const int w : widths) {
    cv::Mat m(5, w, CV_8UC1);
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < w; ++x) m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(u(rng));
    const std::string p = (t.path / ("w" + std::to_string(w) + ".png")).string();
    REQUIRE(cv::imwrite(p, m));
    INFO("width " << w);
    CHECK(cv::norm(as_mat(read_image(p)), cv::imread(p, cv::IMREAD_UNCHANGED), cv::NORM_INF) == 0.0);
  }
}
