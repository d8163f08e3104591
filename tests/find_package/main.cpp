// A consumer of the installed package: solves the built-in two-lamp scene.
#include <vlcloc/vlcloc.hpp>

#include <cstdio>

int main() {
  using namespace vlcloc;
  const Eigen::Matrix3d K = (Eigen::Matrix3d() << 1000, 0, 640, 0, 1000, 360, 0, 0, 1).finished();
  Pose pose;  // camera looking straight up from 2 m below the lamps
  pose.t = {0.3, 0.2, 1.0};
  const Eigen::Vector3d l1(0, 0, 3), l2(1, 0, 3);
  const auto c1 = disk_image_conic(K, pose, l1, 0.1);
  const auto c2 = disk_image_conic(K, pose, l2, 0.1);
  if (!c1 || !c2) return 1;
  std::printf("vlcloc %s: conic of lamp 1 has ellipse centre %.3f %.3f\n", version(),
              ellipse_from_conic(*c1)->center_px.x(), ellipse_from_conic(*c1)->center_px.y());
  return 0;
}
