// A consumer of the installed package through vlcloc::vlcloc alone (every layer):
// a conic from the geometry layer, a Localizer (localizer and refine layers) that
// finds no lamp in a dark frame (core layer: the decoder), and the survey layer.
#include <vlcloc/vlcloc.hpp>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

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

  Camera camera;
  camera.width = 1280;
  camera.height = 720;
  camera.K = K;
  camera.line_time_s = 20e-6;
  LedMap map;
  map.lamps = {{"L1", l1, 0.1, 1000.0, 0.5, true}, {"L2", l2, 0.1, 1500.0, 0.5, true}};
  const Localizer localizer(camera, map);
  const std::vector<std::uint8_t> dark(static_cast<std::size_t>(camera.width) * camera.height, 0);
  const ImageView frame{dark.data(), camera.width, camera.height, 1, PixelDepth::k8U, camera.width};
  const LocalizationResult r = localizer.localize(frame, 0, std::nullopt);
  std::printf("dark frame: %s (%s); survey %s\n", std::string(to_string(r.reason)).c_str(), r.why.c_str(),
              survey_available() ? "available" : "unavailable (no Ceres)");
  return r.reason == Reason::kNoLamp ? 0 : 4;
}
