// The stripe decoder (the patent's step S1): finds each PWM lamp in a rolling-
// shutter frame, measures its ellipse on sub-pixel rim points, reads its stripe
// features (frequency, duty, white-stripe count, area) and matches them to the
// LED map. Method and measured accuracy: docs/decoding.md.
//
// Pixel coordinates are raw (distorted) image pixels, (0,0) the centre of the
// top-left pixel, as in the dataset contract. OpenCV stays in src/.
//
// Threads: StripeDecoder is immutable after construction; decode() and track()
// are const and keep no state between calls, so one decoder serves any number
// of threads at once.
#pragma once

#include <vlcloc/camera.hpp>
#include <vlcloc/common.hpp>
#include <vlcloc/conic.hpp>
#include <vlcloc/image.hpp>
#include <vlcloc/led_map.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace vlcloc {

// How a frame's stored values relate to the light (DecoderOptions::tone_curve).
enum class ToneCurve {
  kAuto,     // colour frames kUnknown (cameras store colour display-encoded), grey frames kLinear
  kLinear,   // stored value proportional to the light (raw, machine-vision output)
  kUnknown,  // some monotone curve of the light (a gamma, an S-curve, a phone's tone mapping)
};

struct DecoderOptions {
  // Blobs smaller than a disk of this radius are ignored.
  double min_radius_px = 4.0;
  // ID matching: a lamp matches when |f - f_i| / f_i <= frequency_tolerance and
  // |duty - duty_i| <= duty_tolerance, combined as an ellipse in (f, duty). The
  // measurement's own standard errors (DetectedLamp::frequency_sigma_hz, duty_sigma)
  // are added to these in quadrature: the distance is a Mahalanobis distance with
  // covariance diag(tolerance^2) + the fit's covariance, so a duty the stripes do
  // not determine (only the fundamental left) counts for what it is worth.
  double frequency_tolerance = 0.04;
  double duty_tolerance = 0.08;
  // When the standard errors give no clean match (no lamp within 1, or two within
  // ambiguity_margin), test each lamp near in frequency on the line profile itself:
  // the stripes fitted under that lamp's code against the free fit
  // (test_stripe_hypothesis), the exact form of the same distance. It matters where
  // only the stripes' fundamental survives the smoothing (small lamps, periods of a
  // few lines): there duty and blur trade off in several basins and the free fit
  // may stop in the wrong one with a small standard error. Costs a few stripe fits,
  // only for such blobs.
  bool stripe_id_test = true;
  // The second-best lamp must be this much farther (in units of the tolerance
  // ellipse) than the best, otherwise the blob is kAmbiguous.
  double ambiguity_margin = 0.5;
  double min_confidence = 0.2;
  // Fewer stripe periods than this along the lamp and the frequency is not measured.
  double min_periods = 1.5;
  // A blob is modulated when its line profile's fitted square wave swings by at
  // least this fraction of the lamp's brightness above ambient, and the fit
  // explains at least min_fit_r2 of the profile's variance. Below: a window, an
  // ordinary light, a reflection without stripes -> not a lamp.
  double min_modulation = 0.15;
  double min_fit_r2 = 0.6;
  // Rim-fit quality: rim points farther than this from the fitted ellipse (RMS) ->
  // the rim is no conic (a crisp rim's half-level edges fit to 0.05-0.3 px; at 1 px the
  // outline is not a disk's image: a bare LED's glare, a halo). Such a blob is read
  // again over its halo and, when that gives its stripes, kept with conic_usable false
  // (its ID and centre); otherwise it is not identified (Reason::kOutlier).
  double max_rim_rms_px = 1.0;
  // A lamp's outline is sharp; a reflection of one (on a glossy fixture, a window)
  // carries its stripes but a blurred outline. Blobs whose rim blur exceeds this,
  // or exceeds blur_ratio x the median of the frame's lamps (and 1.5 px), are not
  // identified (Reason::kOutlier).
  // Both pixel limits (2.5 and 1.5 px) are for a frame 1920 px on its long side and
  // scale with it above that (the same optics blur more pixels of a finer sensor).
  double max_rim_blur_px = 2.5;
  double blur_ratio = 2.0;
  // The image brightness of an extended source does not depend on its distance
  // (radiance is conserved), so the lamps of one map show about the same on-level;
  // a reflection of one shows it times the surface's reflectance (a few % to ~40%
  // for paint, glass, tiles). An identified blob whose on_level is below this
  // fraction of the median of the frame's other identified lamps is not identified
  // (Reason::kOutlier, "a reflection?"). 0 disables the test (maps mixing lamps of
  // very different brightness).
  double min_brightness_ratio = 0.5;
  // Morphological close along the readout axis that merges a lamp's bright bands
  // across its dark stripes, in lines. 0 = from the map: the widest dark stripe,
  // max over lamps of (1 - duty) / (frequency * line_time_s), plus 2 lines.
  int close_lines = 0;
  // Candidate search runs on the frame downscaled (integer factor) to at most
  // this many pixels; the rim and stripes are always measured at full resolution.
  double max_search_pixels = 0.6e6;
  // With coarse_search, when that factor leaves a lamp of min_radius_px at most one
  // search pixel across (a 33 MP photo with the defaults), the search runs coarse
  // to fine: the reduced frame's block maxima give boxes, each searched at full
  // resolution (docs/decoding.md, "Search"). Off by default: with the halo reading
  // of bare LEDs, a box can hold one band of a lamp's halo, read as another lamp
  // (1 of 12 lamps on the bare-LED preset's first pose).
  bool coarse_search = false;
  int max_candidates = 64;  // largest blobs kept; bounds the work on any image
  // Tracking: search boxes = previous ellipse's box grown by this fraction of its
  // size on each side, plus roi_margin_px.
  double roi_growth = 0.6;
  double roi_margin_px = 8.0;
  // Line exposure used to undo the exposure smoothing of the stripes; 0 = use
  // Camera::exposure_s, and when that is 0 too it is fitted from the profile.
  double exposure_s = 0.0;
  // Blur of the stripes along the readout axis on top of the exposure smoothing,
  // sigma in pixels. The lens blurs the scene before the rolling shutter samples it,
  // so it softens the lamp's outline but not its stripes; only what the camera does
  // after the readout (demosaicing, noise reduction, JPEG) smears them. 0.6 px is a
  // phone pipeline's order of magnitude; 0 for a raw sensor.
  double stripe_blur_sigma_px = 0.6;
  // ... fitted around that value with a prior of this standard deviation (0: held fixed).
  double stripe_blur_prior_px = 0.4;
  // Use the blur measured on the rim edges instead (for pipelines that blur the
  // whole frame after the readout much more than the optics do).
  bool stripe_blur_from_rim = false;
  // The stripe model is linear in the light. A monotone tone curve keeps where the
  // stripes repeat (the frequency), but moves the level at which the model reads
  // the ramps between on and off lines: the duty comes out off by up to the ramps'
  // width over the period, (exposure + 2 x stripe blur) / period (a gamma: larger).
  // Where the curve is unknown, ID matching widens the duty tolerance by half that
  // width (in quadrature), so the frequency carries the ID where the ramps are wide.
  ToneCurve tone_curve = ToneCurve::kAuto;
};

