// Fuzz target: camera calibration YAML (OpenCV FileStorage, ROS, Kalibr) through
// load_camera_file. Accepts only a validated camera or a DatasetError.
#include "fuzz_support.hpp"

#include <vlcloc/dataset.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = vlcloc::fuzz::scratch_dir() / "camera.yaml";
  vlcloc::fuzz::write_bytes(path, data, size);
  try {
    const vlcloc::CameraFile f = vlcloc::load_camera_file(path.string());
    vlcloc::fuzz::check_camera(f.camera);
  } catch (const vlcloc::DatasetError& e) {
    vlcloc::fuzz::require(e.file == path.string(), "DatasetError names another file");
  }
  return 0;
}
