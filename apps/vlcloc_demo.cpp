// vlcloc_demo: the patent's two-LED solver on a built-in scene, printing the
// recovered position beside the truth.
#include <vlcloc/attitude.hpp>
#include <vlcloc/common.hpp>
#include <vlcloc/conic.hpp>
#include <vlcloc/pose.hpp>
#include <vlcloc/solvers/patent.hpp>

#include <cstdio>
#include <cstring>
#include <string>

using namespace vlcloc;

int main(int argc, char** argv) {
  if (argc > 1 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))) {
    std::printf(
        "usage: vlcloc_demo\n"
        "Renders the exact image conics of two ceiling lamps seen by a tilted camera,\n"
        "solves the pose with the patent's closed-form two-LED solver and prints the\n"
        "recovered position beside the truth.\n");
    return 0;
  }
  // Two lamps 1.2 m apart on a 3 m ceiling; the camera 1.2 m high, tilted by about 10 degrees.
  const Eigen::Matrix3d K = (Eigen::Matrix3d() << 1400, 0, 959.5, 0, 1400, 539.5, 0, 0, 1).finished();
  const double radius = 0.075, map_north = deg_to_rad(30.0);
  const Eigen::Vector3d lamp1(0.0, 0.0, 3.0), lamp2(1.2, 0.0, 3.0);
  PatentAngles truth_angles;
  truth_angles.azimuth_rad = deg_to_rad(0.0);
  truth_angles.roll_rad = deg_to_rad(-10.0);
  truth_angles.pitch_rad = deg_to_rad(2.0);
  const Eigen::Matrix3d R_enu_cam = attitude_from_patent_angles(truth_angles);
  Pose truth;
  truth.R = map_from_enu(map_north) * R_enu_cam;
  truth.t = {0.6, -0.15, 1.2};

  PatentProblem problem;
  problem.focal_px = K(0, 0);
  problem.principal_point_px = {K(0, 2), K(1, 2)};
  problem.lamp_radius_m = radius;
  problem.map_north_rad = map_north;
  problem.angles = patent_angles_from_attitude(R_enu_cam);
  const Eigen::Vector3d lamps[2] = {lamp1, lamp2};
  for (int k = 0; k < 2; ++k) {
    const auto conic = disk_image_conic(K, truth, lamps[k], radius);
    const auto e = conic ? ellipse_from_conic(*conic) : std::nullopt;
    if (!e) {
      std::fprintf(stderr, "lamp %d is not visible in the built-in scene\n", k + 1);
      return 1;
    }
    problem.lamps[k] = {e->center_px, e->semi_major_px, lamps[k]};
    std::printf("lamp %d: ellipse centre (%.2f, %.2f) px, semi-axes %.2f x %.2f px\n", k + 1, e->center_px.x(),
                e->center_px.y(), e->semi_major_px, e->semi_minor_px);
  }
  std::printf("angle sensor: tilt %.2f deg, AZIMUTH %.2f deg, ROLL %.2f deg\n", rad_to_deg(problem.angles.tilt_rad),
              rad_to_deg(problem.angles.azimuth_rad), rad_to_deg(problem.angles.roll_rad));
  const PatentSolution s = solve_two_led_patent(problem);
  if (!s.ok()) {
    std::printf("patent solver failed: %s (%s)\n", std::string(to_string(s.reason)).c_str(), s.why.c_str());
    return 1;
  }
  std::printf("Z candidates: %.4f %.4f %.4f %.4f m -> Z = %.4f m (pair %d,%d)\n", s.z_candidates_m[0],
              s.z_candidates_m[1], s.z_candidates_m[2], s.z_candidates_m[3], s.Z_m, s.chosen_pair[0] + 1,
              s.chosen_pair[1] + 1);
  std::printf("%s\n", s.why.c_str());
  std::printf("recovered position: %8.4f %8.4f %8.4f m\n", s.position_m.x(), s.position_m.y(), s.position_m.z());
  std::printf("true position:      %8.4f %8.4f %8.4f m\n", truth.t.x(), truth.t.y(), truth.t.z());
  std::printf("error: %.1f mm\n", 1000.0 * (s.position_m - truth.t).norm());
  return 0;
}
