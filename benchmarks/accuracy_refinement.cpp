// Accuracy of the Ceres refinement against the exact closed form and the
// Cramer-Rao bound, by camera height below the lamps and tilt. Prints the
// markdown table for docs/accuracy.md and writes a CSV for the plot
// (benchmarks/plot_refinement_accuracy.py).
//
// Per trial: a random 2-lamp scene (tests/support/scenes.hpp), 200 rim points per
// lamp projected through the camera (vlcloc::project) plus isotropic Gaussian
// noise of 0.3 px per axis, an angle sensor with 0.3 deg gravity error per tilt
// axis and 3 deg compass error. The exact solver (solve_two_lamp_exact) runs on
// conics fitted to the rim points (fit_conic_direct) with the noisy gravity; the
// refinement starts from its pose. The bound is pose_crlb for the same model.
//
// Usage: accuracy_refinement [trials_per_bin=400] [csv_path] [seed=1] [dense|ceres]
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/crlb.hpp>
#include <vlcloc/refinement.hpp>
#include <vlcloc/solvers/exact.hpp>

#include <support/rim_points.hpp>
#include <support/scenes.hpp>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

using namespace vlcloc;

namespace {

struct Bin {
  double depth_lo = 0, depth_hi = 0, tilt_lo_deg = 0, tilt_hi_deg = 0;
  int trials = 0, exact_ok = 0, refined_ok = 0, rejected = 0;
  double se_refined = 0.0, se_exact = 0.0, crlb_sq = 0.0;
  std::vector<double> err_refined, err_exact;
  std::array<int, 3> within_sigma{};
  int with_cov = 0;
};

// Angle between the cameras' "up" directions (map z seen in each camera frame).
double tilt_error_rad(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  const Eigen::Vector3d a = A.transpose() * Eigen::Vector3d::UnitZ(), b = B.transpose() * Eigen::Vector3d::UnitZ();
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::atoi(argv[1]) : 400;
  const std::string csv_path = argc > 2 ? argv[2] : "";
  const unsigned seed = argc > 3 ? static_cast<unsigned>(std::atoi(argv[3])) : 1u;
  const bool use_ceres = argc > 4 && std::string(argv[4]) == "ceres";
  if (use_ceres && !refinement_backend_available(RefinementBackend::kCeres)) {
    std::fprintf(stderr, "accuracy_refinement: vlcloc was built without Ceres (the dense backend needs none)\n");
    return 2;
  }
  const int points = 200;
  const double sigma_px = 0.3, gravity_sigma = deg_to_rad(0.3), yaw_sigma = deg_to_rad(3.0);
  const std::array<double, 5> depths{1.0, 1.5, 2.0, 2.5, 3.0};
  const std::array<double, 5> tilts{0.0, 10.0, 20.0, 28.0, 35.0};
  std::vector<Bin> bins;
  for (std::size_t i = 0; i + 1 < depths.size(); ++i)
    for (std::size_t j = 0; j + 1 < tilts.size(); ++j) {
      Bin b;
      b.depth_lo = depths[i];
      b.depth_hi = depths[i + 1];
      b.tilt_lo_deg = tilts[j];
      b.tilt_hi_deg = tilts[j + 1];
      bins.push_back(b);
    }

  std::mt19937 rng(seed);
  RefinementOptions ropt;
  ropt.rim_sigma_px = sigma_px;
  ropt.backend = use_ceres ? RefinementBackend::kCeres : RefinementBackend::kDense;
  double refine_seconds = 0.0;
  int refine_calls = 0;
  for (Bin& b : bins) {
    testing::SceneOptions so;
    so.min_depth = b.depth_lo;
    so.max_depth = b.depth_hi;
    so.min_tilt_rad = deg_to_rad(b.tilt_lo_deg);
    so.max_tilt_rad = deg_to_rad(b.tilt_hi_deg);
    so.lamps = 2;
    for (int t = 0; t < trials; ++t) {
      const auto s = testing::random_scene(rng, so);
      std::vector<LampObservation> obs;
      const bool fitted =
          testing::noisy_observations(s.camera, s.map_from_cam, s.lamp_positions, s.lamp_radius, points, sigma_px, rng, &obs);
      const auto att = testing::noisy_attitude(s.map_from_cam.R, gravity_sigma, yaw_sigma, rng);
      ++b.trials;
      if (!fitted) continue;
      const auto ex = solve_two_lamp_exact(s.camera.K, {obs[0], obs[1]}, att);
      if (!ex.ok()) continue;
      ++b.exact_ok;
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = refine_pose(s.camera, obs, ex.map_from_cam, &att, ropt);
      refine_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ++refine_calls;
      // Both estimators are scored on the same trials; a rejected refinement
      // returns (and is scored as) the exact start.
      if (r.reason == Reason::kOk) ++b.refined_ok;
      else {
        ++b.rejected;
        // Why: the candidate without the acceptance bound, and the sensor's own error.
        RefinementOptions unbounded = ropt;
        unbounded.prior_bound_probability = 1e-300;
        const auto c = refine_pose(s.camera, obs, ex.map_from_cam, &att, unbounded);
        const auto from_truth = refine_pose(s.camera, obs, s.map_from_cam, &att, unbounded);
        std::fprintf(stderr,
                     "refinement %s: %s | sensor tilt error %.2f deg; unbounded candidate: %s, error %.2f mm, "
                     "tilt error %.2f deg, cost %.2f (from the truth: error %.2f mm, cost %.2f); exact start %.2f mm\n",
                     std::string(to_string(r.reason)).c_str(), r.why.c_str(),
                     rad_to_deg(tilt_error_rad(att.R_map_cam, s.map_from_cam.R)), std::string(to_string(c.reason)).c_str(),
                     1e3 * (c.map_from_cam.t - s.map_from_cam.t).norm(),
                     rad_to_deg(tilt_error_rad(c.map_from_cam.R, s.map_from_cam.R)), c.final_cost,
                     1e3 * (from_truth.map_from_cam.t - s.map_from_cam.t).norm(), from_truth.final_cost,
                     1e3 * (ex.map_from_cam.t - s.map_from_cam.t).norm());
      }
      const double e_ref = (r.map_from_cam.t - s.map_from_cam.t).norm();
      const double e_ex = (ex.map_from_cam.t - s.map_from_cam.t).norm();
      b.se_refined += e_ref * e_ref;
      b.se_exact += e_ex * e_ex;
      b.err_refined.push_back(e_ref);
      b.err_exact.push_back(e_ex);
      AttitudeMeasurement prior;
      prior.gravity_sigma_rad = gravity_sigma;
      prior.yaw_sigma_rad = yaw_sigma;
      const auto bound = pose_crlb(s.camera, s.lamp_positions, s.lamp_radius, s.map_from_cam, points, sigma_px, &prior);
      b.crlb_sq += bound.position_rmse_bound_m * bound.position_rmse_bound_m;
      if (r.has_covariance) {
        ++b.with_cov;
        for (int k = 0; k < 3; ++k)
          if (std::abs(r.map_from_cam.t[k] - s.map_from_cam.t[k]) <= std::sqrt(r.covariance(k, k))) ++b.within_sigma[k];
      }
    }
  }

  std::printf("| height below lamps (m) | tilt (deg) | trials | RMSE refined (mm) | RMSE exact (mm) | CRLB (mm) |"
              " refined / CRLB | exact / refined | median refined (mm) | median exact (mm) | rejected |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    csv << "depth_lo_m,depth_hi_m,tilt_lo_deg,tilt_hi_deg,trials,rmse_refined_m,rmse_exact_m,crlb_m,"
           "median_refined_m,median_exact_m,rejected\n";
  }
  int all_n = 0, all_rej = 0, all_cov = 0;
  double all_ref = 0.0, all_ex = 0.0, all_crlb = 0.0, worst_ratio = 0.0;
  std::array<int, 3> all_within{};
  for (const Bin& b : bins) {
    const int n = static_cast<int>(b.err_refined.size());
    if (n == 0) continue;
    const double rr = std::sqrt(b.se_refined / n), re = std::sqrt(b.se_exact / n), rc = std::sqrt(b.crlb_sq / n);
    const double mr = testing::percentile(b.err_refined, 0.5), me = testing::percentile(b.err_exact, 0.5);
    worst_ratio = std::max(worst_ratio, rr / rc);
    std::printf("| %.1f-%.1f | %.0f-%.0f | %d | %.2f | %.2f | %.2f | %.3f | %.2f | %.2f | %.2f | %d |\n", b.depth_lo,
                b.depth_hi, b.tilt_lo_deg, b.tilt_hi_deg, n, 1e3 * rr, 1e3 * re, 1e3 * rc, rr / rc, re / rr, 1e3 * mr,
                1e3 * me, b.rejected);
    if (csv.is_open())
      csv << b.depth_lo << ',' << b.depth_hi << ',' << b.tilt_lo_deg << ',' << b.tilt_hi_deg << ',' << n << ',' << rr
          << ',' << re << ',' << rc << ',' << mr << ',' << me << ',' << b.rejected << '\n';
    all_n += n;
    all_rej += b.rejected;
    all_ref += b.se_refined;
    all_ex += b.se_exact;
    all_crlb += b.crlb_sq;
    all_cov += b.with_cov;
    for (int k = 0; k < 3; ++k) all_within[k] += b.within_sigma[k];
  }
  const int exact_fail = [&] {
    int f = 0;
    for (const Bin& b : bins) f += b.trials - b.exact_ok;
    return f;
  }();
  std::printf("\nAll bins: %d trials, RMSE refined %.2f mm, exact %.2f mm, CRLB %.2f mm, refined/CRLB %.3f "
              "(worst bin %.3f), refinement rejected %d, exact solver failed %d\n",
              all_n, 1e3 * std::sqrt(all_ref / all_n), 1e3 * std::sqrt(all_ex / all_n), 1e3 * std::sqrt(all_crlb / all_n),
              std::sqrt(all_ref / all_crlb), worst_ratio, all_rej, exact_fail);
  std::printf("Calibration: errors within the reported 1 sigma: x %.1f%%, y %.1f%%, z %.1f%% (%d poses with covariance)\n",
              100.0 * all_within[0] / all_cov, 100.0 * all_within[1] / all_cov, 100.0 * all_within[2] / all_cov, all_cov);
  std::printf("Mean refine_pose time in this loop (%s backend): %.1f us over %d calls (with covariance)\n",
              use_ceres ? "ceres" : "dense", 1e6 * refine_seconds / std::max(1, refine_calls), refine_calls);
  return 0;
}
