// The map survey's fits (docs/survey.md): decoding every frame, the triangulation
// of each lamp from its conics, and the Ceres fit of the rim points: lamps only
// (poses from the ground truth), or poses and unknown lamps jointly (anchors held,
// the angle sensor and the prior map as priors).
//
// Parameter blocks: a lamp is (c_x, c_y, c_z, r); a pose is x = (t, dtheta) with
// R_map_cam = Exp(dtheta) R_ref (R_ref its starting rotation). The residual of a
// rim point is the refinement's (src/rim_residual.hpp): the Sampson distance of
// the raw pixel to the distorted image of the rim, whitened by rim_sigma_px, under
// Huber's loss; the conic's derivatives with respect to (x, c, r) come from Jets.
#include <vlcloc/survey.hpp>

#include <vlcloc/refinement.hpp>
#include <vlcloc/replay.hpp>

#include "pose_priors_ceres.hpp"
#include "rim_residual.hpp"
#include "survey_run.hpp"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>
#include <stdexcept>

namespace vlcloc {

bool survey_available() noexcept { return true; }

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

using detail::RimPoint;
using detail::Sighting;
using detail::SurveyRun;

// Rim points of one lamp in one frame, as a function of the pose (6) and the lamp (4).
class SightingCost final : public ceres::CostFunction {
 public:
  SightingCost(const Sighting* s, const Eigen::Matrix3d* R_ref, double inv_sigma, double huber_k)
      : s_(s), R_ref_(R_ref), inv_sigma_(inv_sigma), huber_k_(huber_k) {
    set_num_residuals(static_cast<int>(s->points.size()));
    mutable_parameter_block_sizes()->push_back(6);
    mutable_parameter_block_sizes()->push_back(4);
  }

  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    using Vec6 = Eigen::Matrix<double, 6, 1>;
    using Row6 = Eigen::Matrix<double, 1, 6>;
    const bool jp = jacobians && jacobians[0], jl = jacobians && jacobians[1];
    Vec6 q;
    Eigen::Matrix<double, 6, 10> Jq;
    if (jp || jl) {
      using Jet = ceres::Jet<double, 10>;
      Jet x[6], l[4];
      for (int i = 0; i < 6; ++i) x[i] = Jet(p[0][i], i);
      for (int i = 0; i < 4; ++i) l[i] = Jet(p[1][i], 6 + i);
      const Eigen::Matrix<Jet, 6, 1> qj = detail::rim_conic_entries<Jet>(
          detail::rotation_from(x + 3, *R_ref_), Eigen::Matrix<Jet, 3, 1>(x[0], x[1], x[2]),
          Eigen::Matrix<Jet, 3, 1>(l[0], l[1], l[2]), l[3]);
      for (int i = 0; i < 6; ++i) {
        q[i] = qj[i].a;
        Jq.row(i) = qj[i].v.transpose();
      }
    } else {
      q = detail::rim_conic_entries<double>(detail::rotation_from(p[0] + 3, *R_ref_),
                                            Eigen::Vector3d(p[0][0], p[0][1], p[0][2]),
                                            Eigen::Vector3d(p[1][0], p[1][1], p[1][2]), p[1][3]);
    }
    if (!is_finite(q)) return false;
    const int n = num_residuals();
    for (int i = 0; i < n; ++i) {
      double e = 0.0, dist = 0.0, dr_de = 1.0;
      Row6 de_dq;
      if (!detail::point_residual(s_->points[static_cast<std::size_t>(i)], q, inv_sigma_, &e, &dist,
                                  (jp || jl) ? &de_dq : nullptr))
        return false;
      residuals[i] = detail::huber_residual(e, huber_k_, &dr_de);
      if (jp || jl) {
        const Eigen::Matrix<double, 1, 10> J = (dr_de * de_dq) * Jq;
        if (jp) Eigen::Map<Row6>(jacobians[0] + 6 * i) = J.head<6>();
        if (jl) Eigen::Map<Eigen::Matrix<double, 1, 4>>(jacobians[1] + 4 * i) = J.tail<4>();
      }
    }
    return true;
  }

 private:
  const Sighting* s_;
  const Eigen::Matrix3d* R_ref_;
  double inv_sigma_, huber_k_;
};

