// The per-frame localizer a robot calls: frame (+ attitude, + timestamp) ->
// camera pose with covariance, the lamps used, the method and a quality figure.
// Per-frame failures come back as a Reason, never as an exception.
//
//   decode (StripeDecoder, tracking between frames)
//     -> lamps matched to the map, conics in ideal pixels
//     -> method by what is in view:
//          2+ lamps + gravity      solve_multi_lamp_gravity (exact, no mirror ambiguity)
//          1 lamp + compass        solve_one_lamp_compass
//          2+ lamps, no attitude   solve_pnp_lamps
//        lamps without a usable conic (DetectedLamp::conic_usable false) count as
//        bearings to their centres:
//          2+ conics + centres     the conics' closed form, then the refinement with both
//          3+ bearings             solve_p3p_centres (no attitude needed)
//          2 bearings + gravity    solve_up2p_centres
//     -> refinement on the rim points with the angle sensor as a prior
//        (solver kRefined; refinement.hpp, the dense backend by default)
#pragma once

#include <vlcloc/attitude.hpp>
#include <vlcloc/camera.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/led_map.hpp>
#include <vlcloc/motion.hpp>
#include <vlcloc/pose.hpp>
#include <vlcloc/refinement.hpp>
#include <vlcloc/solvers/exact.hpp>
#include <vlcloc/solvers/patent.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vlcloc {

enum class SolverChoice {
  kPatent,   // the patent's closed form (two lamps + angle sensor); orientation from the sensor
  kExact,    // the exact gravity-aware closed forms
  kRefined,  // exact, then the refinement (refinement.hpp; LocalizerOptions::refinement picks the backend)
};

enum class LocalizationMethod {
  kNone,
  kPatent,
  kTwoLampGravity,    // 2 lamps + gravity
  kMultiLampGravity,  // 3+ lamps + gravity
  kOneLampCompass,    // 1 lamp + gravity + compass yaw
  kPnpNoAttitude,     // 2+ lamps, no angle sensor
  // Frames with centre-only lamps (DetectedLamp::conic_usable false):
  kMixedConicsCentres,  // 2+ usable conics: their closed form, refined with the centres too
  kPnpCentres,          // fewer conics, 3+ lamps as bearings to their centres (PnP), then refined
  kUp2pCentres,         // fewer conics, 2 lamps as bearings + gravity (upright 2-point), then refined
};

std::string_view to_string(SolverChoice s) noexcept;
std::string_view to_string(LocalizationMethod m) noexcept;
// "patent", "exact", "refined" -> SolverChoice; nullopt otherwise.
std::optional<SolverChoice> parse_solver_choice(std::string_view name) noexcept;

struct LocalizerOptions {
  SolverChoice solver = SolverChoice::kRefined;
  DecoderOptions decoder;
  ExactOptions exact;
  RefinementOptions refinement;
  PatentOptions patent;
  // The angle sensor's accuracy (1 sigma), used for the priors and the covariance
  // of the closed forms: a phone's gravity is good to ~0.3 deg, its compass to ~3 deg.
  double gravity_sigma_rad = deg_to_rad(0.3);
  double yaw_sigma_rad = deg_to_rad(3.0);
  bool use_tracking = true;       // search around the previous frame's lamps
  int full_search_every = 15;     // with tracking: a full-frame search every N frames (new lamps)
  bool use_border_lamps = false;  // lamps cut by the border only when too few others
  // The time model (docs/localizer.md): each lamp is seen from the pose at its own
  // lines' time; the reported pose is the one at the frame's timestamp. false: the
  // frame is one pose (every lamp seen at the timestamp).
  bool per_line_motion = true;
  // The velocity within the frame (docs/localizer.md, "Time model"): with the angle
  // sensor, from each lamp's camera position in this frame and in the track's previous
  // frame (LocalizerTrack::sightings, at most track_max_gap_s before), its covariance
  // from their range precision and acceleration_sigma_mps2 over half their time apart;
  // otherwise from the track's last poses, when they and this frame are at most
  // track_max_gap_s apart in turn (its covariance: the poses' over their time spread,
  // plus acceleration_sigma_mps2 times its age, squared). Without the sensor's rotation
  // the rotation rate comes from the same two poses when it differs from zero by more
  // than the motion_significance quantile (chi-square, 3 dof) of its uncertainty. A
  // frame with a motion that is not still is also solved as one pose, and the lower
  // refinement cost wins (docs/localizer.md).
  double track_max_gap_s = 0.2;
  double acceleration_sigma_mps2 = 2.0;
  double motion_significance = 1e-3;
  // A new track's velocity: 0, with this uncertainty (the refinement's prior: it fits
  // the velocity then, RefinementOptions::fit_velocity).
  double new_track_velocity_sigma_mps = 1.0;
  // A frame with at least this many lamps that give a sighting (a usable conic, not cut
  // by the border) fits its velocity, with the sightings' velocity as the prior: their
  // rim points span the readout and measure it. With fewer lamps that velocity is held
  // (two lamps leave it weakly observed, and a fitted one takes up the model's errors).
  // docs/localizer.md, "Time model", has the measurements. 0: always held.
  int min_lamps_to_fit_velocity = 3;
  // The compass's yaw offset carried along the track (docs/localizer.md, "Compass
  // offset"): a frame whose lamps fix the yaw (two or more lamps with gravity) measures
  // the angle sensor's yaw error, and the track's next frames take the sensor's yaw
  // corrected by it, its uncertainty grown by yaw_offset_drift_rad_per_sqrt_s times the
  // square root of its age, while the sensor's rotation over the readout is gyro grade
  // (its rows interpolated: a smooth error), until it is no better than yaw_sigma_rad.
  // A fused compass error of 3 deg wandering over ~5 s changes by ~sqrt(2 sigma^2 / 5 s)
  // = 1.9 deg per sqrt(s).
  bool carry_yaw_offset = true;
  double yaw_offset_drift_rad_per_sqrt_s = deg_to_rad(2.0);
  // The same for the angle sensor's tilt error (docs/localizer.md, "Tilt offset"): a
  // refined frame of two or more lamps with gravity measures the tilt from its conics
  // (the gravity and yaw priors taken out), and the track's next frames take the
  // sensor's attitude tilted by the offset, with its sigma as gravity_sigma_rad, while
  // the rotation is gyro grade, until it is no better than gravity_sigma_rad. A fused
  // gravity error of 0.3 deg wandering over ~5 s changes by ~sqrt(2 sigma^2 / 5 s) =
  // 0.19 deg per sqrt(s).
  bool carry_tilt_offset = true;
  double tilt_offset_drift_rad_per_sqrt_s = deg_to_rad(0.2);
};

