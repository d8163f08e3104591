// The stripe decoder's stages (docs/decoding.md), internal to src/decoder/:
//
//   grey.cpp       the frame as the stages read it; a colour frame's grey where read
//   search.cpp     bright runs of a (downscaled) frame, grouped by a close along the
//                  readout axis into candidate blobs; a blob split at its widest gap
//   patch.cpp      a candidate cut out in line coordinates (one row per line)
//   rim.cpp        sub-pixel rim points, the robust ellipse fit, the rim blur
//   stripes.cpp    the line profile, its stripe fit, the stripe features
//   measure.cpp    one candidate measured (rim + stripes; second pass if clipped)
//   group.cpp      candidates -> lamps: a blob that is no lamp is split and its
//                  parts measured, the undistorted conic for the solvers
//   match.cpp      ID matching against the map (standard errors, stripe ID test)
//   filters.cpp    per-frame filters: blurred, dim, duplicate IDs
//   track.cpp      search boxes around the previous frame's lamps
//   line_time.cpp  estimate_line_time_s
//
// decoder.cpp strings them together (StripeDecoder::decode, track).
#pragma once

#include <vlcloc/decoder.hpp>

#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vlcloc::decoder_detail {

// ---- Thresholds (those not in DecoderOptions), each with its reason ------------

