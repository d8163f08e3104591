// Python bindings of include/vlcloc/decoder.hpp: the stripe decoder on numpy images (releases the GIL).
#include "bind.hpp"

#include <pybind11/functional.h>

#include <vlcloc/dataset.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/localizer.hpp>
#include <vlcloc/replay.hpp>
#include <vlcloc/simulator.hpp>

#include <cstring>
#include <functional>
#include <memory>
#include <sstream>

namespace vlcloc::python {

void bind_decoder(py::module_& m) {
  // ---- Decoder -------------------------------------------------------------------------
  py::enum_<ToneCurve>(m, "ToneCurve", "How a frame's stored values relate to the light (DecoderOptions.tone_curve).")
      .value("AUTO", ToneCurve::kAuto, "colour frames UNKNOWN (cameras store colour display-encoded), grey LINEAR")
      .value("LINEAR", ToneCurve::kLinear, "stored value proportional to the light (raw, machine-vision output)")
      .value("UNKNOWN", ToneCurve::kUnknown, "some monotone curve of the light (a gamma, an S-curve, tone mapping)");
  auto dopt = py::class_<DecoderOptions>(
      m, "DecoderOptions", "Options of the stripe decoder (docs/decoding.md); defaults are the library's.");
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
      .def_readwrite("coarse_search", &DecoderOptions::coarse_search,
                     "Search frames far above max_search_pixels (33 MP) coarse to fine: faster; off by default (a box "
                     "can hold one band of a bare LED's halo, read as another lamp).")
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
      .def_readonly("why", &DetectedLamp::why, "The reason in words (empty when ok).")
      .def_property_readonly("ok", &DetectedLamp::ok, "reason == Reason.OK")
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
           << ", center=" << fmt_vec(l.ellipse.center_px) << ", a=" << l.ellipse.semi_major_px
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
      .def_readonly("reason", &DecodeResult::reason, "OK (a lamp identified), UNKNOWN_LAMP, NO_LAMP or INVALID_INPUT.")
      .def_readonly("why", &DecodeResult::why, "The outcome in words.")
      .def_property_readonly("ok", &DecodeResult::ok, "reason == Reason.OK")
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
      .def_readonly("why", &LineTimeEstimate::why, "What the line time was read on, or why it was not.")
      .def_property_readonly("ok", &LineTimeEstimate::ok, "reason == Reason.OK")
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
      py::arg("image"), py::arg("lamp_frequency_hz"), py::arg("readout") = Readout::kRows, py::arg("exposure_s") = 0.0,
      py::arg("options") = DecoderOptions{},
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
      .def_readonly("reason", &StripeFit::reason,
                    "OK; INVALID_INPUT, DEGENERATE_GEOMETRY (nothing periodic) or NOT_CONVERGED.")
      .def_readonly("why", &StripeFit::why, "The failure in words (empty when ok).")
      .def_property_readonly("ok", &StripeFit::ok, "reason == Reason.OK")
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
        os << "StripeFit(ok=" << (f.ok() ? "True" : "False") << ", period_lines=" << f.period_lines
           << ", duty=" << f.duty << ", phase=" << f.phase << ", r2=" << f.r2 << ")";
        return os.str();
      });
  m.def("fit_stripe_profile", &fit_stripe_profile, py::arg("profile"), py::arg("first_line") = 0.0,
        py::arg("exposure_lines") = 0.0, py::arg("clip_level") = 0.0, py::arg("blur_sigma_lines") = 0.0,
        py::arg("off_level") = -1.0, py::arg("blur_prior_sigma_lines") = 0.0,
        "Fits a box-smoothed square wave to a line profile (exposure_lines <= 0: fitted too; off_level >= 0: "
        "the lamp's off level as a prior on the offset).");

  auto scode =
      py::class_<StripeCode>(m, "StripeCode", "A lamp's stripe code in lines, with the tolerances the map allows it.");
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
      .def_readonly("reason", &StripeHypothesis::reason, "OK, INVALID_INPUT or NOT_CONVERGED.")
      .def_readonly("why", &StripeHypothesis::why, "The failure in words (empty when ok).")
      .def_property_readonly("ok", &StripeHypothesis::ok, "reason == Reason.OK")
      .def_readonly("distance", &StripeHypothesis::distance,
                    "sqrt(max(0, cost under the code - free cost) / residual variance): about the Mahalanobis "
                    "distance of the free estimate from the code (1 = at the tolerance).")
      .def_readonly("fit", &StripeHypothesis::fit, "The profile fitted under the code.")
      .def_readonly("free_fit", &StripeHypothesis::free_fit,
                    "A deeper free minimum than `fitted` found from the code's solution (the distance is measured "
                    "from it), else None.")
      .def("__bool__", [](const StripeHypothesis& h) { return h.ok(); })
      .def("__repr__", [](const StripeHypothesis& h) {
        std::ostringstream os;
        os << "StripeHypothesis(ok=" << (h.ok() ? "True" : "False") << ", distance=" << h.distance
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
}

}  // namespace vlcloc::python
