// The start of the map survey's joint fit (docs/survey.md, "Method"): each unknown
// lamp triangulated from its conics on the starting poses; without ground truth,
// those poses (solved on the prior map) first brought in by a fit of the lamps'
// centres, then refined on the rim points.
#include "pose_priors_ceres.hpp"
#include "survey_run.hpp"

#include <vlcloc/conic.hpp>
#include <vlcloc/refinement.hpp>

#include <ceres/ceres.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace vlcloc::detail {
namespace {

// Centre and radius of a lamp from its sightings with known poses. The image of
// a horizontal disk's centre is the pole of the horizon line (vanishing line of
// horizontal planes) with respect to its conic (vlcloc/conic.hpp); the centre is
// the least-squares meeting point of those rays, sum |(I - d d^T)(X - t)|^2, with
// the prior position as a weak prior (so two nearly parallel rays still give an
// answer). Each ray is weighted by its precision: 1 / (D sigma_px / f)^2 across
// it, D the distance to the prior position, sigma_px = 0.5 px for the centre's
// image. The radius: the rim points cast onto the plane z = c_z, their median
// distance from the centre, median over frames.
// The image of the lamp's centre in a sighting seen from `pose`: the pole of the
// horizon line with respect to its conic (ideal pixels).
std::optional<Eigen::Vector2d> observed_centre_px(const Camera& cam, const Sighting& s, const Pose& pose) {
  return pole(s.conic, vanishing_line(cam.K, pose.R.transpose() * Eigen::Vector3d::UnitZ()));
}

bool triangulate(const Camera& cam, const std::vector<const Sighting*>& ss, const std::vector<Pose>& poses,
                 const Lamp& prior, double prior_sigma_m, Eigen::Vector3d* c, double* r) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity() / (prior_sigma_m * prior_sigma_m);
  Eigen::Vector3d b = A * prior.position_m;
  const Eigen::Matrix3d Kinv = cam.K.inverse();
  const double focal = 0.5 * (cam.fx() + cam.fy());
  constexpr double kCentreSigmaPx = 0.5;
  int rays = 0;
  for (std::size_t k = 0; k < ss.size(); ++k) {
    const Pose& P = poses[k];
    const auto px = observed_centre_px(cam, *ss[k], P);
    if (!px) continue;
    Eigen::Vector3d d = P.R * (Kinv * px->homogeneous());
    if (!(d.z() > 0.0)) continue;  // the lamp is above the camera
    d.normalize();
    const double D = std::max(0.1, (prior.position_m - P.t).norm());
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

// The worst sighting of a lamp triangulated at c, when its centre lies farther from
// c's image than the lamp's image radius in that sighting: two lamps' images cannot
// overlap, so it is another lamp or a reflection read as this one (the decoder's
// wrong IDs on hard's distractors). -1: none.
int worst_stray(const Camera& cam, const std::vector<const Sighting*>& ss, const std::vector<Pose>& poses,
                const Eigen::Vector3d& c) {
  int worst = -1;
  double worst_ratio = 1.0;
  for (std::size_t k = 0; k < ss.size(); ++k) {
    const auto px = observed_centre_px(cam, *ss[k], poses[k]);
    const auto e = ellipse_from_conic(ss[k]->conic);
    const Eigen::Vector3d q = cam.K * (poses[k].R.transpose() * (c - poses[k].t));
    if (!px || !e || !(q.z() > 1e-9) || !(e->semi_major_px > 0.0)) continue;
    const double ratio = (q.hnormalized() - *px).norm() / e->semi_major_px;
    if (ratio > worst_ratio) {
      worst_ratio = ratio;
      worst = static_cast<int>(k);
    }
  }
  return worst;
}

// Each unknown lamp triangulated from the current poses. With drop_strays, the
// sightings that cannot be the lamp (worst_stray) are left out of the fit one at a
// time, worst first, each time triangulating again, while min_frames remain.
void triangulate_unknowns(SurveyRun& run, bool drop_strays) {
  std::vector<const Sighting*> strays;
  for (std::size_t j = 0; j < run.nl; ++j) {
    if (!run.unknown[j]) continue;
    std::vector<const Sighting*>& ss = run.by_lamp[j];
    std::vector<Pose> poses;
    for (const Sighting* s : ss) poses.push_back(*run.res.poses[s->frame]);
    Eigen::Vector3d c;
    double r = 0.0;
    while (triangulate(run.ds.camera, ss, poses, run.prior.lamps[j], run.opt.prior_position_sigma_m, &c, &r)) {
      run.lamp_x[j] = {c.x(), c.y(), c.z(), r};
      if (!drop_strays || static_cast<int>(ss.size()) <= run.opt.min_frames) break;
      const int k = worst_stray(run.ds.camera, ss, poses, c);
      if (k < 0) break;
      strays.push_back(ss[static_cast<std::size_t>(k)]);
      ss.erase(ss.begin() + k);
      poses.erase(poses.begin() + k);
    }
  }
  if (strays.empty()) return;
  auto& u = run.used;
  u.erase(std::remove_if(u.begin(), u.end(),
                         [&](const Sighting* s) { return std::find(strays.begin(), strays.end(), s) != strays.end(); }),
          u.end());
  run.say(std::to_string(strays.size()) +
          " sightings left out: their centre lies more than the lamp's image radius from where its other sightings "
          "put it (another lamp or a reflection read as it)");
}

// The image of a lamp's centre as a function of the pose (6) and the lamp (4), in
// ideal pixels, against the pole of the ceiling's vanishing line (conic.hpp) seen
// in the sighting. Its basin is as wide as the start's errors (pixels grow
// linearly with them), where the rim points' is a lamp's image radius.
struct CentreCost {
  const Eigen::Matrix3d* R_ref;
  Eigen::Matrix3d K;
  Eigen::Vector2d centre_px;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* x, const T* l, T* r) const {
    const Eigen::Matrix<T, 3, 3> R = detail::rotation_from(x + 3, *R_ref);
    const Eigen::Matrix<T, 3, 1> X(l[0] - x[0], l[1] - x[1], l[2] - x[2]);
    const Eigen::Matrix<T, 3, 1> q = K.cast<T>() * (R.transpose() * X);
    if (!(q.z() > T(1e-9))) return false;
    r[0] = (q.x() / q.z() - T(centre_px.x())) * T(inv_sigma);
    r[1] = (q.y() / q.z() - T(centre_px.y())) * T(inv_sigma);
    return true;
  }
};

// The start's coarse stage without ground truth: poses and unknown lamps fitted
// jointly to the lamps' centres (the angle sensor and the prior map as priors),
// which brings a start centimetres off (poses solved on the prior map) to within
// the rim points' basin. The centre's image is taken on each start pose's rotation
// (the sensor's gravity is good to a fraction of a degree).
void fit_centres(SurveyRun& run) {
  reset_pose_blocks(run);
  ceres::Problem problem;
  constexpr double kCentreSigmaPx = 1.0, kCentreHuberPx = 5.0;
  int n = 0;
  for (const Sighting* s : run.used) {
    const Pose& P = *run.res.poses[s->frame];
    const auto px = pole(s->conic, vanishing_line(run.ds.camera.K, P.R.transpose() * Eigen::Vector3d::UnitZ()));
    if (!px || !is_finite(*px)) continue;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CentreCost, 2, 6, 4>(
                                 new CentreCost{&run.R_ref[s->frame], run.ds.camera.K, *px, 1.0 / kCentreSigmaPx}),
                             new ceres::HuberLoss(kCentreHuberPx / kCentreSigmaPx), run.pose_x[s->frame].data(),
                             run.lamp_x[s->lamp].data());
    ++n;
  }
  if (n == 0) return;
  add_priors(run, problem);
  ceres::Solver::Options so;
  so.max_num_iterations = run.opt.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  order_poses_first(run, problem, so);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    run.say("start, centres: " + summary.message + " (kept the poses solved on the prior map)");
    return;
  }
  read_pose_blocks(run);
  run.say("start, centres: " + std::to_string(n) + " lamp centres, " + std::to_string(summary.iterations.size() - 1) +
          " iterations, cost " + std::to_string(summary.initial_cost) + " -> " + std::to_string(summary.final_cost));
}

