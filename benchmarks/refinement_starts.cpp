// Where the refinement ends from starts of decreasing quality (docs/refinement.md).
//
// Per trial: a random 2-lamp scene 1-3 m below the lamps, tilt 0-35 deg
// (tests/support/scenes.hpp), 200 rim points per lamp with 0.3 px noise, an angle
// sensor with 0.3 deg gravity error per tilt axis and 3 deg compass error. The start
// is the exact closed form (solve_two_lamp_exact on fitted conics) or the truth
// perturbed by a random rotation of A deg and a random shift of D m. The reference
// is the refinement started at the truth: a result whose cost exceeds the
// reference's by more than 1 (the cost is 0.5 chi^2) ended in another minimum.
//
// Usage: refinement_starts [trials_per_row=2000] [seed=1]
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/refinement.hpp>
#include <vlcloc/solvers/exact.hpp>

#include <support/rim_points.hpp>
#include <support/scenes.hpp>

#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

using namespace vlcloc;

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::atoi(argv[1]) : 2000;
  const unsigned seed = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 1u;
  struct Row {
    const char* name;
    double rot_deg, shift_m;  // < 0: the exact closed form
  };
  const Row rows[] = {{"exact closed form", -1, -1}, {"truth + 0.5 deg / 2 cm", 0.5, 0.02},
                      {"truth + 1 deg / 5 cm", 1.0, 0.05}, {"truth + 2 deg / 10 cm", 2.0, 0.10},
                      {"truth + 5 deg / 30 cm", 5.0, 0.30}};
  const double gravity_sigma = deg_to_rad(0.3), yaw_sigma = deg_to_rad(3.0);
  std::printf("| start | trials | accepted | rejected | from the closed form | other minimum | "
              "median error (mm) | median error from the truth (mm) |\n|---|---|---|---|---|---|---|---|\n");
  for (const Row& row : rows) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> N(0.0, 1.0);
    testing::SceneOptions so;
    so.lamps = 2;
    so.max_tilt_rad = deg_to_rad(35.0);
    int n = 0, accepted = 0, rejected = 0, closed = 0, other = 0;
    std::vector<double> err, err_ref;
    while (n < trials) {
      const auto s = testing::random_scene(rng, so);
      std::vector<LampObservation> obs;
      const bool fitted =
          testing::noisy_observations(s.camera, s.map_from_cam, s.lamp_positions, s.lamp_radius, 200, 0.3, rng, &obs);
      const auto att = testing::noisy_attitude(s.map_from_cam.R, gravity_sigma, yaw_sigma, rng);
      if (!fitted) continue;
      Pose start;
      if (row.rot_deg < 0) {
        const auto ex = solve_two_lamp_exact(s.camera.K, {obs[0], obs[1]}, att);
        if (!ex.ok()) continue;
        start = ex.map_from_cam;
      } else {
        const Eigen::Vector3d w(N(rng), N(rng), N(rng)), d(N(rng), N(rng), N(rng));
        start = Pose{testing::small_rotation(deg_to_rad(row.rot_deg) * w.normalized()) * s.map_from_cam.R,
                     s.map_from_cam.t + row.shift_m * d.normalized()};
      }
      ++n;
      const auto r = refine_pose(s.camera, obs, start, &att);
      const auto ref = refine_pose(s.camera, obs, s.map_from_cam, &att);
      if (r.reason == Reason::kOk) ++accepted;
      else ++rejected;
      if (r.reason == Reason::kOk && r.why.find("closed form") != std::string::npos) ++closed;
      if (r.reason == Reason::kOk && ref.reason == Reason::kOk && r.final_cost > ref.final_cost + 1.0) ++other;
      err.push_back((r.map_from_cam.t - s.map_from_cam.t).norm());
      err_ref.push_back((ref.map_from_cam.t - s.map_from_cam.t).norm());
    }
    std::printf("| %s | %d | %d | %d | %d | %d | %.2f | %.2f |\n", row.name, n, accepted, rejected, closed, other,
                1e3 * testing::percentile(err, 0.5), 1e3 * testing::percentile(err_ref, 0.5));
  }
  return 0;
}
