// The map survey's shared state and stages (src/survey_fit.cpp: decoding, the
// joint fit, the results; src/survey_start.cpp: the start of the fit without
// ground truth). Internal to src/.
#pragma once

#include <vlcloc/survey.hpp>

#include "rim_residual.hpp"

#include <ceres/ceres.h>

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace vlcloc::detail {

// One lamp seen fully in one frame: what the fit uses.
struct Sighting {
  std::size_t frame = 0;
  std::size_t lamp = 0;
  std::vector<RimPoint> points;
  std::vector<Eigen::Vector2d> rim_px;  // the same points, raw pixels
  ImageConic conic;                     // ideal pixels
};

// ---- One survey run, in stages --------------------------------------------------------
// What the stages of survey_dataset share: the inputs, the result being filled, the
// sightings, which lamps are fitted, and the parameter blocks of the fit.
struct SurveyRun {
  SurveyRun(const Dataset& d, const SurveyOptions& o, bool gt)
      : ds(d), opt(o), prior(d.leds), nl(d.leds.lamps.size()), use_gt(gt) {}
  const Dataset& ds;
  const SurveyOptions& opt;
  const LedMap& prior;
  std::size_t nl;
  bool use_gt;
  SurveyResult res;
  std::vector<Sighting> sightings;
  std::vector<std::vector<const Sighting*>> by_lamp;
  std::vector<std::optional<AttitudeMeasurement>> attitude;
  std::vector<bool> unknown, anchor;
  std::vector<const Sighting*> used;  // the sightings of unknown lamps and anchors
  std::vector<std::array<double, 4>> lamp_x;
  // The fit's pose blocks: x = (t, dtheta), R_map_cam = Exp(dtheta) R_ref.
  std::vector<std::array<double, 6>> pose_x;
  std::vector<Eigen::Matrix3d> R_ref;
  std::vector<bool> frame_used;

  void say(const std::string& m) const {
    if (opt.log) opt.log(m);
  }
  std::vector<std::vector<const Sighting*>> used_by_frame() const {
    std::vector<std::vector<const Sighting*>> by_frame(ds.frames.size());
    for (const Sighting* s : used) by_frame[s->frame].push_back(s);
    return by_frame;
  }
  Eigen::Vector3d centre(std::size_t j) const { return {lamp_x[j][0], lamp_x[j][1], lamp_x[j][2]}; }
};

// Distances (raw px) of a sighting's rim points to the rim conic at (pose, lamp).
bool sighting_distances(const Sighting& s, const Pose& pose, const Eigen::Vector3d& c, double r,
                        std::vector<double>* d);
// The pose blocks start at the current poses (res.poses); frame_used from `used`.
void reset_pose_blocks(SurveyRun& run);
// The angle sensor's priors on every pose in the fit, the prior map on every
// unknown lamp; anchors held (ground truth: poses held).
void add_priors(SurveyRun& run, ceres::Problem& problem);
// The Schur ordering: poses eliminated first.
void order_poses_first(SurveyRun& run, const ceres::Problem& problem, ceres::Solver::Options& so);
// The poses of the fit's blocks back into res.poses.
void read_pose_blocks(SurveyRun& run);
// The start of the joint fit (survey_start.cpp).
void start_values(SurveyRun& run);

}  // namespace vlcloc::detail