struct DetectedLamp {
  std::optional<std::size_t> map_index;  // index into LedMap::lamps, when matched
  std::string id;                        // empty if unknown
  double confidence = 0.0;               // [0, 1]; 0 when not matched
  Reason reason = Reason::kUnknownLamp;  // kOk, kUnknownLamp, kAmbiguous, kOutlier
  std::string why;                       // in words ("matches no lamp: 1234 Hz, duty 0.41"); empty when ok()

  Ellipse ellipse;                            // raw image pixels
  std::vector<Eigen::Vector2d> rim_points_px; // sub-pixel rim points (inliers), raw pixels
  // Ellipse fitted to the undistorted rim points (ideal camera K), what the
  // solvers take; nullopt when undistortion failed.
  std::optional<ImageConic> conic_undistorted;
  double rim_rms_px = 0.0;                    // RMS distance of the rim points to the ellipse
  // The ellipse is a conic the solvers can use (a crisp rim: rim_rms_px <= DecoderOptions::max_rim_rms_px,
  // and the lamp's stripes not read beyond it). A lamp without one (a bare LED's glare halo)
  // keeps its id, centre (ellipse.center_px: the halo envelope's centre) and stripe features
  // (read over the halo), and the localizer uses it as a bearing to its centre.
  bool conic_usable = true;