// Larger images are refused (kInvalidInput -> empty result).
constexpr int kMaxSide = 1 << 15;
// More bright runs than this in one search: clutter, not lamps.
constexpr std::size_t kMaxRuns = 200000;
// Pixels at or above this fraction of full scale count as clipped.
constexpr double kClip = 0.98;
// Search threshold above the median: lamps are far above the ceiling (this fraction
// of the way to the brightest pixel) and well out of the noise (this many robust
// sigmas: ~1 false pixel per 10^9), and at least this many grey levels.
constexpr double kSearchPeakFraction = 0.2;
constexpr double kSearchNoiseSigmas = 6.0;
constexpr double kSearchMinStep = 4.0;
// Unknown line time: a close this wide (lines) bridges typical dark stripes.
constexpr double kDefaultCloseLines = 40.0;
// Recursion depth of the split of a blob that is no lamp (three objects merged in
// a row need two splits; a third is a margin).
constexpr int kMaxSplitDepth = 3;
// A line takes part in the rim when its maximum is at least this fraction of the
// lamp's brightest line above ambient (dark stripes give no clean edges).
constexpr double kRimLineFraction = 0.3;
// Rim points: fewer than this and no ellipse is fitted (5 determine one; 8 give
// the outlier rejection something to work with).
constexpr std::size_t kMinRimPoints = 8;
// Robust ellipse fit: rounds of rejection beyond max(3 sigma, this many px).
constexpr int kRimFitRounds = 4;
constexpr double kRimOutlierSigmas = 3.0;
constexpr double kRimOutlierFloorPx = 0.3;
// Rim blur: only edges whose normal is within acos(0.8) = 37 deg of the line (the
// edge seen along the line widens by 1 / cos), and the pixel aperture's share of a
// sharp edge's width (0.4 px)^2 removed in quadrature; capped (a wider "edge" is a
// gradient, not a blurred outline).
constexpr double kRimBlurMinCos = 0.8;
constexpr double kPixelApertureVarPx2 = 0.16;
constexpr double kMaxRimBlurPx = 6.0;
// The outline's own edge width (outline_edge_sigma): a blurred step fitted from the
// edge's foot (the first sample within this fraction of the half level above
// ambient, plus two baseline samples) to this many fitted sigmas past its middle (a
// step is at 99.4% of its height there; farther in lies the lamp's own radiance
// profile: a reflector ring, a diffuser's fall-off, a bright centre). At most this
// many edges per lamp are fitted (the median of 64 is within ~0.1 sigma of the
// median of all), each with at least this many unclipped samples, in at most this
// many Gauss-Newton steps (3 parameters from the steepest step's start: 3-5 steps).
constexpr double kEdgeFootFraction = 0.1;
constexpr double kEdgeFitReachSigmas = 2.5;
constexpr std::size_t kEdgeFitMaxEdges = 64;
constexpr int kEdgeFitMinSamples = 5;
constexpr int kEdgeFitIterations = 10;
// A pixel integrates the image over its box: variance 1/12 px^2 of a fitted step.
constexpr double kPixelBoxVarPx2 = 1.0 / 12.0;
constexpr double kSqrtHalf = 0.70710678118654752440;
constexpr double kInvSqrt2Pi = 0.39894228040143267794;
// Line profile: lines this far from the caps (the vertical blur of the outline).
constexpr double kProfileCapLines = 2.0;
// Fewer profile lines than this: too few to read stripes.
constexpr std::size_t kMinProfileLines = 6;
// Tracking: a refit from the previous frame's stripes is kept when its period is
// within this fraction of the previous one (else the stripes are fitted afresh).
constexpr double kRefitPeriodTolerance = 0.05;
// Stripe ID test: a code whose stripes the exposure erases below this fraction of
// the fundamental (|sinc(E / P)|) cannot be tested on the profile.
constexpr double kMinStripeSinc = 0.2;
// Pixel limits of the blur filters are for a frame this many pixels on its long side.
constexpr double kReferenceFramePx = 1920.0;
// The blur relative to the frame's lamps (DecoderOptions::blur_ratio) rejects only
// above this (px at kReferenceFramePx): below it the ratio of two small blurs is
// measurement noise, not a reflection's softened outline.
constexpr double kMinRelativeBlurPx = 1.5;
// Tracking: lamps found through two overlapping boxes closer than this are one.
constexpr double kSameLampPx = 1.0;
// Halo profile (a lamp whose rim is no conic: a bare LED's saturated core in its
// glare halo): a line joins the profile when the halo's envelope on it, with the
// line fully on, lifts a pixel by this fraction of full scale (the benchmark's "lit
// line"; below ~0.1 the line's stripe level rests on a few grey levels and the noise
// of m = sum g v / sum g^2 grows as 1 / envelope). Against the full scale, not the
// envelope's peak: a saturated core's envelope peaks far above full scale.
constexpr double kHaloLineFraction = 0.1;
// Rounds of the alternating fit (envelope <-> line levels): the rank-1 model
// I = m(line) g(radius) converges in 2-3 from a flat start; one more as margin.
constexpr int kHaloRounds = 4;
// ... and in each trial centre of the start search (halo_start in stripes.cpp).
constexpr int kHaloStartRounds = 2;
// The halo is read within this many times the search component's half size around
// the lamp's centre: the component is the part above the search threshold (~0.2 of
// full scale for a saturated lamp), the halo's lit lines (a lift >= 0.1 of full
// scale) reach past it. Light of another source inside that disk enters the
// envelope's bins and biases the levels of its lines: 2x keeps the disk well inside
// a lamp spacing of 6+ radii.
constexpr double kHaloReach = 2.0;
// The envelope's peak (the scale of kHaloLineFraction) is taken over bins with at
// least this many pixels on bright lines: a bin next to the clipped core may hold
// only a few pixels of dim lines, whose level v / m is noise.
constexpr int kHaloMinBinPixels = 8;
// The lines' on-level is this quantile of their levels m (a lamp's duty is 0.2-0.8
// in practice: the top 15% of lines are on), over the lines within this fraction of
// the halo disk's radius from its centre (chords >= 0.7 of its diameter; the lines
// near its edge see only the envelope's tail, and their level is noise).
constexpr double kHaloOnQuantile = 0.85;
constexpr double kHaloInnerLines = 0.7;
// The halo centre search starts with steps of this many pixels: the rim fit's centre
// is off by up to ~half a stripe period along the readout axis (its points lie on the
// bright lines); halving steps and repeated moves reach several times that.
constexpr double kHaloCentreStepPx = 4.0;
// Centre and stripes of a halo are read alternately (measure_stripes: the centre with
// the line levels of the stripes read around the previous one) at most this many
// times after the first reading, until the centre moves less than this (px): on one
// class-2 lamp (one band across its core) the first model pass left the centre 4 px
// off the core, the second put it within 0.4 px.
constexpr int kHaloModelPasses = 3;
constexpr double kHaloSettledPx = 0.5;
// ... on every this-many-th pixel of the halo (tens of thousands of pixels: a
// quarter of them still gives thousands per radius bin range that fixes the centre).
constexpr std::size_t kHaloCentreSubsample = 4;
// Line-time calibration: the second pass's lamp is the first pass's when its centre
// is within this many pixels on each axis.
constexpr double kSameLampLineTimePx = 2.0;

