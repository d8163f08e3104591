// A consumer of vlcloc::geometry alone: every header of the layer, then the exact
// two-lamp solver on a scene made with the exact disk -> conic projection.
#include <vlcloc/attitude.hpp>
#include <vlcloc/camera.hpp>
#include <vlcloc/common.hpp>
#include <vlcloc/conic.hpp>
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/crlb.hpp>
#include <vlcloc/led_map.hpp>
#include <vlcloc/observation.hpp>
#include <vlcloc/pose.hpp>
#include <vlcloc/solvers.hpp>

// None of the compiled layers' dependencies may come in through these headers.
#if defined(CV_VERSION) || defined(OPENCV_CORE_HPP) || defined(YAML_CPP_API) || defined(CERES_VERSION_MAJOR)
#error "a vlcloc::geometry header includes OpenCV, yaml-cpp or Ceres"
#endif

#include <cmath>
#include <cstdio>

int main() {
  using namespace vlcloc;
  const Eigen::Matrix3d K = (Eigen::Matrix3d() << 1000, 0, 640, 0, 1000, 360, 0, 0, 1).finished();
  Pose truth;  // camera looking straight up, 2 m below the lamps
  truth.t = {0.3, 0.2, 1.0};
  const Eigen::Vector3d l1(0, 0, 3), l2(1, 0, 3);
  const double r = 0.1;
  const auto c1 = disk_image_conic(K, truth, l1, r);
  const auto c2 = disk_image_conic(K, truth, l2, r);
  if (!c1 || !c2) return 1;
  AttitudeMeasurement att;
  att.R_map_cam = truth.R;
  const ExactSolution s = solve_two_lamp_exact(K, {{*c1, l1, r, {}}, {*c2, l2, r, {}}}, att);
  if (!s.ok()) return 2;
  const double err = (s.map_from_cam.t - truth.t).norm();
  std::printf("geometry-only consumer: position error %.3g m\n", err);
  return err < 1e-9 ? 0 : 3;
}
