// Monte Carlo accuracy of the closed-form solvers with realistic noise, all run
// on the same noisy inputs: the patent's solver, the exact 2-lamp solver, the
// exact 1-lamp + compass solver, and (for scripts/accuracy_closed_form.py, which
// runs PoseLib's up2p on them) the two lamps' centres = poles of the noisy
// vanishing line. One CSV row per trial on stdout.
//
// Noise: 64 rim points per lamp, sampled from the exact disk projection with
// 0.3 px Gaussian noise per coordinate, ellipse fitted with fit_conic_direct;
// gravity tilted by N(0, 0.3 deg) about each horizontal map axis; compass yaw
// N(0, 3 deg). Scenes: tests/support/scenes.hpp, 1920x1080, f = 1400 px, lamps
// of radius 0.075 m 0.5-2 m apart, camera 1-3 m below them, tilt 0-45 deg.
//
//   build/<dir>/benchmarks/closed_form_accuracy [trials=20000] [seed=1] [noise_scale=1] > trials.csv
// (noise_scale multiplies all three noise levels; 0 gives exact data, a self-check.)
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/solvers/exact.hpp>
#include <vlcloc/solvers/patent.hpp>
#include <vlcloc/solvers/pnp.hpp>

#include <support/scenes.hpp>

#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

using namespace vlcloc;

namespace {
std::vector<LampObservation> noisy_observations(const testing::Scene& s, std::mt19937& rng, double sigma_px,
                                                bool& ok) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<LampObservation> obs;
  ok = true;
  for (std::size_t k = 0; k < s.lamp_positions.size(); ++k) {
    auto pts = testing::sampled_rim_pixels(s.camera, s.map_from_cam, s.lamp_positions[k], s.lamp_radius, 64);
    for (auto& p : pts) p += sigma_px * Eigen::Vector2d(N(rng), N(rng));
    const auto fit = fit_conic_direct(pts);
    if (!fit) {
      ok = false;
      return obs;
    }
    obs.push_back({*fit, s.lamp_positions[k], s.lamp_radius, {}});
  }
  return obs;
}

