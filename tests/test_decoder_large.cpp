// The stripe decoder on 33 MP phone frames (the real-optics phone camera,
// 7712x4352): the candidate search runs on the frame reduced to
// DecoderOptions::max_search_pixels and each lamp is measured at full resolution;
// a colour frame is converted to grey only where it is read.
#include <decoder/stages.hpp>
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

// The first phone scene of the class with at least 5 lamps whole in view (bit_depth
// 16: rendered at 16 bits instead of 8).
LargeFrame large_frame(OpticsClass cls, Readout readout, unsigned seed, int bit_depth = 8) {
  std::mt19937_64 rng(seed);
  for (int attempt = 0; attempt < 50; ++attempt) {
    OpticsSceneOptions o;
    o.cls = cls;
    o.phone = true;
    o.readout = readout;
    LargeFrame f;
    f.os = make_optics_scene(rng, o);
    if (bit_depth == 16) {
      f.os.scene.render.bit_depth = 16;
      f.os.jpeg_quality = 0;
    }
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

const DetectedLamp* identified_as(const DecodeResult& r, std::size_t map_index) {
  for (const DetectedLamp& l : r.lamps)
    if (l.map_index && *l.map_index == map_index) return &l;
  return nullptr;
}

}  // namespace

TEST_CASE("33 MP frames: the coarse search finds the lamps a search at full resolution finds") {
  // Class 2 (bare LEDs in their glare halo, grey) read along rows, at 8 and 16 bits;
  // class 4 (diffuser lamps stored as a colour JPEG, cut by the border) along columns.
  // The reference searches the frame itself (max_search_pixels = its pixel count:
  // scale 1).
  struct Case {
    OpticsClass cls;
    Readout readout;
    int bit_depth;
  };
  for (const Case& k : {Case{OpticsClass::kBareLed, Readout::kRows, 8}, Case{OpticsClass::kBareLed, Readout::kRows, 16},
                        Case{OpticsClass::kCameraOutput, Readout::kColumns, 8}}) {
    const OpticsClass cls = k.cls;
    const LargeFrame f = large_frame(cls, k.readout, 15u + static_cast<unsigned>(cls), k.bit_depth);
    const DecoderScene& sc = f.os.scene;
    REQUIRE(f.image.width == 7712);
    REQUIRE(f.image.height == 4352);
    DecoderOptions full_res, coarse_to_fine;
    full_res.max_search_pixels = static_cast<double>(f.image.width) * f.image.height;
    coarse_to_fine.coarse_search = true;
    const DecodeResult coarse = StripeDecoder(sc.camera, sc.map, coarse_to_fine).decode(f.image.view());
    const DecodeResult fine = StripeDecoder(sc.camera, sc.map, full_res).decode(f.image.view());
    INFO(optics_class_name(cls) << ", " << k.bit_depth << " bits");
    int both = 0;
    for (std::size_t i = 0; i < sc.map.lamps.size(); ++i) {
      const DetectedLamp* a = identified_as(coarse, i);
      const DetectedLamp* b = identified_as(fine, i);
      INFO("lamp " << sc.map.lamps[i].id);
      CHECK((a != nullptr) == (b != nullptr));
      if (!a || !b) continue;
      ++both;
      CHECK((a->ellipse.center_px - b->ellipse.center_px).norm() < 0.5);
    }
    CHECK(both >= 3);
    std::cout << "33 MP, " << optics_class_name(cls) << ", " << k.bit_depth << " bits: " << both
              << " lamps identified by both searches; " << coarse.decode_ms << " ms coarse to fine, " << fine.decode_ms
              << " ms full resolution\n";
  }
}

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
  // The same tone curve for both (kAuto would read the colour frame as tone-mapped
  // and the grey one as linear).
  DecoderOptions o;
  o.tone_curve = ToneCurve::kUnknown;
  const StripeDecoder dec(sc.camera, sc.map, o);
  const DecodeResult a = dec.decode(f.image.view());
  const DecodeResult b = dec.decode(grey.view());
  REQUIRE(a.lamps.size() == b.lamps.size());
  REQUIRE(a.rejected.size() == b.rejected.size());
  int identified = 0;
  for (std::size_t k = 0; k < a.lamps.size(); ++k) {
    CHECK(a.lamps[k].map_index == b.lamps[k].map_index);
    CHECK(a.lamps[k].ellipse.center_px == b.lamps[k].ellipse.center_px);
    CHECK(a.lamps[k].frequency_hz == b.lamps[k].frequency_hz);
    CHECK(a.lamps[k].duty_cycle == b.lamps[k].duty_cycle);
    identified += a.lamps[k].map_index.has_value();
  }
  CHECK(identified >= 3);
}