// The prior map as a prior on a lamp: each coordinate within sigma_m, the radius
// within sigma_rel of the prior radius.
struct LampPriorCost {
  Eigen::Vector3d c0;
  double r0, inv_sigma_m, inv_sigma_r;
  template <typename T>
  bool operator()(const T* l, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = (l[i] - T(c0[i])) * T(inv_sigma_m);
    r[3] = (l[3] - T(r0)) * T(inv_sigma_r);
    return true;
  }
};

void mean_std(const std::vector<double>& v, double* mean, double* sd) {
  *mean = *sd = 0.0;
  if (v.empty()) return;
  *mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  if (v.size() < 2) return;
  double s = 0.0;
  for (const double x : v) s += (x - *mean) * (x - *mean);
  *sd = std::sqrt(s / static_cast<double>(v.size() - 1));
}

void check_options(const SurveyOptions& o) {
  if (!(o.rim_sigma_px > 0.0) || !is_finite(o.rim_sigma_px) || !(o.huber_px > 0.0) || !is_finite(o.huber_px) ||
      o.min_frames < 1 || o.min_rim_points < 6 || !(o.max_rms_px > 0.0) || !(o.max_start_rms_px > 0.0) ||
      !(o.prior_position_sigma_m > 0.0) || !is_finite(o.prior_position_sigma_m) || !(o.prior_radius_sigma > 0.0) ||
      !is_finite(o.prior_radius_sigma) || o.max_iterations < 1)
    throw std::invalid_argument(
        "survey options out of range (rim_sigma_px, huber_px > 0; min_frames >= 1; "
        "min_rim_points >= 6; prior sigmas > 0; max_iterations >= 1)");
}

}  // namespace

namespace detail {

// Distances (raw px) of a sighting's rim points to the rim conic at (pose, lamp).
bool sighting_distances(const Sighting& s, const Pose& pose, const Eigen::Vector3d& c, double r,
                        std::vector<double>* d) {
  const Eigen::Matrix<double, 6, 1> q = detail::rim_conic_entries<double>(pose.R, pose.t, c, r);
  for (const RimPoint& p : s.points) {
    double e = 0.0, dist = 0.0;
    if (!detail::point_residual(p, q, 1.0, &e, &dist, nullptr)) return false;
    d->push_back(dist);
  }
  return true;
}

// The pose blocks start at the current poses.
void reset_pose_blocks(SurveyRun& run) {
  const std::size_t nf = run.ds.frames.size();
  run.pose_x.assign(nf, {0, 0, 0, 0, 0, 0});
  run.R_ref.assign(nf, Eigen::Matrix3d::Identity());
  run.frame_used.assign(nf, false);
  for (const Sighting* s : run.used) run.frame_used[s->frame] = true;
  for (std::size_t i = 0; i < nf; ++i) {
    if (!run.res.poses[i]) continue;
    const Pose& P = *run.res.poses[i];
    run.pose_x[i] = {P.t.x(), P.t.y(), P.t.z(), 0.0, 0.0, 0.0};
    run.R_ref[i] = P.R;
  }
}

// The angle sensor's priors on every pose in the fit, and the prior map on every
// unknown lamp; anchors held.
void add_priors(SurveyRun& run, ceres::Problem& problem) {
  for (std::size_t j = 0; j < run.nl; ++j) {
    if (!run.unknown[j] && !run.anchor[j]) continue;
    if (!problem.HasParameterBlock(run.lamp_x[j].data())) continue;
    if (run.anchor[j]) {
      problem.SetParameterBlockConstant(run.lamp_x[j].data());
      continue;
    }
    const Lamp& l = run.prior.lamps[j];
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<LampPriorCost, 4, 4>(
                                 new LampPriorCost{l.position_m, l.radius_m, 1.0 / run.opt.prior_position_sigma_m,
                                                   1.0 / (run.opt.prior_radius_sigma * l.radius_m)}),
                             nullptr, run.lamp_x[j].data());
    problem.SetParameterLowerBound(run.lamp_x[j].data(), 3, 1e-4);  // a radius stays positive
  }
  for (std::size_t i = 0; i < run.ds.frames.size(); ++i) {
    if (!run.frame_used[i] || !problem.HasParameterBlock(run.pose_x[i].data())) continue;
    if (run.use_gt) {
      problem.SetParameterBlockConstant(run.pose_x[i].data());
      continue;
    }
    if (const auto& a = run.attitude[i]) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<detail::GravityPriorCost, 2, 6>(new detail::GravityPriorCost{
              &run.R_ref[i], a->R_map_cam.transpose() * Eigen::Vector3d::UnitZ(), 1.0 / a->gravity_sigma_rad}),
          nullptr, run.pose_x[i].data());
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<detail::YawPriorCost, 1, 6>(
                                   new detail::YawPriorCost{&run.R_ref[i], a->R_map_cam, 1.0 / a->yaw_sigma_rad}),
                               nullptr, run.pose_x[i].data());
    }
  }
}

