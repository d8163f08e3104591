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

// One lamp seen fully in one frame: what the fit uses.
struct Sighting {
  std::size_t frame = 0;
  std::size_t lamp = 0;
  std::vector<RimPoint> points;
  std::vector<Eigen::Vector2d> rim_px;  // the same points, raw pixels
  ImageConic conic;                     // ideal pixels
};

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

// Centre and radius of a lamp from its sightings with known poses. The image of
// a horizontal disk's centre is the pole of the horizon line (vanishing line of
// horizontal planes) with respect to its conic (vlcloc/conic.hpp); the centre is
// the least-squares meeting point of those rays, sum |(I - d d^T)(X - t)|^2, with
// the prior position as a weak prior (so two nearly parallel rays still give an
// answer). Each ray is weighted by its precision: 1 / (D sigma_px / f)^2 across
// it, D the distance to the prior position, sigma_px = 0.5 px for the centre's
// image. The radius: the rim points cast onto the plane z = c_z, their median
// distance from the centre, median over frames.
bool triangulate(const Camera& cam, const std::vector<const Sighting*>& ss, const std::vector<Pose>& poses,
                 const Lamp& prior, double prior_sigma_m, Eigen::Vector3d* c, double* r) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity() / (prior_sigma_m * prior_sigma_m);
  Eigen::Vector3d b = A * prior.position;
  const Eigen::Matrix3d Kinv = cam.K.inverse();
  const double focal = 0.5 * (cam.fx() + cam.fy());
  constexpr double kCentreSigmaPx = 0.5;
  int rays = 0;
  for (std::size_t k = 0; k < ss.size(); ++k) {
    const Pose& P = poses[k];
    const Eigen::Vector3d n_cam = P.R.transpose() * Eigen::Vector3d::UnitZ();
    const auto px = pole(ss[k]->conic, vanishing_line(cam.K, n_cam));
    if (!px) continue;
    Eigen::Vector3d d = P.R * (Kinv * px->homogeneous());
    if (!(d.z() > 0.0)) continue;  // the lamp is above the camera
    d.normalize();
    const double D = std::max(0.1, (prior.position - P.t).norm());
    const double w = 1.0 / ((D * kCentreSigmaPx / focal) * (D * kCentreSigmaPx / focal));
    const Eigen::Matrix3d M = w * (Eigen::Matrix3d::Identity() - d * d.transpose());
    A += M;
    b += M * P.t;
    ++rays;
  }
  if (rays == 0) return false;
  *c = A.ldlt().solve(b);
  if (!is_finite(*c)) return false;
  std::vector<double> radii;
  for (std::size_t k = 0; k < ss.size(); ++k) {
    const Pose& P = poses[k];
    std::vector<double> d;
    for (const RimPoint& p : ss[k]->points) {
      const Eigen::Vector3d m = P.R * p.b.homogeneous();
      if (!(m.z() > 1e-9)) continue;
      const Eigen::Vector3d X = P.t + ((c->z() - P.t.z()) / m.z()) * m;
      d.push_back((X - *c).head<2>().norm());
    }
    if (d.empty()) continue;
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    radii.push_back(d[d.size() / 2]);
  }
  if (radii.empty()) return false;
  std::nth_element(radii.begin(), radii.begin() + static_cast<std::ptrdiff_t>(radii.size() / 2), radii.end());
  *r = radii[radii.size() / 2];
  return std::isfinite(*r) && *r > 0.0;
}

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
      o.min_frames < 1 || o.min_rim_points < 6 || !(o.max_rms_px > 0.0) || !(o.max_start_rms_px > 0.0) || !(o.prior_position_sigma_m > 0.0) ||
      !is_finite(o.prior_position_sigma_m) || !(o.prior_radius_sigma > 0.0) || !is_finite(o.prior_radius_sigma) ||
      o.max_iterations < 1)
    throw std::invalid_argument("survey options out of range (rim_sigma_px, huber_px > 0; min_frames >= 1; "
                                "min_rim_points >= 6; prior sigmas > 0; max_iterations >= 1)");
}

}  // namespace