double tilt_of(const Eigen::Matrix3d& R_map_cam) {
  return std::acos(std::clamp(R_map_cam(2, 2), -1.0, 1.0));  // optical axis vs up
}
}  // namespace

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::atoi(argv[1]) : 20000;
  const unsigned seed = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 1u;
  const double noise = argc > 3 ? std::atof(argv[3]) : 1.0;
  std::mt19937 rng(seed);
  std::normal_distribution<double> grav(0.0, deg_to_rad(0.3)), compass(0.0, deg_to_rad(3.0));
  std::uniform_real_distribution<double> U(0.0, 2.0 * kPi);
  testing::SceneOptions o;
  o.max_tilt_rad = deg_to_rad(45.0);

  std::printf(
      "scenario,trial,depth_m,tilt_deg,patent_reason,patent_err_m,exact_reason,exact_err_m,exact_yaw_err_deg,"
      "exact_residual_px,one_reason,one_err_m,multi_reason,multi_err_m,pnp_reason,pnp_err_m,"
      "fx,fy,cx,cy,r00,r01,r02,r10,r11,r12,r20,r21,r22,u0,v0,u1,v1,l0x,l0y,l0z,l1x,l1y,l1z,tx,ty,tz,"
      "true_yaw_deg\n");
  for (int scenario = 0; scenario < 2; ++scenario) {
    // Scenario 0: two lamps (patent, exact, 1-lamp + compass, PoseLib).
    // Scenario 1: four lamps (N-lamp exact with gravity, PnP without attitude).
    o.lamps = scenario == 0 ? 2 : 4;
    o.min_depth = 1.0;
    o.min_spacing = scenario == 0 ? 0.5 : 0.3;
    o.max_spacing = scenario == 0 ? 2.0 : 1.0;
    const int n_trials = scenario == 0 ? trials : trials / 4;
    for (int t = 0; t < n_trials; ++t) {
      const auto s = testing::random_scene(rng, o);
      bool fitted = false;
      const auto obs = noisy_observations(s, rng, 0.3 * noise, fitted);
      if (!fitted) continue;  // never seen: the fit fails only on degenerate points
      // The angle sensor: gravity tilted about the map's horizontal axes, compass yaw.
      AttitudeMeasurement att;
      const double dz = noise * compass(rng), dx = noise * grav(rng), dy = noise * grav(rng);
      att.R_map_cam = rot_z(dz) * rot_x(dx) * rot_y(dy) * s.map_from_cam.R;
      const Eigen::Vector3d& tc = s.map_from_cam.t;
      const double depth = o.lamp_z - tc.z();
      const double true_yaw = yaw_of(s.map_from_cam.R);

      Reason patent_reason = Reason::kUnavailable, one_reason = Reason::kUnavailable, multi_reason = Reason::kUnavailable,
             pnp_reason = Reason::kUnavailable;
      double patent_err = 0.0, one_err = 0.0, multi_err = 0.0, pnp_err = 0.0;
      ExactSolution ex;
      ex.reason = Reason::kUnavailable;
      Eigen::Vector2d c0 = Eigen::Vector2d::Zero(), c1 = Eigen::Vector2d::Zero();
      if (scenario == 0) {
        // The patent, fed from the same fitted conics.
        const double map_north = U(rng);
        PatentProblem p;
        p.focal_px = s.camera.fx();
        p.principal_point_px = s.camera.principal_point();
        p.lamp_radius_m = s.lamp_radius;
        p.map_north_rad = map_north;
        p.angles = patent_angles_from_attitude(enu_from_map(map_north) * att.R_map_cam);
        bool ell_ok = true;
        for (int k = 0; k < 2; ++k) {
          const auto e = ellipse_from_conic(obs[k].conic);
          if (!e) ell_ok = false;
          else
            p.lamps[k] = {e->center_px, e->semi_major_px, s.lamp_positions[k]};
        }
        if (ell_ok) {
          const auto ps = solve_two_led_patent(p, PatentOptions{});
          patent_reason = ps.reason;
          if (ps.ok()) patent_err = (ps.position_m - tc).norm();
        }
        ex = solve_two_lamp_exact(s.camera.K, {obs[0], obs[1]}, att);
        const auto one = solve_one_lamp_compass(s.camera.K, {obs[0]}, att);
        one_reason = one.reason;
        if (one.ok()) one_err = (one.map_from_cam.t - tc).norm();
        // Lamp centres as PoseLib gets them: poles of the noisy vanishing line.
        c0 = locate_lamp_gravity(s.camera.K, obs[0].conic, att.R_map_cam, s.lamp_radius).center_px;
        c1 = locate_lamp_gravity(s.camera.K, obs[1].conic, att.R_map_cam, s.lamp_radius).center_px;
      } else {
        const auto m = solve_multi_lamp_gravity(s.camera.K, obs, att);
        multi_reason = m.reason;
        if (m.ok()) multi_err = (m.map_from_cam.t - tc).norm();
        const auto q = solve_pnp_lamps(s.camera.K, obs);
        pnp_reason = q.reason;
        if (q.ok()) pnp_err = (q.map_from_cam.t - tc).norm();
      }
      const double ex_err = ex.ok() ? (ex.map_from_cam.t - tc).norm() : 0.0;
      const double ex_yaw = ex.ok() ? rad_to_deg(std::abs(wrap_pi(ex.yaw_rad - true_yaw))) : 0.0;
      const Eigen::Matrix3d& R = att.R_map_cam;
      const Eigen::Matrix3d& K = s.camera.K;
      const Eigen::Vector3d& L0 = s.lamp_positions[0];
      const Eigen::Vector3d& L1 = s.lamp_positions[1];
      std::printf(
          "%d,%d,%.6f,%.6f,%d,%.9g,%d,%.9g,%.9g,%.6g,%d,%.9g,%d,%.9g,%d,%.9g,%.17g,%.17g,%.17g,%.17g,"
          "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
          "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.9g\n",
          scenario, t, depth, rad_to_deg(tilt_of(s.map_from_cam.R)), static_cast<int>(patent_reason), patent_err,
          static_cast<int>(ex.reason), ex_err, ex_yaw, ex.ok() ? ex.residual_px : 0.0, static_cast<int>(one_reason),
          one_err, static_cast<int>(multi_reason), multi_err, static_cast<int>(pnp_reason), pnp_err, K(0, 0),
          K(1, 1), K(0, 2), K(1, 2), R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
          R(2, 2), c0.x(), c0.y(), c1.x(), c1.y(), L0.x(), L0.y(), L0.z(), L1.x(), L1.y(), L1.z(), tc.x(),
          tc.y(), tc.z(), rad_to_deg(true_yaw));
    }
  }
  return 0;
}