// The Schur ordering of the joint fit: each pose block touches only lamp blocks, so
// the poses are eliminated first and the reduced system is 4 x unknown lamps.
void order_poses_first(SurveyRun& run, const ceres::Problem& problem, ceres::Solver::Options& so) {
  so.linear_solver_type = ceres::DENSE_SCHUR;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (std::size_t i = 0; i < run.ds.frames.size(); ++i)
    if (run.frame_used[i] && problem.HasParameterBlock(run.pose_x[i].data()))
      ordering->AddElementToGroup(run.pose_x[i].data(), 0);
  for (std::size_t j = 0; j < run.nl; ++j)
    if (problem.HasParameterBlock(run.lamp_x[j].data())) ordering->AddElementToGroup(run.lamp_x[j].data(), 1);
  so.linear_solver_ordering = ordering;
}

// The poses of the fit's blocks back into res.poses.
void read_pose_blocks(SurveyRun& run) {
  for (std::size_t i = 0; i < run.ds.frames.size(); ++i) {
    if (!run.frame_used[i] || !run.res.poses[i]) continue;
    const double* x = run.pose_x[i].data();
    run.res.poses[i] = Pose{detail::rotation_from(x + 3, run.R_ref[i]), Eigen::Vector3d(x[0], x[1], x[2])};
  }
}

}  // namespace detail

