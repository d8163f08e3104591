// Surveying the lamp map from a recorded walk (vlcloc_survey, docs/survey.md):
// where each lamp is, how big it is and how its code reads, measured by the
// camera itself, starting from the dataset's leds.yaml as the prior map.
//
//  - With groundtruth.csv (poses known): each lamp's centre is triangulated from
//    the rays through the image of its centre (the pole of the horizon line with
//    respect to its conic, vlcloc/conic.hpp), its radius from the rim points cast
//    onto the lamp plane; then centre and radius are fitted to all its rim points
//    over all frames (the refinement's rim residual) with the poses held.
//  - Without: the lamps marked `surveyed: true` are anchors (held), the others
//    unknowns; the camera poses (start: the Localizer on the prior map) and the
//    unknown lamps are fitted jointly to the rim points, with the angle sensor's
//    gravity and compass priors per frame and the prior map as a prior on each
//    lamp. Needs >= 2 anchors (fewer: DatasetError on leds.yaml's `surveyed`).
//
// The fits need Ceres (survey_available()); without it survey_dataset returns
// Reason::kUnavailable. check_codes needs only the decoder and the simulator.
#pragma once

#include <vlcloc/camera.hpp>
#include <vlcloc/common.hpp>
#include <vlcloc/dataset.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/led_map.hpp>
#include <vlcloc/localizer.hpp>
#include <vlcloc/simulator.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vlcloc {

struct SurveyOptions {
  // Decoding and, without ground truth, the starting poses (the Localizer on the
  // prior map); its gravity_sigma_rad / yaw_sigma_rad are the angle sensor's priors.
  LocalizerOptions localizer;
  double rim_sigma_px = 0.3;   // 1 sigma of a rim point per image axis (raw pixels)
  double huber_px = 1.5;       // Huber threshold on a rim point's distance
  // A lamp is surveyed when seen fully (not cut by the frame border) in at least
  // this many frames; otherwise it is left as in the prior map.
  int min_frames = 3;
  int min_rim_points = 12;     // a detection with fewer rim points is not used
  // The prior map as a prior: 1 sigma of each coordinate of a lamp's position, and
  // of its radius relative to the prior radius (floor plans: centimetres off).
  double prior_position_sigma_m = 0.10;
  double prior_radius_sigma = 0.15;
  int max_iterations = 100;
  // A lamp whose rim points stay farther than this (rms, raw pixels) from its fitted
  // rim is not surveyed (kFailed): a wrong minimum or wrong identifications.
  double max_rms_px = 1.0;
  // Without ground truth: a frame whose start pose (refined on the start map) leaves
  // its rim points farther than this (rms, raw pixels) is left out of the joint fit.
  double max_start_rms_px = 3.0;
  int threads = 0;             // decoding; 0: all cores
  // Ignore groundtruth.csv even when present (fit the poses too).
  bool ignore_groundtruth = false;
  // Called (serialised) while decoding: (frames done, total); then once per stage
  // with a message.
  std::function<void(std::size_t, std::size_t)> progress;
  std::function<void(const std::string&)> log;
};

enum class LampSurveyStatus {
  kSurveyed,      // fitted
  kAnchor,        // surveyed: true without ground truth: held at the prior (its residuals checked)
  kTooFewFrames,  // seen fully in fewer than min_frames frames: left as in the prior map
  kUnseen,        // never identified: left as in the prior map
  kFailed,        // the fit did not converge for it: left as in the prior map
};
std::string_view to_string(LampSurveyStatus s) noexcept;

// A lamp's code as the camera reads it, over the frames it was identified in
// (detections with a measured frequency).
struct MeasuredCode {
  int detections = 0;
  double frequency_mean_hz = 0.0, frequency_std_hz = 0.0;
  double duty_mean = 0.0, duty_std = 0.0;
};

struct LampSurvey {
  std::string id;
  LampSurveyStatus status = LampSurveyStatus::kUnseen;
  std::string why;                     // in words ("surveyed from 12 frames", "never identified: ...")
  Lamp prior;                          // as in the prior map
  Lamp surveyed;                       // as written to the output map
  std::vector<std::size_t> frames;     // frame indices it was identified in
  int frames_used = 0;                 // of those, seen fully and used in the fit
  int rim_points_used = 0;
  double rim_rms_px = 0.0;             // rms distance of its rim points at the solution
  // Covariance of the position (map frame, m^2) and 1 sigma of the radius (m),
  // from the fit's Gauss-Newton normal matrix (rim noise as stated, not rescaled).
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Zero();
  double radius_sigma_m = 0.0;
  bool has_covariance = false;
  double shift_m = 0.0;                // |surveyed position - prior position|
  MeasuredCode code;

  Eigen::Vector3d position_sigma_m() const { return position_covariance.diagonal().cwiseMax(0.0).cwiseSqrt(); }
};

