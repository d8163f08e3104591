// The survey's fits when vlcloc is built without Ceres: survey_dataset reports
// Reason::kUnavailable (check_codes, the report and the plot work without Ceres).
#include <vlcloc/survey.hpp>

namespace vlcloc {

bool survey_available() noexcept { return false; }

SurveyResult survey_dataset(const Dataset& dataset, const SurveyOptions& /*options*/) {
  SurveyResult r;
  r.reason = Reason::kUnavailable;
  r.why = "vlcloc was built without Ceres (VLCLOC_WITH_CERES=OFF or Ceres not found): the survey's fits need it";
  r.map = dataset.leds;
  r.frames = dataset.frames.size();
  r.poses.assign(dataset.frames.size(), std::nullopt);
  for (const Lamp& l : dataset.leds.lamps) {
    LampSurvey s;
    s.id = l.id;
    s.prior = s.surveyed = l;
    s.status = LampSurveyStatus::kFailed;
    s.why = "not surveyed (built without Ceres)";
    r.lamps.push_back(std::move(s));
  }
  return r;
}

}  // namespace vlcloc