namespace {

// Every frame decoded (the Localizer on the prior map: its poses are the starting
// poses without ground truth); the sightings, codes and attitudes kept.
void collect_sightings(SurveyRun& run) {
  const Dataset& ds = run.ds;
  const SurveyOptions& opt = run.opt;
  const auto t0 = Clock::now();
  run.say("decoding " + std::to_string(ds.frames.size()) + " frames");
  ReplayOptions ro;
  ro.localizer = opt.localizer;
  ro.threads = opt.threads;
  ro.keep_decodes = true;
  ro.progress = opt.progress;
  const ReplayResult replay = replay_dataset(ds, ro);
  run.res.decode_s = seconds_since(t0);

  std::vector<std::vector<double>> freq(run.nl), duty(run.nl);
  run.attitude.assign(ds.frames.size(), std::nullopt);
  for (const FrameOutcome& fo : replay.frames) {
    const std::size_t i = fo.index;
    if (run.use_gt)
      run.res.poses[i] = groundtruth_at(ds, fo.timestamp_ns);
    else if (fo.result.ok())
      run.res.poses[i] = fo.result.map_from_cam;
    if (ds.has_imu()) {
      if (const auto q = interpolate_attitude(ds.imu, fo.timestamp_ns)) {
        AttitudeMeasurement a;
        a.R_map_cam = map_from_enu(run.prior.map_north_rad) * q->normalized().toRotationMatrix();
        a.gravity_sigma_rad = opt.localizer.gravity_sigma_rad;
        a.yaw_sigma_rad = opt.localizer.yaw_sigma_rad;
        run.attitude[i] = a;
      }
    }
    for (const DetectedLamp& d : fo.result.decode.lamps) {
      if (d.reason != Reason::kOk || !d.map_index || *d.map_index >= run.nl) continue;
      const std::size_t j = *d.map_index;
      run.res.lamps[j].frames.push_back(i);
      if (d.frequency_hz > 0.0) {
        freq[j].push_back(d.frequency_hz);
        duty[j].push_back(d.duty_cycle);
      }
      // A lamp read over its halo (conic_usable false) has rim points that are no disk's
      // outline: the fit would take them as one (11 px rms on hard's saturated lamps).
      if (d.on_border || !d.conic_usable || !d.conic_undistorted ||
          static_cast<int>(d.rim_points_px.size()) < opt.min_rim_points)
        continue;
      Sighting s;
      s.frame = i;
      s.lamp = j;
      s.conic = *d.conic_undistorted;
      for (const Eigen::Vector2d& px : d.rim_points_px)
        if (const auto rp = detail::rim_point_from_pixel(ds.camera, px)) {
          s.points.push_back(*rp);
          s.rim_px.push_back(px);
        }
      if (static_cast<int>(s.points.size()) >= opt.min_rim_points) run.sightings.push_back(std::move(s));
    }
  }
  for (std::size_t j = 0; j < run.nl; ++j) {
    MeasuredCode& mc = run.res.lamps[j].code;
    mc.detections = static_cast<int>(freq[j].size());
    mean_std(freq[j], &mc.frequency_mean_hz, &mc.frequency_std_hz);
    mean_std(duty[j], &mc.duty_mean, &mc.duty_std);
  }
  // Sightings in frames without a pose cannot be used.
  auto& sg = run.sightings;
  sg.erase(std::remove_if(sg.begin(), sg.end(), [&](const Sighting& s) { return !run.res.poses[s.frame]; }), sg.end());
  run.by_lamp.assign(run.nl, {});
  for (const Sighting& s : sg) run.by_lamp[s.lamp].push_back(&s);
}

// Which lamps are unknowns, anchors, or left alone. False: nothing to survey.
bool classify_lamps(SurveyRun& run) {
  run.unknown.assign(run.nl, false);
  run.anchor.assign(run.nl, false);
  int anchors_seen = 0;
  for (std::size_t j = 0; j < run.nl; ++j) {
    LampSurvey& ls = run.res.lamps[j];
    const int n = static_cast<int>(run.by_lamp[j].size());
    if (!run.use_gt && run.prior.lamps[j].surveyed) {
      run.anchor[j] = n > 0;
      anchors_seen += n > 0 ? 1 : 0;
      ls.status = LampSurveyStatus::kAnchor;
      ls.why =
          n > 0 ? "anchor (surveyed: true): held at the prior position" : "anchor (surveyed: true), not seen fully";
    } else if (ls.frames.empty()) {
      ls.status = LampSurveyStatus::kUnseen;
      ls.why = "never identified: left as in the prior map";
    } else if (n < run.opt.min_frames) {
      ls.status = LampSurveyStatus::kTooFewFrames;
      ls.why = "seen fully in " + std::to_string(n) + " frame(s) with a pose (< " + std::to_string(run.opt.min_frames) +
               "): left as in the prior map";
    } else {
      run.unknown[j] = true;
    }
  }
  if (!run.use_gt && anchors_seen < 2)
    run.say("warning: only " + std::to_string(anchors_seen) +
            " anchor(s) seen fully; the unknown lamps are held mainly by the prior map");
  // Sightings of lamps that are neither unknown nor anchors do not enter the fit.
  for (const Sighting& s : run.sightings)
    if (run.unknown[s.lamp] || run.anchor[s.lamp]) run.used.push_back(&s);
  run.lamp_x.resize(run.nl);
  for (std::size_t j = 0; j < run.nl; ++j) {
    const Lamp& l = run.prior.lamps[j];
    run.lamp_x[j] = {l.position_m.x(), l.position_m.y(), l.position_m.z(), l.radius_m};
  }
  return std::any_of(run.unknown.begin(), run.unknown.end(), [](bool b) { return b; });
}

// The rim points of every used sighting, the priors; lamps alone (ground truth) or
// with the poses. Returns the solver's summary; the problem stays for the covariance.
ceres::Solver::Summary joint_fit(SurveyRun& run, ceres::Problem& problem) {
  reset_pose_blocks(run);
  const double inv_sigma = 1.0 / run.opt.rim_sigma_px, huber_k = run.opt.huber_px / run.opt.rim_sigma_px;
  for (const Sighting* s : run.used)
    problem.AddResidualBlock(new SightingCost(s, &run.R_ref[s->frame], inv_sigma, huber_k), nullptr,
                             run.pose_x[s->frame].data(), run.lamp_x[s->lamp].data());
  add_priors(run, problem);
  ceres::Solver::Options so;
  so.max_num_iterations = run.opt.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.function_tolerance = 1e-9;
  so.parameter_tolerance = 1e-10;
  if (run.use_gt)
    so.linear_solver_type = ceres::DENSE_QR;  // 4 unknowns per lamp, lamps independent
  else
    order_poses_first(run, problem, so);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  return summary;
}

// One fitted lamp's outcome: surveyed, or failed with the reason.
void judge_lamp(SurveyRun& run, std::size_t j, bool has_fit, const ceres::Covariance* cov) {
  LampSurvey& ls = run.res.lamps[j];
  const auto& l = run.lamp_x[j];
  const Eigen::Vector3d c = run.centre(j);
  const auto fail = [&](const std::string& why) {
    ls.status = LampSurveyStatus::kFailed;
    ls.why = why;
  };
  if (!has_fit || ls.frames_used == 0)
    return fail("every frame that sees it fully was left out of the fit: left as in the prior map");
  if (!is_finite(c) || !(l[3] > 0.0) || !std::isfinite(l[3]))
    return fail("the fit left it undefined: left as in the prior map");
  if (!(ls.rim_rms_px <= run.opt.max_rms_px)) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "the fit leaves its rim points %.2f px rms off (> max_rms_px %.2f): left as in the prior map",
                  ls.rim_rms_px, run.opt.max_rms_px);
    return fail(buf);
  }
  ls.status = LampSurveyStatus::kSurveyed;
  ls.surveyed.position_m = c;
  ls.surveyed.radius_m = l[3];
  ls.surveyed.surveyed = true;
  ls.shift_m = (c - ls.prior.position_m).norm();
  ls.why = "surveyed from " + std::to_string(ls.frames_used) + " frames";
  Eigen::Matrix4d C;
  if (cov && cov->GetCovarianceBlock(l.data(), l.data(), C.data()) && is_finite(C)) {
    ls.position_covariance = C.topLeftCorner<3, 3>();
    ls.radius_sigma_m = std::sqrt(std::max(0.0, C(3, 3)));
    ls.has_covariance = true;
  }
  // A lamp seen only in frames that see no other fitted or anchored lamp moves
  // with those frames' positions: the rims do not determine it, only its prior
  // does (its 1 sigma is the prior's). Not surveyed.
  if (ls.has_covariance && ls.position_sigma_m().maxCoeff() > 0.5 * run.opt.prior_position_sigma_m) {
    fail(
        "not determined by the walk (1 sigma near the prior's: seen only in frames without another "
        "anchored or surveyed lamp): left as in the prior map");
    ls.surveyed = ls.prior;
    ls.shift_m = 0.0;
    return;
  }
  run.res.map.lamps[j] = ls.surveyed;
}