struct SurveyResult {
  // kOk, kUnavailable (built without Ceres), kNotConverged (the solver failed;
  // `map` is then the prior map), kNoLamp (no lamp identified in any frame).
  Reason reason = Reason::kInvalidInput;
  std::string why;
  bool used_groundtruth = false;
  LedMap map;                          // the surveyed map (the prior's ids, codes and order)
  std::vector<LampSurvey> lamps;       // one per map lamp, in map order
  std::size_t frames = 0;
  std::size_t frames_used = 0;         // frames with a pose that contributed rim points
  // Per frame: the pose used (ground truth, or fitted: none for a frame not in the fit).
  std::vector<std::optional<Pose>> poses;
  double rim_rms_px = 0.0;             // over all used rim points at the solution
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
  double decode_s = 0.0, fit_s = 0.0;

  bool ok() const noexcept { return reason == Reason::kOk; }
};

// True when built with Ceres (the fits).
bool survey_available() noexcept;

// Surveys the dataset's lamps (its leds.yaml is the prior map). Throws
// DatasetError for an unreadable frame index or, without ground truth, fewer than
// two anchors (lamps with surveyed: true). Frames whose image cannot be read are
// skipped.
SurveyResult survey_dataset(const Dataset& dataset, const SurveyOptions& options = {});

// The survey report as JSON (docs/survey.md lists the fields).
std::string survey_report_json(const SurveyResult& result, const Dataset& dataset);
// One line per lamp, for a terminal.
std::string survey_summary_text(const SurveyResult& result);
// A PNG from above: prior and surveyed lamp positions (shift drawn 10x), the 1 sigma
// ellipses (drawn 100x) and the camera path. Throws DatasetError when not written.
void write_survey_plot(const std::string& path, const SurveyResult& result);

// ---- Code-plan check (before the lamps are installed) ------------------------------

// The rendering check_codes uses by default: the grid-walk preset's optics and
// noise (vlcloc/simulator.hpp), a phone camera's order of magnitude.
inline RenderOptions code_check_render_defaults() {
  RenderOptions r;
  r.ambient = 0.05;
  r.lamp_brightness = 0.85;
  r.blur_sigma_px = 0.7;
  r.read_noise = 0.003;
  r.full_well_electrons = 8000.0;
  return r;
}

struct CodeCheckOptions {
  DecoderOptions decoder;     // the decoder that will read the lamps
  double min_radius_px = 20;  // the smallest image radius the lamps will have
  // Pairs closer than this in the decoder's tolerance units (the distance of its
  // ID matching, |df/f|/frequency_tolerance and |d duty|/duty_tolerance combined)
  // are rendered and decoded; farther ones are separated by the codes alone.
  double screen_distance = 4.0;
  int renders_per_lamp = 6;   // frames rendered of each lamp of a screened pair
  RenderOptions render = code_check_render_defaults();  // exposure: the camera's unless set
  std::uint64_t seed = 1;
};

struct LampCode {
  std::string id;
  double frequency_hz = 0.0, duty_cycle = 0.0;
  double period_lines = 0.0;     // stripe period along the readout axis
  double periods_in_view = 0.0;  // across a lamp of min_radius_px (2 r / period)
  std::string why;               // why it may not be read at all (too few periods, ...), or empty
};

struct CodePairCheck {
  std::size_t a = 0, b = 0;      // indices into the map
  double distance = 0.0;         // tolerance units
  bool rendered = false;         // within screen_distance: decoded in renders
  int renders = 0;               // of both lamps together
  int read_as_other = 0;         // renders of one read as the other
  int ambiguous = 0;             // renders reported ambiguous
  int unread = 0;                // renders identified as neither
  bool confused = false;         // read_as_other + ambiguous > 0
  // For a confused pair: a frequency for lamp b that the codes alone separate from
  // every other lamp (>= screen_distance) and the camera can read, and whether
  // renders of a and b at that frequency decoded apart.
  double suggested_frequency_hz = 0.0;
  bool suggestion_verified = false;
  std::string suggestion;
};

struct CodeCheckResult {
  std::vector<LampCode> lamps;
  std::vector<CodePairCheck> pairs;  // every pair, by increasing distance
  double line_time_s = 0.0, exposure_s = 0.0;
  std::size_t confused_pairs() const noexcept {
    std::size_t n = 0;
    for (const CodePairCheck& p : pairs) n += p.confused ? 1 : 0;
    return n;
  }
};

// Which pairs of the map's codes the decoder confuses on this camera (line time,
// exposure) at min_radius_px, rendered with the simulator and decoded. Throws
// std::invalid_argument for an invalid camera, map or options, or a camera
// without a line time.
CodeCheckResult check_codes(const Camera& camera, const LedMap& map, const CodeCheckOptions& options = {});
// The decoder's tolerance distance between two codes (CodePairCheck::distance).
double code_distance(const Lamp& a, const Lamp& b, const DecoderOptions& decoder);
std::string code_check_text(const CodeCheckResult& result, const LedMap& map);
std::string code_check_json(const CodeCheckResult& result, const LedMap& map);

}  // namespace vlcloc
