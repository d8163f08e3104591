// Speed of refine_pose (Google Benchmark, one thread): a typical refinement is 2
// lamps with 200 rim points each (0.3 px noise), the gravity and compass priors,
// started from the exact closed form, covariance included. Every case runs with
// both backends (dense: hand-written LM, the default; ceres: the reference), so
// the two are measured side by side in one run. The _moving cases are a camera
// turning at 100 deg/s and walking at 1 m/s during the readout, its rim points
// projected from each line's pose, refined with the time model (the angle sensor's
// rotation as 200 Hz samples over the readout, slerped per point).
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/refinement.hpp>
#include <vlcloc/solvers/exact.hpp>

#include <support/rim_points.hpp>
#include <support/scenes.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <optional>
#include <random>

using namespace vlcloc;

namespace {

struct Case {
  Camera camera;
  std::vector<LampObservation> obs;
  Pose start;
  AttitudeMeasurement att;
  ReadoutMotion motion;
};

// A camera turning at w (camera frame) and moving at v from p0: rim point pixels
// from the pose at their own line (the fixed point line = row(project(pose(line)))).
std::vector<Eigen::Vector2d> moving_rim_pixels(const Camera& cam, const Pose& p0, const Eigen::Vector3d& w,
                                               const Eigen::Vector3d& v, const Eigen::Vector3d& c, double r, int n,
                                               double sigma, std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<Eigen::Vector2d> out;
  for (int k = 0; k < n; ++k) {
    const double th = 2.0 * kPi * k / n;
    const Eigen::Vector3d X = c + r * Eigen::Vector3d(std::cos(th), std::sin(th), 0.0);
    double line = 540.0;
    std::optional<Eigen::Vector2d> px;
    for (int it = 0; it < 6; ++it) {
      const double tau = line * cam.line_time_s;
      px = project(cam, Pose{p0.R * testing::small_rotation(w * tau), p0.t + v * tau}.to_camera(X));
      if (!px) break;
      line = px->y();
    }
    if (px) out.push_back(*px + sigma * Eigen::Vector2d(N(rng), N(rng)));
  }
  return out;
}

// A fixed set of scenes, so the timing averages over geometries.
std::vector<Case> make_cases(int lamps, int points, bool moving = false) {
  std::mt19937 rng(77);
  std::vector<Case> cases;
  testing::SceneOptions so;
  so.lamps = lamps;
  so.max_tilt_rad = deg_to_rad(35.0);
  while (cases.size() < 64) {
    const auto s = testing::random_scene(rng, so);
    Case c;
    c.camera = s.camera;
    c.att = testing::noisy_attitude(s.map_from_cam.R, deg_to_rad(0.3), deg_to_rad(3.0), rng);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    const Eigen::Vector3d w = deg_to_rad(100.0) * Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
    const Eigen::Vector3d v = Eigen::Vector3d(U(rng), U(rng), 0.2 * U(rng)).normalized();
    if (moving) {
      for (int k = -1; k <= 7; ++k) {  // 200 Hz rows from before line 0 to after the last line
        c.motion.rotation_tau_s.push_back(k * 0.005);
        c.motion.rotation.push_back(Eigen::Quaterniond(testing::small_rotation(w * k * 0.005)));
      }
      c.motion.velocity_mps = v;
      c.motion.velocity_covariance = 0.01 * Eigen::Matrix3d::Identity();
    }
    bool ok = true;
    for (const auto& L : s.lamp_positions) {
      LampObservation o;
      o.lamp_position_m = L;
      o.lamp_radius_m = s.lamp_radius;
      o.rim_points_px = moving ? moving_rim_pixels(s.camera, s.map_from_cam, w, v, L, s.lamp_radius, points, 0.3, rng)
                               : testing::noisy_rim_pixels(s.camera, s.map_from_cam, L, s.lamp_radius, points, 0.3, rng);
      const auto conic = fit_conic_direct(o.rim_points_px);
      if (!conic) ok = false;
      else o.conic = *conic;
      c.obs.push_back(o);
    }
    if (!ok) continue;
    // The closed form on the observations as the Localizer gives them (moving: each
    // lamp's conic turned to the frame time, the lamp moved by -v * its time).
    std::vector<LampObservation> closed = c.obs;
    if (moving)
      for (auto& o : closed) {
        double tau = 0.0;
        for (const auto& p : o.rim_points_px) tau += readout_time_s(c.camera, p);
        tau /= static_cast<double>(std::max<std::size_t>(1, o.rim_points_px.size()));
        if (const auto C = normalize_conic(conic_at_frame_time(c.camera.K, o.conic.C, c.motion.rotation_at(tau))))
          o.conic = *C;
        o.lamp_position_m -= v * tau;
      }
    const auto ex = solve_multi_lamp_gravity(c.camera.K, closed, c.att);
    if (!ex.ok()) continue;
    c.start = ex.map_from_cam;
    cases.push_back(c);
  }
  return cases;
}

void run(benchmark::State& state, int lamps, int points, bool with_attitude, bool covariance,
         RefinementBackend backend, bool moving = false) {
  if (!refinement_backend_available(backend)) {
    state.SkipWithError("vlcloc was built without Ceres");
    return;
  }
  const auto cases = make_cases(lamps, points, moving);
  RefinementOptions o;
  o.estimate_covariance = covariance;
  o.backend = backend;
  std::size_t i = 0;
  int ok = 0, n = 0;
  double iters = 0.0;
  for (auto _ : state) {
    const Case& c = cases[i++ % cases.size()];
    const auto r = moving ? refine_pose(c.camera, c.obs, c.start, with_attitude ? &c.att : nullptr, &c.motion, o)
                          : refine_pose(c.camera, c.obs, c.start, with_attitude ? &c.att : nullptr, o);
    benchmark::DoNotOptimize(r.map_from_cam.t.data());
    ok += r.reason == Reason::kOk;
    iters += r.iterations;
    ++n;
  }
  state.counters["accepted"] = static_cast<double>(ok) / n;
  state.counters["iterations"] = iters / n;
}

constexpr auto kDense = RefinementBackend::kDense;
constexpr auto kCeres = RefinementBackend::kCeres;
void BM_refine_2lamps_200pts_gravity_cov(benchmark::State& s) { run(s, 2, 200, true, true, kDense); }
void BM_refine_2lamps_200pts_gravity_cov_ceres(benchmark::State& s) { run(s, 2, 200, true, true, kCeres); }
void BM_refine_2lamps_200pts_gravity_nocov(benchmark::State& s) { run(s, 2, 200, true, false, kDense); }
void BM_refine_2lamps_200pts_gravity_nocov_ceres(benchmark::State& s) { run(s, 2, 200, true, false, kCeres); }
void BM_refine_2lamps_200pts_no_prior(benchmark::State& s) { run(s, 2, 200, false, true, kDense); }
void BM_refine_2lamps_200pts_no_prior_ceres(benchmark::State& s) { run(s, 2, 200, false, true, kCeres); }
void BM_refine_4lamps_200pts_gravity_cov(benchmark::State& s) { run(s, 4, 200, true, true, kDense); }
void BM_refine_4lamps_200pts_gravity_cov_ceres(benchmark::State& s) { run(s, 4, 200, true, true, kCeres); }
void BM_refine_2lamps_200pts_gravity_cov_moving(benchmark::State& s) { run(s, 2, 200, true, true, kDense, true); }
void BM_refine_2lamps_200pts_no_prior_moving(benchmark::State& s) { run(s, 2, 200, false, true, kDense, true); }
void BM_refine_4lamps_200pts_gravity_cov_moving(benchmark::State& s) { run(s, 4, 200, true, true, kDense, true); }

}  // namespace

BENCHMARK(BM_refine_2lamps_200pts_gravity_cov)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_2lamps_200pts_gravity_cov_ceres)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_2lamps_200pts_gravity_nocov)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_2lamps_200pts_gravity_nocov_ceres)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_2lamps_200pts_no_prior)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_2lamps_200pts_no_prior_ceres)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_4lamps_200pts_gravity_cov)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_4lamps_200pts_gravity_cov_ceres)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_2lamps_200pts_gravity_cov_moving)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_2lamps_200pts_no_prior_moving)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_4lamps_200pts_gravity_cov_moving)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