// Coarse search (use_coarse_search): a frame whose search scale S
// (max_search_pixels) leaves a lamp of min_radius_px at most this many search pixels
// across (2 r_min / S) is searched coarse to fine: the reduced search cannot delimit
// such a lamp at all (its runs give its rim and bright lines only to S px). On 8 MP
// frames (S = 4: 2 search px) the reduced search is kept: searched at full
// resolution, their large reflector and wide-band lamps lose 5 of 462 identified
// (real_optics_accuracy 30 1, classes 1 and 3), while 33 MP frames (S = 8) of bare
// LEDs gain 28 of 197.
constexpr double kMaxLampSearchPixels = 1.0;

// ---- Search ---------------------------------------------------------------------

// A horizontal run of above-threshold pixels in the search image.
struct Run {
  int y = 0, x0 = 0, x1 = 0;  // inclusive
};

struct Candidate {
  cv::Rect box;           // full-resolution pixels of the component's bounding box
  int area = 0;           // search-scale pixels
  std::vector<int> runs;  // indices into Search::runs
};

// The result of the search over one region of the frame.
struct Search {
  cv::Rect region;  // full-resolution region searched
  int scale = 1;    // search image pixel = scale x scale full-resolution pixels
  std::vector<Run> runs;
  std::vector<Candidate> candidates;
};

// The frame the stages read: a view of the input (1, 3 or 4 channels, 8U or 16U),
// no copy (grey.cpp). A colour frame is converted to grey only where it is read: the
// search's block sums (search.cpp block_means, colour_group_sums_8u) and rows, and the
// patches (cut_patch), with the conversion cv::cvtColor makes, so a colour frame
// decodes exactly as its grey would.
bool to_frame(const ImageView& v, cv::Mat& frame);
// Single-channel 8U or 16U copy (view for grey input) of any supported input.
bool to_grey(const ImageView& v, cv::Mat& grey);
// The cv::cvtColor code to grey of a frame (-1: already grey), and the grey of its
// rectangle r (a view when already grey; else cv::cvtColor's values).
int grey_code(const cv::Mat& frame);
void to_grey_roi(const cv::Mat& frame, const cv::Rect& r, cv::Mat& grey);
// The sums over the rows of r of the grey of each group_px (4 or 8) neighbouring
// pixels of an 8-bit colour frame (group[k]: columns r.x + k group_px on), the grey as
// to_grey_roi's, converted in registers (the frame read once, no grey rows written);
// false, nothing written, where that path is not available (then convert and sum).
bool colour_group_sums_8u(const cv::Mat& frame, const cv::Rect& r, int group_px, std::uint32_t* group);
double full_scale_of(const ImageView& v);
// The close along the readout axis, in lines (DecoderOptions::close_lines).
int close_lines_for(const Camera& cam, const LedMap& map, const DecoderOptions& o, int image_lines);
// The search levels of a whole frame (coarse_boxes), for the search of a box
// within it: 16-bit scaled to 8 bits by to8, the threshold t8 on that scale.
struct SearchLevel {
  double to8 = 1.0;
  std::uint8_t t8 = 0;
};
// The search scale of a region (an integer factor: max_search_pixels).
int search_scale(const cv::Rect& region, const DecoderOptions& o);
// The block means of the grey of the frame's rectangle r (width and height
// multiples of scale > 1) over scale x scale blocks, in the frame's depth: what
// cv::resize INTER_AREA makes of that grey, bit for bit (the search's reduced image).
void search_block_means(const cv::Mat& frame, const cv::Rect& r, int scale, cv::Mat& out);
// level: the frame's levels (else the region's own statistics give the threshold).
Search search_region(const cv::Mat& frame, const cv::Rect& region, Readout readout, int close_lines,
                     const DecoderOptions& o, const SearchLevel* level = nullptr);