  double frequency_hz = 0.0;  // 0 when line_time_s is unknown or too few periods
  double duty_cycle = 0.0;    // exposure-smoothing corrected
  // Standard errors of the two (from the stripe fit's normal matrix; 0 when unknown).
  // ID matching adds them to the map tolerances (DecoderOptions::frequency_tolerance).
  double frequency_sigma_hz = 0.0;
  double duty_sigma = 0.0;
  double frequency_duty_correlation = 0.0;
  double period_lines = 0.0;  // stripe period along the readout axis, in lines
  double phase = 0.0;         // PWM cycle position at the start of exposure of line 0, [0, 1)
  double periods_in_view = 0.0;
  int stripes = 0;            // white (on) stripes crossing the lamp
  double area_px = 0.0;       // pi a b of the ellipse
  double modulation = 0.0;    // profile swing / lamp brightness above ambient
  // The lamp's level when on, above the ambient, in grey levels, from the stripe
  // model (so not limited by saturation or by the exposure smoothing of the stripes).
  double on_level = 0.0;
  double blur_sigma_px = 0.0; // optics blur measured on the rim edges
  double stripe_blur_lines = 0.0;  // blur across lines fitted to the stripes (post-readout)
  double exposure_lines = 0.0;     // exposure smoothing of the stripes used by the fit, lines
  bool on_border = false;     // the lamp touches the image border (ellipse less reliable)

  bool ok() const noexcept { return reason == Reason::kOk; }
};

// A bright blob that was looked at and not reported as a lamp (for overlays).
struct RejectedBlob {
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d size_px = Eigen::Vector2d::Zero();  // bounding box width, height
  std::string why;
};

struct DecodeResult {
  std::vector<DetectedLamp> lamps;
  std::vector<RejectedBlob> rejected;
  int width = 0;
  int height = 0;
  double decode_ms = 0.0;
  bool used_tracking = false;  // track() found every previous lamp in its search box
  // The frame's outcome: kOk (a lamp identified), kUnknownLamp (lamps, none identified),
  // kNoLamp (no lamp-like blob) or kInvalidInput (a pixel format the decoder does not read).
  Reason reason = Reason::kNoLamp;
  std::string why;  // in words, e.g. "3 lamps, 2 identified, 1 unknown; 4 blobs rejected"

  bool ok() const noexcept { return reason == Reason::kOk; }
};

class StripeDecoder {
 public:
  // Throws std::invalid_argument for an invalid camera or map (validate()).
  StripeDecoder(Camera camera, LedMap map, DecoderOptions options = {});

  // Full-frame search. Any image (empty, 1x1, 8000x8000, black, saturated,
  // noise; 8/16-bit, grey/BGR/BGRA) returns cleanly; a frame of a different size
  // than the camera is decoded as is.
  DecodeResult decode(const ImageView& image) const;
  // Searches only boxes around the previous frame's lamps; runs the full-frame
  // search when a previous lamp is not found again (or there was none). New lamps
  // entering the view are found by that fallback or by calling decode() now and then.
  DecodeResult track(const ImageView& image, const DecodeResult& previous) const;

  const Camera& camera() const noexcept { return camera_; }
  const LedMap& map() const noexcept { return map_; }
  const DecoderOptions& options() const noexcept { return options_; }

 private:
  Camera camera_;
  LedMap map_;
  DecoderOptions options_;
};

// Rolling-shutter calibration: the line time from a photo of a lamp of known PWM
// frequency, line_time_s = 1 / (frequency * stripe period in lines). Uses the
// modulated blob with the most stripe periods in view; when no blob has
// min_periods, a flat field (the lamp lighting the whole sensor through a diffuser,
// bands and no outline) is read on every line's mean.
struct LineTimeEstimate {
  Reason reason = Reason::kNoLamp;  // kOk, kInvalidInput, kNoLamp (no modulated blob)
  double line_time_s = 0.0;
  double period_lines = 0.0;
  double periods_in_view = 0.0;
  int lamps_used = 0;  // modulated blobs found (the best one is used)
  // No lamp with enough periods in view, but bands across the whole frame (a lamp
  // lighting the sensor through a diffuser): the period was read on every line's mean.
  bool flat_field = false;
  std::string why;  // in words: what was measured on, or why nothing was

  bool ok() const noexcept { return reason == Reason::kOk; }
};

LineTimeEstimate estimate_line_time_s(const ImageView& image, double lamp_frequency_hz,
                                      Readout readout = Readout::kRows, double exposure_s = 0.0,
                                      const DecoderOptions& options = {});

// A BGR 8-bit picture of the frame for a person to check the decoder at a glance:
// each lamp's ellipse (green: identified, orange: ambiguous, red: unknown or not
// an ellipse), its id and confidence, its rim points (cyan), a border flag, and
// the bright blobs that were rejected (grey boxes with the reason).
Image draw_decode_overlay(const ImageView& image, const DecodeResult& result);