// Poses, per-lamp rim statistics and outcomes from the fitted blocks.
void fill_results(SurveyRun& run, const ceres::Problem& problem, const ceres::Covariance* cov) {
  for (std::size_t i = 0; i < run.ds.frames.size(); ++i)
    if (!run.use_gt && !run.frame_used[i]) run.res.poses[i] = std::nullopt;  // not in the fit: no fitted pose
  if (!run.use_gt) read_pose_blocks(run);
  double sum_sq = 0.0;
  std::size_t n_pts = 0;
  std::vector<double> lamp_sq(run.nl, 0.0);
  std::vector<int> lamp_n(run.nl, 0), lamp_frames(run.nl, 0);
  for (const Sighting* s : run.used) {
    std::vector<double> d;
    if (!sighting_distances(*s, *run.res.poses[s->frame], run.centre(s->lamp), run.lamp_x[s->lamp][3], &d)) continue;
    for (const double v : d) lamp_sq[s->lamp] += v * v;
    lamp_n[s->lamp] += static_cast<int>(d.size());
    lamp_frames[s->lamp] += 1;
  }
  for (std::size_t j = 0; j < run.nl; ++j) {
    LampSurvey& ls = run.res.lamps[j];
    sum_sq += lamp_sq[j];
    n_pts += static_cast<std::size_t>(lamp_n[j]);
    ls.frames_used = lamp_frames[j];
    ls.rim_points_used = lamp_n[j];
    ls.rim_rms_px = lamp_n[j] ? std::sqrt(lamp_sq[j] / lamp_n[j]) : 0.0;
    if (run.unknown[j]) judge_lamp(run, j, problem.HasParameterBlock(run.lamp_x[j].data()), cov);
  }
  run.res.rim_rms_px = n_pts ? std::sqrt(sum_sq / static_cast<double>(n_pts)) : 0.0;
  run.res.frames_used = static_cast<std::size_t>(std::count(run.frame_used.begin(), run.frame_used.end(), true));
}

}  // namespace