// Whether the frame is searched coarse to fine (kMinSearchPixelsAcross).
bool use_coarse_search(const cv::Mat& frame, const DecoderOptions& o);
// The coarse search: block maxima of the frame at its search scale, thresholded at
// the level a search at full resolution would use (set in `level`), grouped as the
// search groups runs; the boxes of the max_candidates largest components (blocks),
// merged until none overlap (each box's search keeps max_candidates blobs). A
// search at full resolution of each box with `level` finds what a search of the
// whole frame at full resolution finds.
std::vector<cv::Rect> coarse_boxes(const cv::Mat& frame, Readout readout, int close_lines, const DecoderOptions& o,
                                   SearchLevel& level);
std::vector<Candidate> split_at_widest_gap(const Search& s, const Candidate& c, Readout readout,
                                           const DecoderOptions& o);

// ---- Line patch ---------------------------------------------------------------

// A candidate cut out in line coordinates: row i = rolling-shutter line
// line0 + i, column j = position along the line pos0 + j.
struct LinePatch {
  int lines = 0, len = 0;
  int line0 = 0, pos0 = 0;
  bool columns = false;                 // readout along columns: line = image x
  std::vector<float> v;                 // lines x len
  std::vector<int> lo, hi;              // component span per line (-1 if none)
  std::vector<char> bright;             // the line has a run of the component (not a filled gap)
  bool at_start = false, at_end = false;   // patch touches the image edge in position (left/right of lines)
  int image_lines = 0;
  float at(int i, int j) const { return v[static_cast<std::size_t>(i) * len + j]; }
  Eigen::Vector2d to_image(double pos, double line) const {
    return columns ? Eigen::Vector2d(line0 + line, pos0 + pos) : Eigen::Vector2d(pos0 + pos, line0 + line);
  }
};

// frame: grey or colour (to_frame); the patch holds its grey.
LinePatch cut_patch(const cv::Mat& frame, const Search& s, const Candidate& c, bool columns, int margin);

// ---- Rim ------------------------------------------------------------------------

// The patch's brightness: ambient (median outside the component) and per-line maxima.
struct PatchLevels {
  double ambient = 0.0;
  std::vector<float> lmax;  // per-line maximum over the component span (+ ext)
  float amax = 0.0f;        // largest lmax above ambient
};
PatchLevels patch_levels(const LinePatch& p, bool eight_bit, int margin, int ext);

// One rim crossing on its line: `outside` the last position below the half level
// (the edge rises from it by dir = +1 towards +pos, or -1), `limit` the span's end
// on that side, `inner_limit` the line's middle between its two crossings.
struct RimEdge {
  int line = 0, outside = 0, limit = 0, inner_limit = 0, dir = 1;
  double half_level = 0.0;
};
// Sub-pixel rim points (pos, line) in patch coordinates.
struct RimPoints {
  std::vector<Eigen::Vector2d> rim;
  std::vector<double> sigma;   // edge width: amplitude / (slope sqrt(2 pi)), along the line
  std::vector<char> clipped;   // the point's line is clipped (its plateau is not measured)
  std::vector<RimEdge> edges;  // where each point's edge lies on its line
  bool cut_by_edge = false;    // the lamp reaches the image border
};
// saturated: the stripe model of a first pass over a saturated lamp (its level
// replaces a clipped line's plateau).
RimPoints find_rim_points(const LinePatch& p, const PatchLevels& lv, int ext, double full_scale,
                          const StripeFit* saturated);

// The robust ellipse fit to the rim points (patch coordinates).
struct RimFit {
  std::optional<ImageConic> conic;       // nullopt: no ellipse fits the rim
  std::vector<Eigen::Vector2d> inliers;
  double rms = 0.0;
};
RimFit fit_rim(const std::vector<Eigen::Vector2d>& rim);
// The optics blur sigma (px) from the rim edges nearly normal to the line:
// outline_px fitted at each edge with its own height (the outline's blur: the blur
// filter's, DetectedLamp::blur_sigma_px), line_px against the line's plateau (>=
// outline_px where the emitter is brighter inside than at its rim: the line
// profile keeps pixels 2 line_px inside the rim, read_line_profile).
struct RimBlur {
  double outline_px = 0.0, line_px = 0.0;
};
RimBlur rim_blur(const LinePatch& p, const RimPoints& pts, const ImageConic& conic, double ambient, double clip);

