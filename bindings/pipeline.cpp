// The image pipeline: stripe decoder on numpy images, simulator, dataset I/O,
// Localizer and dataset replay. Heavy calls release the GIL.
#include "bind.hpp"

#include <vlcloc/dataset.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/localizer.hpp>
#include <vlcloc/replay.hpp>
#include <vlcloc/simulator.hpp>

#include <pybind11/functional.h>

#include <cstring>
#include <functional>
#include <memory>
#include <sstream>

namespace vlcloc::python {

namespace {

// A Python callable usable from any C++ thread: takes the GIL to call (and to be
// released); an exception it raises is reported as unraisable instead of
// unwinding through C++ worker threads.
template <typename... Args>
std::function<void(Args...)> threadsafe_callback(const py::object& f) {
  if (f.is_none()) return {};
  std::shared_ptr<py::object> held(new py::object(f), [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
  return [held](Args... args) {
    py::gil_scoped_acquire gil;
    try {
      (*held)(args...);
    } catch (py::error_already_set& e) {
      e.discard_as_unraisable("vlcloc progress callback");
    }
  };
}

Image image_from_numpy(const py::object& obj) {
  py::array holder;
  const ImageView v = numpy_to_view(obj, holder);
  Image img(v.width, v.height, v.channels, v.depth);
  const auto row_bytes = static_cast<std::size_t>(img.stride_bytes());
  for (int y = 0; y < v.height; ++y) std::memcpy(img.row(y), v.row(y), row_bytes);
  return img;
}

Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows3(const std::vector<Eigen::Vector3d>& v) {
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> out(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  return out;
}

std::optional<Eigen::Quaterniond> optional_quat(const std::optional<Eigen::Vector4d>& q) {
  if (!q) return std::nullopt;
  return wxyz_to_quat(*q);
}

py::dict stats_dict(const ErrorStats& s) {
  py::dict d;
  d["count"] = s.count;
  d["median"] = s.median;
  d["p90"] = s.p90;
  d["max"] = s.max;
  d["rmse"] = s.rmse;
  return d;
}

py::dict summary_dict(const ReplaySummary& s) {
  py::dict d;
  d["frames"] = s.frames;
  d["localized"] = s.localized;
  d["coverage"] = s.coverage();
  d["frames_with_2plus_lamps"] = s.frames_with_2plus_lamps;
  d["localized_with_2plus_lamps"] = s.localized_with_2plus_lamps;
  d["coverage_2plus"] = s.coverage_2plus();
  d["unreadable_images"] = s.unreadable_images;
  d["has_groundtruth"] = s.has_groundtruth;
  d["position_error_m"] = stats_dict(s.position_error_m);
  d["yaw_error_deg"] = stats_dict(s.yaw_error_deg);
  d["wall_s"] = s.wall_s;
  d["frames_per_s"] = s.frames_per_s;
  d["read_s"] = s.read_s;
  d["decode_s"] = s.decode_s;
  d["solve_s"] = s.solve_s;
  d["threads"] = s.threads;
  d["solver"] = s.solver;
  return d;
}

}  // namespace

void bind_pipeline(py::module_& m) {
  // ---- Decoder -------------------------------------------------------------------------
  py::enum_<ToneCurve>(m, "ToneCurve", "How a frame's stored values relate to the light (DecoderOptions.tone_curve).")
      .value("AUTO", ToneCurve::kAuto, "colour frames UNKNOWN (cameras store colour display-encoded), grey LINEAR")
      .value("LINEAR", ToneCurve::kLinear, "stored value proportional to the light (raw, machine-vision output)")
      .value("UNKNOWN", ToneCurve::kUnknown, "some monotone curve of the light (a gamma, an S-curve, tone mapping)");
  auto dopt = py::class_<DecoderOptions>(m, "DecoderOptions",
                                         "Options of the stripe decoder (docs/decoding.md); defaults are the library's.");
  def_kwargs_init<DecoderOptions>(dopt);
  dopt.def_readwrite("min_radius_px", &DecoderOptions::min_radius_px)
      .def_readwrite("frequency_tolerance", &DecoderOptions::frequency_tolerance)
      .def_readwrite("duty_tolerance", &DecoderOptions::duty_tolerance)
      .def_readwrite("ambiguity_margin", &DecoderOptions::ambiguity_margin)
      .def_readwrite("min_confidence", &DecoderOptions::min_confidence)
      .def_readwrite("min_periods", &DecoderOptions::min_periods)
      .def_readwrite("min_modulation", &DecoderOptions::min_modulation)
      .def_readwrite("min_fit_r2", &DecoderOptions::min_fit_r2)
      .def_readwrite("max_rim_rms_px", &DecoderOptions::max_rim_rms_px)
      .def_readwrite("close_lines", &DecoderOptions::close_lines)
      .def_readwrite("max_search_pixels", &DecoderOptions::max_search_pixels)
      .def_readwrite("max_candidates", &DecoderOptions::max_candidates)
      .def_readwrite("roi_growth", &DecoderOptions::roi_growth)
      .def_readwrite("roi_margin_px", &DecoderOptions::roi_margin_px)
      .def_readwrite("exposure_s", &DecoderOptions::exposure_s)
      .def_readwrite("stripe_blur_sigma_px", &DecoderOptions::stripe_blur_sigma_px)
      .def_readwrite("stripe_blur_prior_px", &DecoderOptions::stripe_blur_prior_px)
      .def_readwrite("stripe_blur_from_rim", &DecoderOptions::stripe_blur_from_rim)
      .def_readwrite("tone_curve", &DecoderOptions::tone_curve,
                     "Under an unknown tone curve the duty tolerance of the ID match is widened by half the stripe "
                     "ramps' width over the period, (exposure + 2 x blur) / period: the curve moves the duty the "
                     "linear stripe model reads, not the frequency.")
      .def_readwrite("stripe_id_test", &DecoderOptions::stripe_id_test,
                     "Where the standard errors give no clean match, test each lamp near in frequency on the line "
                     "profile itself (test_stripe_hypothesis).")
      .def_readwrite("max_rim_blur_px", &DecoderOptions::max_rim_blur_px,
                     "A blob with a map lamp's stripes but a rim blur above this is a reflection (1920 px frame).")
      .def_readwrite("blur_ratio", &DecoderOptions::blur_ratio, "... or above this times the frame's median rim blur.")
      .def_readwrite("min_brightness_ratio", &DecoderOptions::min_brightness_ratio,
                     "A blob dimmer than this x the median on-level of the frame's other identified lamps is a "
                     "reflection (0 disables the test).");

  py::class_<DetectedLamp>(m, "DetectedLamp", "A lamp the decoder found (raw, distorted pixels).")
      .def_readonly("map_index", &DetectedLamp::map_index, "Index into LedMap.lamps when matched, else None.")
      .def_readonly("id", &DetectedLamp::id, "Matched lamp id ('' when unknown).")
      .def_readonly("confidence", &DetectedLamp::confidence, "[0, 1]; 0 when not matched.")
      .def_readonly("reason", &DetectedLamp::reason, "OK, UNKNOWN_LAMP, AMBIGUOUS or OUTLIER.")
      .def_readonly("note", &DetectedLamp::note, "Why, in words.")
      .def_readonly("ellipse", &DetectedLamp::ellipse, "Ellipse in raw pixels.")
      .def_property_readonly(
          "rim_points_px", [](const DetectedLamp& l) { return points_to_numpy(l.rim_points_px); },
          "N x 2 sub-pixel rim points (inliers), raw pixels.")
      .def_readonly("conic_undistorted", &DetectedLamp::conic_undistorted,
                    "Conic fitted to the undistorted rim points (what the solvers take), or None.")
      .def_readonly("rim_rms_px", &DetectedLamp::rim_rms_px)
      .def_readonly("conic_usable", &DetectedLamp::conic_usable,
                    "The ellipse is a conic the solvers can use (a crisp rim); False: the lamp is used as a bearing "
                    "to its centre.")
      .def_readonly("frequency_hz", &DetectedLamp::frequency_hz)
      .def_readonly("duty_cycle", &DetectedLamp::duty_cycle)
      .def_readonly("frequency_sigma_hz", &DetectedLamp::frequency_sigma_hz,
                    "Standard error of frequency_hz from the stripe fit (0 when unknown).")
      .def_readonly("duty_sigma", &DetectedLamp::duty_sigma, "Standard error of duty_cycle (0 when unknown).")
      .def_readonly("frequency_duty_correlation", &DetectedLamp::frequency_duty_correlation)
      .def_readonly("period_lines", &DetectedLamp::period_lines)
      .def_readonly("phase", &DetectedLamp::phase)
      .def_readonly("periods_in_view", &DetectedLamp::periods_in_view)
      .def_readonly("stripes", &DetectedLamp::stripes)
      .def_readonly("area_px", &DetectedLamp::area_px)
      .def_readonly("modulation", &DetectedLamp::modulation)
      .def_readonly("on_level", &DetectedLamp::on_level,
                    "Level when on above the ambient, grey levels, from the stripe model.")
      .def_readonly("blur_sigma_px", &DetectedLamp::blur_sigma_px)
      .def_readonly("stripe_blur_lines", &DetectedLamp::stripe_blur_lines,
                    "Blur across lines fitted to the stripes (post-readout), lines.")
      .def_readonly("exposure_lines", &DetectedLamp::exposure_lines,
                    "Exposure smoothing of the stripes used by the fit, lines.")
      .def_readonly("on_border", &DetectedLamp::on_border)
      .def("__repr__", [](const DetectedLamp& l) {
        std::ostringstream os;
        os << "DetectedLamp(id='" << l.id << "', " << reason_name(l.reason) << ", confidence=" << l.confidence
           << ", center=" << fmt_vec(l.ellipse.center) << ", a=" << l.ellipse.semi_major
           << ", frequency_hz=" << l.frequency_hz << ", duty_cycle=" << l.duty_cycle << ")";
        return os.str();
      });

  py::class_<RejectedBlob>(m, "RejectedBlob", "A bright blob that was not reported as a lamp.")
      .def_readonly("center_px", &RejectedBlob::center_px)
      .def_readonly("size_px", &RejectedBlob::size_px, "Bounding box (width, height).")
      .def_readonly("why", &RejectedBlob::why)
      .def("__repr__", [](const RejectedBlob& b) {
        return "RejectedBlob(center_px=" + fmt_vec(b.center_px) + ", why='" + b.why + "')";
      });

  py::class_<DecodeResult>(m, "DecodeResult", "What the decoder found in one frame.")
      .def(py::init<>(), "An empty result (e.g. 'no previous frame' for track()).")
      .def_property_readonly(
          "lamps", [](py::object self) { return ref_list(self.cast<const DecodeResult&>().lamps, self); },
          "The lamps found (list of DetectedLamp, views into this result).")
      .def_property_readonly(
          "rejected", [](py::object self) { return ref_list(self.cast<const DecodeResult&>().rejected, self); },
          "The blobs rejected (list of RejectedBlob).")
      .def_readonly("width", &DecodeResult::width)
      .def_readonly("height", &DecodeResult::height)
      .def_readonly("decode_ms", &DecodeResult::decode_ms)
      .def_readonly("used_tracking", &DecodeResult::used_tracking)
      .def_property_readonly(
          "matched_ids",
          [](const DecodeResult& r) {
            std::vector<std::string> ids;
            for (const auto& l : r.lamps)
              if (l.reason == Reason::kOk) ids.push_back(l.id);
            return ids;
          },
          "Ids of the lamps matched to the map (reason OK).")
      .def("__len__", [](const DecodeResult& r) { return r.lamps.size(); })
      .def("__repr__", [](const DecodeResult& r) {
        std::ostringstream os;
        int ok = 0;
        for (const auto& l : r.lamps) ok += l.reason == Reason::kOk;
        os << "DecodeResult(" << r.lamps.size() << " lamps, " << ok << " matched, " << r.rejected.size()
           << " rejected, " << r.width << "x" << r.height << ", decode_ms=" << r.decode_ms << ")";
        return os.str();
      });

  py::class_<StripeDecoder>(m, "StripeDecoder",
                            "Finds the PWM lamps in a rolling-shutter frame and matches them to the map. Immutable; "
                            "decode()/track() release the GIL and may run from several threads at once.")
      .def(py::init<Camera, LedMap, DecoderOptions>(), py::arg("camera"), py::arg("map"),
           py::arg("options") = DecoderOptions{}, "Raises ValueError for an invalid camera or map.")
      .def(
          "decode",
          [](const StripeDecoder& d, const py::object& image) {
            py::array holder;
            const ImageView v = numpy_to_view(image, holder);
            py::gil_scoped_release release;
            return d.decode(v);
          },
          py::arg("image"),
          "Full-frame search on a numpy image (H x W or H x W x C BGR/BGRA, uint8 or uint16). No copy when the "
          "pixels of each row are packed (any row stride); otherwise one C-contiguous copy.")
      .def(
          "track",
          [](const StripeDecoder& d, const py::object& image, const DecodeResult& prev) {
            py::array holder;
            const ImageView v = numpy_to_view(image, holder);
            py::gil_scoped_release release;
            return d.track(v, prev);
          },
          py::arg("image"), py::arg("previous"),
          "Searches around the previous frame's lamps; full-frame search when one is lost.")
      .def_property_readonly("camera", &StripeDecoder::camera)
      .def_property_readonly("map", &StripeDecoder::map)
      .def_property_readonly("options", &StripeDecoder::options);

  py::class_<LineTimeEstimate>(m, "LineTimeEstimate", "Rolling-shutter line time measured on a photo of a lamp.")
      .def_readonly("reason", &LineTimeEstimate::reason)
      .def_readonly("line_time_s", &LineTimeEstimate::line_time_s)
      .def_readonly("period_lines", &LineTimeEstimate::period_lines)
      .def_readonly("periods_in_view", &LineTimeEstimate::periods_in_view)
      .def_readonly("lamps_used", &LineTimeEstimate::lamps_used)
      .def_readonly("flat_field", &LineTimeEstimate::flat_field,
                    "No lamp outline: the bands across the whole frame were read on every line's mean.")
      .def("__repr__", [](const LineTimeEstimate& e) {
        std::ostringstream os;
        os << "LineTimeEstimate(" << reason_name(e.reason) << ", line_time_s=" << e.line_time_s
           << ", period_lines=" << e.period_lines << ")";
        return os.str();
      });
  m.def(
      "estimate_line_time_s",
      [](const py::object& image, double f, Readout readout, double exposure_s, const DecoderOptions& o) {
        py::array holder;
        const ImageView v = numpy_to_view(image, holder);
        py::gil_scoped_release release;
        return estimate_line_time_s(v, f, readout, exposure_s, o);
      },
      py::arg("image"), py::arg("lamp_frequency_hz"), py::arg("readout") = Readout::kRows,
      py::arg("exposure_s") = 0.0, py::arg("options") = DecoderOptions{},
      "line_time_s = 1 / (frequency * stripe period in lines), from the best modulated blob.");
  m.def(
      "draw_decode_overlay",
      [](const py::object& image, const DecodeResult& r) {
        py::array holder;
        const ImageView v = numpy_to_view(image, holder);
        Image out;
        {
          py::gil_scoped_release release;
          out = draw_decode_overlay(v, r);
        }
        return image_to_numpy(std::move(out));
      },
      py::arg("image"), py::arg("result"), "BGR uint8 picture of what the decoder saw (H x W x 3).");

  py::class_<StripeFit>(m, "StripeFit", "Square-wave fit of one line profile.")
      .def_readonly("ok", &StripeFit::ok)
      .def_readonly("period_lines", &StripeFit::period_lines)
      .def_readonly("phase", &StripeFit::phase)
      .def_readonly("duty", &StripeFit::duty)
      .def_readonly("amplitude", &StripeFit::amplitude)
      .def_readonly("offset", &StripeFit::offset)
      .def_readonly("exposure_lines", &StripeFit::exposure_lines)
      .def_readonly("r2", &StripeFit::r2)
      .def_readonly("blur_sigma_lines", &StripeFit::blur_sigma_lines)
      .def_readonly("period_sigma_lines", &StripeFit::period_sigma_lines, "Standard error of period_lines.")
      .def_readonly("duty_sigma", &StripeFit::duty_sigma, "Standard error of duty.")
      .def_readonly("period_duty_correlation", &StripeFit::period_duty_correlation)
      .def_readonly("blur_sigma_se_lines", &StripeFit::blur_sigma_se_lines)
      .def("__repr__", [](const StripeFit& f) {
        std::ostringstream os;
        os << "StripeFit(ok=" << (f.ok ? "True" : "False") << ", period_lines=" << f.period_lines
           << ", duty=" << f.duty << ", phase=" << f.phase << ", r2=" << f.r2 << ")";
        return os.str();
      });
  m.def("fit_stripe_profile", &fit_stripe_profile, py::arg("profile"), py::arg("first_line") = 0.0,
        py::arg("exposure_lines") = 0.0, py::arg("clip_level") = 0.0, py::arg("blur_sigma_lines") = 0.0,
        py::arg("off_level") = -1.0, py::arg("blur_prior_sigma_lines") = 0.0,
        "Fits a box-smoothed square wave to a line profile (exposure_lines <= 0: fitted too; off_level >= 0: "
        "the lamp's off level as a prior on the offset).");

  auto scode = py::class_<StripeCode>(m, "StripeCode", "A lamp's stripe code in lines, with the tolerances the map allows it.");
  def_kwargs_init<StripeCode>(scode);
  scode.def_readwrite("period_lines", &StripeCode::period_lines)
      .def_readwrite("period_tolerance_lines", &StripeCode::period_tolerance_lines)
      .def_readwrite("duty", &StripeCode::duty)
      .def_readwrite("duty_tolerance", &StripeCode::duty_tolerance)
      .def("__repr__", [](const StripeCode& c) {
        std::ostringstream os;
        os << "StripeCode(period_lines=" << c.period_lines << ", period_tolerance_lines=" << c.period_tolerance_lines
           << ", duty=" << c.duty << ", duty_tolerance=" << c.duty_tolerance << ")";
        return os.str();
      });
  py::class_<StripeHypothesis>(m, "StripeHypothesis", "Outcome of test_stripe_hypothesis.")
      .def_readonly("ok", &StripeHypothesis::ok, "False on invalid input.")
      .def_readonly("distance", &StripeHypothesis::distance,
                    "sqrt(max(0, cost under the code - free cost) / residual variance): about the Mahalanobis "
                    "distance of the free estimate from the code (1 = at the tolerance).")
      .def_readonly("fit", &StripeHypothesis::fit, "The profile fitted under the code.")
      .def_readonly("free_fit", &StripeHypothesis::free_fit,
                    "A deeper free minimum than `fitted` found from the code's solution (the distance is measured "
                    "from it), else None.")
      .def("__bool__", [](const StripeHypothesis& h) { return h.ok; })
      .def("__repr__", [](const StripeHypothesis& h) {
        std::ostringstream os;
        os << "StripeHypothesis(ok=" << (h.ok ? "True" : "False") << ", distance=" << h.distance
           << ", duty=" << h.fit.duty << ", period_lines=" << h.fit.period_lines
           << ", free_fit=" << (h.free_fit ? "StripeFit(...)" : "None") << ")";
        return os.str();
      });
  m.def("test_stripe_hypothesis", &test_stripe_hypothesis, py::arg("profile"), py::arg("first_line"),
        py::arg("exposure_lines"), py::arg("clip_level"), py::arg("off_level"), py::arg("blur_sigma_lines"),
        py::arg("blur_prior_sigma_lines"), py::arg("fitted"), py::arg("code"),
        "Likelihood-ratio test of \"these stripes are the lamp of `code`\": the profile is fitted again with the "
        "code's period and duty as Gaussian priors of its tolerances (the same exposure, clip, offset prior and blur "
        "prior as the free fit `fitted`; blur_prior_sigma_lines 0 when the blur was held fixed) and compared with "
        "the free fit. The decoder's ID test when stripe_id_test is on.");

  // ---- Simulator ------------------------------------------------------------------------
  py::class_<Distractor> dis(m, "Distractor", "A light source not in the LED map (what a decoder must reject).");
  py::enum_<Distractor::Kind>(dis, "Kind")
      .value("UNMODULATED_LAMP", Distractor::Kind::kUnmodulatedLamp)
      .value("WINDOW", Distractor::Kind::kWindow)
      .value("REFLECTION", Distractor::Kind::kReflection);
  def_kwargs_init<Distractor>(dis);
  dis.def_readwrite("kind", &Distractor::kind)
      .def_readwrite("position", &Distractor::position)
      .def_readwrite("radius_m", &Distractor::radius_m)
      .def_readwrite("size_m", &Distractor::size_m)
      .def_readwrite("yaw_rad", &Distractor::yaw_rad)
      .def_readwrite("brightness", &Distractor::brightness)
      .def_readwrite("source_lamp", &Distractor::source_lamp)
      .def_readwrite("blur_sigma_px", &Distractor::blur_sigma_px);

  // Real optics (lamp_optics.hpp; docs/simulator.md "Real optics"): all off by default.
  auto lrad = py::class_<LampRadiance>(
      m, "LampRadiance",
      "Radiance across a lamp's face: base(rho) (1 + unevenness cos theta) + centre_gain exp(-rho^2 / 2 centre_width^2) "
      "+ ring_gain exp(-(rho - ring_radius)^2 / 2 ring_width^2), base = 1 - (1 - edge_level) rho^2; rho in lamp radii. "
      "The defaults are a uniform disk.");
  def_kwargs_init<LampRadiance>(lrad);
  lrad.def_readwrite("centre_gain", &LampRadiance::centre_gain, "A bright centre, >= 0.")
      .def_readwrite("centre_width", &LampRadiance::centre_width, "Lamp radii, > 0.")
      .def_readwrite("ring_gain", &LampRadiance::ring_gain, "A reflector's bright ring, >= 0.")
      .def_readwrite("ring_radius", &LampRadiance::ring_radius, "Lamp radii, (0, 1].")
      .def_readwrite("ring_width", &LampRadiance::ring_width, "Lamp radii, > 0.")
      .def_readwrite("edge_level", &LampRadiance::edge_level, "Base level at the rim relative to the centre, [0, 1].")
      .def_readwrite("unevenness", &LampRadiance::unevenness, "Amplitude of the angular variation, [0, 1).")
      .def("is_uniform", &LampRadiance::is_uniform, "True for the uniform disk (the default).");
  m.def("lamp_radiance", &lamp_radiance, py::arg("radiance"), py::arg("rho"), py::arg("theta_rad"),
        "Relative radiance L(rho, theta) of the pattern (theta relative to the lamp's own angle).");
  auto glare = py::class_<GlarePsf>(
      m, "GlarePsf",
      "Glare halo applied to every source before the readout (so the stripes cross it): (1 - halo_fraction) G + "
      "halo_fraction (M * G), M the Moffat profile (1 + r^2 / halo_width_px^2)^-halo_beta, truncated at 1/1000 of "
      "its peak and normalised.");
  def_kwargs_init<GlarePsf>(glare);
  glare.def_readwrite("halo_fraction", &GlarePsf::halo_fraction, "Share of the light in the halo, [0, 1); 0 = none.")
      .def_readwrite("halo_width_px", &GlarePsf::halo_width_px, "Moffat alpha, pixels, (0, 200].")
      .def_readwrite("halo_beta", &GlarePsf::halo_beta, "Moffat tail exponent, (1, 10].")
      .def("enabled", &GlarePsf::enabled, "True when halo_fraction > 0.");
  m.def("glare_halo_radius_px", &glare_halo_radius_px, py::arg("glare"),
        "Radius of the truncated halo kernel, pixels (0 when the halo is off).");
  m.def("glare_halo_profile", &glare_halo_profile, py::arg("glare"), py::arg("r_px"),
        "The normalised, truncated halo profile at distance r_px (sums to 1 over the pixel grid).");
  auto resp = py::class_<CameraResponse>(
      m, "CameraResponse",
      "Camera output beyond the raw sensor: vignetting (1 + a q^2)^-2 with 1 - vignetting_loss at the farthest "
      "corner, per-channel colours of lamps and ambient (3 channels), tone curve v^(1/gamma).");
  def_kwargs_init<CameraResponse>(resp);
  resp.def_readwrite("vignetting_loss", &CameraResponse::vignetting_loss, "Illumination lost at the farthest corner, [0, 1).")
      .def_readwrite("gamma", &CameraResponse::gamma, "Tone curve exponent, [1, 4]; 1 = linear.")
      .def_readwrite("lamp_colour_bgr", &CameraResponse::lamp_colour_bgr, "Per-channel gains (B, G, R) of the lamps' light.")
      .def_readwrite("ambient_colour_bgr", &CameraResponse::ambient_colour_bgr, "Per-channel gains (B, G, R) of the ambient.")
      .def("is_identity", &CameraResponse::is_identity, "True for the raw sensor output (the default).");
  m.def("vignetting_factor", &vignetting_factor, py::arg("response"), py::arg("q"),
        "V at normalised distance q (1 = the farthest image corner) from the principal point.");

  auto rop = py::class_<RenderOptions>(m, "RenderOptions", "How render_frame draws a frame (docs/simulator.md).");
  def_kwargs_init<RenderOptions>(rop);
  rop.def_readwrite("bit_depth", &RenderOptions::bit_depth, "8 or 16.")
      .def_readwrite("channels", &RenderOptions::channels, "1 (grey) or 3 (BGR).")
      .def_readwrite("supersample", &RenderOptions::supersample)
      .def_readwrite("exposure_s", &RenderOptions::exposure_s)
      .def_readwrite("lamp_brightness", &RenderOptions::lamp_brightness)
      .def_readwrite("ambient", &RenderOptions::ambient)
      .def_readwrite("blur_sigma_px", &RenderOptions::blur_sigma_px)
      .def_readwrite("isp_blur_sigma_px", &RenderOptions::isp_blur_sigma_px)
      .def_readwrite("read_noise", &RenderOptions::read_noise)
      .def_readwrite("full_well_electrons", &RenderOptions::full_well_electrons)
      .def_readwrite("gain", &RenderOptions::gain)
      .def_readwrite("phase_seed", &RenderOptions::phase_seed)
      .def_readwrite("distractors", &RenderOptions::distractors, "List of Distractor (a copy; assign to replace).")
      .def_readwrite("radiance", &RenderOptions::radiance, "LampRadiance of each map lamp's face (a copy; assign to replace).")
      .def_readwrite("glare", &RenderOptions::glare, "GlarePsf around every source (a copy; assign to replace).")
      .def_readwrite("response", &RenderOptions::response, "CameraResponse (a copy; assign to replace).");

  py::class_<LampTruth>(m, "LampTruth", "Ground truth of one map lamp in one rendered frame.")
      .def_readonly("map_index", &LampTruth::map_index)
      .def_readonly("id", &LampTruth::id)
      .def_readonly("in_front", &LampTruth::in_front)
      .def_readonly("visible", &LampTruth::visible)
      .def_readonly("on_border", &LampTruth::on_border)
      .def_readonly("ellipse", &LampTruth::ellipse, "The lamp's image ellipse, distorted pixels.")
      .def_readonly("conic_undistorted", &LampTruth::conic_undistorted, "Exact conic in ideal pixels.")
      .def_readonly("center_px", &LampTruth::center_px, "Image of the disk centre, distorted pixels.")
      .def_readonly("stripe_period_lines", &LampTruth::stripe_period_lines)
      .def_readonly("phase", &LampTruth::phase)
      .def_readonly("frequency_hz", &LampTruth::frequency_hz)
      .def_readonly("duty_cycle", &LampTruth::duty_cycle)
      .def_readonly("lit_first_line", &LampTruth::lit_first_line,
                    "First in-frame line on which the lamp's full-on light lifts a stored value by >= 0.1 of full "
                    "scale above the ambient (halo included); -1 when none.")
      .def_readonly("lit_last_line", &LampTruth::lit_last_line, "Last such line; -1 when none.")
      .def_readonly("radiance_angle_rad", &LampTruth::radiance_angle_rad, "Direction of the lamp's unevenness.")
      .def("__repr__", [](const LampTruth& t) {
        std::ostringstream os;
        os << "LampTruth(id='" << t.id << "', visible=" << (t.visible ? "True" : "False")
           << ", center_px=" << fmt_vec(t.center_px) << ", a=" << t.ellipse.semi_major << ")";
        return os.str();
      });

  py::class_<RenderedFrame>(m, "RenderedFrame", "A rendered frame and the truth of every map lamp in it.")
      .def_property_readonly(
          "image", [](py::object self) { return image_view_numpy(self.cast<const RenderedFrame&>().image, self); },
          "The image as numpy (H x W or H x W x 3, uint8/uint16), a view that keeps this frame alive.")
      .def_property_readonly(
          "lamps", [](py::object self) { return ref_list(self.cast<const RenderedFrame&>().lamps, self); },
          "One LampTruth per map lamp, in map order.")
      .def("__repr__", [](const RenderedFrame& f) {
        int vis = 0;
        for (const auto& l : f.lamps) vis += l.visible;
        std::ostringstream os;
        os << "RenderedFrame(" << f.image.width << "x" << f.image.height << "x" << f.image.channels << ", "
           << (f.image.depth == PixelDepth::k8U ? "uint8" : "uint16") << ", " << vis << " lamps visible)";
        return os.str();
      });

  m.def("pwm_on_fraction", &pwm_on_fraction, py::arg("c0"), py::arg("width_cycles"), py::arg("duty"),
        "Fraction of the window [c0, c0 + width] (PWM cycles) during which the square wave is on.");
  m.def("render_frame", &render_frame, py::arg("camera"), py::arg("leds"), py::arg("map_from_cam"),
        py::arg("frame_time_s") = 0.0, py::arg("options") = RenderOptions{}, py::arg("seed") = 0,
        py::call_guard<py::gil_scoped_release>(),
        "Renders one rolling-shutter frame with exact ground truth. Deterministic by seed; releases the GIL. "
        "Raises ValueError for an invalid camera, map or options.");

  auto an = py::class_<AttitudeNoise>(m, "AttitudeNoise", "Errors of the simulated angle sensor.");
  def_kwargs_init<AttitudeNoise>(an);
  an.def_readwrite("gravity_sigma_rad", &AttitudeNoise::gravity_sigma_rad)
      .def_readwrite("yaw_sigma_rad", &AttitudeNoise::yaw_sigma_rad)
      .def_readwrite("correlation_time_s", &AttitudeNoise::correlation_time_s)
      .def_readwrite("white_fraction", &AttitudeNoise::white_fraction);

  py::class_<Trajectory> tr(m, "Trajectory", "The simulated camera's path (static poses or a walk).");
  py::enum_<Trajectory::Kind>(tr, "Kind").value("STATIC", Trajectory::Kind::kStatic).value("WALK", Trajectory::Kind::kWalk);
  def_kwargs_init<Trajectory>(tr);
  tr.def_readwrite("kind", &Trajectory::kind)
      .def_readwrite("poses", &Trajectory::poses, "List of Pose (a copy; assign to replace).")
      .def_readwrite("frames_per_pose", &Trajectory::frames_per_pose)
      .def_property(
          "waypoints", [](const Trajectory& t) { return rows3(t.waypoints); },
          [](Trajectory& t, const py::object& p) { t.waypoints = numpy_to_points3(p); }, "N x 3 walk polyline.")
      .def_readwrite("speed_mps", &Trajectory::speed_mps)
      .def_readwrite("max_tilt_rad", &Trajectory::max_tilt_rad)
      .def_readwrite("sway_period_s", &Trajectory::sway_period_s);

  auto sc = py::class_<SimulationScene>(m, "SimulationScene", "A scene vlcloc_simulate runs (docs/simulator.md).");
  def_kwargs_init<SimulationScene>(sc);
  sc.def_readwrite("name", &SimulationScene::name)
      .def_readwrite("camera", &SimulationScene::camera)
      .def_readwrite("leds", &SimulationScene::leds)
      .def_readwrite("render", &SimulationScene::render)
      .def_readwrite("trajectory", &SimulationScene::trajectory)
      .def_readwrite("frame_rate_hz", &SimulationScene::frame_rate_hz)
      .def_readwrite("frames", &SimulationScene::frames, "0: the default count.")
      .def_readwrite("start_time_s", &SimulationScene::start_time_s)
      .def_readwrite("write_imu", &SimulationScene::write_imu)
      .def_readwrite("imu_rate_hz", &SimulationScene::imu_rate_hz)
      .def_readwrite("attitude_noise", &SimulationScene::attitude_noise)
      .def_property(
          "image_format",
          [](const SimulationScene& s) { return s.image_format == SimulationScene::ImageFormat::kJpeg ? "jpeg" : "png"; },
          [](SimulationScene& s, const std::string& f) {
            if (f == "png") s.image_format = SimulationScene::ImageFormat::kPng;
            else if (f == "jpeg") s.image_format = SimulationScene::ImageFormat::kJpeg;
            else throw py::value_error("image_format must be 'png' or 'jpeg'");
          },
          "'png' (default) or 'jpeg' frame files.")
      .def_readwrite("jpeg_quality", &SimulationScene::jpeg_quality, "JPEG quality, [1, 100].")
      .def("__repr__", [](const SimulationScene& s) {
        return "SimulationScene(name='" + s.name + "', " + std::to_string(s.leds.lamps.size()) + " lamps, " +
               std::to_string(scene_frame_count(s)) + " frames)";
      });
  m.def("trajectory_pose", &trajectory_pose, py::arg("trajectory"), py::arg("frame_rate_hz"), py::arg("t_s"),
        "Pose of the camera at t_s seconds since the first frame.");
  m.def("scene_frame_count", &scene_frame_count, py::arg("scene"), "Number of frames the scene renders.");
  m.def("simulation_preset_names", &simulation_preset_names, "Names of the built-in scenes.");
  m.def("simulation_preset", &simulation_preset, py::arg("name"), "A built-in scene (ValueError for an unknown name).");
  m.def("simulation_preset_description", &simulation_preset_description, py::arg("name"),
        "One line saying what the preset renders (ValueError for an unknown name).");
  m.def("load_simulation_scene", &load_simulation_scene, py::arg("path"),
        "Reads a scene YAML file (DatasetError names file, line and field).");
  py::class_<SimulationSummary>(m, "SimulationSummary", "What simulate_dataset wrote.")
      .def_readonly("frames", &SimulationSummary::frames)
      .def_readonly("imu_samples", &SimulationSummary::imu_samples)
      .def_readonly("mean_lamps_visible", &SimulationSummary::mean_lamps_visible)
      .def_readonly("frames_without_lamp", &SimulationSummary::frames_without_lamp)
      .def("__repr__", [](const SimulationSummary& s) {
        std::ostringstream os;
        os << "SimulationSummary(frames=" << s.frames << ", imu_samples=" << s.imu_samples
           << ", mean_lamps_visible=" << s.mean_lamps_visible << ", frames_without_lamp=" << s.frames_without_lamp
           << ")";
        return os.str();
      });
  m.def(
      "simulate_dataset",
      [](const SimulationScene& scene, const std::string& out_dir, std::uint64_t seed, int frames_override,
         const py::object& progress) {
        auto cb = threadsafe_callback<int, int>(progress);
        py::gil_scoped_release release;
        return simulate_dataset(scene, out_dir, seed, frames_override, cb);
      },
      py::arg("scene"), py::arg("out_dir"), py::arg("seed") = 0, py::arg("frames_override") = 0,
      py::arg("progress") = py::none(),
      "Writes a dataset folder (+ truth.csv). progress(done, total) is called after each frame. Releases the GIL.");

  // ---- Dataset ----------------------------------------------------------------------------
  py::enum_<CalibrationFormat>(m, "CalibrationFormat", "Calibration file layout load_camera_file found.")
      .value("OPENCV", CalibrationFormat::kOpenCV)
      .value("ROS", CalibrationFormat::kROS)
      .value("KALIBR", CalibrationFormat::kKalibr);
  py::class_<CameraFile>(m, "CameraFile", "A camera read from a calibration file and the format found.")
      .def_readonly("camera", &CameraFile::camera)
      .def_readonly("format", &CameraFile::format);
  m.def("load_camera_file", &load_camera_file, py::arg("path"),
        "Reads an OpenCV, ROS or Kalibr calibration (+ rolling-shutter keys). Raises DatasetError.");
  m.def("load_camera", &load_camera, py::arg("path"), "Reads a camera calibration. Raises DatasetError.");
  m.def("save_camera", &save_camera, py::arg("camera"), py::arg("path"), "Writes OpenCV FileStorage YAML.");
  m.def("load_led_map", &load_led_map, py::arg("path"), "Reads leds.yaml. Raises DatasetError.");
  m.def("save_led_map", &save_led_map, py::arg("map"), py::arg("path"), "Writes leds.yaml.");

  py::class_<FrameRecord>(m, "FrameRecord", "frames.csv row.")
      .def(py::init([](std::int64_t t, std::string f) { return FrameRecord{t, std::move(f)}; }),
           py::arg("timestamp_ns") = 0, py::arg("filename") = "")
      .def_readwrite("timestamp_ns", &FrameRecord::timestamp_ns, "Start of exposure of line 0.")
      .def_readwrite("filename", &FrameRecord::filename, "Relative to DATASET/frames/; 'NAME#INDEX' names a video frame.")
      .def_readonly("line", &FrameRecord::line, "Its line in frames.csv (1-based; 0 when not read from a file).")
      .def("__repr__", [](const FrameRecord& f) {
        return "FrameRecord(timestamp_ns=" + std::to_string(f.timestamp_ns) + ", filename='" + f.filename + "')";
      });
  py::class_<AttitudeSample>(m, "AttitudeSample", "imu.csv row: R_enu_cam as a quaternion [w, x, y, z].")
      .def(py::init([](std::int64_t t, const Eigen::Vector4d& q) { return AttitudeSample{t, wxyz_to_quat(q)}; }),
           py::arg("timestamp_ns") = 0, py::arg("q_enu_cam") = Eigen::Vector4d(1, 0, 0, 0))
      .def_readwrite("timestamp_ns", &AttitudeSample::timestamp_ns)
      .def_property(
          "q_enu_cam", [](const AttitudeSample& s) { return quat_to_wxyz(s.q_enu_cam); },
          [](AttitudeSample& s, const Eigen::Vector4d& q) { s.q_enu_cam = wxyz_to_quat(q); }, "[w, x, y, z].");
  py::class_<GroundTruthSample>(m, "GroundTruthSample", "groundtruth.csv row.")
      .def(py::init([](std::int64_t t, const Pose& p) { return GroundTruthSample{t, p}; }),
           py::arg("timestamp_ns") = 0, py::arg("map_from_cam") = Pose{})
      .def_readwrite("timestamp_ns", &GroundTruthSample::timestamp_ns)
      .def_readwrite("map_from_cam", &GroundTruthSample::map_from_cam);

  py::class_<Dataset>(m, "Dataset",
                      "A dataset folder's index (not the images). List fields are copies; the *_ns/_positions/"
                      "_quaternions properties are numpy arrays (quaternions [w, x, y, z]).")
      .def(py::init<>())
      .def_readwrite("root", &Dataset::root)
      .def_readwrite("camera", &Dataset::camera)
      .def_readwrite("camera_format", &Dataset::camera_format)
      .def_readwrite("leds", &Dataset::leds)
      .def_readwrite("frames", &Dataset::frames)
      .def_readwrite("imu", &Dataset::imu)
      .def_readwrite("groundtruth", &Dataset::groundtruth)
      .def_property_readonly("has_imu", &Dataset::has_imu)
      .def_property_readonly("has_groundtruth", &Dataset::has_groundtruth)
      .def("frame_path", &Dataset::frame_path, py::arg("i"), "root/frames/filename of frame i (IndexError).")
      .def_property_readonly(
          "frame_timestamps_ns",
          [](const Dataset& d) {
            Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> t(static_cast<Eigen::Index>(d.frames.size()));
            for (std::size_t i = 0; i < d.frames.size(); ++i) t[static_cast<Eigen::Index>(i)] = d.frames[i].timestamp_ns;
            return t;
          },
          "int64 array of the frames' timestamps.")
      .def_property_readonly(
          "groundtruth_timestamps_ns",
          [](const Dataset& d) {
            Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> t(static_cast<Eigen::Index>(d.groundtruth.size()));
            for (std::size_t i = 0; i < d.groundtruth.size(); ++i)
              t[static_cast<Eigen::Index>(i)] = d.groundtruth[i].timestamp_ns;
            return t;
          })
      .def_property_readonly(
          "groundtruth_positions",
          [](const Dataset& d) {
            std::vector<Eigen::Vector3d> p;
            for (const auto& g : d.groundtruth) p.push_back(g.map_from_cam.t);
            return rows3(p);
          },
          "N x 3 true optical centres.")
      .def_property_readonly(
          "groundtruth_quaternions",
          [](const Dataset& d) {
            Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> q(static_cast<Eigen::Index>(d.groundtruth.size()), 4);
            for (std::size_t i = 0; i < d.groundtruth.size(); ++i)
              q.row(static_cast<Eigen::Index>(i)) = quat_to_wxyz(d.groundtruth[i].map_from_cam.quaternion()).transpose();
            return q;
          },
          "N x 4 true q_map_cam, [w, x, y, z].")
      .def("__repr__", [](const Dataset& d) {
        return "Dataset(root='" + d.root + "', " + std::to_string(d.frames.size()) + " frames, " +
               std::to_string(d.leds.lamps.size()) + " lamps, imu=" + (d.has_imu() ? "True" : "False") +
               ", groundtruth=" + (d.has_groundtruth() ? "True" : "False") + ")";
      });
  m.def("read_dataset", &read_dataset, py::arg("dir"), "Reads and checks a dataset folder's index. Raises DatasetError.");
  m.def("write_dataset_index", &write_dataset_index, py::arg("dir"), py::arg("dataset"),
        "Writes camera.yaml, leds.yaml and the CSV files.");
  m.def(
      "interpolate_attitude",
      [](const std::vector<AttitudeSample>& s, std::int64_t t) -> std::optional<Eigen::Vector4d> {
        const auto q = interpolate_attitude(s, t);
        if (!q) return std::nullopt;
        return quat_to_wxyz(*q);
      },
      py::arg("samples"), py::arg("t_ns"), "Slerped R_enu_cam [w, x, y, z] at t_ns, or None outside the samples.");
  m.def("groundtruth_at", &groundtruth_at, py::arg("dataset"), py::arg("t_ns"),
        "The ground-truth pose within 1 ms of t_ns, or None.");
  m.def(
      "read_image",
      [](const std::string& path, bool grey) {
        Image img;
        {
          py::gil_scoped_release release;
          img = read_image(path, grey ? ImageReadMode::kGrey : ImageReadMode::kAsStored);
        }
        return image_to_numpy(std::move(img));
      },
      py::arg("path"), py::arg("grey") = false,
      "Reads a still (PNG, JPEG, TIFF) as stored (8/16-bit, grey/BGR/BGRA) into numpy; grey=True: one channel "
      "(colour through the decoder's BGR2GRAY). Raises DatasetError.");
  m.def(
      "write_png", [](const std::string& path, const py::object& image) { write_png(path, image_from_numpy(image)); },
      py::arg("path"), py::arg("image"), "Writes a numpy image (uint8/uint16, 1/3/4 channels) as PNG.");
  m.def(
      "tum_line",
      [](std::int64_t t, const Pose& p) {
        std::ostringstream os;
        write_tum(os, t, p);
        return os.str();
      },
      py::arg("timestamp_ns"), py::arg("map_from_cam"), "One TUM line 'timestamp_s x y z qx qy qz qw\\n'.");

  // ---- Localizer ----------------------------------------------------------------------------
  py::enum_<SolverChoice>(m, "SolverChoice", "Which solver family the Localizer uses.")
      .value("PATENT", SolverChoice::kPatent, "the patent's closed form; orientation from the sensor")
      .value("EXACT", SolverChoice::kExact, "the exact gravity-aware closed forms")
      .value("REFINED", SolverChoice::kRefined, "exact, then the Ceres refinement (exact without Ceres)");
  py::enum_<LocalizationMethod>(m, "LocalizationMethod", "The method that produced a pose.")
      .value("NONE", LocalizationMethod::kNone)
      .value("PATENT_TWO_LED", LocalizationMethod::kPatentTwoLed)
      .value("TWO_LED_GRAVITY", LocalizationMethod::kTwoLedGravity)
      .value("MULTI_LED_GRAVITY", LocalizationMethod::kMultiLedGravity)
      .value("ONE_LED_COMPASS", LocalizationMethod::kOneLedCompass)
      .value("PNP_NO_ATTITUDE", LocalizationMethod::kPnpNoAttitude)
      .value("MIXED_CONICS_CENTRES", LocalizationMethod::kMixedConicsCentres)
      .value("PNP_CENTRES", LocalizationMethod::kPnpCentres)
      .value("UP2P_CENTRES", LocalizationMethod::kUp2pCentres)
      .def_property_readonly("text", [](LocalizationMethod x) { return std::string(to_string(x)); });
  m.def(
      "parse_solver_choice", [](const std::string& s) { return parse_solver_choice(s); }, py::arg("name"),
      "'patent', 'exact', 'refined' -> SolverChoice; None otherwise.");

  auto lo = py::class_<LocalizerOptions>(m, "LocalizerOptions", "Options of the Localizer (nested option structs).");
  def_kwargs_init<LocalizerOptions>(lo);
  lo.def_readwrite("solver", &LocalizerOptions::solver)
      .def_readwrite("decoder", &LocalizerOptions::decoder)
      .def_readwrite("exact", &LocalizerOptions::exact)
      .def_readwrite("refinement", &LocalizerOptions::refinement)
      .def_readwrite("patent", &LocalizerOptions::patent)
      .def_readwrite("gravity_sigma_rad", &LocalizerOptions::gravity_sigma_rad)
      .def_readwrite("yaw_sigma_rad", &LocalizerOptions::yaw_sigma_rad)
      .def_readwrite("use_tracking", &LocalizerOptions::use_tracking)
      .def_readwrite("full_search_every", &LocalizerOptions::full_search_every)
      .def_readwrite("use_border_lamps", &LocalizerOptions::use_border_lamps)
      .def_readwrite("per_line_motion", &LocalizerOptions::per_line_motion,
                     "The time model: each lamp seen from the pose at its lines' time (False: one pose).")
      .def_readwrite("track_max_gap_s", &LocalizerOptions::track_max_gap_s,
                     "The track's velocity only from poses at most this far apart in turn (and from this frame).")
      .def_readwrite("acceleration_sigma_mps2", &LocalizerOptions::acceleration_sigma_mps2)
      .def_readwrite("motion_significance", &LocalizerOptions::motion_significance,
                     "Chi-square (3 dof) tail probability for using the track's rotation rate (without the sensor).")
      .def_readwrite("new_track_velocity_sigma_mps", &LocalizerOptions::new_track_velocity_sigma_mps);

  py::class_<LocalizationResult>(m, "LocalizationResult",
                                 "One frame's pose, or why there is none (reason, why). Never raises per frame.")
      .def_readonly("reason", &LocalizationResult::reason)
      .def_readonly("why", &LocalizationResult::why, "What happened, in one line (also on success).")
      .def_readonly("timestamp_ns", &LocalizationResult::timestamp_ns)
      .def_readonly("map_from_cam", &LocalizationResult::map_from_cam, "Camera-to-map pose (valid when ok).")
      .def_property_readonly(
          "position", [](const LocalizationResult& r) -> Eigen::Vector3d { return r.map_from_cam.t; },
          "Optical centre in the map frame (map_from_cam.t).")
      .def_property_readonly(
          "quaternion", [](const LocalizationResult& r) { return quat_to_wxyz(r.map_from_cam.quaternion()); },
          "q_map_cam as [w, x, y, z].")
      .def_readonly("covariance", &LocalizationResult::covariance,
                    "6x6 over (x, y, z, rot x, rot y, rot z), map frame, rotation on the left.")
      .def_readonly("method", &LocalizationResult::method)
      .def_readonly("refined", &LocalizationResult::refined)
      .def_readonly("lamp_ids", &LocalizationResult::lamp_ids)
      .def_readonly("centre_lamps_used", &LocalizationResult::centre_lamps_used,
                    "Of lamp_ids, the lamps used by their centre only (no usable conic).")
      .def_readonly("lamps_detected", &LocalizationResult::lamps_detected)
      .def_readonly("lamps_matched", &LocalizationResult::lamps_matched)
      .def_readonly("residual_px", &LocalizationResult::residual_px)
      .def_readonly("position_sigma_m", &LocalizationResult::position_sigma_m)
      .def_readonly("decode_ms", &LocalizationResult::decode_ms)
      .def_readonly("solve_ms", &LocalizationResult::solve_ms)
      .def_readonly("decode", &LocalizationResult::decode, "What the decoder saw.")
      .def_readonly("readout_motion", &LocalizationResult::readout_motion,
                    "The camera's motion over the readout the solution used (ReadoutMotion).")
      .def_property_readonly("ok", &LocalizationResult::ok)
      .def("__bool__", &LocalizationResult::ok)
      .def("__repr__", [](const LocalizationResult& r) {
        std::ostringstream os;
        os << "LocalizationResult(" << reason_name(r.reason);
        if (r.ok())
          os << ", t=" << fmt_vec(r.map_from_cam.t) << ", method=" << to_string(r.method)
             << ", refined=" << (r.refined ? "True" : "False") << ", lamps=" << r.lamp_ids.size()
             << ", sigma_m=" << r.position_sigma_m;
        os << ", why='" << r.why << "')";
        return os.str();
      });

  py::class_<LocalizerTrack>(m, "LocalizerTrack",
                             "Tracking state of one camera stream (owned by the caller; one per stream).")
      .def(py::init<>())
      .def_readonly("previous", &LocalizerTrack::previous, "The previous frame's DecodeResult, or None.")
      .def_readwrite("frames_since_full_search", &LocalizerTrack::frames_since_full_search)
      .def(
          "reset", [](LocalizerTrack& t) { t = LocalizerTrack{}; }, "Forgets the previous frame.");

  m.def(
      "localize_lamps",
      [](const Camera& c, const LedMap& mp, const DecodeResult& d, const std::optional<Eigen::Vector4d>& q,
         const LocalizerOptions& o) {
        const auto qq = optional_quat(q);
        py::gil_scoped_release release;
        return localize_lamps(c, mp, d, qq, o);
      },
      py::arg("camera"), py::arg("map"), py::arg("decoded"), py::arg("q_enu_cam") = py::none(),
      py::arg("options") = LocalizerOptions{},
      "Solves a pose from an already decoded frame. q_enu_cam: the angle sensor's R_enu_cam as [w, x, y, z].");

  py::class_<Localizer>(m, "Localizer",
                        "Per-frame localizer: decode, choose the solver by what is in view, refine. localize() "
                        "is thread-safe and releases the GIL.")
      .def(py::init<Camera, LedMap, LocalizerOptions>(), py::arg("camera"), py::arg("map"),
           py::arg("options") = LocalizerOptions{}, "Raises ValueError for an invalid camera or map.")
      .def(
          "localize",
          [](const Localizer& L, const py::object& image, std::int64_t t_ns, const std::optional<Eigen::Vector4d>& q,
             LocalizerTrack* track, const std::optional<ReadoutMotion>& sensor_rotation) {
            py::array holder;
            const ImageView v = numpy_to_view(image, holder);
            const auto qq = optional_quat(q);
            py::gil_scoped_release release;
            return L.localize(v, t_ns, qq, sensor_rotation, track);
          },
          py::arg("image"), py::arg("timestamp_ns") = 0, py::arg("q_enu_cam") = py::none(),
          py::arg("track") = nullptr, py::arg("sensor_rotation") = py::none(),
          "Pose of one frame. image: numpy H x W (x C), uint8/uint16; q_enu_cam: angle sensor R_enu_cam as "
          "[w, x, y, z] or None; track: a LocalizerTrack to track lamps between frames; sensor_rotation: "
          "the sensor's rotation over the readout (readout_rotation_from_imu) or None.")
      .def_property_readonly("camera", &Localizer::camera)
      .def_property_readonly("map", &Localizer::map)
      .def_property_readonly("options", &Localizer::options);

  // ---- Replay -------------------------------------------------------------------------------
  py::class_<ReplayOptions>(m, "ReplayOptions", "Options of replay_dataset.")
      .def(py::init([](const LocalizerOptions& lo, int threads, bool keep, const py::object& progress) {
             ReplayOptions o;
             o.localizer = lo;
             o.threads = threads;
             o.keep_decodes = keep;
             o.progress = threadsafe_callback<std::size_t, std::size_t>(progress);
             return o;
           }),
           py::arg("localizer") = LocalizerOptions{}, py::arg("threads") = 0, py::arg("keep_decodes") = false,
           py::arg("progress") = py::none(),
           "threads: 0 = all cores; progress(done, total) is called (serialised) from worker threads.")
      .def_readwrite("localizer", &ReplayOptions::localizer)
      .def_readwrite("threads", &ReplayOptions::threads)
      .def_readwrite("keep_decodes", &ReplayOptions::keep_decodes)
      .def_property(
          "progress", [](const ReplayOptions& o) { return static_cast<bool>(o.progress); },
          [](ReplayOptions& o, const py::object& f) { o.progress = threadsafe_callback<std::size_t, std::size_t>(f); },
          "Set a callable progress(done, total) or None; reads back whether one is set.");

  py::class_<FrameOutcome>(m, "FrameOutcome", "One replayed frame.")
      .def_readonly("index", &FrameOutcome::index)
      .def_readonly("timestamp_ns", &FrameOutcome::timestamp_ns)
      .def_readonly("filename", &FrameOutcome::filename)
      .def_readonly("result", &FrameOutcome::result)
      .def_readonly("image_read", &FrameOutcome::image_read)
      .def_readonly("attitude_used", &FrameOutcome::attitude_used)
      .def_readonly("warning", &FrameOutcome::warning)
      .def_readonly("read_ms", &FrameOutcome::read_ms)
      .def_readonly("position_error_m", &FrameOutcome::position_error_m, "Against groundtruth.csv, or None.")
      .def_readonly("yaw_error_rad", &FrameOutcome::yaw_error_rad, "Against groundtruth.csv, or None.")
      .def("__repr__", [](const FrameOutcome& f) {
        std::ostringstream os;
        os << "FrameOutcome(index=" << f.index << ", " << reason_name(f.result.reason);
        if (f.position_error_m) os << ", position_error_m=" << *f.position_error_m;
        if (!f.warning.empty()) os << ", warning='" << f.warning << "'";
        os << ")";
        return os.str();
      });

  py::class_<ErrorStats>(m, "ErrorStats", "count, median, p90, max, rmse of an error.")
      .def_readonly("count", &ErrorStats::count)
      .def_readonly("median", &ErrorStats::median)
      .def_readonly("p90", &ErrorStats::p90)
      .def_readonly("max", &ErrorStats::max)
      .def_readonly("rmse", &ErrorStats::rmse)
      .def("to_dict", &stats_dict)
      .def("__repr__", [](const ErrorStats& s) {
        std::ostringstream os;
        os << "ErrorStats(count=" << s.count << ", median=" << s.median << ", p90=" << s.p90 << ", max=" << s.max
           << ", rmse=" << s.rmse << ")";
        return os.str();
      });
  m.def("error_stats", &error_stats, py::arg("values"), "count/median/p90/max/rmse of a list of errors.");

  py::class_<ReplaySummary>(m, "ReplaySummary", "Coverage, accuracy against the truth, speed.")
      .def_readonly("frames", &ReplaySummary::frames)
      .def_readonly("localized", &ReplaySummary::localized)
      .def_readonly("frames_with_2plus_lamps", &ReplaySummary::frames_with_2plus_lamps)
      .def_readonly("localized_with_2plus_lamps", &ReplaySummary::localized_with_2plus_lamps)
      .def_readonly("unreadable_images", &ReplaySummary::unreadable_images)
      .def_readonly("has_groundtruth", &ReplaySummary::has_groundtruth)
      .def_readonly("position_error_m", &ReplaySummary::position_error_m)
      .def_readonly("yaw_error_deg", &ReplaySummary::yaw_error_deg)
      .def_readonly("wall_s", &ReplaySummary::wall_s)
      .def_readonly("frames_per_s", &ReplaySummary::frames_per_s)
      .def_readonly("read_s", &ReplaySummary::read_s)
      .def_readonly("decode_s", &ReplaySummary::decode_s)
      .def_readonly("solve_s", &ReplaySummary::solve_s)
      .def_readonly("threads", &ReplaySummary::threads)
      .def_readonly("solver", &ReplaySummary::solver)
      .def_property_readonly("coverage", &ReplaySummary::coverage)
      .def_property_readonly("coverage_2plus", &ReplaySummary::coverage_2plus)
      .def("to_dict", &summary_dict, "The summary as a dict (nested dicts for the error stats).")
      .def("__str__", &summary_text)
      .def("__repr__", [](const ReplaySummary& s) {
        std::ostringstream os;
        os << "ReplaySummary(frames=" << s.frames << ", localized=" << s.localized << ", coverage=" << s.coverage()
           << ", position_error_median_m=" << s.position_error_m.median << ", frames_per_s=" << s.frames_per_s
           << ")";
        return os.str();
      });

  py::class_<ReplayResult>(m, "ReplayResult",
                           "Per-frame outcomes (frames) plus numpy columns and the summary. Frames that were not "
                           "localized have ok False, position 0 and quaternion [1, 0, 0, 0]; errors that are not "
                           "available are 0 with has_error False.")
      .def_property_readonly(
          "frames", [](py::object self) { return ref_list(self.cast<const ReplayResult&>().frames, self); },
          "List of FrameOutcome, in frame order.")
      .def_readonly("summary", &ReplayResult::summary)
      .def_property_readonly(
          "timestamps_ns",
          [](const ReplayResult& r) {
            Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> t(static_cast<Eigen::Index>(r.frames.size()));
            for (std::size_t i = 0; i < r.frames.size(); ++i) t[static_cast<Eigen::Index>(i)] = r.frames[i].timestamp_ns;
            return t;
          },
          "int64 [N].")
      .def_property_readonly(
          "positions",
          [](const ReplayResult& r) {
            std::vector<Eigen::Vector3d> p;
            for (const auto& f : r.frames) p.push_back(f.result.ok() ? f.result.map_from_cam.t : Eigen::Vector3d::Zero());
            return rows3(p);
          },
          "N x 3 optical centres (0 where not ok).")
      .def_property_readonly(
          "quaternions",
          [](const ReplayResult& r) {
            Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> q(static_cast<Eigen::Index>(r.frames.size()), 4);
            for (std::size_t i = 0; i < r.frames.size(); ++i)
              q.row(static_cast<Eigen::Index>(i)) =
                  r.frames[i].result.ok() ? quat_to_wxyz(r.frames[i].result.map_from_cam.quaternion()).transpose()
                                          : Eigen::RowVector4d(1.0, 0.0, 0.0, 0.0);
            return q;
          },
          "N x 4 q_map_cam [w, x, y, z] ([1, 0, 0, 0] where not ok).")
      .def_property_readonly(
          "ok",
          [](const ReplayResult& r) {
            Eigen::Matrix<bool, Eigen::Dynamic, 1> ok(static_cast<Eigen::Index>(r.frames.size()));
            for (std::size_t i = 0; i < r.frames.size(); ++i) ok[static_cast<Eigen::Index>(i)] = r.frames[i].result.ok();
            return ok;
          },
          "bool [N]: the frame was localized.")
      .def_property_readonly(
          "reasons",
          [](const ReplayResult& r) {
            std::vector<Reason> v;
            for (const auto& f : r.frames) v.push_back(f.result.reason);
            return v;
          },
          "List of Reason, one per frame.")
      .def_property_readonly(
          "position_errors_m",
          [](const ReplayResult& r) {
            Eigen::VectorXd e(static_cast<Eigen::Index>(r.frames.size()));
            for (std::size_t i = 0; i < r.frames.size(); ++i)
              e[static_cast<Eigen::Index>(i)] = r.frames[i].position_error_m.value_or(0.0);
            return e;
          },
          "float [N] position error against the truth, metres (0 where has_error is False).")
      .def_property_readonly(
          "yaw_errors_rad",
          [](const ReplayResult& r) {
            Eigen::VectorXd e(static_cast<Eigen::Index>(r.frames.size()));
            for (std::size_t i = 0; i < r.frames.size(); ++i)
              e[static_cast<Eigen::Index>(i)] = r.frames[i].yaw_error_rad.value_or(0.0);
            return e;
          },
          "float [N] yaw error, radians (0 where has_error is False).")
      .def_property_readonly(
          "has_error",
          [](const ReplayResult& r) {
            Eigen::Matrix<bool, Eigen::Dynamic, 1> h(static_cast<Eigen::Index>(r.frames.size()));
            for (std::size_t i = 0; i < r.frames.size(); ++i)
              h[static_cast<Eigen::Index>(i)] = r.frames[i].position_error_m.has_value();
            return h;
          },
          "bool [N]: an error against the truth is available.")
      .def("__len__", [](const ReplayResult& r) { return r.frames.size(); })
      .def("__repr__", [](const ReplayResult& r) {
        std::ostringstream os;
        os << "ReplayResult(" << r.frames.size() << " frames, " << r.summary.localized << " localized)";
        return os.str();
      });

  m.def("replay_dataset", &replay_dataset, py::arg("dataset"), py::arg("options") = ReplayOptions{},
        py::call_guard<py::gil_scoped_release>(),
        "Replays every frame of a Dataset through the Localizer (in parallel, results in frame order). "
        "Releases the GIL.");
  m.def(
      "replay_dataset",
      [](const std::string& dir, const ReplayOptions& o) {
        py::gil_scoped_release release;
        return replay_dataset(read_dataset(dir), o);
      },
      py::arg("dataset"), py::arg("options") = ReplayOptions{},
      "Reads the dataset folder (DatasetError for broken configuration) and replays it.");
  m.def("write_tum_trajectory", &write_tum_trajectory, py::arg("path"), py::arg("result"),
        "TUM trajectory of the localized frames.");
  m.def("write_frame_table_csv", &write_frame_table_csv, py::arg("path"), py::arg("result"), "One row per frame.");
  m.def("write_report_json", &write_report_json, py::arg("path"), py::arg("result"), py::arg("dataset"),
        "The replay report as JSON.");
  m.def("summary_text", &summary_text, py::arg("summary"), "The summary as the text vlcloc_replay prints.");
  m.def("write_error_plot", &write_error_plot, py::arg("path"), py::arg("result"), py::arg("dataset"),
        "PNG with the position error over time and the trajectory from above.");
}

}  // namespace vlcloc::python
