// Speed of refine_pose (Google Benchmark, one thread): a typical refinement is 2
// lamps with 200 rim points each (0.3 px noise), the gravity and compass priors,
// started from the exact closed form, covariance included. Every case runs with
// both backends (dense: hand-written LM, the default; ceres: the reference), so
// the two are measured side by side in one run.
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/refinement.hpp>
#include <vlcloc/solvers/exact.hpp>

#include <support/rim_points.hpp>
#include <support/scenes.hpp>

#include <benchmark/benchmark.h>

#include <random>

using namespace vlcloc;

namespace {

struct Case {
  Camera camera;
  std::vector<LampObservation> obs;
  Pose start;
  AttitudeMeasurement att;
};

// A fixed set of scenes, so the timing averages over geometries.
std::vector<Case> make_cases(int lamps, int points) {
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
    bool ok = true;
    for (const auto& L : s.lamp_positions) {
      LampObservation o;
      o.lamp_position = L;
      o.lamp_radius = s.lamp_radius;
      o.rim_points_px = testing::noisy_rim_pixels(s.camera, s.map_from_cam, L, s.lamp_radius, points, 0.3, rng);
      const auto conic = fit_conic_direct(o.rim_points_px);
      if (!conic) ok = false;
      else o.conic = *conic;
      c.obs.push_back(o);
    }
    if (!ok) continue;
    const auto ex = solve_multi_led_gravity(c.camera.K, c.obs.data(), c.obs.size(), c.att);
    if (!ex.ok()) continue;
    c.start = ex.map_from_cam;
    cases.push_back(c);
  }
  return cases;
}

void run(benchmark::State& state, int lamps, int points, bool with_attitude, bool covariance,
         RefinementBackend backend) {
  const auto cases = make_cases(lamps, points);
  RefinementOptions o;
  o.estimate_covariance = covariance;
  o.backend = backend;
  std::size_t i = 0;
  int ok = 0, n = 0;
  double iters = 0.0;
  for (auto _ : state) {
    const Case& c = cases[i++ % cases.size()];
    const auto r = refine_pose(c.camera, c.obs, c.start, with_attitude ? &c.att : nullptr, o);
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

}  // namespace

BENCHMARK(BM_refine_2lamps_200pts_gravity_cov)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_2lamps_200pts_gravity_cov_ceres)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_2lamps_200pts_gravity_nocov)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_2lamps_200pts_gravity_nocov_ceres)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_2lamps_200pts_no_prior)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_2lamps_200pts_no_prior_ceres)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_4lamps_200pts_gravity_cov)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_4lamps_200pts_gravity_cov_ceres)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