// ---- Stripes --------------------------------------------------------------------

// The ellipse's extent along the lines (patch coordinates) and its half width at
// mid height; !ok when the conic has no such extent.
struct LineExtent {
  bool ok = false;
  double ymin = 0.0, ymax = 0.0, wmax = 0.0;
};
LineExtent line_extent(const Eigen::Matrix3d& C);

// The line profile: mean over the inner chord of each line.
struct LineProfile {
  std::vector<double> values;
  int first = -1;      // patch line of values[0]
  float pmax = 0.0f;   // brightest pixel that entered it
  bool unclipped = false;  // the values are line levels of unclipped pixels only (read_halo_profile)
  double lit_radius_px = 0.0;  // read_halo_profile: where the envelope falls below kHaloLineFraction
};
LineProfile read_line_profile(const LinePatch& p, const Eigen::Matrix3d& C, const LineExtent& e,
                              double blur_sigma);
// The line profile of a lamp whose rim is no conic (a saturated core in a glare
// halo): the glare acts before the readout, so every pixel of line i reads
// ambient + m(i) g(x) with g the lamp's static image (core + halo). With g radial
// around `centre` (patch coordinates), m, g and the ambient's error are fitted
// alternately (least squares over the unclipped pixels within `radius` of it);
// values[i] = ambient + m(i) * the envelope's brightest unclipped level, over the
// lines the halo lights (kHaloLineFraction).
// centre: in, the rim fit's; out, the envelope's (the one that explains the pixels best),
// searched first over +-range_px along the readout axis. ambient: in, the patch's;
// out, corrected by the fitted offset.
// model: the stripes already read on this halo; the centre is then searched with the
// line levels of that model (kHaloModelCentre), from `centre`, not over range_px.
LineProfile read_halo_profile(const LinePatch& p, Eigen::Vector2d& centre, double radius, double& ambient,
                              double full_scale, double range_px = 0.0, const StripeFit* model = nullptr);

// The stripe features of a lamp from its stripe fit; line_first, line_last: the
// lamp's extent along the readout axis (absolute lines).
void set_stripe_features(DetectedLamp& L, const StripeFit& fit, double ambient, double line_first, double line_last,
                         double profile_lines, const Camera& cam, const DecoderOptions& o);

// ---- One candidate --------------------------------------------------------------

struct Measured {
  bool ok = false;
  bool saturated = false;  // the lamp's brightest lines are clipped
  bool clipped = false;    // some line of the blob reaches the clip (set even when !ok)
  StripeFit fit;
  std::string why;  // when !ok: why this blob is not a lamp
  DetectedLamp lamp;
  double brightness = 0.0;  // plateau above ambient (for duplicate resolution)
  RimBlur blur;             // the rim blur (the second pass over a saturated lamp: the first pass's)
  // The line profile the stripes were fitted to and how (for the ID test against
  // each map lamp's code, test_stripe_hypothesis).
  std::vector<double> profile;
  double profile_first_line = 0.0, exposure_lines = -1.0, clip = 0.0, ambient = 0.0;
  double blur_centre_lines = 0.0, blur_prior_lines = 0.0;  // the fit's blur prior (0: blur held)
  double line_first = 0.0, line_last = 0.0;                 // the lamp's extent along the readout axis
};

// The stripe fit of a measured lamp's line profile: fills out's stripe fields and
// the lamp's stripe features; out.ok when the stripes are periodic, else out.why.
void read_stripes(Measured& out, LineProfile&& lp, const LinePatch& p, const LineExtent& e, double ambient,
                  const RimBlur& blur, double full_scale, const Camera& cam, const DecoderOptions& o,
                  const StripeFit* hint);

// The rim stage of a candidate's measurement: its patch, levels, ellipse fit, rim
// blur and extent; !ok with `why` when the candidate fails there (then every
// reading of its stripes fails too, so none is attempted).
struct RimStage {
  bool ok = false;
  std::string why;
  bool clipped = false;  // some line of the blob reaches the clip
  int margin = 0;        // the patch's margin around the component
  LinePatch p;
  PatchLevels lv;
  RimFit rf;
  RimBlur blur;
  LineExtent extent;
  bool cut_by_edge = false;
};
RimStage measure_rim(const cv::Mat& grey, const Search& s, const Candidate& c, const Camera& cam, double full_scale,
                     const StripeFit* saturated = nullptr, const RimBlur* saturated_blur = nullptr);