TEST_CASE("search block means: cv::resize INTER_AREA of the grey, bit for bit") {
  // The search's reduced image (8-bit blocks of 4 or 8 pixels: sums of groups of
  // pixels by _mm_sad_epu8; other blocks and 16-bit: column sums) against OpenCV's
  // own area resize of the region's grey (cv::cvtColor for colour), on random
  // frames: rows of any length (the group sums' tails), regions offset in the frame,
  // and a saturated frame (the largest sums).
  std::mt19937 rng(15);
  int cases = 0;
  for (const int scale : {2, 3, 4, 5, 8, 12, 16})
    for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1})
      for (int trial = 0; trial < 6; ++trial) {
        const int sw = 1 + static_cast<int>(rng() % 70), sh = 1 + static_cast<int>(rng() % 5);
        const cv::Rect r(static_cast<int>(rng() % 9), static_cast<int>(rng() % 5), sw * scale, sh * scale);
        cv::Mat frame(r.y + r.height + static_cast<int>(rng() % 4), r.x + r.width + static_cast<int>(rng() % 7), type);
        const double top = CV_MAT_DEPTH(type) == CV_8U ? 256.0 : 65536.0;
        if (trial == 0)
          frame.setTo(cv::Scalar::all(top - 1.0));
        else
          cv::randu(frame, cv::Scalar::all(0.0), cv::Scalar::all(top));
        cv::Mat out, grey, ref;
        vlcloc::decoder_detail::search_block_means(frame, r, scale, out);
        const int code = vlcloc::decoder_detail::grey_code(frame);
        if (code >= 0)
          cv::cvtColor(frame(r), grey, code);
        else
          grey = frame(r);
        cv::resize(grey, ref, cv::Size(sw, sh), 0.0, 0.0, cv::INTER_AREA);
        INFO("scale " << scale << ", type " << type << ", " << sw << " x " << sh << " blocks");
        REQUIRE(out.type() == ref.type());
        CHECK(cv::norm(out, ref, cv::NORM_INF) == 0.0);
        ++cases;
      }
  CHECK(cases == 7 * 4 * 6);
}

TEST_CASE("colour to grey where read: cv::cvtColor's values for every 8-bit colour") {
  // to_grey_roi (the patches, the search rows) and colour_group_sums_8u (the search's
  // block sums) against OpenCV's own conversion: all 2^24 BGR colours (and BGRA, alpha
  // drawn), then regions of every width up to 70 ending at the frame's last column
  // (the conversion's tails must not read past the row), and the group sums of 4 and 8
  // pixels over 1-9 rows (where that path exists: AVX2).
  for (const int cn : {3, 4}) {
    cv::Mat all(4096, 4096, CV_8UC(cn));
    for (int y = 0; y < 4096; ++y) {
      std::uint8_t* p = all.ptr<std::uint8_t>(y);
      for (int x = 0; x < 4096; ++x, p += cn) {
        const int c = y * 4096 + x;
        p[0] = static_cast<std::uint8_t>(c & 255);
        p[1] = static_cast<std::uint8_t>((c >> 8) & 255);
        p[2] = static_cast<std::uint8_t>(c >> 16);
        if (cn == 4) p[3] = static_cast<std::uint8_t>((c * 37) >> 5);
      }
    }
    const int code = vlcloc::decoder_detail::grey_code(all);
    cv::Mat ref, grey;
    cv::cvtColor(all, ref, code);
    vlcloc::decoder_detail::to_grey_roi(all, cv::Rect(0, 0, all.cols, all.rows), grey);
    INFO(cn << " channels");
    REQUIRE(grey.type() == CV_8UC1);
    CHECK(cv::norm(grey, ref, cv::NORM_INF) == 0.0);
    std::mt19937 rng(cn);
    cv::Mat frame(12, 97, CV_8UC(cn));  // a frame of its own: its last row ends its buffer
    cv::randu(frame, cv::Scalar::all(0.0), cv::Scalar::all(256.0));
    int mismatches = 0, summed = 0;
    for (int w = 1; w <= 70; ++w) {
      const cv::Rect r(frame.cols - w, static_cast<int>(rng() % 3), w, 1 + static_cast<int>(rng() % 9));
      cv::Mat g, gr;
      vlcloc::decoder_detail::to_grey_roi(frame, r, g);
      cv::cvtColor(frame(r), gr, code);
      mismatches += cv::norm(g, gr, cv::NORM_INF) != 0.0;
      for (const int G : {4, 8}) {
        if (w % G != 0) continue;
        std::vector<std::uint32_t> group(static_cast<std::size_t>(w / G), 0u);
        if (!vlcloc::decoder_detail::colour_group_sums_8u(frame, r, G, group.data())) continue;
        ++summed;
        for (int k = 0; k < w / G; ++k)
          mismatches += group[k] != static_cast<std::uint32_t>(cv::sum(gr(cv::Rect(k * G, 0, G, r.height)))[0]);
      }
    }
    CHECK(mismatches == 0);
    CHECK((summed == 0 || summed == 17 + 8));
  }
}