// Features of one line profile (intensity per line across a lamp), exposed for
// tests and tools: fits a box-smoothed square wave by Levenberg-Marquardt.
struct StripeFit {
  Reason reason = Reason::kInvalidInput;  // kOk; kInvalidInput, kDegenerateGeometry (nothing periodic), kNotConverged
  std::string why;                        // the failure in words; empty when ok()
  double period_lines = 0.0;
  double phase = 0.0;   // cycle position at line 0 (start of exposure), [0, 1)
  double duty = 0.0;
  double amplitude = 0.0;
  double offset = 0.0;
  double exposure_lines = 0.0;
  double blur_sigma_lines = 0.0;  // Gaussian blur across lines (discrete, line to line)
  double r2 = 0.0;      // fraction of the profile's variance explained
  // Standard errors of period and duty from the LM's normal matrix at the solution
  // (residual variance x (J^T J + priors)^-1, the blur's and offset's priors
  // included): when only the fundamental survives, blur and duty trade off and
  // duty_sigma says so. 0 when not computed (singular normal matrix).
  double period_sigma_lines = 0.0;
  double duty_sigma = 0.0;
  double period_duty_correlation = 0.0;
  double blur_sigma_se_lines = 0.0;  // standard error of blur_sigma_lines (0: the blur was held fixed)

  bool ok() const noexcept { return reason == Reason::kOk; }
};
// profile[i] is the mean intensity of line first_line + i. exposure_lines <= 0:
// the exposure smoothing is fitted too. clip_level > 0: samples at or above it are
// treated as saturated (the model is clipped there). blur_sigma_lines > 0: the
// profile is also blurred along the lines by a Gaussian of that sigma.
// off_level >= 0: the lamp's off level (the ambient around it) as a prior on the
// offset; needed when the smoothing leaves little more than the fundamental.
// blur_prior_sigma_lines > 0 (exposure known): the blur is fitted too, with a
// Gaussian prior of that standard deviation centred on blur_sigma_lines (the
// harmonics of sharp stripes measure it; only the prior holds it when the stripes
// are smoothed to their fundamental, where blur and duty trade off).
StripeFit fit_stripe_profile(const std::vector<double>& profile, double first_line,
                             double exposure_lines, double clip_level = 0.0,
                             double blur_sigma_lines = 0.0, double off_level = -1.0,
                             double blur_prior_sigma_lines = 0.0);
// Tracking: one LM run started from the previous frame's fit of the same lamp
// (period, duty, blur; the phase is re-read from the profile's fundamental), the
// blur held at the previous value. Much cheaper than fit_stripe_profile.
StripeFit refit_stripe_profile(const std::vector<double>& profile, double first_line, double exposure_lines,
                               double clip_level, double off_level, const StripeFit& previous);
// A lamp's stripe code in lines, with the tolerances the map allows it.
struct StripeCode {
  double period_lines = 0.0;
  double period_tolerance_lines = 0.0;
  double duty = 0.0;
  double duty_tolerance = 0.0;
};
// Likelihood-ratio test of "these stripes are the lamp of `code`": the profile is
// fitted again with the code's period and duty as Gaussian priors of its
// tolerances (the same exposure, clip, offset prior and blur prior as the free
// fit `fitted`; blur_prior_sigma_lines 0 when the blur was held fixed), started
// from `fitted` moved onto the code, and compared with the free fit:
//   distance = sqrt(max(0, cost under the code - free cost) / residual variance).
// When the model is linear that is the Mahalanobis distance of the free estimate
// from the code with covariance tolerance^2 + the fit's covariance (what the
// decoder's ID matching computes from the standard errors); when it is not, this is
// the exact (profile-likelihood) value: where only the fundamental survives the
// smoothing, duty and blur trade off along a curved valley with several basins,
// which the normal matrix at one of them does not see. If the code's solution,
// released, falls into a deeper free minimum than `fitted`, that fit is returned as
// free_fit (the free fit had stopped in a local minimum) and the distance is
// measured from it. !ok() on invalid input (kInvalidInput) or a fit that fails (kNotConverged).
struct StripeHypothesis {
  Reason reason = Reason::kInvalidInput;
  std::string why;  // the failure in words; empty when ok()
  double distance = 0.0;
  StripeFit fit;                      // the profile fitted under the code
  std::optional<StripeFit> free_fit;  // a deeper free minimum found from there

  bool ok() const noexcept { return reason == Reason::kOk; }
};
StripeHypothesis test_stripe_hypothesis(const std::vector<double>& profile, double first_line, double exposure_lines,
                                        double clip_level, double off_level, double blur_sigma_lines,
                                        double blur_prior_sigma_lines, const StripeFit& fitted,
                                        const StripeCode& code);
// The fitted model's line level at (absolute) line `line`, without the clip: what
// a saturated line would read with an unlimited sensor (offset + amplitude * the
// smoothed square wave). 0 when !fit.ok().
double stripe_profile_level(const StripeFit& fit, double line) noexcept;

}  // namespace vlcloc