// The stripes of a candidate from its rim stage (halo, hint: as in measure).
Measured measure_stripes(const RimStage& st, const cv::Mat& grey, const Search& s, const Candidate& c,
                         const Camera& cam, const DecoderOptions& o, double full_scale, const StripeFit* hint,
                         bool halo);
// measure_stripes(measure_rim(...)).
// saturated: the stripe model of a first pass over a saturated lamp, and
// saturated_blur the rim blur that pass measured. hint: a known stripe fit to start from.
// halo: the stripes are read on the halo profile (read_halo_profile), not inside the
// rim (for a lamp whose rim is no conic).
Measured measure(const cv::Mat& grey, const Search& s, const Candidate& c, const Camera& cam, const DecoderOptions& o,
                 double full_scale, const StripeFit* saturated = nullptr, const StripeFit* hint = nullptr,
                 const RimBlur* saturated_blur = nullptr, bool halo = false);

// ---- ID match -------------------------------------------------------------------

// tone_curve_unknown: the frame's response is an unknown monotone curve
// (DecoderOptions::tone_curve), so the duty tolerance is widened by the ramps' width.
void match(Measured& m, const Camera& cam, const LedMap& map, const DecoderOptions& o, bool tone_curve_unknown = false);

// ---- Candidates -> lamps --------------------------------------------------------

struct Pipeline {
  const Camera& cam;
  const LedMap& map;
  const DecoderOptions& o;
  double full_scale;
  bool tone_curve_unknown = false;  // DecoderOptions::tone_curve resolved for this frame
};
// DecoderOptions::tone_curve for this frame (kAuto: unknown for colour input).
bool response_unknown(const DecoderOptions& o, const ImageView& image);

// What the frame filters read of a lamp's light beside its DetectedLamp.
struct LampLight {
  double brightness = 0.0;  // plateau above ambient (Measured::brightness)
  bool saturated = false;   // its stripes were fitted clipped (Measured::saturated)
};

// Searches `region`, measures and matches its candidates, appends the lamps to
// res.lamps (their light to `brightness`) and the rest to res.rejected.
// must_be_inside: a tracking box (lamps touching its edge are dropped); previous:
// the lamp tracked (its stripe fit is the start).
// level: the frame's search levels (coarse_boxes), for a box of the coarse search.
void measure_region(const cv::Mat& grey, const cv::Rect& region, const Pipeline& pl, DecodeResult& res,
                    std::vector<LampLight>& brightness, const std::optional<cv::Rect>& must_be_inside,
                    const DetectedLamp* previous = nullptr, const SearchLevel* level = nullptr);
// The whole frame searched coarse to fine (use_coarse_search): each box of
// coarse_boxes searched at full resolution and measured (measure_region).
void measure_coarse_to_fine(const cv::Mat& frame, const Pipeline& pl, DecodeResult& res,
                            std::vector<LampLight>& brightness);

// ---- Frame filters --------------------------------------------------------------

void reject_blurred(DecodeResult& res, const DecoderOptions& o);
void reject_dim(DecodeResult& res, const DecoderOptions& o, const std::vector<LampLight>& light);
void resolve_duplicates(DecodeResult& res, const std::vector<LampLight>& brightness);

// ---- Tracking -------------------------------------------------------------------

// The search box around a previous lamp (DecoderOptions::roi_growth), clipped to
// the frame; nullopt when there is none (an absurd ellipse, or too small).
std::optional<cv::Rect> track_box(const DetectedLamp& previous, const DecoderOptions& o, int cols, int rows);
// Appends part's lamps to res unless already found through another box.
void merge_tracked(DecodeResult& res, std::vector<LampLight>& brightness, DecodeResult& part,
                   const std::vector<LampLight>& part_brightness);
// Every lamp of `wanted` (map indices) identified in res.
bool all_found(const DecodeResult& res, const std::vector<std::size_t>& wanted);

// ---- Helpers --------------------------------------------------------------------

inline double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

}  // namespace vlcloc::decoder_detail