// Each frame's pose refined on the current map (refine_pose: its lamps' rim points,
// the angle sensor), then the unknown lamps triangulated again on those poses.
void refine_start_poses(SurveyRun& run, int round) {
  const auto by_frame = run.used_by_frame();
  RefinementOptions rfo = run.opt.localizer.refinement;
  rfo.rim_sigma_px = run.opt.rim_sigma_px;
  rfo.huber_px = run.opt.huber_px;
  rfo.estimate_covariance = false;
  int refined = 0;
  for (std::size_t i = 0; i < run.ds.frames.size(); ++i) {
    if (by_frame[i].empty() || !run.res.poses[i]) continue;
    std::vector<LampObservation> obs;
    for (const Sighting* s : by_frame[i])
      obs.push_back(LampObservation{s->conic, run.centre(s->lamp), run.lamp_x[s->lamp][3], s->rim_px});
    const auto& a = run.attitude[i];
    const RefinementResult rr = refine_pose(run.ds.camera, obs, *run.res.poses[i], a ? &*a : nullptr, rfo);
    if (rr.reason == Reason::kOk) {
      run.res.poses[i] = rr.map_from_cam;
      ++refined;
    }
  }
  triangulate_unknowns(run, round == 2);  // round 2: the poses are on the rims, to a pixel
  run.say("start, round " + std::to_string(round) + ": " + std::to_string(refined) +
          " poses refined on the current map, unknown lamps triangulated again");
}

