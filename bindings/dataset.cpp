// Python bindings of include/vlcloc/dataset.hpp: the dataset contract's files.
#include "bind.hpp"

#include <pybind11/functional.h>

#include <vlcloc/dataset.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/localizer.hpp>
#include <vlcloc/replay.hpp>
#include <vlcloc/simulator.hpp>

#include <cstring>
#include <functional>
#include <memory>
#include <sstream>

namespace vlcloc::python {

void bind_dataset(py::module_& m) {
  // ---- Dataset ----------------------------------------------------------------------------
  py::enum_<CalibrationFormat>(m, "CalibrationFormat", "Calibration file layout load_camera_file found.")
      .value("OPENCV", CalibrationFormat::kOpenCV)
      .value("ROS", CalibrationFormat::kROS)
      .value("KALIBR", CalibrationFormat::kKalibr);
  py::class_<CameraFile>(m, "CameraFile", "A camera read from a calibration file and the format found.")
      .def_readonly("camera", &CameraFile::camera)
      .def_readonly("format", &CameraFile::format);
  m.def("load_camera_file", &load_camera_file, py::arg("path"),
        "Reads an OpenCV, ROS or Kalibr calibration (+ rolling-shutter keys). Raises DatasetError.");
  m.def("load_camera", &load_camera, py::arg("path"), "Reads a camera calibration. Raises DatasetError.");
  m.def("save_camera", &save_camera, py::arg("camera"), py::arg("path"), "Writes OpenCV FileStorage YAML.");
  m.def("load_led_map", &load_led_map, py::arg("path"), "Reads leds.yaml. Raises DatasetError.");
  m.def("save_led_map", &save_led_map, py::arg("map"), py::arg("path"), "Writes leds.yaml.");

  py::class_<FrameRecord>(m, "FrameRecord", "frames.csv row.")
      .def(py::init([](std::int64_t t, std::string f) {
             return FrameRecord{t, std::move(f)};
           }),
           py::arg("timestamp_ns") = 0, py::arg("filename") = "")
      .def_readwrite("timestamp_ns", &FrameRecord::timestamp_ns, "Start of exposure of line 0.")
      .def_readwrite("filename", &FrameRecord::filename,
                     "Relative to DATASET/frames/; 'NAME#INDEX' names a video frame.")
      .def_readonly("line", &FrameRecord::line, "Its line in frames.csv (1-based; 0 when not read from a file).")
      .def("__repr__", [](const FrameRecord& f) {
        return "FrameRecord(timestamp_ns=" + std::to_string(f.timestamp_ns) + ", filename='" + f.filename + "')";
      });
  py::class_<AttitudeSample>(m, "AttitudeSample", "imu.csv row: R_enu_cam as a quaternion [w, x, y, z].")
      .def(py::init([](std::int64_t t, const Eigen::Vector4d& q) {
             return AttitudeSample{t, wxyz_to_quat(q)};
           }),
           py::arg("timestamp_ns") = 0, py::arg("q_enu_cam") = Eigen::Vector4d(1, 0, 0, 0))
      .def_readwrite("timestamp_ns", &AttitudeSample::timestamp_ns)
      .def_property(
          "q_enu_cam", [](const AttitudeSample& s) { return quat_to_wxyz(s.q_enu_cam); },
          [](AttitudeSample& s, const Eigen::Vector4d& q) { s.q_enu_cam = wxyz_to_quat(q); }, "[w, x, y, z].");
  py::class_<GroundTruthSample>(m, "GroundTruthSample", "groundtruth.csv row.")
      .def(py::init([](std::int64_t t, const Pose& p) {
             return GroundTruthSample{t, p};
           }),
           py::arg("timestamp_ns") = 0, py::arg("map_from_cam") = Pose{})
      .def_readwrite("timestamp_ns", &GroundTruthSample::timestamp_ns)
      .def_readwrite("map_from_cam", &GroundTruthSample::map_from_cam);

  py::class_<Dataset>(m, "Dataset",
                      "A dataset folder's index (not the images). List fields are copies; the *_ns/_positions/"
                      "_quaternions properties are numpy arrays (quaternions [w, x, y, z]).")
      .def(py::init<>())
      .def_readwrite("root", &Dataset::root)
      .def_readwrite("camera", &Dataset::camera)
      .def_readwrite("camera_format", &Dataset::camera_format)
      .def_readwrite("leds", &Dataset::leds)
      .def_readwrite("frames", &Dataset::frames)
      .def_readwrite("imu", &Dataset::imu)
      .def_readwrite("groundtruth", &Dataset::groundtruth)
      .def_property_readonly("has_imu", &Dataset::has_imu)
      .def_property_readonly("has_groundtruth", &Dataset::has_groundtruth)
      .def("frame_path", &Dataset::frame_path, py::arg("i"), "root/frames/filename of frame i (IndexError).")
      .def_property_readonly(
          "frame_timestamps_ns",
          [](const Dataset& d) {
            Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> t(static_cast<Eigen::Index>(d.frames.size()));
            for (std::size_t i = 0; i < d.frames.size(); ++i)
              t[static_cast<Eigen::Index>(i)] = d.frames[i].timestamp_ns;
            return t;
          },
          "int64 array of the frames' timestamps.")
      .def_property_readonly(
          "groundtruth_timestamps_ns",
          [](const Dataset& d) {
            Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> t(static_cast<Eigen::Index>(d.groundtruth.size()));
            for (std::size_t i = 0; i < d.groundtruth.size(); ++i)
              t[static_cast<Eigen::Index>(i)] = d.groundtruth[i].timestamp_ns;
            return t;
          })
      .def_property_readonly(
          "groundtruth_positions",
          [](const Dataset& d) {
            std::vector<Eigen::Vector3d> p;
            for (const auto& g : d.groundtruth) p.push_back(g.map_from_cam.t);
            return rows3(p);
          },
          "N x 3 true optical centres.")
      .def_property_readonly(
          "groundtruth_quaternions",
          [](const Dataset& d) {
            Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> q(static_cast<Eigen::Index>(d.groundtruth.size()),
                                                                        4);
            for (std::size_t i = 0; i < d.groundtruth.size(); ++i)
              q.row(static_cast<Eigen::Index>(i)) =
                  quat_to_wxyz(d.groundtruth[i].map_from_cam.quaternion()).transpose();
            return q;
          },
          "N x 4 true q_map_cam, [w, x, y, z].")
      .def("__repr__", [](const Dataset& d) {
        return "Dataset(root='" + d.root + "', " + std::to_string(d.frames.size()) + " frames, " +
               std::to_string(d.leds.lamps.size()) + " lamps, imu=" + (d.has_imu() ? "True" : "False") +
               ", groundtruth=" + (d.has_groundtruth() ? "True" : "False") + ")";
      });
  m.def("read_dataset", &read_dataset, py::arg("dir"),
        "Reads and checks a dataset folder's index. Raises DatasetError.");
  m.def("write_dataset_index", &write_dataset_index, py::arg("dir"), py::arg("dataset"),
        "Writes camera.yaml, leds.yaml and the CSV files.");
  m.def(
      "interpolate_attitude",
      [](const std::vector<AttitudeSample>& s, std::int64_t t) -> std::optional<Eigen::Vector4d> {
        const auto q = interpolate_attitude(s, t);
        if (!q) return std::nullopt;
        return quat_to_wxyz(*q);
      },
      py::arg("samples"), py::arg("t_ns"), "Slerped R_enu_cam [w, x, y, z] at t_ns, or None outside the samples.");
  m.def("groundtruth_at", &groundtruth_at, py::arg("dataset"), py::arg("t_ns"),
        "The ground-truth pose within 1 ms of t_ns, or None.");
  m.def(
      "read_image",
      [](const std::string& path, bool grey) {
        Image img;
        {
          py::gil_scoped_release release;
          img = read_image(path, grey ? ImageReadMode::kGrey : ImageReadMode::kAsStored);
        }
        return image_to_numpy(std::move(img));
      },
      py::arg("path"), py::arg("grey") = false,
      "Reads a still (PNG, JPEG, TIFF) as stored (8/16-bit, grey/BGR/BGRA) into numpy; grey=True: one channel "
      "(colour through the decoder's BGR2GRAY). Raises DatasetError.");
  m.def(
      "write_png", [](const std::string& path, const py::object& image) { write_png(path, image_from_numpy(image)); },
      py::arg("path"), py::arg("image"), "Writes a numpy image (uint8/uint16, 1/3/4 channels) as PNG.");
  m.def(
      "tum_line",
      [](std::int64_t t, const Pose& p) {
        std::ostringstream os;
        write_tum(os, t, p);
        return os.str();
      },
      py::arg("timestamp_ns"), py::arg("map_from_cam"), "One TUM line 'timestamp_s x y z qx qy qz qw\\n'.");
}

}  // namespace vlcloc::python
