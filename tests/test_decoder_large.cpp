// The stripe decoder on 33 MP phone frames (the real-optics phone camera,
// 7712x4352): the candidate search runs on the frame reduced to
// DecoderOptions::max_search_pixels and each lamp is measured at full resolution;
// a colour frame is converted to grey only where it is read.
#include <support/jpeg.hpp>
#include <support/real_optics_scenes.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/simulator.hpp>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>
#include <iostream>
#include <random>

using namespace vlcloc;
using namespace vlcloc::testing;

namespace {

struct LargeFrame {
  OpticsScene os;
  RenderedFrame truth;
  Image image;  // as stored (class 4: colour JPEG)
};

// The first phone scene of the class with at least 5 lamps whole in view.
LargeFrame large_frame(OpticsClass cls, Readout readout, unsigned seed) {
  std::mt19937_64 rng(seed);
  for (int attempt = 0; attempt < 50; ++attempt) {
    OpticsSceneOptions o;
    o.cls = cls;
    o.phone = true;
    o.readout = readout;
    LargeFrame f;
    f.os = make_optics_scene(rng, o);
    const DecoderScene& sc = f.os.scene;
    f.truth = render_frame(sc.camera, sc.map, sc.map_from_cam, 0.0, sc.render, rng());
    int whole = 0;
    for (const LampTruth& t : f.truth.lamps) whole += t.visible && !t.on_border;
    if (whole < 5) continue;
    f.image = f.os.jpeg_quality > 0 ? jpeg_round_trip(f.truth.image, f.os.jpeg_quality) : f.truth.image;
    return f;
  }
  FAIL("no phone scene with 5 lamps in view");
  return {};
}

}  // namespace

TEST_CASE("33 MP colour frame: decoded exactly as its grey (cv::cvtColor) is") {
  // The decoder converts a colour frame only where it reads it (the search's rows,
  // each lamp's patch), with the conversion cv::cvtColor makes of the whole frame.
  const LargeFrame f = large_frame(OpticsClass::kCameraOutput, Readout::kRows, 43u);
  const DecoderScene& sc = f.os.scene;
  REQUIRE(f.image.channels == 3);
  const cv::Mat colour(f.image.height, f.image.width, CV_8UC3, const_cast<std::uint8_t*>(f.image.bytes.data()));
  cv::Mat g;
  cv::cvtColor(colour, g, cv::COLOR_BGR2GRAY);
  Image grey(g.cols, g.rows, 1, PixelDepth::k8U);
  for (int y = 0; y < g.rows; ++y) std::memcpy(grey.row(y), g.ptr(y), static_cast<std::size_t>(g.cols));
  const StripeDecoder dec(sc.camera, sc.map);
  const DecodeResult a = dec.decode(f.image.view());
  const DecodeResult b = dec.decode(grey.view());
  REQUIRE(a.lamps.size() == b.lamps.size());
  REQUIRE(a.rejected.size() == b.rejected.size());
  int identified = 0;
  for (std::size_t k = 0; k < a.lamps.size(); ++k) {
    CHECK(a.lamps[k].map_index == b.lamps[k].map_index);
    CHECK(a.lamps[k].ellipse.center == b.lamps[k].ellipse.center);
    CHECK(a.lamps[k].frequency_hz == b.lamps[k].frequency_hz);
    CHECK(a.lamps[k].duty_cycle == b.lamps[k].duty_cycle);
    identified += a.lamps[k].map_index.has_value();
  }
  CHECK(identified >= 3);
}
