// The lamp-map survey and the code-plan check (vlcloc/survey.hpp).
#include "bind.hpp"

#include <vlcloc/survey.hpp>

#include <sstream>

namespace vlcloc::python {

void bind_survey(py::module_& m) {
  py::enum_<LampSurveyStatus>(m, "LampSurveyStatus", "What the survey did with a lamp.")
      .value("SURVEYED", LampSurveyStatus::kSurveyed, "fitted")
      .value("ANCHOR", LampSurveyStatus::kAnchor, "surveyed: true without ground truth: held at the prior")
      .value("TOO_FEW_FRAMES", LampSurveyStatus::kTooFewFrames, "seen fully in fewer than min_frames frames: left as it was")
      .value("UNSEEN", LampSurveyStatus::kUnseen, "never identified: left as it was")
      .value("FAILED", LampSurveyStatus::kFailed, "the fit left it undefined: left as it was")
      .def_property_readonly("text", [](LampSurveyStatus s) { return std::string(to_string(s)); }, "The status in words.");

  py::class_<SurveyOptions> so(m, "SurveyOptions", "Options of survey (docs/survey.md).");
  def_kwargs_init<SurveyOptions>(so);
  so.def_readwrite("localizer", &SurveyOptions::localizer,
                   "Decoding and the starting poses; its gravity/yaw sigmas weight the angle sensor's priors.")
      .def_readwrite("rim_sigma_px", &SurveyOptions::rim_sigma_px, "1 sigma of a rim point per axis, raw pixels.")
      .def_readwrite("huber_px", &SurveyOptions::huber_px, "Huber threshold on a rim point's distance, pixels.")
      .def_readwrite("min_frames", &SurveyOptions::min_frames, "Frames a lamp must be seen fully in to be surveyed.")
      .def_readwrite("min_rim_points", &SurveyOptions::min_rim_points, "A detection with fewer rim points is not used.")
      .def_readwrite("prior_position_sigma_m", &SurveyOptions::prior_position_sigma_m,
                     "1 sigma of each coordinate of the prior map's positions, metres.")
      .def_readwrite("prior_radius_sigma", &SurveyOptions::prior_radius_sigma,
                     "1 sigma of the prior radius, relative.")
      .def_readwrite("max_iterations", &SurveyOptions::max_iterations)
      .def_readwrite("threads", &SurveyOptions::threads, "Decoding threads; 0 = all cores.")
      .def_readwrite("ignore_groundtruth", &SurveyOptions::ignore_groundtruth,
                     "Fit the poses even when groundtruth.csv is present.");

  py::class_<MeasuredCode>(m, "MeasuredCode", "A lamp's code as the camera reads it, over its detections.")
      .def_readonly("detections", &MeasuredCode::detections)
      .def_readonly("frequency_mean_hz", &MeasuredCode::frequency_mean_hz)
      .def_readonly("frequency_std_hz", &MeasuredCode::frequency_std_hz)
      .def_readonly("duty_mean", &MeasuredCode::duty_mean)
      .def_readonly("duty_std", &MeasuredCode::duty_std);

  py::class_<LampSurvey>(m, "LampSurvey", "One lamp of the survey report.")
      .def_readonly("id", &LampSurvey::id)
      .def_readonly("status", &LampSurvey::status)
      .def_readonly("why", &LampSurvey::why, "The status in words.")
      .def_readonly("prior", &LampSurvey::prior, "The lamp as in the prior map.")
      .def_readonly("surveyed", &LampSurvey::surveyed, "The lamp as written to the surveyed map.")
      .def_readonly("frames", &LampSurvey::frames, "Indices of the frames it was identified in.")
      .def_readonly("frames_used", &LampSurvey::frames_used, "Frames it was seen fully in and used by the fit.")
      .def_readonly("rim_points_used", &LampSurvey::rim_points_used)
      .def_readonly("rim_rms_px", &LampSurvey::rim_rms_px)
      .def_readonly("position_covariance", &LampSurvey::position_covariance, "3x3, m^2, from the fit.")
      .def_property_readonly("position_sigma_m", &LampSurvey::position_sigma_m, "1 sigma per axis, metres.")
      .def_readonly("radius_sigma_m", &LampSurvey::radius_sigma_m)
      .def_readonly("has_covariance", &LampSurvey::has_covariance)
      .def_readonly("shift_m", &LampSurvey::shift_m, "Distance moved from the prior position.")
      .def_readonly("code", &LampSurvey::code)
      .def("__repr__", [](const LampSurvey& l) {
        std::ostringstream os;
        os << "LampSurvey(id='" << l.id << "', " << to_string(l.status) << ", frames=" << l.frames.size()
           << ", shift_m=" << l.shift_m << ")";
        return os.str();
      });

  py::class_<SurveyResult>(m, "SurveyResult", "The surveyed map and the report.")
      .def_readonly("reason", &SurveyResult::reason)
      .def_readonly("why", &SurveyResult::why)
      .def_property_readonly("ok", &SurveyResult::ok)
      .def_readonly("used_groundtruth", &SurveyResult::used_groundtruth)
      .def_readonly("map", &SurveyResult::map, "The surveyed map (save_led_map writes it as leds.yaml).")
      .def_readonly("lamps", &SurveyResult::lamps, "One LampSurvey per map lamp, in map order.")
      .def_readonly("frames", &SurveyResult::frames)
      .def_readonly("frames_used", &SurveyResult::frames_used)
      .def_readonly("poses", &SurveyResult::poses, "Per frame: the pose used (ground truth or fitted), or None.")
      .def_readonly("rim_rms_px", &SurveyResult::rim_rms_px)
      .def_readonly("iterations", &SurveyResult::iterations)
      .def_readonly("decode_s", &SurveyResult::decode_s)
      .def_readonly("fit_s", &SurveyResult::fit_s)
      .def(
          "report_json", [](const SurveyResult& r, const Dataset& ds) { return survey_report_json(r, ds); },
          py::arg("dataset"), "The JSON report vlcloc_survey --report writes.")
      .def("summary_text", &survey_summary_text, "One line per lamp, as vlcloc_survey prints.")
      .def(
          "write_plot", [](const SurveyResult& r, const std::string& path) { write_survey_plot(path, r); },
          py::arg("path"), "PNG from above: prior, surveyed, 1 sigma, camera path.")
      .def("__repr__", [](const SurveyResult& r) {
        std::ostringstream os;
        os << "SurveyResult(" << reason_name(r.reason) << ", " << r.lamps.size() << " lamps)";
        return os.str();
      });

  m.def("survey_available", &survey_available, "Whether the survey's fits (Ceres) were built.");
  m.def("survey", &survey_dataset, py::arg("dataset"), py::arg("options") = SurveyOptions{},
        py::call_guard<py::gil_scoped_release>(),
        "Surveys a Dataset's lamps, its leds.yaml as the prior map: returns the surveyed map (`.map`) and the "
        "report (`.lamps`, `.report_json(dataset)`). Raises DatasetError without ground truth and fewer than two "
        "anchors. Releases the GIL.");
  m.def(
      "survey",
      [](const std::string& dir, const SurveyOptions& o) {
        py::gil_scoped_release release;
        return survey_dataset(read_dataset(dir), o);
      },
      py::arg("dataset"), py::arg("options") = SurveyOptions{}, "Reads the dataset folder and surveys it.");

  // ---- Code-plan check -------------------------------------------------------------
  py::class_<CodeCheckOptions> co(m, "CodeCheckOptions", "Options of check_codes.");
  def_kwargs_init<CodeCheckOptions>(co);
  co.def_readwrite("decoder", &CodeCheckOptions::decoder)
      .def_readwrite("min_radius_px", &CodeCheckOptions::min_radius_px, "Smallest lamp image radius, pixels.")
      .def_readwrite("screen_distance", &CodeCheckOptions::screen_distance,
                     "Pairs closer than this (decoder tolerance units) are rendered and decoded.")
      .def_readwrite("renders_per_lamp", &CodeCheckOptions::renders_per_lamp)
      .def_readwrite("render", &CodeCheckOptions::render)
      .def_readwrite("seed", &CodeCheckOptions::seed);

  py::class_<LampCode>(m, "LampCode", "A lamp's stripe code on the checked camera.")
      .def_readonly("id", &LampCode::id)
      .def_readonly("frequency_hz", &LampCode::frequency_hz)
      .def_readonly("duty_cycle", &LampCode::duty_cycle)
      .def_readonly("period_lines", &LampCode::period_lines)
      .def_readonly("periods_in_view", &LampCode::periods_in_view)
      .def_readonly("why", &LampCode::why, "Why it may not be read at all (too few periods, ...), or empty.");

  py::class_<CodePairCheck>(m, "CodePairCheck", "One pair of codes: distance, renders, verdict, suggestion.")
      .def_readonly("a", &CodePairCheck::a)
      .def_readonly("b", &CodePairCheck::b)
      .def_readonly("distance", &CodePairCheck::distance)
      .def_readonly("rendered", &CodePairCheck::rendered)
      .def_readonly("renders", &CodePairCheck::renders)
      .def_readonly("read_as_other", &CodePairCheck::read_as_other)
      .def_readonly("ambiguous", &CodePairCheck::ambiguous)
      .def_readonly("unread", &CodePairCheck::unread)
      .def_readonly("confused", &CodePairCheck::confused)
      .def_readonly("suggested_frequency_hz", &CodePairCheck::suggested_frequency_hz)
      .def_readonly("suggestion_verified", &CodePairCheck::suggestion_verified)
      .def_readonly("suggestion", &CodePairCheck::suggestion);

  py::class_<CodeCheckResult>(m, "CodeCheckResult", "check_codes' answer.")
      .def_readonly("lamps", &CodeCheckResult::lamps)
      .def_readonly("pairs", &CodeCheckResult::pairs, "Every pair, by increasing distance.")
      .def_readonly("line_time_s", &CodeCheckResult::line_time_s)
      .def_readonly("exposure_s", &CodeCheckResult::exposure_s)
      .def_property_readonly("confused_pairs", &CodeCheckResult::confused_pairs);

  m.def("check_codes", &check_codes, py::arg("camera"), py::arg("leds"), py::arg("options") = CodeCheckOptions{},
        py::call_guard<py::gil_scoped_release>(),
        "Which pairs of the map's codes the decoder confuses on this camera at options.min_radius_px, "
        "rendered and decoded. Releases the GIL.");
  m.def("code_distance", &code_distance, py::arg("a"), py::arg("b"), py::arg("decoder") = DecoderOptions{},
        "The decoder's tolerance distance between two lamps' codes.");
}

}  // namespace vlcloc::python
