// Speed of the pose solvers, one call at a time on one core. Inputs: 256 random
// noise-free scenes (tests/support/scenes.hpp: 1920x1080, f = 1400 px, lamps of
// 0.075 m radius 1-3 m above the camera, tilt up to 45 deg), cycled so that the
// branch predictor cannot learn one answer.
//
//   cmake -B build -DVLCLOC_BUILD_BENCHMARKS=ON && cmake --build build --target bench_solvers
//   taskset -c 0 build/benchmarks/bench_solvers
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/solvers/exact.hpp>
#include <vlcloc/solvers/patent.hpp>
#include <vlcloc/solvers/pnp.hpp>

#include <support/scenes.hpp>

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

using namespace vlcloc;

namespace {
constexpr std::size_t kScenes = 256;

struct Case {
  Eigen::Matrix3d K;
  std::vector<LampObservation> obs;
  AttitudeMeasurement att;
  PatentProblem patent;
  std::vector<Eigen::Vector2d> rim;
};

std::vector<Case> make_cases(int lamps, bool wrong_id = false) {
  std::mt19937 rng(1000 + lamps + (wrong_id ? 100 : 0));
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(45.0);
  o.lamps = lamps;
  if (lamps > 2) {
    o.min_depth = 1.5;
    o.min_spacing = 0.3;
    o.max_spacing = 1.0;
  }
  std::vector<Case> cases;
  for (std::size_t i = 0; i < kScenes; ++i) {
    const auto s = testing::random_scene(rng, o);
    Case c;
    c.K = s.camera.K;
    for (int k = 0; k < lamps; ++k) c.obs.push_back({s.conics[k], s.lamp_positions[k], s.lamp_radius, {}});
    if (wrong_id) c.obs[0].lamp_position_m += Eigen::Vector3d(1.0, 0.4, 0.0);
    c.att.R_map_cam = rot_z(deg_to_rad(3.0)) * s.map_from_cam.R;
    c.patent.focal_px = s.camera.fx();
    c.patent.principal_point_px = s.camera.principal_point();
    c.patent.lamp_radius_m = s.lamp_radius;
    c.patent.angles = patent_angles_from_attitude(enu_from_map(0.0) * c.att.R_map_cam);
    if (lamps >= 2)
      for (int k = 0; k < 2; ++k)
        c.patent.lamps[k] = {s.ellipses[k].center_px, s.ellipses[k].semi_major_px, s.lamp_positions[k]};
    c.rim = testing::sampled_rim_pixels(s.camera, s.map_from_cam, s.lamp_positions[0], s.lamp_radius, 64);
    cases.push_back(std::move(c));
  }
  return cases;
}

const std::vector<Case>& cases(int lamps, bool wrong_id = false) {
  static const std::vector<Case> c1 = make_cases(1), c2 = make_cases(2), c4 = make_cases(4),
                                 c5w = make_cases(5, true);
  if (wrong_id) return c5w;
  return lamps == 1 ? c1 : lamps == 2 ? c2 : c4;
}

// Two conics + gravity -> pose, with the residual (the default) or without.
void BM_TwoLedExact(benchmark::State& state) {
  const auto& cs = cases(2);
  ExactOptions opt;
  opt.compute_residual = state.range(0) != 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const Case& c = cs[i++ % kScenes];
    benchmark::DoNotOptimize(solve_two_lamp_exact(c.K, {c.obs.data(), 2}, c.att, opt));
  }
}
BENCHMARK(BM_TwoLedExact)->ArgName("residual")->Arg(1)->Arg(0);

void BM_LocateLampGravity(benchmark::State& state) {
  const auto& cs = cases(2);
  std::size_t i = 0;
  for (auto _ : state) {
    const Case& c = cs[i++ % kScenes];
    benchmark::DoNotOptimize(locate_lamp_gravity(c.K, c.obs[0].conic, c.att.R_map_cam, c.obs[0].lamp_radius_m));
  }
}
BENCHMARK(BM_LocateLampGravity);

void BM_ConicResidualTwoLamps(benchmark::State& state) {
  const auto& cs = cases(2);
  std::vector<Pose> poses;
  for (const auto& c : cs) poses.push_back(solve_two_lamp_exact(c.K, {c.obs.data(), 2}, c.att).map_from_cam);
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % kScenes;
    benchmark::DoNotOptimize(conic_reprojection_residual_px(cs[k].K, poses[k], cs[k].obs));
  }
}
BENCHMARK(BM_ConicResidualTwoLamps);

void BM_OneLedCompass(benchmark::State& state) {
  const auto& cs = cases(1);
  std::size_t i = 0;
  for (auto _ : state) {
    const Case& c = cs[i++ % kScenes];
    benchmark::DoNotOptimize(solve_one_lamp_compass(c.K, {c.obs.data(), 1}, c.att));
  }
}
BENCHMARK(BM_OneLedCompass);

void BM_MultiLedGravity4(benchmark::State& state) {
  const auto& cs = cases(4);
  std::size_t i = 0;
  for (auto _ : state) {
    const Case& c = cs[i++ % kScenes];
    benchmark::DoNotOptimize(solve_multi_lamp_gravity(c.K, c.obs, c.att));
  }
}
BENCHMARK(BM_MultiLedGravity4);

// Five lamps, one with a wrong ID: the pair-RANSAC path.
void BM_MultiLedGravity5WrongId(benchmark::State& state) {
  const auto& cs = cases(5, true);
  std::size_t i = 0;
  for (auto _ : state) {
    const Case& c = cs[i++ % kScenes];
    benchmark::DoNotOptimize(solve_multi_lamp_gravity(c.K, c.obs, c.att));
  }
}
BENCHMARK(BM_MultiLedGravity5WrongId);

void BM_PnpLamps4(benchmark::State& state) {
  const auto& cs = cases(4);
  std::size_t i = 0;
  for (auto _ : state) {
    const Case& c = cs[i++ % kScenes];
    benchmark::DoNotOptimize(solve_pnp_lamps(c.K, c.obs));
  }
}
BENCHMARK(BM_PnpLamps4);

// The patent's solver from its own inputs (ellipse centres and semi-major axes).
void BM_TwoLedPatent(benchmark::State& state) {
  const auto& cs = cases(2);
  std::size_t i = 0;
  for (auto _ : state) {
    const Case& c = cs[i++ % kScenes];
    benchmark::DoNotOptimize(solve_two_led_patent(c.patent));
  }
}
BENCHMARK(BM_TwoLedPatent);

// The patent's solver from the same two conics: ellipse parameters first.
void BM_TwoLedPatentFromConics(benchmark::State& state) {
  const auto& cs = cases(2);
  std::size_t i = 0;
  for (auto _ : state) {
    const Case& c = cs[i++ % kScenes];
    PatentProblem p = c.patent;
    for (int k = 0; k < 2; ++k) {
      const auto e = ellipse_from_conic(c.obs[k].conic);
      if (e) {
        p.lamps[k].ellipse_center_px = e->center_px;
        p.lamps[k].semi_major_px = e->semi_major_px;
      }
    }
    benchmark::DoNotOptimize(solve_two_led_patent(p));
  }
}
BENCHMARK(BM_TwoLedPatentFromConics);

void BM_FitConicDirect64(benchmark::State& state) {
  const auto& cs = cases(2);
  std::size_t i = 0;
  for (auto _ : state) {
    const Case& c = cs[i++ % kScenes];
    benchmark::DoNotOptimize(fit_conic_direct(c.rim));
  }
}
BENCHMARK(BM_FitConicDirect64);
}  // namespace

BENCHMARK_MAIN();