struct LocalizationResult {
  Reason reason = Reason::kNoLamp;
  std::string why;                        // one line: what happened (also on success)
  std::int64_t timestamp_ns = 0;
  Pose map_from_cam;                      // camera-to-map (valid when ok())
  // 6x6 over (x, y, z, rot x, rot y, rot z) in the map frame, REP-103; rotation as a
  // small rotation vector applied on the left. From the refinement's Gauss-Newton
  // normal matrix, or a first-order model of the closed form (docs/localizer.md).
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  LocalizationMethod method = LocalizationMethod::kNone;
  bool refined = false;
  std::vector<std::string> lamp_ids;      // lamps used in the solution
  int centre_lamps_used = 0;              // of those, used by their centre only (no usable conic)
  int lamps_detected = 0;                 // modulated lamps the decoder found
  int lamps_matched = 0;                  // of those, matched to the map
  double residual_px = 0.0;               // RMS conic/rim reprojection residual
  // The refinement's final cost (RefinementResult::final_cost; the closed form's when
  // the refinement kept it), 0 without a refinement.
  double refinement_cost = 0.0;
  double position_sigma_m = 0.0;          // sqrt(trace of the position covariance)
  double decode_ms = 0.0;
  double solve_ms = 0.0;
  // The camera's motion over the readout the solution used (still() with
  // per_line_motion off); its `source` says where the rotation and velocity came from.
  ReadoutMotion readout_motion;
  // Mean readout time of the used lamps (s after the timestamp): the covariance holds
  // readout_time_s^2 * readout_motion.velocity_covariance for the velocity.
  double readout_time_s = 0.0;
  DecodeResult decode;                    // what the decoder saw (overlays, tracking)

  bool ok() const noexcept { return reason == Reason::kOk; }
};

// Solves a pose from lamps that are already decoded and matched (the second half
// of Localizer::localize). `R_enu_cam` is the angle sensor's attitude, if any.
LocalizationResult localize_lamps(const Camera& camera, const LedMap& map, const DecodeResult& decoded,
                                  const std::optional<Eigen::Quaterniond>& q_enu_cam,
                                  const LocalizerOptions& options = {});
// The same with the camera's motion over the readout (null: one pose). The closed
// forms see each lamp's conic turned to the frame's time by the rotation at the lamp's
// mean rim time and the lamp moved by -velocity * that time; the refinement fits each
// rim point at its own line's time (refine_pose with motion). `q_enu_cam` is the
// attitude at the frame's timestamp. The patent solver ignores the motion.
LocalizationResult localize_lamps(const Camera& camera, const LedMap& map, const DecodeResult& decoded,
                                  const std::optional<Eigen::Quaterniond>& q_enu_cam, const ReadoutMotion* motion,
                                  const LocalizerOptions& options);