// A frame whose rims the start still misses by pixels (a pose in the wrong basin,
// e.g. the mirrored solution of one circle) would pull the joint fit into a wrong
// minimum: such frames are left out of it.
void drop_missed_frames(SurveyRun& run) {
  const auto by_frame = run.used_by_frame();
  std::vector<bool> drop(run.ds.frames.size(), false);
  int dropped = 0;
  for (std::size_t i = 0; i < run.ds.frames.size(); ++i) {
    if (by_frame[i].empty() || !run.res.poses[i]) continue;
    std::vector<double> d;
    for (const Sighting* s : by_frame[i])
      if (!sighting_distances(*s, *run.res.poses[i], run.centre(s->lamp), run.lamp_x[s->lamp][3], &d)) d.push_back(1e9);
    double sq = 0.0;
    for (const double v : d) sq += v * v;
    if (!(std::sqrt(sq / static_cast<double>(std::max<std::size_t>(1, d.size()))) <= run.opt.max_start_rms_px)) {
      drop[i] = true;
      ++dropped;
    }
  }
  auto& u = run.used;
  u.erase(std::remove_if(u.begin(), u.end(), [&](const Sighting* s) { return drop[s->frame]; }), u.end());
  if (dropped)
    run.say(std::to_string(dropped) + " frames left out: their start misses the rims by more than max_start_rms_px");
}

}  // namespace

// The start of the joint fit: the unknown lamps triangulated on the starting poses;
// without ground truth, those poses (solved on the prior map, centimetres off) are
// first brought in by the centres' fit, then refined on the rims twice.
void start_values(SurveyRun& run) {
  triangulate_unknowns(run, run.use_gt);  // ground-truth poses: the rays meet to a pixel
  if (run.use_gt) return;
  fit_centres(run);
  triangulate_unknowns(run, false);
  for (int round = 1; round <= 2; ++round) refine_start_poses(run, round);
  drop_missed_frames(run);
}

}  // namespace vlcloc::detail