SurveyResult survey_dataset(const Dataset& ds, const SurveyOptions& opt) {
  check_options(opt);
  const LedMap& prior = ds.leds;
  const bool use_gt = ds.has_groundtruth() && !opt.ignore_groundtruth;
  if (!use_gt) {
    const auto anchors =
        std::count_if(prior.lamps.begin(), prior.lamps.end(), [](const Lamp& l) { return l.surveyed; });
    if (anchors < 2)
      throw DatasetError(ds.root + "/leds.yaml", 0, "leds[].surveyed",
                         "a survey without groundtruth.csv needs at least 2 anchors (lamps with surveyed: true, "
                         "the default), found " +
                             std::to_string(anchors) +
                             ": mark the lamps whose position is measured, or record ground-truth poses");
  }
  SurveyRun run(ds, opt, use_gt);
  SurveyResult& res = run.res;
  res.used_groundtruth = use_gt;
  res.map = prior;
  res.frames = ds.frames.size();
  res.poses.assign(ds.frames.size(), std::nullopt);
  res.lamps.resize(run.nl);
  for (std::size_t j = 0; j < run.nl; ++j) {
    res.lamps[j].id = prior.lamps[j].id;
    res.lamps[j].prior = res.lamps[j].surveyed = prior.lamps[j];
  }

  collect_sightings(run);
  if (!classify_lamps(run)) {
    res.reason = run.sightings.empty() && !ds.frames.empty() ? Reason::kNoLamp : Reason::kOk;
    res.why = "no lamp to survey (every lamp is an anchor, unseen or seen in too few frames)";
    return std::move(run.res);
  }
  const auto t1 = Clock::now();
  start_values(run);
  run.say("fitting " + std::to_string(std::count(run.unknown.begin(), run.unknown.end(), true)) + " lamps" +
          (use_gt ? " (ground-truth poses)" : " and the poses of the frames that see them") + ", " +
          std::to_string(run.used.size()) + " sightings");

  ceres::Problem::Options po;
  po.enable_fast_removal = false;
  ceres::Problem problem(po);
  const ceres::Solver::Summary summary = joint_fit(run, problem);
  res.iterations = static_cast<int>(summary.iterations.size()) - 1;
  res.initial_cost = summary.initial_cost;
  res.final_cost = summary.final_cost;
  if (!summary.IsSolutionUsable()) {
    res.reason = Reason::kNotConverged;
    res.why = "survey fit failed: " + summary.message;
    res.fit_s = seconds_since(t1);
    return std::move(run.res);
  }

  // Covariance of the unknown lamps: dense SVD with ground truth (lamps independent),
  // sparse QR without (the poses' uncertainty included).
  ceres::Covariance::Options co;
  co.algorithm_type = use_gt ? ceres::DENSE_SVD : ceres::SPARSE_QR;
  co.null_space_rank = use_gt ? -1 : 0;
  co.num_threads = 1;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (std::size_t j = 0; j < run.nl; ++j)
    if (run.unknown[j] && problem.HasParameterBlock(run.lamp_x[j].data()))
      blocks.emplace_back(run.lamp_x[j].data(), run.lamp_x[j].data());
  const bool have_cov = !blocks.empty() && cov.Compute(blocks, &problem);

  fill_results(run, problem, have_cov ? &cov : nullptr);
  res.fit_s = seconds_since(t1);
  res.reason = Reason::kOk;
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s: %d iterations, rim rms %.3f px, covariance %s",
                use_gt ? "lamps fitted on ground-truth poses" : "poses and lamps fitted jointly", res.iterations,
                res.rim_rms_px, have_cov ? "computed" : "not available (rank deficient)");
  res.why = buf;
  return std::move(run.res);
}

}  // namespace vlcloc