// One Localizer per camera stream. localize() is const and thread-safe; the
// tracking state lives in a LocalizerTrack that the caller owns, one per stream.
struct LocalizerTrack {
  std::optional<DecodeResult> previous;
  int frames_since_full_search = 0;
  // The last kMaxPoses localized frames (oldest first): the velocity within the next
  // frame, a straight line through their positions (1/10 s at 30 fps: the noise of two
  // poses' difference over 1/30 s is ~3x larger).
  // Each holds the pose at its lamps' mean readout time (timestamp + readout_time_s),
  // which the lamps determine whatever velocity was assumed (the pose at the timestamp
  // carries the assumed velocity times readout_time_s: differencing those would feed
  // the velocity back into itself), and the pose's covariance without the velocity's.
  struct Localized {
    std::int64_t timestamp_ns = 0;
    double readout_time_s = 0.0;
    Pose map_from_cam;  // at timestamp_ns + readout_time_s
    Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  };
  std::vector<Localized> poses;
  static constexpr std::size_t kMaxPoses = 4;
  // The last frame's lamps as seen one by one (lamp_sightings): the camera's position at
  // each lamp's mean readout time from its conic alone with the angle sensor's attitude
  // at that time. Differences of one lamp's positions between frames give the velocity:
  // they hold neither the velocity assumed for the frame's fit nor (for the same lamp
  // and a slowly wandering sensor error) the attitude's bias.
  struct LampSighting {
    std::string lamp_id;
    double time_s = 0.0;  // timestamp + the lamp's mean readout time, seconds
    Eigen::Vector3d camera_position_m = Eigen::Vector3d::Zero();
    double sigma_m = 0.0;  // its range precision (1 sigma)
  };
  std::vector<LampSighting> sightings;
  // The compass's yaw offset (LocalizerOptions::carry_yaw_offset): the yaw measured
  // from the lamps minus the angle sensor's, a Kalman estimate over the track's frames
  // (a random walk from N(0, yaw_sigma_rad^2)) as of timestamp_ns.
  struct YawOffset {
    std::int64_t timestamp_ns = 0;
    double offset_rad = 0.0;
    double variance_rad2 = 0.0;
  };
  std::optional<YawOffset> yaw_offset;
  // The angle sensor's tilt offset (LocalizerOptions::carry_tilt_offset): the rotation
  // about the map's horizontal axes (x, y) that takes the sensor's "up" to the one the
  // lamps measured, a Kalman estimate over the track's frames (a random walk from
  // N(0, gravity_sigma_rad^2 I)) as of timestamp_ns. The frame's attitude is
  // Rz(yaw offset) Exp(offset) R_sensor (map frame).
  struct TiltOffset {
    std::int64_t timestamp_ns = 0;
    Eigen::Vector2d offset_rad = Eigen::Vector2d::Zero();
    Eigen::Matrix2d covariance_rad2 = Eigen::Matrix2d::Zero();
  };
  std::optional<TiltOffset> tilt_offset;
};

// The camera's motion over the frame at timestamp_ns: the rotation from the angle
// sensor's (sensor_rotation, e.g. readout_rotation_from_imu) or else the track's
// rotation rate, the velocity from this frame's lamp sightings and the track's
// (LocalizerTrack::sightings) or else the track's poses (LocalizerOptions:
// track_max_gap_s, ...).
ReadoutMotion readout_motion_from_track(const LocalizerTrack& track, std::int64_t timestamp_ns,
                                        const std::optional<ReadoutMotion>& sensor_rotation, const Camera& camera,
                                        const LocalizerOptions& options,
                                        const std::vector<LocalizerTrack::LampSighting>& sightings = {});

class Localizer {
 public:
  // Throws std::invalid_argument for an invalid camera or map.
  Localizer(Camera camera, LedMap map, LocalizerOptions options = {});

  // Decodes the frame and solves its pose. With a track, searches around the
  // previous frame's lamps first and updates the track.
  LocalizationResult localize(const ImageView& image, std::int64_t timestamp_ns,
                              const std::optional<Eigen::Quaterniond>& q_enu_cam,
                              LocalizerTrack* track = nullptr) const;
  // The same with the angle sensor's rotation over the readout (relative to
  // q_enu_cam's time, the timestamp; readout_rotation_from_imu), which the time model
  // uses in place of the track's rotation rate.
  LocalizationResult localize(const ImageView& image, std::int64_t timestamp_ns,
                              const std::optional<Eigen::Quaterniond>& q_enu_cam,
                              const std::optional<ReadoutMotion>& sensor_rotation, LocalizerTrack* track) const;

  const Camera& camera() const noexcept { return decoder_.camera(); }
  const LedMap& map() const noexcept { return decoder_.map(); }
  const LocalizerOptions& options() const noexcept { return options_; }

 private:
  LocalizerOptions options_;
  StripeDecoder decoder_;
};

}  // namespace vlcloc