SurveyResult survey_dataset(const Dataset& ds, const SurveyOptions& opt) {
  check_options(opt);
  const auto say = [&](const std::string& m) {
    if (opt.log) opt.log(m);
  };
  const LedMap& prior = ds.leds;
  const std::size_t nl = prior.lamps.size();
  const bool use_gt = ds.has_groundtruth() && !opt.ignore_groundtruth;
  if (!use_gt) {
    const auto anchors = std::count_if(prior.lamps.begin(), prior.lamps.end(), [](const Lamp& l) { return l.surveyed; });
    if (anchors < 2)
      throw DatasetError(ds.root + "/leds.yaml", 0, "leds[].surveyed",
                         "a survey without groundtruth.csv needs at least 2 anchors (lamps with surveyed: true, "
                         "the default), found " + std::to_string(anchors) +
                             ": mark the lamps whose position is measured, or record ground-truth poses");
  }
  SurveyResult res;
  res.used_groundtruth = use_gt;
  res.map = prior;
  res.frames = ds.frames.size();
  res.poses.assign(ds.frames.size(), std::nullopt);
  res.lamps.resize(nl);
  for (std::size_t j = 0; j < nl; ++j) {
    res.lamps[j].id = prior.lamps[j].id;
    res.lamps[j].prior = res.lamps[j].surveyed = prior.lamps[j];
  }

  // ---- Decode every frame (the Localizer on the prior map: its poses are the
  // starting poses without ground truth) ---------------------------------------------
  const auto t0 = Clock::now();
  say("decoding " + std::to_string(ds.frames.size()) + " frames");
  ReplayOptions ro;
  ro.localizer = opt.localizer;
  ro.threads = opt.threads;
  ro.keep_decodes = true;
  ro.progress = opt.progress;
  const ReplayResult replay = replay_dataset(ds, ro);
  res.decode_s = seconds_since(t0);

  std::vector<Sighting> sightings;
  std::vector<std::vector<double>> freq(nl), duty(nl);
  std::vector<std::optional<AttitudeMeasurement>> attitude(ds.frames.size());
  for (const FrameOutcome& fo : replay.frames) {
    const std::size_t i = fo.index;
    if (use_gt) res.poses[i] = groundtruth_at(ds, fo.timestamp_ns);
    else if (fo.result.ok()) res.poses[i] = fo.result.map_from_cam;
    if (ds.has_imu()) {
      if (const auto q = interpolate_attitude(ds.imu, fo.timestamp_ns)) {
        AttitudeMeasurement a;
        a.R_map_cam = map_from_enu(prior.map_north_rad) * q->normalized().toRotationMatrix();
        a.gravity_sigma_rad = opt.localizer.gravity_sigma_rad;
        a.yaw_sigma_rad = opt.localizer.yaw_sigma_rad;
        attitude[i] = a;
      }
    }
    for (const DetectedLamp& d : fo.result.decode.lamps) {
      if (d.reason != Reason::kOk || !d.map_index || *d.map_index >= nl) continue;
      const std::size_t j = *d.map_index;
      res.lamps[j].frames.push_back(i);
      if (d.frequency_hz > 0.0) {
        freq[j].push_back(d.frequency_hz);
        duty[j].push_back(d.duty_cycle);
      }
      if (d.on_border || !d.conic_undistorted || static_cast<int>(d.rim_points_px.size()) < opt.min_rim_points)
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
      if (static_cast<int>(s.points.size()) >= opt.min_rim_points) sightings.push_back(std::move(s));
    }
  }
  for (std::size_t j = 0; j < nl; ++j) {
    MeasuredCode& mc = res.lamps[j].code;
    mc.detections = static_cast<int>(freq[j].size());
    mean_std(freq[j], &mc.frequency_mean_hz, &mc.frequency_std_hz);
    mean_std(duty[j], &mc.duty_mean, &mc.duty_std);
  }
  // Sightings in frames without a pose cannot be used.
  sightings.erase(std::remove_if(sightings.begin(), sightings.end(),
                                 [&](const Sighting& s) { return !res.poses[s.frame]; }),
                  sightings.end());
  std::vector<std::vector<const Sighting*>> by_lamp(nl);
  for (const Sighting& s : sightings) by_lamp[s.lamp].push_back(&s);

  // ---- Which lamps are unknowns, anchors, or left alone -----------------------------
  std::vector<bool> unknown(nl, false), anchor(nl, false);
  int anchors_seen = 0;
  for (std::size_t j = 0; j < nl; ++j) {
    LampSurvey& ls = res.lamps[j];
    const int n = static_cast<int>(by_lamp[j].size());
    if (!use_gt && prior.lamps[j].surveyed) {
      anchor[j] = n > 0;
      anchors_seen += n > 0 ? 1 : 0;
      ls.status = LampSurveyStatus::kAnchor;
      ls.note = n > 0 ? "anchor (surveyed: true): held at the prior position" : "anchor (surveyed: true), not seen fully";
    } else if (ls.frames.empty()) {
      ls.status = LampSurveyStatus::kUnseen;
      ls.note = "never identified: left as in the prior map";
    } else if (n < opt.min_frames) {
      ls.status = LampSurveyStatus::kTooFewFrames;
      ls.note = "seen fully in " + std::to_string(n) + " frame(s) with a pose (< " + std::to_string(opt.min_frames) +
                "): left as in the prior map";
    } else {
      unknown[j] = true;
    }
  }
  if (!use_gt && anchors_seen < 2)
    say("warning: only " + std::to_string(anchors_seen) +
        " anchor(s) seen fully; the unknown lamps are held mainly by the prior map");
  // Sightings of lamps that are neither unknown nor anchors do not enter the fit.
  std::vector<const Sighting*> used;
  for (const Sighting& s : sightings)
    if (unknown[s.lamp] || anchor[s.lamp]) used.push_back(&s);
  if (std::none_of(unknown.begin(), unknown.end(), [](bool b) { return b; })) {
    res.reason = sightings.empty() && replay.frames.size() ? Reason::kNoLamp : Reason::kOk;
    res.why = "no lamp to survey (every lamp is an anchor, unseen or seen in too few frames)";
    return res;
  }

  // ---- Starting values: each unknown lamp triangulated from the starting poses -------
  const auto t1 = Clock::now();
  std::vector<std::array<double, 4>> lamp_x(nl);
  for (std::size_t j = 0; j < nl; ++j) {
    const Lamp& l = prior.lamps[j];
    lamp_x[j] = {l.position.x(), l.position.y(), l.position.z(), l.radius};
  }
  const auto triangulate_unknowns = [&] {
    for (std::size_t j = 0; j < nl; ++j) {
      if (!unknown[j]) continue;
      std::vector<Pose> poses;
      for (const Sighting* s : by_lamp[j]) poses.push_back(*res.poses[s->frame]);
      Eigen::Vector3d c;
      double r = 0.0;
      if (triangulate(ds.camera, by_lamp[j], poses, prior.lamps[j], opt.prior_position_sigma_m, &c, &r))
        lamp_x[j] = {c.x(), c.y(), c.z(), r};
    }
  };
  triangulate_unknowns();
  if (!use_gt) {
    // The starting poses were solved on the prior map (centimetres off). Two rounds
    // of: each frame's pose refined on the current map (refine_pose: its lamps' rim
    // points, the angle sensor), then the unknown lamps triangulated again on those
    // poses. This brings the joint fit's start within its basin (a start a lamp's
    // image radius off the rims is not).
    std::vector<std::vector<const Sighting*>> by_frame(ds.frames.size());
    for (const Sighting* s : used) by_frame[s->frame].push_back(s);
    RefinementOptions rfo = opt.localizer.refinement;
    rfo.rim_sigma_px = opt.rim_sigma_px;
    rfo.huber_px = opt.huber_px;
    rfo.estimate_covariance = false;
    for (int round = 0; round < 2; ++round) {
      int refined = 0;
      for (std::size_t i = 0; i < ds.frames.size(); ++i) {
        if (by_frame[i].empty() || !res.poses[i]) continue;
        std::vector<LampObservation> obs;
        for (const Sighting* s : by_frame[i]) {
          const auto& l = lamp_x[s->lamp];
          obs.push_back(LampObservation{s->conic, Eigen::Vector3d(l[0], l[1], l[2]), l[3], s->rim_px});
        }
        const RefinementResult rr =
            refine_pose(ds.camera, obs, *res.poses[i], attitude[i] ? &*attitude[i] : nullptr, rfo);
        if (rr.reason == Reason::kOk) {
          res.poses[i] = rr.map_from_cam;
          ++refined;
        }
      }
      triangulate_unknowns();
      say("start, round " + std::to_string(round + 1) + ": " + std::to_string(refined) +
          " poses refined on the current map, unknown lamps triangulated again");
    }
    // A frame whose rims the start still misses by pixels (a pose in the wrong
    // basin, e.g. the mirrored solution of one circle) would pull the joint fit
    // into a wrong minimum: such frames are left out of it.
    std::vector<bool> drop(ds.frames.size(), false);
    int dropped = 0;
    for (std::size_t i = 0; i < ds.frames.size(); ++i) {
      if (by_frame[i].empty() || !res.poses[i]) continue;
      std::vector<double> d;
      for (const Sighting* s : by_frame[i]) {
        const auto& l = lamp_x[s->lamp];
        if (!sighting_distances(*s, *res.poses[i], Eigen::Vector3d(l[0], l[1], l[2]), l[3], &d)) d.push_back(1e9);
      }
      double sq = 0.0;
      for (const double v : d) sq += v * v;
      if (!(std::sqrt(sq / static_cast<double>(std::max<std::size_t>(1, d.size()))) <= opt.max_start_rms_px)) {
        drop[i] = true;
        ++dropped;
      }
    }
    used.erase(std::remove_if(used.begin(), used.end(), [&](const Sighting* s) { return drop[s->frame]; }), used.end());
    if (dropped) say(std::to_string(dropped) + " frames left out: their start misses the rims by more than max_start_rms_px");
  }
  say("fitting " + std::to_string(std::count(unknown.begin(), unknown.end(), true)) + " lamps" +
      (use_gt ? " (ground-truth poses)" : " and the poses of the frames that see them") + ", " +
      std::to_string(used.size()) + " sightings");

  // ---- The joint fit -------------------------------------------------------------------
  std::vector<std::array<double, 6>> pose_x(ds.frames.size());
  std::vector<Eigen::Matrix3d> R_ref(ds.frames.size(), Eigen::Matrix3d::Identity());
  std::vector<bool> frame_used(ds.frames.size(), false);
  for (const Sighting* s : used) frame_used[s->frame] = true;
  for (std::size_t i = 0; i < ds.frames.size(); ++i) {
    if (!res.poses[i]) continue;
    const Pose& P = *res.poses[i];
    pose_x[i] = {P.t.x(), P.t.y(), P.t.z(), 0.0, 0.0, 0.0};
    R_ref[i] = P.R;
  }
  ceres::Problem::Options po;
  po.enable_fast_removal = false;
  ceres::Problem problem(po);
  const double inv_sigma = 1.0 / opt.rim_sigma_px, huber_k = opt.huber_px / opt.rim_sigma_px;
  for (const Sighting* s : used)
    problem.AddResidualBlock(new SightingCost(s, &R_ref[s->frame], inv_sigma, huber_k), nullptr,
                             pose_x[s->frame].data(), lamp_x[s->lamp].data());
  for (std::size_t j = 0; j < nl; ++j) {
    if (!unknown[j] && !anchor[j]) continue;
    if (anchor[j] || !problem.HasParameterBlock(lamp_x[j].data())) {
      if (problem.HasParameterBlock(lamp_x[j].data())) problem.SetParameterBlockConstant(lamp_x[j].data());
      continue;
    }
    const Lamp& l = prior.lamps[j];
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<LampPriorCost, 4, 4>(new LampPriorCost{
            l.position, l.radius, 1.0 / opt.prior_position_sigma_m, 1.0 / (opt.prior_radius_sigma * l.radius)}),
        nullptr, lamp_x[j].data());
    problem.SetParameterLowerBound(lamp_x[j].data(), 3, 1e-4);  // a radius stays positive
  }
  for (std::size_t i = 0; i < ds.frames.size(); ++i) {
    if (!frame_used[i]) continue;
    if (use_gt) {
      problem.SetParameterBlockConstant(pose_x[i].data());
      continue;
    }
    if (const auto& a = attitude[i]) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<detail::GravityPriorCost, 2, 6>(
                                   new detail::GravityPriorCost{&R_ref[i], a->R_map_cam.transpose() * Eigen::Vector3d::UnitZ(),
                                                                1.0 / a->gravity_sigma_rad}),
                               nullptr, pose_x[i].data());
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<detail::YawPriorCost, 1, 6>(
                                   new detail::YawPriorCost{&R_ref[i], a->R_map_cam, 1.0 / a->yaw_sigma_rad}),
                               nullptr, pose_x[i].data());
    }
  }
  ceres::Solver::Options so;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.function_tolerance = 1e-9;
  so.parameter_tolerance = 1e-10;
  if (use_gt) {
    so.linear_solver_type = ceres::DENSE_QR;  // 4 unknowns per lamp, lamps independent
  } else {
    // Schur complement on the lamps: each pose block touches only lamp blocks, so
    // the poses are eliminated first and the reduced system is 4 x unknown lamps.
    so.linear_solver_type = ceres::DENSE_SCHUR;
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (std::size_t i = 0; i < ds.frames.size(); ++i)
      if (frame_used[i]) ordering->AddElementToGroup(pose_x[i].data(), 0);
    for (std::size_t j = 0; j < nl; ++j)
      if (problem.HasParameterBlock(lamp_x[j].data())) ordering->AddElementToGroup(lamp_x[j].data(), 1);
    so.linear_solver_ordering = ordering;
  }
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  res.iterations = static_cast<int>(summary.iterations.size()) - 1;
  res.initial_cost = summary.initial_cost;
  res.final_cost = summary.final_cost;
  if (!summary.IsSolutionUsable()) {
    res.reason = Reason::kNotConverged;
    res.why = "survey fit failed: " + summary.message;
    res.fit_s = seconds_since(t1);
    return res;
  }

  // ---- Covariance of the unknown lamps ------------------------------------------------
  ceres::Covariance::Options co;
  co.algorithm_type = use_gt ? ceres::DENSE_SVD : ceres::SPARSE_QR;
  co.null_space_rank = use_gt ? -1 : 0;
  co.num_threads = 1;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (std::size_t j = 0; j < nl; ++j)
    if (unknown[j] && problem.HasParameterBlock(lamp_x[j].data()))
      blocks.emplace_back(lamp_x[j].data(), lamp_x[j].data());
  const bool have_cov = !blocks.empty() && cov.Compute(blocks, &problem);

  // ---- Results ---------------------------------------------------------------------------
  for (std::size_t i = 0; i < ds.frames.size(); ++i) {
    if (!use_gt && !frame_used[i]) res.poses[i] = std::nullopt;  // not in the fit: no fitted pose
    if (use_gt || !frame_used[i] || !res.poses[i]) continue;
    const double* x = pose_x[i].data();
    res.poses[i] = Pose{detail::rotation_from(x + 3, R_ref[i]), Eigen::Vector3d(x[0], x[1], x[2])};
  }
  double sum_sq = 0.0;
  std::size_t n_pts = 0;
  std::vector<double> lamp_sq(nl, 0.0);
  std::vector<int> lamp_n(nl, 0), lamp_frames(nl, 0);
  for (const Sighting* s : used) {
    const auto& l = lamp_x[s->lamp];
    std::vector<double> d;
    if (!sighting_distances(*s, *res.poses[s->frame], Eigen::Vector3d(l[0], l[1], l[2]), l[3], &d)) continue;
    for (const double v : d) lamp_sq[s->lamp] += v * v;
    lamp_n[s->lamp] += static_cast<int>(d.size());
    lamp_frames[s->lamp] += 1;
  }
  for (std::size_t j = 0; j < nl; ++j) {
    LampSurvey& ls = res.lamps[j];
    sum_sq += lamp_sq[j];
    n_pts += static_cast<std::size_t>(lamp_n[j]);
    ls.frames_used = lamp_frames[j];
    ls.rim_points_used = lamp_n[j];
    ls.rim_rms_px = lamp_n[j] ? std::sqrt(lamp_sq[j] / lamp_n[j]) : 0.0;
    if (!unknown[j]) continue;
    if (!problem.HasParameterBlock(lamp_x[j].data()) || lamp_frames[j] == 0) {
      ls.status = LampSurveyStatus::kFailed;
      ls.note = "every frame that sees it fully was left out of the fit: left as in the prior map";
      continue;
    }
    const auto& l = lamp_x[j];
    const Eigen::Vector3d c(l[0], l[1], l[2]);
    if (!is_finite(c) || !(l[3] > 0.0) || !std::isfinite(l[3])) {
      ls.status = LampSurveyStatus::kFailed;
      ls.note = "the fit left it undefined: left as in the prior map";
      continue;
    }
    if (!(ls.rim_rms_px <= opt.max_rms_px)) {
      ls.status = LampSurveyStatus::kFailed;
      char buf[160];
      std::snprintf(buf, sizeof buf, "the fit leaves its rim points %.2f px rms off (> max_rms_px %.2f): left as in the prior map",
                    ls.rim_rms_px, opt.max_rms_px);
      ls.note = buf;
      continue;
    }
    ls.status = LampSurveyStatus::kSurveyed;
    ls.surveyed.position = c;
    ls.surveyed.radius = l[3];
    ls.surveyed.surveyed = true;
    ls.shift_m = (c - ls.prior.position).norm();
    ls.note = "surveyed from " + std::to_string(lamp_frames[j]) + " frames";
    if (have_cov) {
      Eigen::Matrix4d C;
      if (cov.GetCovarianceBlock(l.data(), l.data(), C.data()) && is_finite(C)) {
        ls.position_covariance = C.topLeftCorner<3, 3>();
        ls.radius_sigma_m = std::sqrt(std::max(0.0, C(3, 3)));
        ls.has_covariance = true;
      }
    }
    // A lamp seen only in frames that see no other fitted or anchored lamp moves
    // with those frames' positions: the rims do not determine it, only its prior
    // does (its 1 sigma is the prior's). Not surveyed.
    if (ls.has_covariance && ls.position_sigma_m().maxCoeff() > 0.5 * opt.prior_position_sigma_m) {
      ls.status = LampSurveyStatus::kFailed;
      ls.note = "not determined by the walk (1 sigma near the prior's: seen only in frames without another "
                "anchored or surveyed lamp): left as in the prior map";
      ls.surveyed = ls.prior;
      ls.shift_m = 0.0;
      continue;
    }
    res.map.lamps[j] = ls.surveyed;
  }
  res.rim_rms_px = n_pts ? std::sqrt(sum_sq / static_cast<double>(n_pts)) : 0.0;
  res.frames_used = static_cast<std::size_t>(std::count(frame_used.begin(), frame_used.end(), true));
  res.fit_s = seconds_since(t1);
  res.reason = Reason::kOk;
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s: %d iterations, rim rms %.3f px, covariance %s",
                use_gt ? "lamps fitted on ground-truth poses" : "poses and lamps fitted jointly", res.iterations,
                res.rim_rms_px, have_cov ? "computed" : "not available (rank deficient)");
  res.why = buf;
  return res;
}

}  // namespace vlcloc
